//! Every named shape family (`tingrow_gen::shapes::FAMILIES`) is triangulated exactly, and the
//! third-point search stays within its documented cost: points evaluated per triangle (a
//! machine-independent, deterministic counter on one thread) at most the bound below.
//!
//! The same for the cells and blocks of cells the best-first phase bounded per triangle (the
//! cost of ordering the search): a search that queued every live cell of its query box, as the
//! engine did before blocks (`index::BLOCK_CELLS`), bounds 12.4 cells a triangle on the
//! contours at 20k points and 30 at 250k (it grows with n); with blocks 6.9 and 7.7; with the
//! warm start from the front (`Engine::find_third`) 2.7 and 2.9.
//!
//! The bounds are the measured counts with about 20% of room (BENCHMARKS.md, "Shapes"). On the
//! families where an exact growth search is quadratic (points on one circle; two rows whose
//! hull runs are nearly collinear) growth gives way to the second engine (`crate::fallback`)
//! once its work runs ahead of the triangles made (`fallback::RATE`, 96 a triangle past a
//! floor of 2^18) or its budget is spent (`128 n + 2^20`, about 75 a triangle at 50k points).
//! Their bounds are the rate's measured counts: without the rate, only the budget stops
//! growth, and two mm-rounded rows of 50k points evaluated 37 points a triangle with a budget
//! of `64 n` (bound 4).

use tingrow::{MadeBy, Triangulation};

/// (family, n, most points evaluated per triangle, most cells bounded per triangle).
const BOUNDS: &[(&str, usize, f64, f64)] = &[
    ("uniform", 20_000, 10.0, 1.0),
    ("clustered", 20_000, 17.0, 1.0),
    ("multiscale", 20_000, 16.5, 1.0),
    ("grid", 20_000, 7.5, 1.0),
    ("lidar-like", 20_000, 10.0, 1.0),
    ("contours", 20_000, 19.0, 3.2),
    ("scan-lines", 20_000, 31.0, 6.5),
    ("corridor", 20_000, 12.0, 2.5),
    ("clipped-tile", 20_000, 12.0, 3.5),
    ("cocircular-rings", 20_000, 15.5, 1.5),
    ("collinear-runs", 20_000, 10.5, 1.0),
    ("circle", 50_000, 3.0, 2.0),
    ("two-rows-float", 50_000, 1.0, 1.0),
    ("two-rows-mm", 50_000, 4.0, 3.5),
];

#[test]
fn every_family_has_a_bound() {
    for &(name, _, _) in tingrow_gen::shapes::FAMILIES {
        assert!(BOUNDS.iter().any(|b| b.0 == name), "no bound for {name}");
    }
}

#[test]
fn families_are_exact_and_within_their_search_bounds() {
    for &(name, n, bound, bounded_bound) in BOUNDS {
        let generate = tingrow_gen::shapes::family(name).expect("known family");
        let pts = generate(n, 1);
        let tri = Triangulation::builder()
            .threads(1)
            .build(&pts)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let report = tingrow::check_flat(&pts, &tri.triangles);
        assert!(report.is_valid(), "{name}: {report:?}");
        let s = &tri.stats;
        let per_triangle = s.points_evaluated as f64 / s.triangles as f64;
        assert!(
            per_triangle <= bound,
            "{name} (n = {n}): {per_triangle:.2} points evaluated per triangle, bound {bound}"
        );
        let bounded = s.cells_bounded as f64 / s.triangles as f64;
        assert!(
            bounded <= bounded_bound,
            "{name} (n = {n}): {bounded:.2} cells bounded per triangle, bound {bounded_bound}"
        );
        let engine = match name {
            "circle" => MadeBy::Convex,
            "two-rows-float" | "two-rows-mm" => MadeBy::SecondEngine,
            _ => MadeBy::Growth,
        };
        assert_eq!(s.made_by, engine, "{name} (n = {n})");
    }
}

/// The costliest family growth handles in linear time, scan lines (about 77 work a point;
/// contours about 37, uniform points 17), stays on growth where its work budget's constant
/// term no longer covers it (`128 n + 2^20`). With a budget of 64 a point, scan lines of 250k
/// points gave way to the second engine (BENCHMARKS.md, "Larger leaves"); this test fails so.
#[test]
fn scan_lines_stay_on_growth_past_the_budget_constant() {
    let pts = tingrow_gen::shapes::family("scan-lines").expect("known family")(250_000, 1);
    let tri = Triangulation::builder().threads(1).build(&pts).unwrap();
    assert!(tingrow::check_flat(&pts, &tri.triangles).is_valid());
    let s = &tri.stats;
    assert_eq!(s.made_by, MadeBy::Growth);
    let work = s.points_evaluated + 32 * s.predicates.incircle_exact;
    assert!(
        work < 100 * pts.len() as u64,
        "{work} work for {} points",
        pts.len()
    );
}

