//! The check the fuzz target runs on every input, shared with the test suite: decode the
//! bytes into a small point set with degenerate structure ([`crate::bytes`]), then
//!
//! * the engine returns the predicted typed error, or a triangulation with every property of
//!   `props::assert_triangulation` (validator, twins, hull, duplicates, 2V − H − 2,
//!   perturbed Delaunay) — and never panics or hangs;
//! * the reversed input gives the same triangles as coordinates;
//! * on sets of at most 16 distinct points, the brute-force oracle gives the same triangles;
//! * on sets of at most 64 points, the other three algorithms give the same triangles (the
//!   decoder picks each of the four equally often as the fully checked one);
//! * growth: the multi-core engine (two threads, 1 to 8 tiles a thread by the set's size, so
//!   tiles hold a few points and most triangles go to its final pass) gives the same
//!   triangles, with every property of `props::assert_triangulation`, or the same error;
//! * constrained: with the edges of the Delaunay triangulation of every other point as
//!   segments (they never cross, and may pass through other points), the same algorithm gives
//!   a mesh the exact constrained validator accepts, and the reversed input the same triangles.

use crate::bytes::{decode, FuzzCase};
use crate::{oracle, props};
use tingrow::{Algorithm, Duplicates, Triangulation, NONE};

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
        if algorithm == Algorithm::Growth {
            check_threads(pts, &case.z, policy, None);
        }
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

    if algorithm == Algorithm::Growth {
        check_threads(pts, &case.z, policy, Some(&tri));
    }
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
    if pts.len() <= 256 {
        check_constrained(pts, &case.z, policy, algorithm);
    }
}

/// The multi-core part of [`check_case`]: two threads give one thread's triangles `one`
/// (same indices), or, where one thread refused the set (`None`), the same error.
fn check_threads(pts: &[[f64; 2]], z: &[f64], policy: Duplicates, one: Option<&Triangulation>) {
    let tiles = 1 + pts.len() % 8;
    let two = Triangulation::builder()
        .algorithm(Algorithm::Growth)
        .duplicates(policy)
        .threads(2)
        .tiles_per_thread(tiles)
        .build_with_z(pts, z);
    match (one, two) {
        (Some(one), Ok(two)) => {
            props::assert_triangulation(pts, Some(z), policy, &two);
            assert!(
                props::index_triangles(&two.triangles) == props::index_triangles(&one.triangles),
                "two threads × {tiles} tiles give other triangles than one thread"
            );
        }
        (Some(_), Err(e)) => {
            panic!("one thread triangulates, two threads × {tiles} tiles fail: {e}")
        }
        (None, Err(e)) => {
            let want = props::expected_error(pts, Some(z), policy).expect("one thread refused");
            assert!(
                props::same_error(&e, &want),
                "two threads × {tiles} tiles: got error {e:?}, one thread {want:?}"
            );
        }
        (None, Ok(t)) => panic!(
            "one thread refuses the set, two threads × {tiles} tiles give {} triangles",
            t.num_triangles()
        ),
    }
}

/// The constrained part of [`check_case`] (the set is known to triangulate).
fn check_constrained(pts: &[[f64; 2]], z: &[f64], policy: Duplicates, algorithm: Algorithm) {
    let subset: Vec<u32> = (0..pts.len() as u32).step_by(2).collect();
    let sub: Vec<[f64; 2]> = subset.iter().map(|&i| pts[i as usize]).collect();
    let Ok(sub_tri) = tingrow::triangulate(&sub) else {
        return; // too few or collinear: nothing to constrain with
    };
    let mut segments = Vec::new();
    for e in 0..sub_tri.triangles.len() as u32 {
        let twin = sub_tri.halfedges[e as usize];
        if twin != NONE && twin < e {
            continue;
        }
        let u = sub_tri.triangles[e as usize];
        let v = sub_tri.triangles[Triangulation::next_halfedge(e) as usize];
        segments.push([subset[u as usize], subset[v as usize]]);
    }
    let build = |points: &[[f64; 2]], z: &[f64], segments: &[[u32; 2]]| {
        Triangulation::builder()
            .algorithm(algorithm)
            .duplicates(policy)
            .constraints(segments)
            .build_with_z(points, z)
    };
    let tri = build(pts, z, &segments)
        .unwrap_or_else(|e| panic!("{algorithm}: non-crossing segments refused: {e}"));
    let report = tingrow::check_constrained_flat(pts, &tri.triangles, &segments);
    assert!(
        report.is_valid(),
        "{algorithm}: not a valid CDT: {report:?}"
    );
    let n = pts.len() as u32;
    let rev: Vec<[f64; 2]> = pts.iter().rev().copied().collect();
    let rev_z: Vec<f64> = z.iter().rev().copied().collect();
    let rev_segments: Vec<[u32; 2]> = segments
        .iter()
        .rev()
        .map(|&[a, b]| [n - 1 - b, n - 1 - a])
        .collect();
    let other = build(&rev, &rev_z, &rev_segments)
        .unwrap_or_else(|e| panic!("{algorithm}: reversed constrained input refused: {e}"));
    assert!(
        props::coord_triangles(&rev, &other.triangles)
            == props::coord_triangles(pts, &tri.triangles),
        "{algorithm}: reversed constrained input gives other triangles"
    );
}
