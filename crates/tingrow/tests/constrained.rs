//! Constrained Delaunay triangulations (breaklines): every result passes the exact constrained
//! validator; the result does not depend on input order, segment order or thread count; on
//! general-position sets it is spade's CDT, triangle for triangle; crossing segments and bad
//! segments are typed errors; and the validator rejects a plain Delaunay mesh that ignores a
//! constraint.

use std::collections::BTreeSet;

use proptest::prelude::*;
use rand::{rngs::StdRng, Rng, SeedableRng};
use spade::{ConstrainedDelaunayTriangulation, Point2, Triangulation as _};
use tingrow::predicates::orient2d;
use tingrow::{Error, Triangulation};
use tingrow_testkit::props;
use tingrow_testkit::sets::{self, Kind};

type P = [f64; 2];

/// Non-crossing segments: a random subset of the edges of the Delaunay triangulation of a
/// random half of the points (edges of one planar triangulation never cross; they may pass
/// through points left out, which then split them).
fn segments_from_other_triangulation(pts: &[P], seed: u64, keep: f64) -> Vec<[u32; 2]> {
    let mut rng = StdRng::seed_from_u64(seed);
    let subset: Vec<u32> = (0..pts.len() as u32)
        .filter(|_| rng.gen_bool(0.5))
        .collect();
    let sub: Vec<P> = subset.iter().map(|&i| pts[i as usize]).collect();
    let Ok(tri) = tingrow::triangulate(&sub) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for e in 0..tri.triangles.len() as u32 {
        let t = tri.halfedges[e as usize];
        if t != tingrow::NONE && t < e {
            continue;
        }
        if rng.gen_bool(keep) {
            let u = tri.triangles[e as usize];
            let v = tri.triangles[Triangulation::next_halfedge(e) as usize];
            out.push([subset[u as usize], subset[v as usize]]);
        }
    }
    out
}

fn build(pts: &[P], segs: &[[u32; 2]], threads: usize) -> Result<Triangulation, Error> {
    Triangulation::builder()
        .threads(threads)
        .tiles_per_thread(2)
        .constraints(segs)
        .build(pts)
}

/// Every flagged half-edge lies on a constraint (collinear with it, between its ends), and the
/// exact validator accepts the mesh as the CDT.
fn assert_cdt(pts: &[P], segs: &[[u32; 2]], tri: &Triangulation, ctx: &str) {
    let report = tingrow::check_constrained_flat(pts, &tri.triangles, segs);
    assert!(report.is_valid(), "{ctx}: {report}");
    let flags = if segs.is_empty() {
        0
    } else {
        tri.halfedges.len()
    };
    assert_eq!(tri.constrained.len(), flags, "{ctx}");
    props::assert_twins(tri);
    let on_some = |u: u32, v: u32| {
        segs.iter().any(|&[a, b]| {
            let (pa, pb) = (pts[a as usize], pts[b as usize]);
            [u, v].iter().all(|&w| {
                let pw = pts[w as usize];
                orient2d(pa, pb, pw) == 0.0
                    && pw[0] >= pa[0].min(pb[0])
                    && pw[0] <= pa[0].max(pb[0])
                    && pw[1] >= pa[1].min(pb[1])
                    && pw[1] <= pa[1].max(pb[1])
            })
        })
    };
    for e in 0..tri.halfedges.len() as u32 {
        let t = tri.halfedges[e as usize];
        if t != tingrow::NONE {
            assert_eq!(
                tri.is_constrained(e),
                tri.is_constrained(t),
                "{ctx}: twin flags"
            );
        }
    }
    for [u, v] in tri.constrained_edges() {
        assert!(
            on_some(u, v),
            "{ctx}: flagged edge {u} - {v} is on no constraint"
        );
    }
}

fn coord_set(pts: &[P], tri: &Triangulation) -> BTreeSet<tingrow_testkit::oracle::CoordTri> {
    props::coord_triangles(pts, &tri.triangles)
}

