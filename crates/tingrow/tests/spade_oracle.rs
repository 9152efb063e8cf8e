//! On general-position sets the Delaunay triangulation is unique, so the engine must give
//! exactly spade's triangle set (spade is a dev-dependency only). Every case first asserts
//! that the set *is* in general position for the test's purpose (no interior edge with an
//! exactly cocircular quad), so a comparison is never silently vacuous.

use proptest::prelude::*;
use tingrow::{Algorithm, Duplicates};
use tingrow_testkit::{props, sets};

fn same_as_spade(pts: &[[f64; 2]], ctx: &str) {
    let tri = props::checked(pts, None, Duplicates::First, Algorithm::Growth)
        .unwrap_or_else(|| panic!("{ctx}: no triangulation"));
    assert!(
        tingrow_testkit::strictly_delaunay(pts, &tri),
        "{ctx}: set has an exactly cocircular interior quad; not general position"
    );
    let ours = props::coord_triangles(pts, &tri.triangles);
    let theirs = tingrow_testkit::spade_triangles(pts);
    assert_eq!(
        ours.len(),
        theirs.len(),
        "{ctx}: triangle count differs from spade"
    );
    assert!(
        ours == theirs,
        "{ctx}: {} triangles differ from spade's",
        ours.symmetric_difference(&theirs).count()
    );
}

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn growth_equals_spade_on_general_position_sets((kind, n, seed) in sets::any_set(sets::GENERAL, 2000)) {
        same_as_spade(&sets::make(kind, n, seed), &format!("{kind:?} n={n} seed={seed}"));
    }
}

#[test]
fn growth_equals_spade_on_large_sets() {
    same_as_spade(&tingrow_gen::uniform(200_000, 11), "uniform 200k");
    same_as_spade(&tingrow_gen::clustered(100_000, 12), "clustered 100k");
    same_as_spade(&tingrow_gen::multiscale(100_000, 13), "multiscale 100k");
}
