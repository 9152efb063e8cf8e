//! Peak memory of one triangulation call, in bytes per point beyond the loaded input:
//! `cargo run --release --example memory -- uniform 1000000 [threads]`.
//! (Linux: resets the peak with /proc/self/clear_refs, reads VmHWM and VmRSS.)
fn status(key: &str) -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap();
    let line = s.lines().find(|l| l.starts_with(key)).unwrap();
    line.split_whitespace()
        .nth(1)
        .unwrap()
        .parse::<f64>()
        .unwrap()
        * 1024.0
}
fn main() {
    let kind = std::env::args().nth(1).unwrap_or_else(|| "uniform".into());
    let n: usize = std::env::args()
        .nth(2)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let threads: usize = std::env::args()
        .nth(3)
        .and_then(|s| s.parse().ok())
        .unwrap_or(1);
    let side = (n as f64).sqrt() as usize;
    let pts = match kind.as_str() {
        "grid" => tingrow_gen::grid(side, side),
        "clustered" => tingrow_gen::clustered(n, 1),
        "multiscale" => tingrow_gen::multiscale(n, 1),
        "lidar" => tingrow_gen::lidar_tile(n, 1),
        "circle" => tingrow_gen::circle(n, 1),
        "dups" => tingrow_gen::with_duplicates(tingrow_gen::lidar_tile(n, 1), 0.3, 2),
        _ => tingrow_gen::uniform(n, 1),
    };
    let pts = if std::env::var("PUSHLOAD").is_ok() {
        let mut v: Vec<[f64; 2]> = Vec::new();
        for p in &pts {
            v.push(*p);
        }
        drop(pts);
        v.shrink_to_fit();
        v
    } else {
        pts
    };
    let n = pts.len();
    std::fs::write("/proc/self/clear_refs", "5").unwrap();
    let before = status("VmRSS:");
    let tri = tingrow::Triangulation::builder()
        .threads(threads)
        .build(&pts)
        .unwrap();
    let peak = status("VmHWM:");
    let after = status("VmRSS:");
    println!(
        "{kind} n={n} threads={threads}: peak {:.1} B/pt, after {:.1} B/pt, engine {:.1} B/pt, {} triangles",
        (peak - before) / n as f64,
        (after - before) / n as f64,
        tri.stats.engine_bytes as f64 / n as f64,
        tri.num_triangles()
    );
}