fn spade_cdt(pts: &[P], segs: &[[u32; 2]]) -> BTreeSet<tingrow_testkit::oracle::CoordTri> {
    let vertices: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let edges: Vec<[usize; 2]> = segs
        .iter()
        .map(|s| [s[0] as usize, s[1] as usize])
        .collect();
    let cdt = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(vertices, edges)
        .expect("spade CDT");
    cdt.inner_faces()
        .map(|f| {
            let [a, b, c] = f.vertices().map(|v| [v.position().x, v.position().y]);
            tingrow_testkit::oracle::coord_tri(a, b, c)
        })
        .collect()
}

/// The same CDT for shuffled points, reversed and reordered segments, and 1 or 2 threads.
fn assert_invariant(pts: &[P], segs: &[[u32; 2]], tri: &Triangulation, seed: u64, ctx: &str) {
    let want = coord_set(pts, tri);
    let two = build(pts, segs, 2).expect("two threads");
    assert_cdt(pts, segs, &two, ctx);
    assert_eq!(coord_set(pts, &two), want, "{ctx}: threads 2");
    let mut rng = StdRng::seed_from_u64(seed ^ 0x5eed);
    let mut perm: Vec<u32> = (0..pts.len() as u32).collect();
    for i in (1..perm.len()).rev() {
        perm.swap(i, rng.gen_range(0..=i));
    }
    // Input point i goes to position perm[i].
    let mut shuffled = vec![[0.0; 2]; pts.len()];
    for (i, &p) in perm.iter().enumerate() {
        shuffled[p as usize] = pts[i];
    }
    let mut segs2: Vec<[u32; 2]> = segs
        .iter()
        .map(|&[a, b]| [perm[b as usize], perm[a as usize]])
        .collect();
    segs2.reverse();
    let other = build(&shuffled, &segs2, 1).expect("shuffled");
    assert_cdt(&shuffled, &segs2, &other, ctx);
    assert_eq!(coord_set(&shuffled, &other), want, "{ctx}: shuffled");
}

fn run_case(kind: Kind, n: usize, seed: u64, keep: f64) {
    let pts = sets::make(kind, n, seed);
    let ctx = format!("{kind:?} n={n} seed={seed}");
    let segs = segments_from_other_triangulation(&pts, seed, keep);
    let tri = match build(&pts, &segs, 1) {
        Ok(t) => t,
        Err(e) => {
            // Sets without a triangulation refuse with or without constraints.
            let plain = tingrow::triangulate(&pts).expect_err(&format!("{ctx}: {e}"));
            assert_eq!(plain.kind(), e.kind(), "{ctx}");
            return;
        }
    };
    assert_cdt(&pts, &segs, &tri, &ctx);
    assert_invariant(&pts, &segs, &tri, seed, &ctx);
}

const FAMILIES: &[Kind] = &[
    Kind::Uniform,
    Kind::Clustered,
    Kind::Grid,
    Kind::GridOffset,
    Kind::RotatedGrid,
    Kind::LatticeRotated,
    Kind::IntegerCircle,
    Kind::CocircularRings,
    Kind::CollinearRuns,
    Kind::NearCollinear,
    Kind::Duplicates,
    Kind::DuplicateGrid,
    Kind::LidarTile,
    Kind::Tiny,
    Kind::Huge,
];

proptest! {
    #![proptest_config(sets::config(256))]

    #[test]
    fn every_cdt_is_valid_and_invariant((kind, n, seed) in sets::any_set(FAMILIES, 400), keep in 0.05f64..0.9) {
        run_case(kind, n, seed, keep);
    }

    #[test]
    fn general_position_cdt_equals_spade((kind, n, seed) in sets::any_set(&[Kind::Uniform, Kind::Clustered, Kind::Multiscale], 1500), keep in 0.05f64..0.9) {
        let pts = sets::make(kind, n, seed);
        let segs = segments_from_other_triangulation(&pts, seed, keep);
        let tri = build(&pts, &segs, 1).expect("triangulation");
        let ctx = format!("{kind:?} n={n} seed={seed}");
        assert_cdt(&pts, &segs, &tri, &ctx);
        // General position for the purpose: no unconstrained edge with a cocircular quad (then
        // the CDT is unique without the perturbation).
        prop_assert!(strictly_cdt(&pts, &tri), "{}: cocircular quad", ctx);
        prop_assert_eq!(coord_set(&pts, &tri), spade_cdt(&pts, &segs), "{}", ctx);
    }
}

