//! The properties every triangulation the tests make must have, checked independently of the
//! engine (exact predicates called directly, the perturbed rule from [`crate::oracle`]):
//!
//! * the exact validator `tingrow::check` passes;
//! * `halfedges` is exactly the twin relation of `triangles` (a half-edge has `NONE` iff its
//!   reverse is in no triangle);
//! * `hull` is the CCW convex hull with collinear boundary points, and its edges are exactly
//!   the half-edges without a twin;
//! * `vertex_of` maps every input index to the representative its duplicate policy names, and
//!   triangles and hull use representatives only;
//! * the triangle count is `2V − H − 2` for the independently counted distinct points `V`;
//! * every interior edge is locally Delaunay under the *perturbed* incircle — on a
//!   triangulation of all points that makes it THE perturbed-Delaunay triangulation (the
//!   lifted perturbed points are in general position, and a locally convex lifted surface over
//!   all points is their lower hull), so on cocircular input the tie-break is checked too;
//! * `stats` agree with the output.
//!
//! Bad input must give the right typed error: [`expected_error`] predicts it from the input
//! alone. This module uses only tingrow, robust and std.

use std::collections::{BTreeMap, BTreeSet, HashMap};

use crate::oracle::{self, coord_tri, CoordTri, P};
use tingrow::{Algorithm, Duplicates, Error, Triangulation, MAX_SPREAD_BITS, NONE};

/// Coordinate triangle set of a flat triangle list over `points`.
pub fn coord_triangles(points: &[P], triangles: &[u32]) -> BTreeSet<CoordTri> {
    triangles
        .chunks_exact(3)
        .map(|t| {
            coord_tri(
                points[t[0] as usize],
                points[t[1] as usize],
                points[t[2] as usize],
            )
        })
        .collect()
}

/// Index triangle set (each triangle rotated so its smallest index is first).
pub fn index_triangles(triangles: &[u32]) -> BTreeSet<[u32; 3]> {
    triangles
        .chunks_exact(3)
        .map(|t| {
            let m = (0..3).min_by_key(|&k| t[k]).unwrap();
            [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
        })
        .collect()
}

/// Runs the engine with the given options.
pub fn build(
    points: &[P],
    z: Option<&[f64]>,
    policy: Duplicates,
    algorithm: Algorithm,
) -> Result<Triangulation, Error> {
    let b = Triangulation::builder()
        .algorithm(algorithm)
        .duplicates(policy);
    match z {
        Some(z) => b.build_with_z(points, z),
        None => b.build(points),
    }
}

/// The error the engine must return for this input, or `None` if it must triangulate it.
pub fn expected_error(points: &[P], z: Option<&[f64]>, policy: Duplicates) -> Option<Error> {
    if let Some(index) = points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Some(Error::NonFinite { index });
    }
    if let Some((top, bottom)) = oracle::bit_range(points) {
        let spread = (top - bottom) as u32;
        if spread > MAX_SPREAD_BITS {
            // `bits` is compared loosely (see `same_error`).
            return Some(Error::CoordinateSpread {
                bits: spread,
                max: MAX_SPREAD_BITS,
            });
        }
    }
    if let Some(z) = z {
        if z.len() != points.len() {
            return Some(Error::LengthMismatch {
                points: points.len(),
                z: z.len(),
            });
        }
        if let Some(index) = z.iter().position(|v| !v.is_finite()) {
            return Some(Error::NonFinite { index });
        }
    } else if matches!(policy, Duplicates::Highest | Duplicates::Lowest) {
        return Some(Error::MissingZ);
    }
    let d = oracle::rescaled(&oracle::distinct(points));
    if d.len() < 3 {
        return Some(Error::TooFewPoints { distinct: d.len() });
    }
    if d.iter().all(|&p| oracle::orient(d[0], d[1], p) == 0) {
        return Some(Error::AllCollinear { distinct: d.len() });
    }
    None
}

