//! The check the fuzz target runs on every input, shared with the test suite: decode the
//! bytes into a small point set with degenerate structure ([`crate::bytes`]), then
//!
//! * the engine returns the predicted typed error, or a triangulation with every property of
//!   `props::assert_triangulation` (validator, twins, hull, duplicates, 2V − H − 2,
//!   perturbed Delaunay) — and never panics or hangs;
//! * the reversed input gives the same triangles as coordinates;
//! * on sets of at most 16 distinct points, the brute-force oracle gives the same triangles;
//! * on sets of at most 64 points, the other three algorithms give the same triangles (the
//!   decoder picks each of the four equally often as the fully checked one).

use crate::bytes::{decode, FuzzCase};
use crate::{oracle, props};
use tingrow::{Algorithm, Duplicates};

/// Decodes and checks one fuzz input (panics on any violated property).
pub fn check_bytes(data: &[u8]) {
    check_case(&decode(data));
}

/// Checks one decoded case.
pub fn check_case(case: &FuzzCase) {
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
        let want = props::index_triangles(&tri.triangles);
        for other in Algorithm::ALL {
            if other == algorithm {
                continue;
            }
            let t = props::build(pts, z, policy, other)
                .unwrap_or_else(|e| panic!("{algorithm} triangulates, {other} fails: {e}"));
            assert!(
                props::index_triangles(&t.triangles) == want,
                "{algorithm} and {other} differ"
            );
        }
    }
}
