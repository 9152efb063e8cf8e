//! The check the fuzz target runs on every input, shared with the test suite (the fuzz target
//! includes this file, `oracle.rs` and `props.rs` by path): decode the bytes into a small
//! point set with degenerate structure (`tingrow_gen::bytes`), then
//!
//! * the engine returns the predicted typed error, or a triangulation with every property of
//!   `props::assert_triangulation` (validator, twins, hull, duplicates, 2V − H − 2,
//!   perturbed Delaunay) — and never panics or hangs;
//! * the reversed input gives the same triangles as coordinates;
//! * on sets of at most 16 distinct points, the brute-force oracle gives the same triangles;
//! * on sets of at most 64 points, the paper's algorithm C gives the same triangles as growth.
#![allow(dead_code)]

use super::{oracle, props};
use tingrow::{Algorithm, Duplicates};
use tingrow_gen::bytes::{decode, FuzzCase};

/// Decodes and checks one fuzz input (panics on any violated property).
pub fn check_bytes(data: &[u8]) {
    check_case(&decode(data));
}

/// Checks one decoded case.
///
/// With `TINGROW_FUZZ_CANONICAL_ZEROS` set, every `-0.0` is first written as `0.0`: this lets
/// a long run look past the known signed-zero bugs (regression tests
/// `validator_treats_signed_zeros_as_one_location` and
/// `duplicate_policy_orders_signed_zero_copies_by_index`) until they are fixed.
pub fn check_case(case: &FuzzCase) {
    if std::env::var_os("TINGROW_FUZZ_CANONICAL_ZEROS").is_some()
        && case
            .points
            .iter()
            .flatten()
            .any(|v| *v == 0.0 && v.is_sign_negative())
    {
        let mut canonical = case.clone();
        for p in canonical.points.iter_mut() {
            *p = [p[0] + 0.0, p[1] + 0.0];
        }
        return check_decoded(&canonical);
    }
    check_decoded(case);
}

fn check_decoded(case: &FuzzCase) {
    let policy = Duplicates::ALL[case.policy];
    let algorithm = Algorithm::ALL[case.algorithm];
    let pts = &case.points;
    let z = Some(&case.z[..]);
    let Some(tri) = props::checked(pts, z, policy, algorithm) else {
        return;
    };
    let coords = props::coord_triangles(pts, &tri.triangles);

    let rev: Vec<[f64; 2]> = pts.iter().rev().copied().collect();
    let rev_z: Vec<f64> = case.z.iter().rev().copied().collect();
    let other = props::build(&rev, Some(&rev_z), policy, algorithm)
        .expect("the reversed input must triangulate too");
    assert!(
        props::coord_triangles(&rev, &other.triangles) == coords,
        "{algorithm}: reversed input gives other triangles"
    );

    if tri.stats.vertices <= 16 {
        assert!(
            oracle::brute_force_triangles(pts) == coords,
            "{algorithm}: differs from the brute-force oracle"
        );
    }
    if pts.len() <= 64 {
        let other_algorithm = if algorithm == Algorithm::Growth {
            Algorithm::PaperC
        } else {
            Algorithm::Growth
        };
        let t = props::build(pts, z, policy, other_algorithm)
            .expect("both algorithms must triangulate");
        assert!(
            props::index_triangles(&t.triangles) == props::index_triangles(&tri.triangles),
            "{algorithm} and {other_algorithm} differ"
        );
    }
}