/// True if no unconstrained interior edge has an exactly cocircular quad.
fn strictly_cdt(pts: &[P], tri: &Triangulation) -> bool {
    (0..tri.halfedges.len() as u32).all(|e| {
        let f = tri.halfedges[e as usize];
        if f == tingrow::NONE || tri.is_constrained(e) {
            return true;
        }
        let at = |x: u32| pts[tri.triangles[x as usize] as usize];
        let (a, b, c) = (
            at(e),
            at(Triangulation::next_halfedge(e)),
            at(Triangulation::prev_halfedge(e)),
        );
        tingrow::predicates::incircle(a, b, c, at(Triangulation::prev_halfedge(f))) != 0.0
    })
}

#[test]
fn large_uniform_set_with_many_segments_equals_spade() {
    let pts = tingrow_gen::uniform(50_000, 7);
    let segs = segments_from_other_triangulation(&pts, 7, 0.3);
    assert!(segs.len() > 10_000);
    // Most segments are not Delaunay edges of the whole set: the insertion has work to do.
    let plain = tingrow::triangulate(&pts).expect("plain");
    let plain_edges: BTreeSet<(u32, u32)> = (0..plain.triangles.len() as u32)
        .map(|e| {
            let (u, v) = (
                plain.triangles[e as usize],
                plain.triangles[Triangulation::next_halfedge(e) as usize],
            );
            (u.min(v), u.max(v))
        })
        .collect();
    let missing = segs
        .iter()
        .filter(|s| !plain_edges.contains(&(s[0].min(s[1]), s[0].max(s[1]))))
        .count();
    assert!(missing > segs.len() / 4, "{missing} of {}", segs.len());
    let tri = build(&pts, &segs, 1).expect("triangulation");
    assert_cdt(&pts, &segs, &tri, "uniform 50k");
    assert_eq!(coord_set(&pts, &tri), spade_cdt(&pts, &segs));
    let two = build(&pts, &segs, 2).expect("two threads");
    assert_eq!(coord_set(&pts, &two), coord_set(&pts, &tri));
}

#[test]
fn a_constraint_through_collinear_points_is_split_at_them() {
    // A 5 × 5 integer grid; the segment from (0, 2) to (4, 2) passes through three points,
    // the diagonal from (0, 0) to (4, 4) through three more (one shared).
    let pts: Vec<P> = (0..25).map(|i| [(i % 5) as f64, (i / 5) as f64]).collect();
    let segs = [[10, 14], [0, 24], [4, 20]];
    let tri = build(&pts, &segs, 1).expect("triangulation");
    assert_cdt(&pts, &segs, &tri, "grid");
    for (u, v) in [
        (10, 11),
        (11, 12),
        (12, 13),
        (13, 14),
        (0, 6),
        (6, 12),
        (12, 18),
        (18, 24),
    ] {
        assert!(tri.has_edge(u, v), "{u} - {v}");
    }
    // The two diagonals meet at the grid point 12, which splits both: no crossing.
    assert_eq!(tri.constrained_edges().len(), 12);
}

#[test]
fn crossing_segments_are_an_error_naming_both() {
    let pts = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [3.0, 1.0]];
    let err = build(&pts, &[[0, 2], [3, 1]], 1).expect_err("the diagonals cross");
    assert_eq!(err.kind(), "constraints-cross");
    assert_eq!(
        err,
        Error::ConstraintsCross {
            first: [0, 2],
            second: [3, 1]
        }
    );
    assert!(err.to_string().contains("0 -> 2") && err.to_string().contains("3 -> 1"));
    // Meeting at an endpoint, or overlapping along a line, is no crossing.
    let ok = build(&pts, &[[0, 2], [2, 4], [0, 2], [2, 0]], 1).expect("no crossing");
    assert_cdt(&pts, &[[0, 2], [2, 4]], &ok, "shared end");
}

