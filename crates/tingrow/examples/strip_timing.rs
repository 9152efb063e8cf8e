//! Timing of thin strips and other slow shapes: `cargo run --release --example strip_timing`.
use std::time::Instant;
fn main() {
    for n in [2000usize, 8000] {
        for (name, pts) in [
            ("rotated 2xN", tingrow_gen::rotated_grid(2, n / 2, 0.3)),
            ("near_collinear", tingrow_gen::near_collinear(n, 1)),
            ("circle", tingrow_gen::circle(n, 1)),
            ("noisy line", noisy_line(n)),
        ] {
            let t = Instant::now();
            let tri = tingrow::triangulate(&pts).unwrap();
            let s = &tri.stats;
            println!(
                "{name:>15} n={n:>6}: {:>8.1} ms, cells/tri {:>8.1}, evals/tri {:>8.1}, rounds {:.2}, exact {:.1}%",
                t.elapsed().as_secs_f64() * 1e3,
                s.cells_visited as f64 / s.triangles as f64,
                s.points_evaluated as f64 / s.triangles as f64,
                s.search_rounds as f64 / s.searches as f64,
                100.0 * s.exact_share()
            );
        }
    }
}

/// Points along the x axis, one apart with up to 0.3 of jitter in x and 1e-6 in y: a hull made of
/// one nearly collinear run.
fn noisy_line(n: usize) -> Vec<[f64; 2]> {
    let mut s = 1u64;
    let mut rnd = || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|i| [i as f64 + 0.3 * rnd(), 1e-6 * rnd()])
        .collect()
}
