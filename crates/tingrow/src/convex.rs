//! The engine for points in strictly convex position: every point a corner of the hull.
//!
//! Points on one circle are the worst shape for an exact growth search (each search from a
//! hull edge has every point within rounding of its circle, so growth is quadratic there,
//! [`crate::fallback`]); they are also the one shape with a simple expected-linear algorithm.
//! Chew's randomised algorithm for convex polygons (L. P. Chew, "Building Voronoi diagrams for
//! convex polygons in linear expected time", Dartmouth College TR PCS-TR90-147, 1990):
//!
//! 1. remove the polygon's vertices one at a time in a random order, each time remembering
//!    its two neighbours on the polygon of the vertices left, until three remain;
//! 2. start from the triangle of those three, and put the vertices back in the reverse
//!    order: a vertex `p` that had neighbours `q`, `r` lies outside the current polygon,
//!    beyond its edge `q → r`, so the triangle `(q, p, r)` is added on that edge and the edges
//!    opposite `p` are flipped while they are not locally Delaunay (Lawson's legalisation, as
//!    in incremental insertion).
//!
//! Backwards analysis: the vertex put back last is a uniformly random vertex of the polygon, and
//! the flips it causes are its degree in the Delaunay triangulation of the polygon minus two,
//! whose mean is below 4; so the expected total work is linear.
//!
//! Every incircle question is [`Predicates::in_circle`] (the one tie-break): the perturbed
//! points are in general position, so legalisation reaches the unique perturbed Delaunay
//! triangulation, the same triangles growth gives. As for every engine, the exact validator
//! proves the result before it is returned; a failure is an error, never a mesh.
//!
//! [`furthest_site`] is the same algorithm with the test reversed: the furthest-site Delaunay
//! triangulation of a convex polygon (`tingrow.Delaunay(furthest_site=True)` in Python).
//!
//! Memory: the output (12 B a triangle, its twins 12 B) and 20 B a point of working lists
//! (order, the removed vertices' neighbours, each polygon vertex's outgoing boundary edge),
//! freed on return.

use crate::error::Invariant;
use crate::mesh::{self, next_halfedge, NONE};
use crate::predicates::{Point, Predicates};

/// Flat CCW triangles and their twins.
type Mesh = (Vec<u32>, Vec<u32>);

/// True if `hull` (CCW, collinear boundary points included) holds all `n` working points and
/// every one is a strict corner (exact orientations): the input of [`triangulate`].
pub(crate) fn is_strictly_convex(pts: &[Point], hull: &[u32], preds: &mut Predicates) -> bool {
    let h = hull.len();
    if h != pts.len() || h < 3 {
        return false;
    }
    (0..h).all(|i| {
        let p = |k: usize| pts[hull[k % h] as usize];
        preds.orient(p(i + h - 1), p(i), p(i + 1)) > 0
    })
}

/// The Delaunay triangulation of points in strictly convex position ([`is_strictly_convex`]):
/// `hull` lists them counter-clockwise. Returns the CCW triangles (working ids, `h − 2` of
/// them) and their twins ([`NONE`] on the hull), proven by the exact validator.
///
/// `Ok(None)` when the legalisation runs past [`budget`] incircle tests: expected work is
/// linear for every input (the order is random), but the order is a fixed one, so an input
/// made against it could make the flips quadratic; the pipeline then gives the points to
/// growth and its second engine, whose work is bounded too.
pub(crate) fn triangulate(
    pts: &[Point],
    hull: &[u32],
    preds: &mut Predicates,
) -> Result<Option<Mesh>, Invariant> {
    let flip = &mut |a, b, c, d| preds.in_circle(a, b, c, d);
    let Some((triangles, halfedges)) = polygon(pts, hull, flip, budget(hull.len())) else {
        return Ok(None);
    };
    let report = crate::check::check_flat(pts, &triangles);
    if !report.is_valid() {
        return Err(Invariant::NotDelaunay {
            problems: report.problem_count.max(1),
        });
    }
    Ok(Some((triangles, halfedges)))
}