#[test]
fn families_give_the_same_triangles_on_two_threads() {
    for name in ["contours", "scan-lines", "clipped-tile"] {
        let pts = tingrow_gen::shapes::family(name).expect("known family")(20_000, 2);
        let one = Triangulation::builder().threads(1).build(&pts).unwrap();
        let two = Triangulation::builder().threads(2).build(&pts).unwrap();
        assert_eq!(triangle_set(&one), triangle_set(&two), "{name}");
    }
}

/// The multi-core engine on the families where exact growth is quadratic: its tiles and its
/// final pass have work budgets (`crate::parallel`), so the points evaluated stay within a
/// linear bound — the budgets, `128` a loaded point plus `128 n + 2^21`, with room for the one
/// search each run may finish past its budget — and the result is the one-thread triangle set,
/// proven by the validator. Without the budgets two rows of 20k points evaluate billions.
#[test]
fn multi_core_runs_on_quadratic_shapes_stay_linear() {
    for name in ["two-rows-float", "two-rows-mm"] {
        let n = 20_000;
        let pts = tingrow_gen::shapes::family(name).expect("known family")(n, 3);
        let one = Triangulation::builder().threads(1).build(&pts).unwrap();
        let two = Triangulation::builder()
            .threads(2)
            .build(&pts)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let report = tingrow::check_flat(&pts, &two.triangles);
        assert!(report.is_valid(), "{name}: {report:?}");
        let split = two.stats.parallel.expect("two threads split the work");
        let bound = 160 * (split.loaded_points + n) as u64 + (1 << 22);
        assert!(
            two.stats.points_evaluated <= bound,
            "{name}: {} points evaluated on two threads, linear bound {bound}",
            two.stats.points_evaluated
        );
        assert_eq!(triangle_set(&one), triangle_set(&two), "{name}");
    }
}

/// Points in strictly convex position (one circle, in floats and on an integer circle with
/// exact cocircular ties) go to Chew's engine (`crate::convex`) on any thread count: no growth
/// search runs (no point evaluated), the work is linear in expectation, and the result is the
/// validator-proven triangulation, the same on one and two threads and the same as an
/// independent oracle's.
#[test]
fn convex_position_skips_the_growth_search() {
    let mut ring = Vec::new();
    for x in -74i64..=74 {
        let y2 = 5525 - x * x;
        let y = (y2 as f64).sqrt() as i64;
        if y * y == y2 {
            ring.push([x as f64, y as f64]);
            ring.push([x as f64, -y as f64]);
        }
    }
    let circle = tingrow_gen::shapes::family("circle").expect("known family")(20_000, 3);
    for (name, pts) in [("circle", circle), ("integer ring", ring)] {
        let one = Triangulation::builder().threads(1).build(&pts).unwrap();
        let two = Triangulation::builder().threads(2).build(&pts).unwrap();
        assert!(
            tingrow::check_flat(&pts, &one.triangles).is_valid(),
            "{name}"
        );
        assert_eq!(one.stats.points_evaluated, 0, "{name}: no growth search");
        assert_eq!(
            one.num_triangles(),
            one.stats.vertices - 2,
            "{name}: all on the hull"
        );
        assert_eq!(triangle_set(&one), triangle_set(&two), "{name}");
        // Oracles independent of the engines: the brute-force perturbed triangulation for the
        // ring (exact ties), spade's for the float circle (no exact ties there).
        let ours = tingrow_testkit::props::coord_triangles(&pts, &one.triangles);
        if name == "integer ring" {
            assert_eq!(
                ours,
                tingrow_testkit::oracle::brute_force_triangles(&pts),
                "{name}"
            );
        } else {
            assert!(
                tingrow_testkit::strictly_delaunay(&pts, &one),
                "{name}: no exact ties"
            );
            assert_eq!(ours, tingrow_testkit::spade_triangles(&pts), "{name}");
        }
    }
}

/// The triangles as sorted vertex triples, each rotated to start at its smallest vertex.
fn triangle_set(t: &Triangulation) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = t
        .triangle_iter()
        .map(|mut x| {
            let k = (0..3).min_by_key(|&i| x[i]).unwrap();
            x.rotate_left(k);
            x
        })
        .collect();
    v.sort_unstable();
    v
}
