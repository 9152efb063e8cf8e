//! Named regression tests: each is a minimal input that once broke a property, found by the
//! fuzz target (`fuzz/`, `make fuzz`) or by the property tests. Every bug named here is fixed;
//! each test says what broke and what fixed it. The raw fuzz inputs are in `fuzz/regressions/`
//! too, which `tests/fuzz_corpus.rs` replays through the fuzz target's own checks.

use tingrow::{Algorithm, Duplicates};
use tingrow_testkit::props;

/// Every algorithm under every duplicate policy gives a triangulation that passes every check
/// of `props::checked` (exact validator, twins, hull, 2V − H − 2, perturbed Delaunay), and all
/// give the same triangles.
fn assert_all_algorithms_agree(pts: &[[f64; 2]], z: &[f64]) {
    for policy in Duplicates::ALL {
        let growth = props::checked(pts, Some(z), policy, Algorithm::Growth)
            .expect("the points can be triangulated");
        let want = props::index_triangles(&growth.triangles);
        for algorithm in Algorithm::ALL {
            let tri = props::checked(pts, Some(z), policy, algorithm).expect("triangulable");
            assert_eq!(
                props::index_triangles(&tri.triangles),
                want,
                "{algorithm}/{policy} differs from growth"
            );
        }
    }
}

/// Validator bug (fixed: the validator works on a copy with one zero): `tingrow::check` sorted locations with `f64::total_cmp`, which orders
/// `-0.0` before `0.0`, but compared neighbours with IEEE `!=`, which calls them equal. When
/// `(-0.0, y)` and `(0.0, y)` were not neighbours in that order they counted as two locations,
/// so the validator rejected a correct mesh (the engine merges them, as IEEE equality says).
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

/// Hull bug (fixed: the working copy has one zero, `-0.0 + 0.0`), found by the property checks
/// on `-0.0` inputs: the hull sorted points with `f64::total_cmp`, which puts `(-0.0, 5)` before
/// `(0.0, 1)` although IEEE order (the order of every predicate) has `x` equal and `1 < 5`. The
/// monotone chain over that misordered list returned a hull that repeated a vertex, so the
/// expected triangle count was wrong and growth stopped with `TriangleLimit { limit: 1 }` on
/// this valid input (no duplicates at all; three points on the line x = 0, written with both
/// zeros — as "-0.000" in a CSV gives). Correct: hull (0,0), (3,0), (0,5), (0,1), 2 triangles.
#[test]
fn signed_zero_x_on_a_collinear_hull_edge() {
    let pts = [[-0.0, 5.0], [0.0, 1.0], [3.0, 0.0], [-0.0, -0.0]];
    for algorithm in Algorithm::ALL {
        let tri = props::checked(&pts, None, Duplicates::First, algorithm).unwrap();
        assert_eq!(tri.num_triangles(), 2);
    }
}

/// The engine merges `-0.0` and `0.0` duplicates and keeps one vertex per location, for
/// every policy and algorithm (it failed through the hull bug above).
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

/// Duplicate-policy bug (fixed with the one zero of the working copy), found by the fuzz
/// target: the engine ordered the copies of a location with `f64::total_cmp`, so a `-0.0` copy
/// sorted before a `0.0` copy whatever their input indices, and `first` picked the `-0.0` copy
/// (likewise `last`, and the index tie-break of `highest`/`lowest`). `first` must be the
/// smallest input index. Raw input: `fuzz/regressions/duplicate_policy_signed_zero`.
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

/// Paper-a bug, found by the fuzz target: algorithm A started from working point 0 and its
/// nearest neighbour by float distance; the check of that start edge passed when one side of
/// it was empty, even if another point lay on the open segment between the two (here four
/// points are exactly collinear, at very different scales, and float distances tie). Growth
/// from that non-edge stopped after one triangle, returned as a triangulation: 1 triangle where
/// every triangulation has 3. The first fix (a hull-adjacency check when one side is empty)
/// left the case with points on both sides open (issue 13, the six tests below). Fixed at the
/// root: the nearest neighbour is now found by exact distance comparison, so the start edge is
/// always a Delaunay edge; a start edge that is not is `Error::Internal`, and every paper run
/// ends with the structural self-check (count, twins, every point used).
/// Fuzz input (base64) `HwUBZsPXwsIFBR/D18LC//8Abg==`, `fuzz/regressions/paper_a_start_edge_collinear`;
/// minimized by hand to five points.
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

