//! Timing of thin strips (a known hard case for growth): `cargo run --release --example strip_timing`.
use std::time::Instant;
fn main() {
    for n in [2000usize, 8000, 32000] {
        for (name, pts) in [
            ("near_collinear", tingrow_gen::near_collinear(n, 1)),
            ("grid 2xN", tingrow_gen::grid(2, n / 2)),
            ("grid 3xN", tingrow_gen::grid(3, n / 3)),
        ] {
            let t = Instant::now();
            let tri = tingrow::triangulate(&pts).unwrap();
            let s = &tri.stats;
            println!(
                "{name:>15} n={n:>6}: {:>8.1} ms, cells/tri {:>8.1}, evals/tri {:>8.1}, rounds {:.2}",
                t.elapsed().as_secs_f64() * 1e3,
                s.cells_visited as f64 / s.triangles as f64,
                s.points_evaluated as f64 / s.triangles as f64,
                s.search_rounds as f64 / s.searches as f64
            );
        }
    }
}