/// Equal errors; for `CoordinateSpread` the reported bit count must exceed the limit and be
/// within one of the measured spread (the engine counts bit positions, the oracle distances).
pub fn same_error(got: &Error, want: &Error) -> bool {
    match (got, want) {
        (
            Error::CoordinateSpread { bits, max },
            Error::CoordinateSpread {
                bits: spread,
                max: m,
            },
        ) => max == m && *bits > *max && (*bits == *spread || *bits == *spread + 1),
        _ => got == want,
    }
}

/// Runs the engine and checks the outcome: the predicted typed error, or a triangulation with
/// every property of [`assert_triangulation`]. Returns the triangulation if there is one.
pub fn checked(
    points: &[P],
    z: Option<&[f64]>,
    policy: Duplicates,
    algorithm: Algorithm,
) -> Option<Triangulation> {
    let want = expected_error(points, z, policy);
    match (build(points, z, policy, algorithm), want) {
        (Ok(tri), None) => {
            assert_triangulation(points, z, policy, &tri);
            assert_eq!(tri.stats.algorithm, algorithm);
            Some(tri)
        }
        (Err(e), Some(want)) => {
            assert!(
                same_error(&e, &want),
                "{algorithm}/{policy}: got error {e:?}, expected {want:?}"
            );
            let msg = e.to_string();
            assert!(
                !msg.is_empty() && !msg.contains('\n'),
                "error message must be one line: {msg:?}"
            );
            None
        }
        (Ok(tri), Some(want)) => panic!(
            "{algorithm}/{policy}: expected error {want:?} but got {} triangles on {} points",
            tri.num_triangles(),
            points.len()
        ),
        (Err(e), None) => panic!(
            "{algorithm}/{policy} on {} points: unexpected error {e:?} ({e})",
            points.len()
        ),
    }
}

/// Input indices grouped by location (IEEE equality), each group in increasing index order.
pub fn location_groups(points: &[P]) -> Vec<Vec<u32>> {
    let mut map: BTreeMap<[u64; 2], Vec<u32>> = BTreeMap::new();
    for (i, &p) in points.iter().enumerate() {
        map.entry(oracle::coord_key(p)).or_default().push(i as u32);
    }
    map.into_values().collect()
}

/// The representative the policy names for one group of duplicates.
pub fn expected_representative(group: &[u32], z: Option<&[f64]>, policy: Duplicates) -> u32 {
    match policy {
        Duplicates::First => group[0],
        Duplicates::Last => *group.last().unwrap(),
        Duplicates::Highest | Duplicates::Lowest => {
            let z = z.expect("policy needs z");
            let mut best = group[0];
            for &i in &group[1..] {
                let (zi, zb) = (z[i as usize], z[best as usize]);
                let better = if policy == Duplicates::Highest {
                    zi > zb
                } else {
                    zi < zb
                };
                if better {
                    best = i;
                }
            }
            best
        }
    }
}

/// The validator's verdict (`-0.0` and `0.0` are one location to it, as to the engine; see
/// the regression test `validator_treats_signed_zeros_as_one_location`).
pub fn validator_report(points: &[P], triangles: &[u32]) -> tingrow::CheckReport {
    tingrow::check_flat(points, triangles)
}