/// Random segment sets (not from one triangulation): an error exactly when two segments cross
/// at a point that is not an input point.
#[test]
fn crossing_detection_matches_brute_force() {
    let (mut accepted, mut refused) = (0, 0);
    for seed in 0..300u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let n = rng.gen_range(6..40);
        // Small integer coordinates: collinear and through-point cases are common.
        let pts: Vec<P> = (0..n)
            .map(|_| [rng.gen_range(0..8) as f64, rng.gen_range(0..8) as f64])
            .collect();
        let k = rng.gen_range(1..6);
        let segs: Vec<[u32; 2]> = (0..k)
            .map(|_| [rng.gen_range(0..n as u32), rng.gen_range(0..n as u32)])
            .filter(|s| pts[s[0] as usize] != pts[s[1] as usize])
            .collect();
        let ctx = format!("seed {seed}");
        let crossing = brute_crossing(&pts, &segs);
        match build(&pts, &segs, 1) {
            Ok(tri) => {
                assert!(!crossing, "{ctx}: crossing segments accepted");
                assert_cdt(&pts, &segs, &tri, &ctx);
                accepted += 1;
            }
            Err(e) if e.kind() == "constraints-cross" => {
                assert!(crossing, "{ctx}: {e}");
                refused += 1;
            }
            Err(e) => {
                let plain = tingrow::triangulate(&pts).expect_err(&format!("{ctx}: {e}"));
                assert_eq!(plain.kind(), e.kind(), "{ctx}");
            }
        }
    }
    assert!(
        accepted > 50 && refused > 50,
        "{accepted} accepted, {refused} refused"
    );
}

/// Two segments cross properly (each strictly separates the other's ends) at a point that is
/// no input point (an input point on both open segments splits them there).
fn brute_crossing(pts: &[P], segs: &[[u32; 2]]) -> bool {
    let s = |x: f64| x.partial_cmp(&0.0).map_or(0, |o| o as i32);
    let on_open = |a: P, b: P, c: P| {
        orient2d(a, b, c) == 0.0
            && ((a[0].min(b[0]) < c[0] && c[0] < a[0].max(b[0]))
                || (a[0] == b[0] && a[1].min(b[1]) < c[1] && c[1] < a[1].max(b[1])))
    };
    for (i, &[a, b]) in segs.iter().enumerate() {
        for &[c, d] in &segs[i + 1..] {
            let [pa, pb, pc, pd] = [a, b, c, d].map(|v| pts[v as usize]);
            let proper = s(orient2d(pa, pb, pc)) * s(orient2d(pa, pb, pd)) < 0
                && s(orient2d(pc, pd, pa)) * s(orient2d(pc, pd, pb)) < 0;
            if proper
                && !pts
                    .iter()
                    .any(|&q| on_open(pa, pb, q) && on_open(pc, pd, q))
            {
                return true;
            }
        }
    }
    false
}

#[test]
fn bad_segments_are_typed_errors() {
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 1.0]];
    let err = build(&pts, &[[0, 3], [1, 5]], 1).expect_err("out of range");
    assert_eq!(
        err,
        Error::ConstraintOutOfRange {
            constraint: 1,
            index: 5,
            points: 5
        }
    );
    assert_eq!(err.kind(), "constraint-out-of-range");
    let err = build(&pts, &[[2, 2]], 1).expect_err("repeated index");
    assert_eq!(err.kind(), "zero-length-constraint");
    // 3 and 4 are exact duplicates, merged into one vertex.
    let err = build(&pts, &[[0, 1], [3, 4]], 1).expect_err("duplicates");
    assert_eq!(
        err,
        Error::ZeroLengthConstraint {
            constraint: 1,
            a: 3,
            b: 4
        }
    );
    // A duplicate endpoint resolves to its representative (the first by default).
    let tri = build(&pts, &[[0, 4]], 1).expect("duplicate end");
    assert!(tri.has_edge(0, 3));
    assert!(tri.is_constrained(
        (0..tri.triangles.len() as u32)
            .find(|&e| {
                let (u, v) = (
                    tri.triangles[e as usize],
                    tri.triangles[Triangulation::next_halfedge(e) as usize],
                );
                (u, v) == (0, 3) || (u, v) == (3, 0)
            })
            .expect("edge")
    ));
}

