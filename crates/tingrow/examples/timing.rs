//! Quick timing and counters of the production engine:
//! `cargo run --release --example timing -- N [uniform|grid|lidar] [reps] [threads]`.
use std::time::Instant;
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let kind = std::env::args().nth(2).unwrap_or_else(|| "uniform".into());
    let mut s = 0x2545F4914F6CDD1Du64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let pts: Vec<[f64; 2]> = match kind.as_str() {
        "grid" => {
            let side = (n as f64).sqrt() as usize;
            (0..side * side)
                .map(|i| [(i % side) as f64, (i / side) as f64])
                .collect()
        }
        "lidar" => tingrow_gen::lidar_tile(n, 6),
        _ => (0..n).map(|_| [next(), next()]).collect(),
    };
    let reps: usize = std::env::args()
        .nth(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(3);
    for _ in 0..reps {
        let c0 = cpu_seconds();
        let t = Instant::now();
        let threads: usize = std::env::args()
            .nth(4)
            .and_then(|s| s.parse().ok())
            .unwrap_or(1);
        let tri = tingrow::Triangulation::builder()
            .threads(threads)
            .build(&pts)
            .unwrap();
        if let Some(p) = &tri.stats.parallel {
            println!("  parallel: {p:?}");
        }
        let el = t.elapsed().as_secs_f64();
        let cpu = cpu_seconds() - c0;
        let st = &tri.stats;
        println!(
            "{} pts: {:.3} s = {:.0} ns/pt (cpu {:.0} ns/pt) | index {:.3} hull {:.3} growth {:.3} out {:.3} | cells/tri {:.2} evals/tri {:.2} rounds/search {:.2} exact {:.4}% pending {}",
            pts.len(), el, el * 1e9 / pts.len() as f64, cpu * 1e9 / pts.len() as f64, st.seconds.index, st.seconds.hull, st.seconds.growth, st.seconds.output,
            st.cells_visited as f64 / st.triangles as f64, st.points_evaluated as f64 / st.triangles as f64,
            st.search_rounds as f64 / st.searches as f64, 100.0 * st.exact_share(), st.pending_peak
        );
    }
}

/// User + system CPU seconds of this process (from /proc/self/stat; Linux only).
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}