/// Asserts every property listed in the module docs.
pub fn assert_triangulation(
    points: &[P],
    z: Option<&[f64]>,
    policy: Duplicates,
    tri: &Triangulation,
) {
    let n = points.len();
    let ctx = format!("{} on {n} points, policy {policy}", tri.stats.algorithm);

    // The exact validator.
    let report = validator_report(points, &tri.triangles);
    assert!(report.is_valid(), "{ctx}: {report}");

    // Duplicates: representatives by policy; triangles and hull use them only.
    assert_eq!(tri.vertex_of.len(), n, "{ctx}: vertex_of length");
    let groups = location_groups(points);
    for g in &groups {
        let rep = expected_representative(g, z, policy);
        for &i in g {
            assert_eq!(
                tri.vertex_of[i as usize], rep,
                "{ctx}: vertex_of[{i}] (group {g:?})"
            );
        }
    }
    for &v in tri.triangles.iter().chain(&tri.hull) {
        assert!((v as usize) < n, "{ctx}: index {v} out of range");
        assert_eq!(
            tri.vertex_of[v as usize], v,
            "{ctx}: vertex {v} is not its own representative"
        );
    }

    // Half-edges are the twin relation.
    assert_eq!(
        tri.halfedges.len(),
        tri.triangles.len(),
        "{ctx}: halfedges length"
    );
    let m = tri.triangles.len() as u32;
    let edge = |e: u32| {
        (
            tri.triangles[e as usize],
            tri.triangles[Triangulation::next_halfedge(e) as usize],
        )
    };
    let mut by_edge: HashMap<(u32, u32), u32> = HashMap::with_capacity(m as usize);
    for e in 0..m {
        assert_eq!(
            Triangulation::next_halfedge(e) / 3,
            e / 3,
            "next stays in the triangle"
        );
        assert_eq!(
            Triangulation::prev_halfedge(Triangulation::next_halfedge(e)),
            e,
            "prev inverts next"
        );
        assert!(
            by_edge.insert(edge(e), e).is_none(),
            "{ctx}: directed edge {:?} twice",
            edge(e)
        );
    }
    let mut open: BTreeSet<(u32, u32)> = BTreeSet::new();
    for e in 0..m {
        let (u, v) = edge(e);
        let want = by_edge.get(&(v, u)).copied().unwrap_or(NONE);
        assert_eq!(
            tri.halfedges[e as usize], want,
            "{ctx}: halfedges[{e}] for edge {u} -> {v}"
        );
        if want == NONE {
            open.insert((u, v));
        }
    }

    // Hull: its edges are the open half-edges; it is the CCW convex hull with collinear
    // boundary points, checked exactly on rescaled coordinates.
    let h = tri.hull.len();
    assert!(h >= 3, "{ctx}: hull of {h} points");
    let hull_edges: BTreeSet<(u32, u32)> = (0..h)
        .map(|k| (tri.hull[k], tri.hull[(k + 1) % h]))
        .collect();
    assert_eq!(hull_edges.len(), h, "{ctx}: hull repeats a vertex");
    assert_eq!(
        hull_edges, open,
        "{ctx}: hull edges are not the half-edges without a twin"
    );
    let scaled = oracle::rescaled(points);
    let hp: Vec<P> = tri.hull.iter().map(|&v| scaled[v as usize]).collect();
    let want = convex_hull(&oracle::rescaled(&oracle::distinct(points)));
    let start = hp
        .iter()
        .position(|p| *p == want[0])
        .unwrap_or_else(|| panic!("{ctx}: hull misses the lexicographically smallest point"));
    let rotated: Vec<P> = (0..h).map(|k| hp[(start + k) % h]).collect();
    assert_eq!(
        rotated.len(),
        want.len(),
        "{ctx}: hull has {h} points, the convex hull with collinear boundary points has {}",
        want.len()
    );
    assert!(
        rotated == want,
        "{ctx}: hull differs from the CCW convex hull (collinear points included)"
    );

    // Counts.
    let v = groups.len();
    assert_eq!(
        tri.num_triangles(),
        2 * v - h - 2,
        "{ctx}: triangle count 2V - H - 2 (V = {v}, H = {h})"
    );
    let s = &tri.stats;
    assert_eq!(
        (s.input_points, s.vertices, s.duplicates),
        (n, v, n - v),
        "{ctx}: stats point counts"
    );
    assert_eq!(
        (s.hull_vertices, s.triangles),
        (h, tri.num_triangles()),
        "{ctx}: stats hull/triangles"
    );

    // Perturbed local Delaunay on every interior edge (so: the perturbed-Delaunay triangulation).
    for e in 0..m {
        let f = tri.halfedges[e as usize];
        if f == NONE || f < e {
            continue;
        }
        let at = |x: u32| scaled[tri.triangles[x as usize] as usize];
        let (pu, pv) = (at(e), at(Triangulation::next_halfedge(e)));
        let (pw, pw2) = (
            at(Triangulation::prev_halfedge(e)),
            at(Triangulation::prev_halfedge(f)),
        );
        assert!(
            !oracle::perturbed_in_circle(pu, pv, pw, pw2)
                && !oracle::perturbed_in_circle(pv, pu, pw2, pw),
            "{ctx}: edge {:?} is not perturbed-Delaunay (quad {pu:?} {pv:?} {pw:?} {pw2:?})",
            edge(e)
        );
    }
}

