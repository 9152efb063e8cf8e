//! Permutation invariance: the same points in any order give the same triangles as coordinate
//! triples (the perturbation ranks points by coordinates, never by input index), on every
//! family, degenerate ones included, and for every algorithm.

use proptest::prelude::*;
use tingrow::{Algorithm, Duplicates};
use tingrow_gen as gen;
use tingrow_testkit::props;
use tingrow_testkit::sets;

fn same_in_any_order(
    points: &[[f64; 2]],
    order_seed: u64,
    policy: Duplicates,
    algorithm: Algorithm,
) {
    let z = gen::z_levels(points.len(), 2, order_seed);
    let z = policy.needs_z().then_some(&z[..]);
    let a = props::checked(points, z, policy, algorithm);
    // Shuffle points and z together.
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx = gen::shuffled(
        &idx.iter().map(|&i| [i as f64, 0.0]).collect::<Vec<_>>(),
        order_seed,
    )
    .iter()
    .map(|p| p[0] as usize)
    .collect();
    let shuffled: Vec<[f64; 2]> = idx.iter().map(|&i| points[i]).collect();
    let shuffled_z: Option<Vec<f64>> = z.map(|z| idx.iter().map(|&i| z[i]).collect());
    let b = props::checked(&shuffled, shuffled_z.as_deref(), policy, algorithm);
    match (a, b) {
        (Some(a), Some(b)) => {
            assert_eq!(
                props::coord_triangles(points, &a.triangles),
                props::coord_triangles(&shuffled, &b.triangles),
                "{algorithm}/{policy}: the order changed the triangles"
            );
            let hull_a: std::collections::BTreeSet<[u64; 2]> = a
                .hull
                .iter()
                .map(|&v| tingrow_testkit::oracle::coord_key(points[v as usize]))
                .collect();
            let hull_b: std::collections::BTreeSet<[u64; 2]> = b
                .hull
                .iter()
                .map(|&v| tingrow_testkit::oracle::coord_key(shuffled[v as usize]))
                .collect();
            assert_eq!(
                hull_a, hull_b,
                "{algorithm}/{policy}: the order changed the hull"
            );
        }
        // Both orders refused with the error the oracle predicts (a small sample of a family can
        // be all collinear, e.g. three points of concentric rings on one line): invariant too.
        (None, None) => {}
        _ => panic!("{algorithm}/{policy}: one order triangulates, the other does not"),
    }
}

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn growth_is_invariant_under_permutation((kind, n, seed) in sets::any_set(sets::ALL, 2000), order in any::<u64>(), p in 0usize..4) {
        let pts = sets::make(kind, n, seed);
        same_in_any_order(&pts, order, Duplicates::ALL[p], Algorithm::Growth);
    }

    #[test]
    fn paper_algorithms_are_invariant_under_permutation((kind, n, seed) in sets::any_set(sets::ALL, 100), order in any::<u64>(), a in 1usize..4) {
        let pts = sets::make(kind, n, seed);
        same_in_any_order(&pts, order, Duplicates::First, Algorithm::ALL[a]);
    }
}

#[test]
fn reversed_grid_gives_the_same_triangles() {
    let pts = gen::grid(40, 30);
    let rev: Vec<[f64; 2]> = pts.iter().rev().copied().collect();
    let a = props::checked(&pts, None, Duplicates::First, Algorithm::Growth).unwrap();
    let b = props::checked(&rev, None, Duplicates::First, Algorithm::Growth).unwrap();
    assert_eq!(
        props::coord_triangles(&pts, &a.triangles),
        props::coord_triangles(&rev, &b.triangles)
    );
}

/// What `build_point_set_observed` lends is the result before its renumbering: the same
/// triangles and twins once mapped by `input_ids`, over the input's points in working units,
/// each distinct point once (merged duplicates are not working points).
fn observed_mesh_is_the_result(pts: &[[f64; 2]], threads: usize) {
    let set = tingrow::PointSet::new(pts).unwrap();
    let e = set.scale_exponent();
    let scaled: Vec<[f64; 2]> = set.working_coords().to_vec();
    let Ok((tri, (triangles, halfedges, coords, ids))) = tingrow::Triangulation::builder()
        .threads(threads)
        .build_point_set_observed(set, |m| {
            (
                m.triangles.to_vec(),
                m.halfedges.to_vec(),
                m.coords.to_vec(),
                m.input_ids.to_vec(),
            )
        })
    else {
        return; // too few or collinear points: refused alike by every build (other tests)
    };
    let mapped: Vec<u32> = triangles.iter().map(|&v| ids[v as usize]).collect();
    assert_eq!(mapped, tri.triangles);
    assert_eq!(halfedges, tri.halfedges);
    assert_eq!(ids.len(), tri.stats.vertices);
    for (w, &i) in ids.iter().enumerate() {
        assert_eq!(
            coords[w], scaled[i as usize],
            "working point {w} (input {i}), exponent {e}"
        );
        assert_eq!(
            tri.vertex_of[i as usize], i,
            "a working point is its own representative"
        );
    }
}

proptest! {
    #![proptest_config(sets::config(64))]

    #[test]
    fn the_observed_working_mesh_is_the_result((kind, n, seed) in sets::any_set(sets::ALL, 3000), threads in 1usize..3) {
        observed_mesh_is_the_result(&sets::make(kind, n, seed), threads);
    }
}