/// Incircle tests the legalisation of `h` corners may make before [`triangulate`] gives up:
/// the expected count is below `7h` (each corner put back costs one test plus two a flip, and
/// its expected flips are its mean degree minus two, below 4, by Chew's backwards analysis).
pub(crate) fn budget(h: usize) -> u64 {
    64 * h as u64 + 4096
}

/// The furthest-site Delaunay triangulation of a convex polygon: `corners` are ids into
/// `points`, counter-clockwise, each a strict corner (the caller's promise). Every triangle's
/// circumcircle contains every corner (closed disk). Returns the CCW triangles (ids of
/// `points`, `h − 2` of them) and their twins ([`NONE`] on the polygon's boundary).
///
/// The same algorithm as the convex engine with the test reversed: an edge is flipped when the
/// far corner is strictly *outside* the circle of the new corner's triangle (exact
/// [`incircle`](crate::predicates::incircle)); on an exact tie it is left, and either diagonal
/// is correct. Exact for any finite coordinates whose squared differences do not overflow
/// (rescale extreme inputs first, as [`crate::PointSet`] does). Expected `O(h)` predicates.
///
/// # Panics
/// If there are fewer than 3 corners or an id is out of range.
pub fn furthest_site(points: &[Point], corners: &[u32]) -> (Vec<u32>, Vec<u32>) {
    assert!(corners.len() >= 3, "a polygon has at least 3 corners");
    let flip = &mut |a, b, c, d| crate::predicates::incircle(a, b, c, d) < 0.0;
    polygon(points, corners, flip, u64::MAX).expect("no budget")
}

/// Chew's algorithm over the convex polygon `hull` (CCW ids into `pts`): flips edge `(a, b)` of
/// triangle `(a, b, c)` when `flip(a, b, c, d)` says so for the far vertex `d`; `None` after
/// `budget` calls of `flip`.
fn polygon(
    pts: &[Point],
    hull: &[u32],
    flip: &mut dyn FnMut(Point, Point, Point, Point) -> bool,
    budget: u64,
) -> Option<Mesh> {
    let h = hull.len();
    debug_assert!(h >= 3);
    // 1. Removal order: a fixed pseudo-random permutation of the polygon's positions (a
    // Fisher–Yates shuffle driven by SplitMix64), so a run is reproducible.
    let mut order: Vec<u32> = (0..h as u32).collect();
    let mut state = 0x7469_6E67_726F_7721u64 ^ h as u64;
    for i in (1..h).rev() {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        let j = ((z as u128 * (i as u128 + 1)) >> 64) as usize;
        order.swap(i, j);
    }
    // Polygon as a doubly linked list of positions; each removal notes its neighbours.
    let mut prev: Vec<u32> = (0..h as u32)
        .map(|i| (i + h as u32 - 1) % h as u32)
        .collect();
    let mut next: Vec<u32> = (0..h as u32).map(|i| (i + 1) % h as u32).collect();
    let mut removed = Vec::with_capacity(h - 3);
    for &v in &order[..h - 3] {
        let (q, r) = (prev[v as usize], next[v as usize]);
        next[q as usize] = r;
        prev[r as usize] = q;
        removed.push([q, v, r]);
    }
    let first = order[h - 3];
    let second = next[first as usize];
    let third = next[second as usize];
    drop((prev, next, order));

    // 2. Put them back. `out[v]`: the half-edge from v along the current polygon.
    let vertex = |k: u32| hull[k as usize];
    let mut triangles: Vec<u32> = Vec::with_capacity(3 * (h - 2));
    let mut halfedges: Vec<u32> = Vec::with_capacity(3 * (h - 2));
    let mut out = vec![NONE; h];
    triangles.extend_from_slice(&[vertex(first), vertex(second), vertex(third)]);
    halfedges.extend_from_slice(&[NONE; 3]);
    out[first as usize] = 0;
    out[second as usize] = 1;
    out[third as usize] = 2;
    // Hull vertex id → position in `hull`, for `out` (working ids are not hull positions).
    let mut position = vec![NONE; pts.len()];
    for (k, &v) in hull.iter().enumerate() {
        position[v as usize] = k as u32;
    }
    let mut stack = Vec::new();
    let mut tests = 0u64;
    for &[q, p, r] in removed.iter().rev() {
        let e = out[q as usize]; // q → r, a polygon edge of the current triangulation
        debug_assert!(
            halfedges[e as usize] == NONE && triangles[next_halfedge(e) as usize] == vertex(r)
        );
        let t = triangles.len() as u32;
        triangles.extend_from_slice(&[vertex(q), vertex(p), vertex(r)]);
        halfedges.extend_from_slice(&[NONE, NONE, e]);
        halfedges[e as usize] = t + 2;
        out[q as usize] = t;
        out[p as usize] = t + 1;
        stack.push(t + 2);
        while let Some(a) = stack.pop() {
            tests += 1;
            if tests > budget {
                return None;
            }
            legalize(
                a,
                pts,
                &mut triangles,
                &mut halfedges,
                &mut out,
                &position,
                flip,
                &mut stack,
            );
        }
    }
    Some((triangles, halfedges))
}