/// The CCW convex hull of distinct points given in lexicographic order, collinear boundary
/// points included, starting at the smallest point (Andrew's monotone chain, popping only on
/// strict right turns). The points must not all be collinear.
pub fn convex_hull(sorted: &[P]) -> Vec<P> {
    let mut chain: Vec<P> = Vec::new();
    for pass in 0..2 {
        let mut part: Vec<P> = Vec::new();
        let mut visit = |p: P| {
            while part.len() >= 2
                && oracle::orient(part[part.len() - 2], part[part.len() - 1], p) < 0
            {
                part.pop();
            }
            part.push(p);
        };
        if pass == 0 {
            sorted.iter().for_each(|&p| visit(p));
        } else {
            sorted.iter().rev().for_each(|&p| visit(p));
        }
        part.pop();
        chain.extend(part);
    }
    chain
}

/// Asserts that `other` (made under `policy`) is the mesh `base` with each vertex replaced by
/// the representative `policy` names: same triangles, same hull, the twin relation, and the
/// policy's `vertex_of`. Cheaper than [`assert_triangulation`] when `base` has passed it.
pub fn assert_same_mesh_other_policy(
    points: &[P],
    z: Option<&[f64]>,
    policy: Duplicates,
    base: &Triangulation,
    other: &Triangulation,
) {
    let ctx = format!("policy {policy} on {} points", points.len());
    let mut map: Vec<u32> = (0..points.len() as u32).collect();
    for g in location_groups(points) {
        let rep = expected_representative(&g, z, policy);
        for &i in &g {
            map[i as usize] = rep;
        }
    }
    assert_eq!(other.vertex_of, map, "{ctx}: vertex_of");
    let mapped: Vec<u32> = base.triangles.iter().map(|&v| map[v as usize]).collect();
    assert_eq!(
        index_triangles(&other.triangles),
        index_triangles(&mapped),
        "{ctx}: triangles differ from the other policy's, mapped"
    );
    assert_eq!(
        other.triangles.len(),
        base.triangles.len(),
        "{ctx}: triangle count"
    );
    let hull: Vec<u32> = base.hull.iter().map(|&v| map[v as usize]).collect();
    let h = hull.len();
    assert_eq!(other.hull.len(), h, "{ctx}: hull length");
    let start = other
        .hull
        .iter()
        .position(|&v| v == hull[0])
        .unwrap_or_else(|| panic!("{ctx}: hull vertex missing"));
    assert!(
        (0..h).all(|k| other.hull[(start + k) % h] == hull[k]),
        "{ctx}: hull differs"
    );
    assert_twins(other);
}

/// Asserts that `halfedges` is exactly the twin relation of `triangles`.
pub fn assert_twins(tri: &Triangulation) {
    assert_eq!(tri.halfedges.len(), tri.triangles.len(), "halfedges length");
    let m = tri.triangles.len() as u32;
    let edge = |e: u32| {
        (
            tri.triangles[e as usize],
            tri.triangles[Triangulation::next_halfedge(e) as usize],
        )
    };
    let by_edge: HashMap<(u32, u32), u32> = (0..m).map(|e| (edge(e), e)).collect();
    assert_eq!(by_edge.len(), m as usize, "a directed edge occurs twice");
    for e in 0..m {
        let (u, v) = edge(e);
        let want = by_edge.get(&(v, u)).copied().unwrap_or(NONE);
        assert_eq!(
            tri.halfedges[e as usize], want,
            "halfedges[{e}] for edge {u} -> {v}"
        );
    }
}
