//! Times the exact validator on a triangulation of uniform points:
//! `cargo run --release --example check_timing -- 1000000`.
fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let pts = tingrow_gen::uniform(n, 3);
    let tri = tingrow::triangulate(&pts).unwrap();
    let t = std::time::Instant::now();
    let report = tingrow::check_flat(&pts, &tri.triangles);
    println!(
        "{n} points: check {:.2} s, valid {}",
        t.elapsed().as_secs_f64(),
        report.is_valid()
    );
}
