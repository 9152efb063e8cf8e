//! Points on a line with tiny noise (a hard case for growth).
use std::time::Instant;
fn main() {
    for n in [1000usize, 4000, 16000] {
        let mut s = 1u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|i| [i as f64 + 0.3 * rnd(), 1e-6 * rnd()])
            .collect();
        let t = Instant::now();
        let tri = tingrow::triangulate(&pts).unwrap();
        let st = &tri.stats;
        println!(
            "n={n}: {:.1} ms, evals/tri {:.1}, hull {}",
            t.elapsed().as_secs_f64() * 1e3,
            st.points_evaluated as f64 / st.triangles as f64,
            st.hull_vertices
        );
    }
}