/// One Lawson step on half-edge `a`, whose triangle's third vertex is the vertex being put
/// back: if `flip` says so for the vertex across `a` (for Delaunay: inside, perturbed, the
/// circle of `a`'s triangle), the edge is flipped and the two edges now opposite the new
/// vertex are pushed on `stack`.
#[allow(clippy::too_many_arguments)]
#[inline]
fn legalize(
    a: u32,
    pts: &[Point],
    triangles: &mut [u32],
    halfedges: &mut [u32],
    out: &mut [u32],
    position: &[u32],
    flip: &mut dyn FnMut(Point, Point, Point, Point) -> bool,
    stack: &mut Vec<u32>,
) {
    // a = pr → pl in (pr, pl, p0); its twin pl → pr in (pl, pr, p1); p0 is the new vertex.
    let Some([pr, pl, p0, p1]) = mesh::quad(triangles, halfedges, a) else {
        return;
    };
    let p = |v: u32| pts[v as usize];
    if !flip(p(pr), p(pl), p(p0), p(p1)) {
        return;
    }
    // The diagonal p0–p1 replaces pr–pl: (pr, p1, p0) at t, (p1, pl, p0) at u.
    let (t, u) = mesh::flip(triangles, halfedges, a);
    // A polygon edge that moved to another slot: its start's outgoing boundary edge.
    for s in [t, t + 2, u, u + 1] {
        if halfedges[s as usize] == NONE {
            out[position[triangles[s as usize] as usize] as usize] = s;
        }
    }
    // The edges now opposite p0: pr → p1 and p1 → pl.
    stack.push(t);
    stack.push(u);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::triangle_set;

    /// Strictly convex sets, with exact cocircular ties (a regular lattice octagon, integer
    /// points on one circle) and without (random angles): the same triangles as the second
    /// engine's, twins consistent, and the exact validator passes.
    #[test]
    fn convex_position_gives_the_second_engines_triangles() {
        let mut sets: Vec<Vec<Point>> = Vec::new();
        // Integer points on x² + y² = 5525 (many, all exactly cocircular).
        let r2 = 5525i64;
        let mut ring = Vec::new();
        for x in -74i64..=74 {
            let y2 = r2 - x * x;
            let y = (y2 as f64).sqrt() as i64;
            if y * y == y2 {
                ring.push([x as f64, y as f64]);
                if y != 0 {
                    ring.push([x as f64, -y as f64]);
                }
            }
        }
        sets.push(ring);
        for (n, seed) in [(5usize, 1u64), (50, 2), (1000, 3), (4000, 4)] {
            let mut s = seed;
            let pts: Vec<Point> = (0..n)
                .map(|_| {
                    s = s
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    let a = (s >> 11) as f64 / (1u64 << 53) as f64 * std::f64::consts::TAU;
                    [a.cos(), a.sin()]
                })
                .collect();
            sets.push(pts);
        }
        let mut ran = 0;
        for pts in sets {
            let mut preds = Predicates::default();
            let mut hull: Vec<u32> = (0..pts.len() as u32).collect();
            let c = |v: &u32| {
                let p = pts[*v as usize];
                p[1].atan2(p[0])
            };
            hull.sort_by(|a, b| c(a).total_cmp(&c(b)));
            hull.dedup_by(|a, b| pts[*a as usize] == pts[*b as usize]);
            let pts: Vec<Point> = hull.iter().map(|&v| pts[v as usize]).collect();
            let hull: Vec<u32> = (0..pts.len() as u32).collect();
            if !is_strictly_convex(&pts, &hull, &mut preds) {
                continue; // rounding put a point inside: not this engine's input
            }
            let (tri, he) = triangulate(&pts, &hull, &mut preds)
                .unwrap()
                .expect("within budget");
            // A budget too small to legalise: the engine gives up instead of running on.
            if pts.len() > 8 {
                let flip = &mut |a, b, c, d| preds.in_circle(a, b, c, d);
                assert!(polygon(&pts, &hull, flip, pts.len() as u64 / 4).is_none());
            }
            assert_eq!(tri.len(), 3 * (pts.len() - 2));
            for (e, &f) in he.iter().enumerate() {
                if f != NONE {
                    assert_eq!(he[f as usize], e as u32);
                    assert_eq!(tri[f as usize], tri[next_halfedge(e as u32) as usize]);
                }
            }
            // The second engine (spade, then flips under the same tie-break) is independent of
            // this one; `crate::triangulate` would come here itself.
            let (other, _) = crate::fallback::triangulate(&pts, pts.len() - 2, &mut preds).unwrap();
            assert_eq!(triangle_set(&tri), triangle_set(&other));
            assert!(crate::check::check_flat(&pts, &tri).is_valid());
            ran += 1;
        }
        assert!(
            ran >= 4,
            "only {ran} of the sets were in strictly convex position"
        );
    }

    #[test]
    fn a_point_inside_or_on_an_edge_is_not_convex_position() {
        let mut preds = Predicates::default();
        let square = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert!(is_strictly_convex(&square, &[0, 1, 2, 3], &mut preds));
        let with_edge_point = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
        assert!(!is_strictly_convex(
            &with_edge_point,
            &[0, 1, 2, 3, 4],
            &mut preds
        ));
        let with_inner = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]];
        assert!(!is_strictly_convex(&with_inner, &[0, 1, 2, 3], &mut preds));
    }

    #[test]
    fn furthest_site_triangles_have_every_point_in_their_circle() {
        // A convex polygon: points on an ellipse (no four cocircular).
        let h = 40;
        let c: Vec<Point> = (0..h)
            .map(|i| {
                let a = i as f64 / h as f64 * std::f64::consts::TAU;
                [3.0 * a.cos(), a.sin()]
            })
            .collect();
        let (tris, twins) = furthest_site(&c, &(0..c.len() as u32).collect::<Vec<_>>());
        assert_eq!(tris.len(), 3 * (h - 2));
        for t in tris.chunks(3) {
            assert!(
                crate::predicates::orient2d(c[t[0] as usize], c[t[1] as usize], c[t[2] as usize])
                    > 0.0
            );
            for (i, &q) in c.iter().enumerate() {
                if !t.contains(&(i as u32)) {
                    let v = crate::predicates::incircle(
                        c[t[0] as usize],
                        c[t[1] as usize],
                        c[t[2] as usize],
                        q,
                    );
                    assert!(v > 0.0, "point {i} outside the circle of {t:?}");
                }
            }
        }
        for (e, &f) in twins.iter().enumerate() {
            if f != NONE {
                assert_eq!(twins[f as usize] as usize, e);
                assert_eq!(tris[e], tris[next_halfedge(f) as usize]);
            }
        }
        assert_eq!(twins.iter().filter(|&&f| f == NONE).count(), h);
    }
}
