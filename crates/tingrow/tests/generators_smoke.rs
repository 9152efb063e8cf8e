mod common;
use common::*;
use tingrow::Algorithm;
use tingrow_gen as gen;

#[test]
fn growth_is_valid_on_every_generator() {
    let sets: Vec<(&str, Vec<[f64; 2]>)> = vec![
        ("uniform", gen::uniform(3000, 1)),
        ("clustered", gen::clustered(5000, 2)),
        ("multiscale", gen::multiscale(5000, 3)),
        ("grid", gen::grid(60, 40)),
        ("rotated grid", gen::rotated_grid(50, 50, 0.3)),
        ("integer circle", gen::integer_circle(3, true)),
        ("circle", gen::circle(2000, 4)),
        ("collinear runs", gen::collinear_runs(2000, 5)),
        ("duplicates", gen::with_duplicates(gen::uniform(2000, 6), 0.3, 6)),
        ("lidar tile", gen::lidar_tile(20000, 7)),
        ("tiny", gen::scaled(&gen::uniform(2000, 8), 1e-300)),
        ("huge", gen::scaled(&gen::uniform(2000, 9), 1e300)),
    ];
    for (name, pts) in sets {
        for algorithm in [Algorithm::Growth] {
            let tri = valid(&pts, algorithm);
            eprintln!("{name}: {} triangles, {} dups", tri.num_triangles(), tri.stats.duplicates);
        }
    }
}