#[test]
fn the_validator_rejects_a_mesh_that_ignores_a_constraint() {
    // Mutation check: the plain Delaunay mesh of a uniform set, with a constraint that is not
    // one of its edges, is no CDT; the CDT of the same set is.
    let pts = tingrow_gen::uniform(2000, 3);
    let plain = tingrow::triangulate(&pts).expect("plain");
    let (a, b) = (0u32, 1u32);
    assert!(!plain.has_edge(a, b));
    let report = tingrow::check_constrained_flat(&pts, &plain.triangles, &[[a, b]]);
    assert!(!report.is_valid());
    assert!(report.problems.iter().any(|p| matches!(
        p,
        tingrow::Problem::ConstraintNotCovered { constraint: 0, .. }
    )));
    let cdt = build(&pts, &[[a, b]], 1).expect("cdt");
    assert!(tingrow::check_constrained_flat(&pts, &cdt.triangles, &[[a, b]]).is_valid());
    // ... and the CDT is no (unconstrained) Delaunay triangulation, nor a CDT without the
    // constraint: the local Delaunay test of the constrained edges is what it skips.
    assert!(!tingrow::check_flat(&pts, &cdt.triangles).is_valid());
    assert!(!tingrow::check_constrained_flat(&pts, &cdt.triangles, &[]).is_valid());
    // Without constraints the constrained validator accepts the plain mesh.
    assert!(tingrow::check_constrained_flat(&pts, &plain.triangles, &[]).is_valid());
}

// ---- Crossing segments split (`Crossings::Split`) ----

use tingrow::Crossings;

fn build_split(pts: &[P], segs: &[[u32; 2]]) -> Result<Triangulation, Error> {
    Triangulation::builder()
        .constraints(segs)
        .crossings(Crossings::Split)
        .build(pts)
}

/// The rounding the docs state: half an ulp per coordinate at each new vertex, so every
/// vertex of a segment's chain lies within `tol` of the segment (a bound on the distance in
/// f64 of a point off by half an ulp of the largest coordinate, computed in f64 itself).
fn tolerance(pts: &[P]) -> f64 {
    let m = pts
        .iter()
        .flat_map(|p| [p[0].abs(), p[1].abs()])
        .fold(f64::MIN_POSITIVE, f64::max);
    8.0 * m * f64::EPSILON
}

