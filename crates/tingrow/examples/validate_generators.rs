//! Triangulates every generator of `tingrow-gen` and runs the exact validator:
//! `cargo run --release --example validate_generators -- [n]`.
use tingrow_gen as gen;

fn main() {
    let n: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(20_000);
    let side = (n as f64).sqrt() as usize;
    let sets: Vec<(&str, Vec<[f64; 2]>)> = vec![
        ("uniform", gen::uniform(n, 1)),
        ("clustered", gen::clustered(n, 2)),
        ("multiscale", gen::multiscale(n, 3)),
        ("grid", gen::grid(side, side)),
        ("rotated grid", gen::rotated_grid(side, side, 0.3)),
        ("integer circle", gen::integer_circle(4, true)),
        ("circle", gen::circle(n, 4)),
        ("collinear runs", gen::collinear_runs(n, 5)),
        (
            "duplicates",
            gen::with_duplicates(gen::uniform(n, 6), 0.3, 6),
        ),
        ("lidar tile", gen::lidar_tile(n, 7)),
        ("tiny", gen::scaled(&gen::uniform(n, 8), 1e-300)),
        ("huge", gen::scaled(&gen::uniform(n, 9), 1e300)),
    ];
    let mut failed = 0;
    for (name, pts) in sets {
        let tri = tingrow::triangulate(&pts).unwrap_or_else(|e| panic!("{name}: {e}"));
        let report = tingrow::check_flat(&pts, &tri.triangles);
        let s = &tri.stats;
        println!(
            "{name:>15}: {:>8} tri, valid {} | cells/tri {:.2} evals/tri {:.2} rounds {:.2} exact {:.3}%",
            tri.num_triangles(),
            report.is_valid(),
            s.cells_visited as f64 / s.triangles as f64,
            s.points_evaluated as f64 / s.triangles as f64,
            s.search_rounds as f64 / s.searches as f64,
            100.0 * s.exact_share()
        );
        if !report.is_valid() {
            failed += 1;
            println!("{report}");
        }
        let canon = |t: &tingrow::Triangulation| {
            let mut v: Vec<[u32; 3]> = t
                .triangle_iter()
                .map(|mut x| {
                    let m = (0..3).min_by_key(|&k| x[k]).unwrap();
                    x.rotate_left(m);
                    x
                })
                .collect();
            v.sort_unstable();
            v
        };
        let reference = canon(&tri);
        for (threads, tiles) in [(2, 4), (3, 1), (8, 16)] {
            let par = tingrow::Triangulation::builder()
                .threads(threads)
                .tiles_per_thread(tiles)
                .build(&pts)
                .unwrap();
            let split = par.stats.parallel.unwrap();
            let same = canon(&par) == reference;
            println!(
                "{:>17} threads {threads} tiles {:>3}: same {same}, final pass {:.1}%",
                "",
                split.tiles,
                100.0 * split.final_pass_triangles as f64 / par.num_triangles() as f64
            );
            if !same {
                failed += 1;
            }
        }
    }
    std::process::exit(if failed == 0 { 0 } else { 1 });
}
