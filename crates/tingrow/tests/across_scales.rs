//! The family that broke the paper's algorithm A (issue 13): collinear and nearly collinear
//! runs at scales from 1e−60 to 1e3 along one random lattice direction, the same direction
//! again many orders of magnitude larger, a few points off the line, duplicates
//! (`tingrow_gen::collinear_across_scales`). All four algorithms must give a triangulation that
//! passes every check of `tingrow_testkit::props` (the exact validator, twins, hull, 2V − H − 2,
//! perturbed Delaunay), and the same triangles, under every duplicate policy.

use proptest::prelude::*;
use tingrow::{Algorithm, Duplicates};
use tingrow_testkit::{props, sets};

fn all_four_agree(n: usize, seed: u64, policy: Duplicates) {
    let pts = tingrow_gen::collinear_across_scales(n, seed);
    let ctx = format!(
        "collinear_across_scales({n}, {seed}) ({} points)",
        pts.len()
    );
    let z = tingrow_gen::z_levels(pts.len(), 3, seed);
    let results: Vec<_> = Algorithm::ALL
        .iter()
        .map(|&algorithm| props::checked(&pts, Some(&z), policy, algorithm))
        .collect();
    // The generator keeps one point surely off the line: every algorithm must triangulate.
    let growth = results[0]
        .as_ref()
        .unwrap_or_else(|| panic!("{ctx}: growth made no triangulation"));
    let want = props::index_triangles(&growth.triangles);
    for (tri, algorithm) in results.iter().zip(Algorithm::ALL) {
        let tri = tri
            .as_ref()
            .unwrap_or_else(|| panic!("{ctx}: {algorithm} made no triangulation"));
        assert!(
            props::index_triangles(&tri.triangles) == want,
            "{ctx}: {algorithm}/{policy} differs from growth"
        );
    }
}

proptest! {
    #![proptest_config(sets::config(512))]

    #[test]
    fn all_algorithms_agree_on_runs_across_scales(n in 4usize..60, seed in any::<u64>(), p in 0usize..4) {
        all_four_agree(n, seed, Duplicates::ALL[p]);
    }
}

/// The first 300 seeds at a few sizes, every policy: a fixed sweep that does not depend on
/// proptest's random seeds.
#[test]
fn all_algorithms_agree_on_the_first_seeds() {
    for seed in 0..300u64 {
        let n = [5, 9, 16, 30, 48][seed as usize % 5];
        all_four_agree(n, seed, Duplicates::ALL[(seed / 5) as usize % 4]);
    }
}