/// Distance from `p` to the closed segment `a — b` and the projection parameter.
fn dist(a: P, b: P, p: P) -> (f64, f64) {
    let d = [b[0] - a[0], b[1] - a[1]];
    let t = ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]);
    let tc = t.clamp(0.0, 1.0);
    let q = [a[0] + tc * d[0], a[1] + tc * d[1]];
    (((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt(), t)
}

/// The split result is a valid CDT of all its vertices and its pieces, its arrays agree, and
/// every original segment is covered by a chain of constrained edges from one end to the
/// other whose vertices lie within the stated rounding of the segment, in order along it.
fn assert_split(pts: &[P], segs: &[[u32; 2]], tri: &Triangulation, ctx: &str) {
    let all = tri.points(pts);
    assert_eq!(tri.vertex_of.len(), all.len(), "{ctx}");
    assert_eq!(tri.stats.input_points, all.len(), "{ctx}");
    assert!(tri.added_z.is_empty(), "{ctx}");
    assert_cdt(&all, &tri.segments, tri, ctx);
    let c = tri.stats.constraints.expect("constraint stats");
    assert_eq!(c.segments, segs.len(), "{ctx}");
    assert_eq!(c.added_vertices, tri.added_points.len(), "{ctx}");
    assert_eq!(c.pieces, tri.segments.len(), "{ctx}");
    assert_eq!(c.constrained_edges, tri.constrained_edges().len(), "{ctx}");
    // Added vertices are distinct from each other and from every input point.
    let mut seen: BTreeSet<(u64, u64)> = pts
        .iter()
        .map(|p| (p[0].to_bits(), p[1].to_bits()))
        .collect();
    for p in &tri.added_points {
        assert!(
            seen.insert((p[0].to_bits(), p[1].to_bits())),
            "{ctx}: added point {p:?} repeats a vertex"
        );
    }
    // The graph of constrained edges, by representative vertex.
    let rep = |v: u32| tri.vertex_of[v as usize];
    let mut adj: std::collections::HashMap<u32, Vec<u32>> = Default::default();
    for [u, v] in tri.constrained_edges() {
        adj.entry(u).or_default().push(v);
        adj.entry(v).or_default().push(u);
    }
    let tol = tolerance(&all);
    for (k, &[a, b]) in segs.iter().enumerate() {
        let (pa, pb) = (all[a as usize], all[b as usize]);
        let (start, goal) = (rep(a), rep(b));
        // A search from a over constrained edges to vertices near the segment, each step
        // forward along it.
        let mut stack = vec![(start, 0.0f64)];
        let mut seen = std::collections::HashSet::from([start]);
        let mut found = false;
        while let Some((at, t_at)) = stack.pop() {
            if at == goal {
                found = true;
                break;
            }
            for &w in adj.get(&at).into_iter().flatten() {
                let (d, t) = dist(pa, pb, all[w as usize]);
                if d <= tol && t > t_at && t <= 1.0 + 1e-12 && seen.insert(w) {
                    stack.push((w, t));
                }
            }
        }
        assert!(
            found,
            "{ctx}: segment {k} ({a} -> {b}) is not covered by a chain of constrained edges"
        );
    }
}

/// A street grid: `m × m` blocks of side 1, turned by `angle` and moved by `shift`, as block
/// segments; a second grid over it at another angle makes crossings; random points fill in.
fn street_grids(m: usize, seed: u64) -> (Vec<P>, Vec<[u32; 2]>) {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut pts: Vec<P> = (0..m * m * 4)
        .map(|_| {
            [
                rng.gen_range(-1.0..m as f64 + 1.0),
                rng.gen_range(-1.0..m as f64 + 1.0),
            ]
        })
        .collect();
    let mut segs = Vec::new();
    // The second grid is the first turned about its centre by a = 0.1–1.4 rad and moved by
    // s ∈ [0, 0.1)² so that their outer streets always cross: with half-side h = 0.4m ≥ 0.8,
    // the turned square's corner at 45° + a lies h(sin a + cos a − 1) ≥ 0.07 beyond the first
    // square's top side (raised by s_y ≥ 0), while its side midpoint opposite the direction a
    // lies strictly inside the first square (coordinates s − h(cos a, sin a)), so its boundary
    // leaves the first square. (Turned about the origin, as before, the grids could miss each
    // other: m = 2, seed 207910.)
    let centre = m as f64 * 0.4;
    for g in 0..2 {
        let angle: f64 = if g == 0 { 0.0 } else { rng.gen_range(0.1..1.4) };
        let shift = [rng.gen_range(0.0..0.1), rng.gen_range(0.0..0.1)];
        let (c, s) = (angle.cos(), angle.sin());
        let base = pts.len() as u32;
        let side = m + 1;
        for i in 0..side {
            for j in 0..side {
                let (x, y) = (i as f64 * 0.8 - centre, j as f64 * 0.8 - centre);
                pts.push([
                    c * x - s * y + centre + shift[0],
                    s * x + c * y + centre + shift[1],
                ]);
            }
        }
        let id = |i: usize, j: usize| base + (i * side + j) as u32;
        for i in 0..side {
            for j in 0..side {
                if i + 1 < side {
                    segs.push([id(i, j), id(i + 1, j)]);
                }
                if j + 1 < side {
                    segs.push([id(i, j), id(i, j + 1)]);
                }
            }
        }
    }
    (pts, segs)
}

fn coord_triangles(all: &[P], tri: &Triangulation) -> BTreeSet<[[u64; 2]; 3]> {
    tri.triangle_iter()
        .map(|t| {
            let mut c = t.map(|v| {
                let p = all[v as usize];
                [p[0].to_bits(), p[1].to_bits()]
            });
            c.sort();
            c
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn crossing_street_grids_split_into_a_valid_cdt(m in 2usize..9, seed in 0u64..1_000_000) {
        let (pts, segs) = street_grids(m, seed);
        let tri = build_split(&pts, &segs).expect("split");
        assert!(!tri.added_points.is_empty());
        assert_split(&pts, &segs, &tri, &format!("grid {m} seed {seed}"));
        // The same vertices and triangles for the segments in reverse order.
        let mut rev = segs.clone();
        rev.reverse();
        let other = build_split(&pts, &rev).expect("reversed");
        let a: BTreeSet<_> = tri.added_points.iter().map(|p| (p[0].to_bits(), p[1].to_bits())).collect();
        let b: BTreeSet<_> = other.added_points.iter().map(|p| (p[0].to_bits(), p[1].to_bits())).collect();
        prop_assert_eq!(a, b);
        prop_assert_eq!(coord_triangles(&tri.points(&pts), &tri), coord_triangles(&other.points(&pts), &other));
        // ... and on two threads.
        let two = Triangulation::builder().threads(2).tiles_per_thread(2).constraints(&segs).crossings(Crossings::Split).build(&pts).expect("two threads");
        prop_assert_eq!(coord_triangles(&tri.points(&pts), &tri), coord_triangles(&two.points(&pts), &two));
        // Without the option the first crossing is an error.
        prop_assert_eq!(build(&pts, &segs, 1).expect_err("crossing").kind(), "constraints-cross");
    }

    #[test]
    fn stars_through_one_point_share_one_vertex(s in 2usize..24, seed in 0u64..1_000_000, centre_is_point in any::<bool>()) {
        // Segments `-d — d` through the origin (exactly, as the ends are exact negatives).
        let mut rng = StdRng::seed_from_u64(seed);
        let mut pts: Vec<P> = (0..200).map(|_| [rng.gen_range(-3.0..3.0), rng.gen_range(-3.0..3.0)]).collect();
        let mut segs = Vec::new();
        for i in 0..s {
            let a = std::f64::consts::PI * (i as f64 + rng.gen_range(0.0..0.9)) / s as f64;
            let d = [2.0 * a.cos(), 2.0 * a.sin()];
            let k = pts.len() as u32;
            pts.push(d);
            pts.push([-d[0], -d[1]]);
            segs.push([k, k + 1]);
        }
        if centre_is_point {
            pts.push([0.0, 0.0]);
        }
        let tri = build_split(&pts, &segs).expect("split");
        let ctx = format!("star {s} seed {seed}");
        assert_split(&pts, &segs, &tri, &ctx);
        let added = if centre_is_point { 0 } else { 1 };
        prop_assert_eq!(tri.added_points.len(), added, "{}", ctx);
        if added == 1 {
            prop_assert_eq!(tri.added_points[0], [0.0, 0.0]);
        }
        prop_assert_eq!(tri.segments.len(), 2 * s);
    }

    #[test]
    fn near_parallel_crossings_split_into_a_valid_cdt(seed in 0u64..1_000_000, k in 2usize..12) {
        // Long segments at angles within 1e-9 of each other, crossing in a bundle.
        let mut rng = StdRng::seed_from_u64(seed);
        let mut pts: Vec<P> = (0..300).map(|_| [rng.gen_range(0.0..100.0), rng.gen_range(-1.0..1.0)]).collect();
        let mut segs = Vec::new();
        for _ in 0..k {
            let (y0, y1) = (rng.gen_range(-1e-7..1e-7), rng.gen_range(-1e-7..1e-7));
            let base = pts.len() as u32;
            pts.push([0.0 + rng.gen_range(-1e-3..1e-3), y0]);
            pts.push([100.0 + rng.gen_range(-1e-3..1e-3), y1]);
            segs.push([base, base + 1]);
        }
        let tri = build_split(&pts, &segs).expect("split");
        assert_split(&pts, &segs, &tri, &format!("bundle {k} seed {seed}"));
    }
}

/// Random segments on a small integer grid (crossings, T-junctions, shared and collinear
/// overlapping segments all common): split always gives a valid CDT covering every segment.
#[test]
fn random_integer_segments_split_like_the_brute_force_says() {
    let mut split_some = 0;
    for seed in 0..300u64 {
        let mut rng = StdRng::seed_from_u64(seed);
        let n = rng.gen_range(6..40);
        let pts: Vec<P> = (0..n)
            .map(|_| [rng.gen_range(0..8) as f64, rng.gen_range(0..8) as f64])
            .collect();
        let k = rng.gen_range(1..8);
        let segs: Vec<[u32; 2]> = (0..k)
            .map(|_| [rng.gen_range(0..n as u32), rng.gen_range(0..n as u32)])
            .filter(|s| pts[s[0] as usize] != pts[s[1] as usize])
            .collect();
        if segs.is_empty() {
            continue;
        }
        let ctx = format!("seed {seed}");
        match build_split(&pts, &segs) {
            Ok(tri) => {
                assert_split(&pts, &segs, &tri, &ctx);
                // Without crossings (but maybe crossings at input points, which the pieces then
                // end at) nothing is added.
                if !brute_crossing(&pts, &segs) {
                    assert!(tri.added_points.is_empty(), "{ctx}");
                } else {
                    split_some += 1;
                }
            }
            Err(e) => {
                let plain = tingrow::triangulate(&pts).expect_err(&format!("{ctx}: {e}"));
                assert_eq!(plain.kind(), e.kind(), "{ctx}");
            }
        }
    }
    assert!(split_some > 50, "{split_some}");
}

#[test]
fn the_crossing_is_the_nearest_double_and_z_is_interpolated() {
    // y = 3x and y = 1 − x/3 cross at (3/10, 9/10): rounded to the nearest doubles 0.3, 0.9.
    let pts = [
        [0.0, 0.0],
        [1.0, 3.0],
        [0.0, 1.0],
        [3.0, 0.0],
        [2.0, 2.0],
        [-1.0, 2.0],
    ];
    let z: Vec<f64> = pts.iter().map(|p| 1.0 + p[0] + 2.0 * p[1]).collect();
    let tri = Triangulation::builder()
        .constraints(&[[0, 1], [2, 3]])
        .crossings(Crossings::Split)
        .build_with_z(&pts, &z)
        .expect("split");
    assert_eq!(tri.added_points, vec![[0.3, 0.9]]);
    assert_eq!(tri.segments, vec![[0, 6], [6, 1], [2, 6], [6, 3]]);
    // z of a plane is the plane's value at the new vertex (up to rounding).
    assert!(
        (tri.added_z[0] - (1.0 + 0.3 + 1.8)).abs() < 1e-12,
        "{:?}",
        tri.added_z
    );
    let all = tri.points(&pts);
    assert!(tingrow::check_constrained_flat(&all, &tri.triangles, &tri.segments).is_valid());
    // A crossing at an input point reuses it (and is no error without the option either).
    let pts = [
        [0.0, 0.0],
        [2.0, 2.0],
        [0.0, 2.0],
        [2.0, 0.0],
        [1.0, 1.0],
        [3.0, 1.0],
    ];
    for crossings in Crossings::ALL {
        let tri = Triangulation::builder()
            .constraints(&[[0, 1], [2, 3]])
            .crossings(crossings)
            .build(&pts)
            .expect("through a point");
        assert!(tri.added_points.is_empty());
        assert!(
            tri.has_edge(0, 4) && tri.has_edge(4, 1) && tri.has_edge(2, 4) && tri.has_edge(4, 3)
        );
    }
    // Overlapping collinear segments are merged in both modes.
    let pts = [
        [0.0, 0.0],
        [1.0, 0.0],
        [2.0, 0.0],
        [3.0, 0.0],
        [1.5, 1.0],
        [1.5, -1.0],
    ];
    for crossings in Crossings::ALL {
        let segs = [[0, 2], [1, 3], [0, 3]];
        let tri = Triangulation::builder()
            .constraints(&segs)
            .crossings(crossings)
            .build(&pts)
            .expect("overlap");
        assert_cdt(&pts, &segs, &tri, crossings.name());
        assert_eq!(tri.constrained_edges().len(), 3);
    }
}

#[test]
fn split_mode_keeps_the_errors_of_bad_segments() {
    let pts = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 1.0]];
    let split = |segs: &[[u32; 2]]| build_split(&pts, segs).expect_err("bad");
    assert_eq!(
        split(&[[0, 3], [1, 5]]),
        Error::ConstraintOutOfRange {
            constraint: 1,
            index: 5,
            points: 5
        }
    );
    assert_eq!(
        split(&[[0, 1], [3, 4]]),
        Error::ZeroLengthConstraint {
            constraint: 1,
            a: 3,
            b: 4
        }
    );
    assert_eq!(split(&[[2, 2]]).kind(), "zero-length-constraint");
}
