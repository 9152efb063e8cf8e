//! Engine statistics on a generated set: `cargo run --release --example probe -- lidar 1000000`.
use std::time::Instant;
fn main() {
    let kind = std::env::args().nth(1).unwrap_or_else(|| "uniform".into());
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let pts = match kind.as_str() {
        "lidar" => tingrow_gen::lidar_tile(n, 6),
        "lidar0" => tingrow_gen::lidar_tile(n, 6)
            .into_iter()
            .map(|p| [p[0] - 85_000.0, p[1] - 447_000.0])
            .collect(),
        _ => tingrow_gen::uniform(n, 2),
    };
    let t = Instant::now();
    let tri = tingrow::Triangulation::builder().build(&pts).unwrap();
    let st = &tri.stats;
    println!(
        "{kind} {n}: {:.3} s = {:.0} ns/pt | index {:.3} growth {:.3} | cells/tri {:.2} evals/tri {:.2} rounds/search {:.3} exact {:.4}% incircle/tri {:.2} orient/tri {:.2}",
        t.elapsed().as_secs_f64(),
        t.elapsed().as_secs_f64() * 1e9 / n as f64,
        st.seconds.index,
        st.seconds.growth,
        st.cells_visited as f64 / st.triangles as f64,
        st.points_evaluated as f64 / st.triangles as f64,
        st.search_rounds as f64 / st.searches as f64,
        100.0 * st.exact_share(),
        st.predicates.incircle as f64 / st.triangles as f64,
        st.predicates.orient as f64 / st.triangles as f64,
    );
}