// Issue 13 (fixed): paper-a returned invalid meshes (or `TriangleLimit`) on near-collinear runs
// across scales. Root cause in every one of them: the float nearest neighbour of working point 0 had
// another point exactly on the open segment between them (the rounded squared distances tie or
// misorder at these spreads), and the start-edge check could not see a point on the segment
// when both sides had points. Fixed by the exact nearest neighbour (`predicates::cmp_dist2`).
// Found by one 15-minute fork-mode fuzz run at commit 6ed66d6; decoded points below, z as
// decoded, all duplicate policies.

/// Fuzz input `crash-0ce43c29f6c1e05a3154e7151097ed534e337487` (base64 `fwUsampqampqnAaf/f9b/ykqDw==`, also
/// `fuzz/regressions/paper_a_diagonal_run_at_1e_68_with_points_at_1e_41_and_1e_95`): a run of 11 along (1, −1)·5.3e−69, points at 1e−41 and 1e−95 on the same diagonal: paper-a made 17 triangles where 27 exist, points missing (fixed).
#[test]
fn paper_a_diagonal_run_at_1e_68_with_points_at_1e_41_and_1e_95() {
    let pts = [
        [5.298865929553459e-69, -5.298865929553459e-69],
        [1.0597731859106918e-68, -1.0597731859106918e-68],
        [1.5896597788660376e-68, -1.5896597788660376e-68],
        [2.1195463718213835e-68, -2.1195463718213835e-68],
        [2.6494329647767296e-68, -2.6494329647767296e-68],
        [3.1793195577320753e-68, -3.1793195577320753e-68],
        [3.7092061506874214e-68, -3.7092061506874214e-68],
        [4.239092743642767e-68, -4.239092743642767e-68],
        [4.7689793365981136e-68, -4.7689793365981136e-68],
        [5.298865929553459e-68, -5.298865929553459e-68],
        [5.828752522508805e-68, -5.828752522508805e-68],
        [3.4442628542097485e-68, 3.4442628542097485e-68],
        [-3.4442628542097485e-68, 0.0],
        [4.591774807899561e-41, -4.591774807899561e-41],
        [3.424311848003436e-95, -3.424311848003436e-95],
        [2.7822533765027922e-95, 2.7822533765027922e-95],
    ];
    let z = [
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 2.0, 3.0, 3.0,
    ];
    assert_all_algorithms_agree(&pts, &z);
}

/// Fuzz input `crash-1c18c70b9a6e3ebc8679ccd1f47805240674ce4e` (base64 `//VUC4eHyVQ=`, also
/// `fuzz/regressions/paper_a_run_at_1e_27_and_a_point_at_scale_1`): a run of 8 along (3.46e−28, −9.23e−28)·k and (6/7, −16/7) on nearly the same line: paper-a made 13 triangles where 11 exist, four edges used twice (fixed).
#[test]
fn paper_a_run_at_1e_27_and_a_point_at_scale_1() {
    let pts = [
        [3.461972429769926e-28, -9.231926479386469e-28],
        [6.923944859539852e-28, -1.8463852958772938e-27],
        [1.0385917289309779e-27, -2.7695779438159407e-27],
        [1.3847889719079704e-27, -3.6927705917545876e-27],
        [1.730986214884963e-27, -4.615963239693235e-27],
        [2.0771834578619558e-27, -5.5391558876318814e-27],
        [2.4233807008389483e-27, -6.462348535570529e-27],
        [2.7695779438159407e-27, -7.385541183509175e-27],
        [0.8571428571428571, -2.2857142857142856],
    ];
    let z = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 2.0];
    assert_all_algorithms_agree(&pts, &z);
}

