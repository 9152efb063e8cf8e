//! The paper's algorithms `paper-a`, `paper-b`, `paper-c` (brute-force third-point search,
//! O(n²): small sets only) give exactly the triangles of `growth`, with every property of
//! `tingrow_testkit::props`, on every family — grids and cocircular sets included.

use proptest::prelude::*;
use tingrow::{Algorithm, Duplicates};
use tingrow_gen as gen;
use tingrow_testkit::{props, sets};

const PAPER: [Algorithm; 3] = [Algorithm::PaperA, Algorithm::PaperB, Algorithm::PaperC];

fn all_agree(pts: &[[f64; 2]], policy: Duplicates, ctx: &str) {
    let z = gen::z_levels(pts.len(), 3, pts.len() as u64);
    let growth = props::checked(pts, Some(&z), policy, Algorithm::Growth)
        .unwrap_or_else(|| panic!("{ctx}: no triangulation"));
    let want = props::index_triangles(&growth.triangles);
    for algorithm in PAPER {
        let tri = props::checked(pts, Some(&z), policy, algorithm)
            .unwrap_or_else(|| panic!("{ctx}: {algorithm} failed"));
        assert!(
            props::index_triangles(&tri.triangles) == want,
            "{ctx}: {algorithm} differs from growth"
        );
        let s = &tri.stats;
        assert!(
            s.points_evaluated > 0 && s.searches > 0,
            "{ctx}: {algorithm} reports no work"
        );
        assert!(
            s.closed_points as usize <= s.vertices,
            "{ctx}: {algorithm} closed more points than exist"
        );
        if algorithm == Algorithm::PaperC {
            // Every interior point closes (its fan is complete), so C closes at least those.
            let interior = s.vertices - s.hull_vertices;
            assert!(
                s.closed_points as usize >= interior,
                "{ctx}: paper-c closed {} of {interior} interior points",
                s.closed_points
            );
        }
    }
}

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn paper_algorithms_equal_growth((kind, n, seed) in sets::any_set(sets::ALL, 120), p in 0usize..4) {
        all_agree(&sets::make(kind, n, seed), Duplicates::ALL[p], &format!("{kind:?} n={n} seed={seed}"));
    }
}

#[test]
fn paper_algorithms_equal_growth_on_grids_and_circles() {
    for (nx, ny) in [(2, 2), (3, 3), (2, 9), (10, 10), (25, 12), (30, 30)] {
        all_agree(
            &gen::grid(nx, ny),
            Duplicates::First,
            &format!("grid {nx}x{ny}"),
        );
        all_agree(
            &gen::lattice_rotated(nx, ny),
            Duplicates::Last,
            &format!("lattice {nx}x{ny}"),
        );
    }
    all_agree(
        &gen::cocircular_rings(&[5, 25, 65, 85], [3, -4]),
        Duplicates::First,
        "rings",
    );
    all_agree(
        &gen::integer_circle(3, true),
        Duplicates::First,
        "circle 125 with centre",
    );
    all_agree(
        &gen::with_duplicates(gen::grid(12, 12), 1.0, 3),
        Duplicates::Highest,
        "grid with duplicates",
    );
    all_agree(&gen::uniform(1500, 4), Duplicates::First, "uniform 1500");
}
