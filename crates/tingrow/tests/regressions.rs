//! Named regression tests: each is a minimal input that once broke (or still breaks) a
//! property, found by the fuzz target (`fuzz/`, `make fuzz`) or by the property tests.
//! Failing tests here name a core bug that has been reported to the lead and is not fixed yet.

mod common;

use common::props;
use tingrow::{Algorithm, Duplicates};

/// Core bug (validator): `tingrow::check` sorts locations with `f64::total_cmp`, which orders
/// `-0.0` before `0.0`, but compares neighbours with IEEE `!=`, which calls them equal. When
/// `(-0.0, y)` and `(0.0, y)` are not neighbours in that order they count as two locations, so
/// the validator rejects a correct mesh (the engine merges them, as IEEE equality says).
/// Minimal: point 3 is an exact duplicate of point 2; the one triangle [0, 1, 2] is right.
#[test]
fn validator_treats_signed_zeros_as_one_location() {
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-0.0, 1.0]];
    let tri = tingrow::triangulate(&pts).unwrap();
    // The engine is right (checked on canonical zeros) ...
    props::assert_triangulation(&pts, None, Duplicates::First, &tri);
    assert_eq!(tri.vertex_of[3], 2);
    // ... and the validator must accept it as given.
    let report = tingrow::check(&pts, &[[0, 1, 2]]);
    assert!(report.is_valid(), "{report}");
}

/// The engine itself merges `-0.0` and `0.0` duplicates and keeps one vertex per location,
/// for every policy and algorithm.
#[test]
fn engine_merges_signed_zero_duplicates() {
    let pts = [
        [-0.0, 5.0],
        [0.0, 1.0],
        [0.0, 5.0],
        [3.0, 0.0],
        [3.0, 4.0],
        [-0.0, -0.0],
        [0.0, 0.0],
    ];
    let z = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0];
    for algorithm in Algorithm::ALL {
        for policy in Duplicates::ALL {
            props::checked(&pts, Some(&z), policy, algorithm).expect("triangulable");
        }
    }
}