/// Fuzz input `crash-4170bf0e0d73363e4b7a0f9db6fe733027f286fc` (base64 `HwUUCwDbZQEAQACzAAAAAAAAAAMAAAAE`, also
/// `fuzz/regressions/paper_a_run_at_1e_27_and_1e_40_with_duplicates`): duplicates of (0, 0), a point of a run at 1e−27 and one at 1e−40 on the line through (3, −8): paper-a stopped with `TriangleLimit { limit: 7 }` (fixed).
#[test]
fn paper_a_run_at_1e_27_and_1e_40_with_duplicates() {
    let pts = [
        [2.4233807008389483e-27, -6.462348535570529e-27],
        [6.887662211849341e-41, -1.8367099231598242e-40],
        [0.0, 8.0],
        [-10.0, 0.0],
        [0.0, 0.0],
        [0.0, 0.0],
        [3.0, -8.0],
        [0.0, 0.0],
    ];
    let z = [0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    assert_all_algorithms_agree(&pts, &z);
}

/// Fuzz input `crash-4d2bc0761be2cc8faf2289fd411ea753a259ea73` (base64 `ngU/BgFgpBsAAAAAAAEMAKoDBw==`, also
/// `fuzz/regressions/paper_a_nearest_neighbour_tie_through_the_origin`): 5 points on and near y = −x at scales 1e1 and 1e−40: paper-a stopped with `TriangleLimit { limit: 5 }` (fixed).
#[test]
fn paper_a_nearest_neighbour_tie_through_the_origin() {
    let pts = [
        [12.0, -12.0],
        [2.7550648847397363e-40, -2.7550648847397363e-40],
        [0.0, 0.0],
        [0.0, 1.0],
        [-11.0, 0.0],
    ];
    let z = [0.0, 0.0, 0.0, 0.0, 0.0];
    assert_all_algorithms_agree(&pts, &z);
}

/// Fuzz input `crash-cdaa744edb26961c30f9259c5ef5fba6655a5b9d` (base64 `nV3USd0DATZlOwAAAAA=`, also
/// `fuzz/regressions/paper_a_run_at_1e_27_with_a_cluster_at_1e_81`): a run of 14 along (1, −4)·8.1e−28, (2, −8), and a cluster at 1e−81: paper-a made 36 triangles where 40 exist (fixed).
#[test]
fn paper_a_run_at_1e_27_with_a_cluster_at_1e_81() {
    let pts = [
        [8.077935669463161e-28, -3.2311742677852644e-27],
        [1.6155871338926322e-27, -6.462348535570529e-27],
        [2.4233807008389483e-27, -9.693522803355793e-27],
        [3.2311742677852644e-27, -1.2924697071141057e-26],
        [4.0389678347315804e-27, -1.6155871338926322e-26],
        [4.8467614016778965e-27, -1.9387045606711586e-26],
        [5.6545549686242126e-27, -2.261821987449685e-26],
        [6.462348535570529e-27, -2.5849394142282115e-26],
        [7.270142102516845e-27, -2.908056841006738e-26],
        [8.077935669463161e-27, -3.2311742677852644e-26],
        [8.885729236409477e-27, -3.554291694563791e-26],
        [9.693522803355793e-27, -3.877409121342317e-26],
        [1.0501316370302109e-26, -4.2005265481208437e-26],
        [1.1309109937248425e-26, -4.52364397489937e-26],
        [2.0, -8.0],
        [-1.5813296914845785e-81, -4.2168791772922093e-81],
        [-1.0542197943230523e-81, -2.635549485807631e-81],
        [-5.271098971615262e-82, -2.1084395886461046e-81],
        [-5.271098971615262e-82, -6.325318765938314e-81],
        [1.0542197943230523e-81, -1.5813296914845785e-81],
        [2.635549485807631e-81, -6.325318765938314e-81],
        [3.162659382969157e-81, -2.635549485807631e-81],
        [3.689769280130683e-81, -4.2168791772922093e-81],
        [0.0, 0.0],
    ];
    let z = [
        3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 0.0, 0.0, 0.0, 0.0,
        0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    assert_all_algorithms_agree(&pts, &z);
}

/// Fuzz input `crash-e14f3823cbe71539cd9039a532e8c81fe33c15fe` (base64 `P/0tBH4EBJoOyGQKhCi9KA==`, also
/// `fuzz/regressions/paper_a_runs_at_1e_68_and_1e_52_with_a_point_at_1e_38`): runs at 1e−68 and 1e−52 and a point at 1e−38 along (1, −4): paper-a made 25 triangles where 27 exist (fixed).
#[test]
fn paper_a_runs_at_1e_68_and_1e_52_with_a_point_at_1e_38() {
    let pts = [
        [0.0, 0.0],
        [1.8546030753437107e-68, 0.0],
        [3.7092061506874214e-68, 0.0],
        [5.563809226031132e-68, 0.0],
        [7.418412301374843e-68, 0.0],
        [-1.737838262861744e-93, -5.243477517255262e-94],
        [-5.992545734006014e-94, -1.752819627196759e-93],
        [7.191054880807217e-94, -1.752819627196759e-93],
        [1.8576891775418643e-93, -5.243477517255262e-94],
        [1.1892696752459862e-38, -4.757078700983945e-38],
        [3.393158323359233e-52, -1.357263329343693e-51],
        [3.40620893229523e-52, -1.362483572918092e-51],
        [3.419259541231227e-52, -1.3677038164924907e-51],
        [3.432310150167224e-52, -1.3729240600668896e-51],
        [3.445360759103221e-52, -1.3781443036412884e-51],
        [-4.597561023777059e-65, 2.744812551508692e-65],
    ];
    let z = [
        0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.0,
    ];
    assert_all_algorithms_agree(&pts, &z);
}
