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

/// Core bug (hull), found by the property checks on `-0.0` inputs: the hull sorts points with
/// `f64::total_cmp`, which puts `(-0.0, 5)` before `(0.0, 1)` although IEEE order (the order
/// of every predicate) has `x` equal and `1 < 5`. The monotone chain over that misordered list
/// returns a hull that repeats a vertex, so the expected triangle count is wrong and growth
/// stops with `TriangleLimit { limit: 1 }` on this valid input (no duplicates at all; three
/// points on the line x = 0, written with both zeros — as "-0.000" in a CSV gives).
/// Correct: hull (0,0), (3,0), (0,5), (0,1) and 2 triangles. (Writing every zero as `+0.0`
/// when the point set is built would fix this and the two signed-zero bugs above.)
#[test]
fn signed_zero_x_on_a_collinear_hull_edge() {
    let pts = [[-0.0, 5.0], [0.0, 1.0], [3.0, 0.0], [-0.0, -0.0]];
    for algorithm in Algorithm::ALL {
        let tri = props::checked(&pts, None, Duplicates::First, algorithm).unwrap();
        assert_eq!(tri.num_triangles(), 2);
    }
}

/// The engine merges `-0.0` and `0.0` duplicates and keeps one vertex per location, for
/// every policy and algorithm (fails today through the hull bug above).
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

/// Core bug (duplicate policy), found by the fuzz target: the engine orders the copies of a
/// location with `f64::total_cmp`, so a `-0.0` copy sorts before a `0.0` copy whatever their
/// input indices, and `first` picks the `-0.0` copy (likewise `last`, and the index tie-break
/// of `highest`/`lowest`). `first` must be the smallest input index.
/// Fuzz input (base64) `ADAAAQAA/3//////n//A+uM=`; minimized by hand to four points.
#[test]
fn duplicate_policy_orders_signed_zero_copies_by_index() {
    let pts = [[0.0, 0.0], [-0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    let z = [1.0, 1.0, 0.0, 0.0];
    for (policy, rep) in [
        (Duplicates::First, 0),
        (Duplicates::Last, 1),
        (Duplicates::Highest, 0),
        (Duplicates::Lowest, 0),
    ] {
        let tri = tingrow::Triangulation::builder()
            .duplicates(policy)
            .build_with_z(&pts, &z)
            .unwrap();
        assert_eq!(tri.vertex_of[..2], [rep, rep], "{policy}");
    }
}

/// Core bug (paper-a), found by the fuzz target: algorithm A starts from working point 0 and
/// its nearest neighbour by float distance; the exact check of that start edge passes when
/// one side of it is empty, even if another point lies on the open segment between the two
/// (here four points are exactly collinear, at very different scales, and float distances
/// tie). Growth from that non-edge stops after one triangle, and the pipeline returns it as a
/// triangulation: 1 triangle where every triangulation has 3. (Two things to fix: the start
/// edge check, and the missing triangle-count check on the paper algorithms' output.)
/// Fuzz input (base64) `HwUBZsPXwsIFBR/D18LC//8Abg==`; minimized by hand to five points.
#[test]
fn paper_a_start_edge_through_a_collinear_point() {
    let t90 = tingrow_gen::scaled_pow2(&[[3.0, -2.0]], -90)[0];
    let t130 = tingrow_gen::scaled_pow2(&[[3.0, -2.0]], -130)[0];
    let pts = [[12.0, -8.0], t90, [0.0, 0.0], t130, [-1.0, -1.0]];
    let growth = props::checked(&pts, None, Duplicates::First, Algorithm::Growth).unwrap();
    let a = props::checked(&pts, None, Duplicates::First, Algorithm::PaperA).unwrap();
    assert_eq!(
        props::index_triangles(&a.triangles),
        props::index_triangles(&growth.triangles)
    );
}
