//! Property tests of the production engine over every point-set family (proptest, 256+ cases
//! each, up to 2000 points): every case passes the exact validator and all the independent
//! checks of `tingrow_testkit::props` (twin relation, hull, duplicate policy, 2V − H − 2, perturbed
//! Delaunay). The duplicate policy is drawn per case (every policy on every case in the
//! duplicates test); the other policies and the z-free run must give the same mesh up to the
//! choice of representatives.

use proptest::prelude::*;
use tingrow::{Algorithm, Duplicates};
use tingrow_testkit::props;
use tingrow_testkit::sets::{self, Kind};

/// Triangulates one generated set with z under `policies` (the first one fully checked, the
/// others checked against it) and without z.
fn check_family_case(kind: Kind, n: usize, seed: u64, policies: &[Duplicates]) {
    let pts = sets::make(kind, n, seed);
    let ctx = format!("{kind:?} n={} seed={seed}", pts.len());
    let z = tingrow_gen::z_levels(pts.len(), 3, seed ^ 0x9e37_79b9);
    // `checked` asserts the right typed error if there is one; these families always have
    // three non-collinear points, so there must be none.
    let base = props::checked(&pts, Some(&z), policies[0], Algorithm::Growth)
        .unwrap_or_else(|| panic!("{ctx}: the family must give a triangulable set"));
    for &policy in &policies[1..] {
        let tri = props::build(&pts, Some(&z), policy, Algorithm::Growth)
            .unwrap_or_else(|e| panic!("{ctx}: {e}"));
        props::assert_same_mesh_other_policy(&pts, Some(&z), policy, &base, &tri);
    }
    // Without z the z-free policies give the same mesh; the z policies are refused.
    let free = if policies[0].needs_z() {
        Duplicates::First
    } else {
        policies[0]
    };
    let no_z =
        props::build(&pts, None, free, Algorithm::Growth).unwrap_or_else(|e| panic!("{ctx}: {e}"));
    props::assert_same_mesh_other_policy(&pts, None, free, &base, &no_z);
    assert_eq!(
        props::build(&pts, None, Duplicates::Lowest, Algorithm::Growth).unwrap_err(),
        tingrow::Error::MissingZ
    );
}

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn general_position_sets((kind, n, seed) in sets::any_set(sets::GENERAL, 2000), p in 0usize..4) {
        check_family_case(kind, n, seed, &[Duplicates::ALL[p]]);
    }

    #[test]
    fn integer_and_rotated_grids((kind, n, seed) in sets::any_set(sets::GRIDS, 2000), p in 0usize..4) {
        check_family_case(kind, n, seed, &[Duplicates::ALL[p]]);
    }

    #[test]
    fn points_on_circles((kind, n, seed) in sets::any_set(sets::COCIRCULAR, 2000), p in 0usize..4) {
        check_family_case(kind, n, seed, &[Duplicates::ALL[p]]);
    }

    #[test]
    fn collinear_runs((kind, n, seed) in sets::any_set(sets::COLLINEAR, 2000), p in 0usize..4) {
        check_family_case(kind, n, seed, &[Duplicates::ALL[p]]);
    }

    #[test]
    fn duplicates_under_every_policy((kind, n, seed) in sets::any_set(sets::DUPLICATES, 2000), p in 0usize..4) {
        // Every policy on every case, the fully checked one rotating.
        let mut policies = Duplicates::ALL;
        policies.rotate_left(p);
        check_family_case(kind, n, seed, &policies);
    }

    #[test]
    fn clustered_and_multiscale((kind, n, seed) in sets::any_set(&[Kind::Clustered, Kind::Multiscale], 2000), p in 0usize..4) {
        check_family_case(kind, n, seed, &[Duplicates::ALL[p]]);
    }

    #[test]
    fn millimetre_quantised_tiles((kind, n, seed) in sets::any_set(sets::TILES, 2000), p in 0usize..4) {
        check_family_case(kind, n, seed, &[Duplicates::ALL[p]]);
    }

    #[test]
    fn coordinates_near_1e300_and_1e_minus_300((kind, n, seed) in sets::any_set(sets::EXTREME, 2000), p in 0usize..4) {
        check_family_case(kind, n, seed, &[Duplicates::ALL[p]]);
    }
}

/// Every family once at a size well past the property tests' 2000 points, under every policy.
#[test]
fn every_family_at_twenty_thousand_points() {
    for (k, &kind) in sets::ALL.iter().enumerate() {
        let mut policies = Duplicates::ALL;
        policies.rotate_left(k % 4);
        check_family_case(kind, 20_000, 7 + k as u64, &policies);
    }
}
