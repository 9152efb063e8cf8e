//! The second engine, for the shapes where an exact growth search is inherently expensive.
//!
//! On points all on one circle, or along a nearly (not exactly) collinear hull run, every
//! point lies within rounding of the answer's circle for many base edges, so an exact growth
//! search must examine all of them: growth is quadratic there (README, "Known limits"). The
//! production engine therefore runs with a work budget ([`budget`]; on several threads each
//! tile gets [`tile_budget`] and the final pass [`budget`]); when a run exceeds it, the
//! pipeline triangulates the working points here instead (on one thread):
//!
//! 1. incremental insertion into `spade`'s triangulation (exact predicates) in a biased
//!    randomised order ([`insertion_order`]): expected `O(n log n)` work for every input, as
//!    the randomised analysis does not depend on how nearly cocircular the points are.
//!    (spade's own bulk load is a sweep that near-collinear hull runs slow down too: 33× on
//!    two rotated rows of 50k points here.) Then
//! 2. Lawson flips with tingrow's own perturbed incircle ([`Predicates::in_circle`]) until
//!    every interior edge is locally Delaunay under the one tie-break. spade breaks exact
//!    cocircular ties its own way; flipping with a consistent symbolic lifting converges to the
//!    unique perturbed-Delaunay triangulation (each flip lowers the lifted surface), so the
//!    result is the same triangle set growth would give. Only exactly cocircular quadruples
//!    can need a flip.
//! 3. The exact validator ([`crate::check`]) proves the result before it is returned; a
//!    failure is an error, never a wrong mesh.
//!
//! Memory: spade's structure holds about 130 bytes a point while it exists (the production
//! engine's peak is about 77); it is freed before the output is finished.

use spade::{DelaunayTriangulation, HasPosition, Point2, Triangulation as _};

use crate::error::{Error, Invariant};
use crate::mesh::{checked_twins, flip, quad, NONE};
use crate::predicates::{Point, Predicates};
use crate::Algorithm;

/// The work budget of a single-thread growth run over `n` points: points evaluated plus
/// [`EXACT_WEIGHT`] per incircle test that needed the exact stage. Uniform data use about 17
/// a point, contours about 32 and scan lines about 64 at 250k points, scan lines 49 at 4M
/// (BENCHMARKS.md, "Warm start from the front"; before it 17, 37 and 77, and 67 at 4M); the
/// quadratic shapes pass any constant per point as `n` grows (two rows of 50k mm-rounded
/// points: 180 a point and rising). The constant term keeps small inputs on growth. Growth
/// stops after at most this much work, so the wasted part of a fallback run is linear in
/// `n`. A run that passes the budget by accident is still correct, but slower and larger (the
/// second engine holds about 130 bytes a point): with 64 a point, scan lines of a few million
/// points came within 3% of it.
pub(crate) fn budget(n: usize) -> u64 {
    WORK_PER_POINT * n as u64 + (1 << 20)
}

/// The work budget of one tile of the multi-core engine ([`crate::parallel`]) that loads
/// `loaded` of the `n` working points: [`WORK_PER_POINT`] a loaded point plus its share of
/// [`budget`]'s constant term. Summed over the tiles it is at most `budget(n)` times the
/// tiles' duplication (loaded points over `n`), so the multi-core engine's wasted work before
/// it gives way is linear in `n` too.
pub(crate) fn tile_budget(loaded: usize, n: usize) -> u64 {
    WORK_PER_POINT * loaded as u64 + (1u64 << 20) * loaded as u64 / n.max(1) as u64
}

/// Work allowed per point before growth gives way (see [`budget`]).
const WORK_PER_POINT: u64 = 128;

/// Work allowed per triangle made, beyond [`RATE_FLOOR`], before a single-thread growth run
/// gives way. The budget alone lets a quadratic shape spend `128 n` before the second engine
/// starts; the rate catches it when the work runs ahead of the triangles. On the quadratic
/// shapes it does so at once: on points on one circle the first search from a hull edge
/// evaluates every point, and on two rows of 250k mm-rounded points the work passes the floor
/// within 120 triangles (about 2,500 a triangle), so the wasted growth is small (two-rows-mm
/// 250k, `examples/shapes`: 14.2 → 3.4 µs a point). Every other family of
/// `tingrow_gen::shapes` uses at most about 40 a triangle on average (scan lines: 32 points
/// evaluated a triangle at 250k, plus the exact incircle tests' weight), so 96 leaves them
/// more than twice the room; a run that passes it by accident is still correct, only slower
/// (the second engine is about 1.6× growth's time on uniform points).
pub(crate) const RATE: u64 = 96;

/// Work a single-thread growth run may spend before [`RATE`] applies (the first searches of
/// a run, from the hull, are larger than the average).
pub(crate) const RATE_FLOOR: u64 = 1 << 18;

/// Weight of an exact-stage incircle test in the work count (it costs tens of float
/// evaluations).
pub(crate) const EXACT_WEIGHT: u64 = 32;

/// A working point with its id, as spade stores it.
struct Site {
    position: Point2<f64>,
    id: u32,
}

impl HasPosition for Site {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.position
    }
}

/// True if spade takes every coordinate exactly (magnitudes in its exact range, or zero):
/// only then may growth be given a budget.
pub(crate) fn accepts(pts: &[Point]) -> bool {
    let fits = |v: f64| {
        v == 0.0 || (spade::MIN_ALLOWED_VALUE..=spade::MAX_ALLOWED_VALUE).contains(&v.abs())
    };
    pts.iter().all(|p| fits(p[0]) && fits(p[1]))
}

/// Why the second engine gave no triangulation (a bug if it ever happens: it becomes
/// [`Error::Internal`], never a mesh).
#[derive(Debug)]
pub(crate) enum Failure {
    /// spade refused the points or merged some (they are distinct and in range).
    Refused,
    /// The mesh broke a structural invariant (count, twins, every point used).
    Broken(Invariant),
    /// The exact validator found this many problems in the result.
    Invalid(usize),
}

/// Triangulates the working points `pts` (distinct, not all collinear, [`accepts`]; `expected`
/// = `2V − H − 2` triangles): the CCW triangles (working ids) and their twins ([`NONE`] on the
/// hull), proven by the exact validator.
pub(crate) fn triangulate(
    pts: &[Point],
    expected: usize,
    preds: &mut Predicates,
) -> Result<(Vec<u32>, Vec<u32>), Failure> {
    let mut dt = DelaunayTriangulation::<Site>::new();
    for i in insertion_order(pts) {
        let p = pts[i as usize];
        dt.insert(Site {
            position: Point2::new(p[0], p[1]),
            id: i,
        })
        .map_err(|_| Failure::Refused)?;
    }
    if dt.num_vertices() != pts.len() {
        return Err(Failure::Refused);
    }
    let (mut triangles, mut halfedges) = match spade_mesh(&dt, pts, expected, preds) {
        Some(mesh) => mesh,
        None => {
            // Not spade's usual layout (a face clockwise, or face indices not 1..=m): the
            // generic path, twins by edge hashing with its structural checks.
            let mut triangles = Vec::with_capacity(3 * dt.num_inner_faces());
            for face in dt.inner_faces() {
                let [a, b, c] = face.vertices().map(|v| v.data().id);
                let (pa, pb, pc) = (pts[a as usize], pts[b as usize], pts[c as usize]);
                if preds.orient(pa, pb, pc) > 0 {
                    triangles.extend_from_slice(&[a, b, c]);
                } else {
                    triangles.extend_from_slice(&[a, c, b]);
                }
            }
            let halfedges =
                checked_twins(&triangles, pts.len(), expected).map_err(Failure::Broken)?;
            (triangles, halfedges)
        }
    };
    drop(dt);
    flip_to_perturbed_delaunay(pts, &mut triangles, &mut halfedges, preds);
    let report = crate::check::check_flat(pts, &triangles);
    if !report.is_valid() {
        return Err(Failure::Invalid(report.problem_count.max(1)));
    }
    Ok((triangles, halfedges))
}

/// spade's inner faces as tingrow's flat mesh, the twins read off spade's own topology (each
/// directed edge's reverse and its face) instead of hashed: triangle `i` is spade's face of
/// index `i + 1` (inner faces are numbered from 1 after insertions only), its half-edge `k` is
/// the face's adjacent edge `k`, from vertex `k` to vertex `k + 1`. `None` when a face is not
/// counter-clockwise by the exact orientation or the numbering is not that one; the count
/// must be `expected` (else `None` too, and the generic path reports it). The validator that
/// follows proves the result either way.
fn spade_mesh(
    dt: &DelaunayTriangulation<Site>,
    pts: &[Point],
    expected: usize,
    preds: &mut Predicates,
) -> Option<(Vec<u32>, Vec<u32>)> {
    let m = dt.num_inner_faces();
    if m != expected {
        return None;
    }
    let mut triangles = vec![NONE; 3 * m];
    for face in dt.inner_faces() {
        let i = face.fix().index().checked_sub(1).filter(|&i| i < m)?;
        let [a, b, c] = face.vertices().map(|v| v.data().id);
        if preds.orient(pts[a as usize], pts[b as usize], pts[c as usize]) <= 0 {
            return None;
        }
        triangles[3 * i..3 * i + 3].copy_from_slice(&[a, b, c]);
    }
    if triangles.contains(&NONE) {
        return None;
    }
    let mut halfedges = vec![NONE; 3 * m];
    for face in dt.inner_faces() {
        let i = face.fix().index() - 1;
        for (k, edge) in face.adjacent_edges().iter().enumerate() {
            let Some(other) = edge.rev().face().as_inner() else {
                continue; // a hull edge
            };
            let j = other.fix().index().checked_sub(1).filter(|&j| j < m)?;
            // The reverse runs from this edge's end: that vertex's slot in the other face.
            let end = triangles[3 * i + (k + 1) % 3];
            let slot = (0..3).find(|&s| triangles[3 * j + s] == end)?;
            halfedges[3 * i + k] = (3 * j + slot) as u32;
        }
    }
    Some((triangles, halfedges))
}

/// A biased randomised insertion order (BRIO, Amenta, Choi & Rote 2003): rounds of doubling
/// size in a fixed pseudo-random assignment, each round in Morton order, so that every
/// insertion's conflict region is small in expectation whatever the shape of the points, and
/// the walk from the previous insertion (spade's hint) is short.
fn insertion_order(pts: &[Point]) -> Vec<u32> {
    let n = pts.len();
    let bbox = crate::geometry::Rect::of_points(pts);
    let (w, h) = (
        bbox.width().max(f64::MIN_POSITIVE),
        bbox.height().max(f64::MIN_POSITIVE),
    );
    let morton = |p: Point| {
        let q =
            |v: f64, lo: f64, span: f64| (((v - lo) / span) * 65535.0).clamp(0.0, 65535.0) as u32;
        let spread = |mut x: u32| {
            x = (x | (x << 8)) & 0x00FF_00FF;
            x = (x | (x << 4)) & 0x0F0F_0F0F;
            x = (x | (x << 2)) & 0x3333_3333;
            (x | (x << 1)) & 0x5555_5555
        };
        spread(q(p[0], bbox.min[0], w)) | (spread(q(p[1], bbox.min[1], h)) << 1)
    };
    // Round of point i: the number of trailing zeros of a hash of i (round r holds about
    // n / 2^(r+1) points); round 0, the largest, is inserted last.
    let round = |i: u32| {
        let mut x = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        x ^= x >> 29;
        (x.trailing_zeros() as u8).min(40)
    };
    let mut order: Vec<(u8, u32, u32)> = (0..n as u32)
        .map(|i| (40 - round(i), morton(pts[i as usize]), i))
        .collect();
    order.sort_unstable();
    order.into_iter().map(|(_, _, i)| i).collect()
}

impl Failure {
    /// The error the pipeline returns (`expected`: the triangle count `2V − H − 2`).
    pub(crate) fn into_error(self, expected: usize) -> Error {
        let invariant = match self {
            Failure::Refused => Invariant::TooFewTriangles { made: 0, expected },
            Failure::Broken(invariant) => invariant,
            Failure::Invalid(problems) => Invariant::NotDelaunay { problems },
        };
        Error::Internal {
            algorithm: Algorithm::Growth,
            invariant,
        }
    }
}

/// Lawson flips until every interior edge is locally Delaunay under the perturbed incircle.
fn flip_to_perturbed_delaunay(
    pts: &[Point],
    triangles: &mut [u32],
    halfedges: &mut [u32],
    preds: &mut Predicates,
) {
    let mut stack: Vec<u32> = (0..triangles.len() as u32)
        .filter(|&e| halfedges[e as usize] != NONE && halfedges[e as usize] > e)
        .collect();
    while let Some(e) = stack.pop() {
        // e = a→b in (a, b, c); its twin b→a in (b, a, d).
        let Some([a, b, c, d]) = quad(triangles, halfedges, e) else {
            continue;
        };
        let p = |v: u32| pts[v as usize];
        if !preds.in_circle(p(a), p(b), p(c), p(d)) {
            continue;
        }
        // d strictly inside (perturbed) the circle of (a, b, c): the quad a, d, b, c is convex
        // and the diagonal c–d replaces a–b.
        let (t, u) = flip(triangles, halfedges, e);
        stack.extend_from_slice(&[t, t + 2, u, u + 1]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An exact grid: spade breaks the cocircular ties its way; the flips must reach the
    /// perturbed triangulation growth gives.
    #[test]
    fn grid_reaches_the_perturbed_triangulation() {
        let pts: Vec<Point> = (0..100)
            .map(|i| [(i % 10) as f64, (i / 10) as f64])
            .collect();
        let mut preds = Predicates::default();
        assert!(accepts(&pts));
        // 10 × 10 grid: 2·100 − 36 − 2 triangles.
        let (tri, he) = triangulate(&pts, 162, &mut preds).unwrap();
        let growth = crate::triangulate(&pts).unwrap();
        let set = crate::mesh::triangle_set;
        assert_eq!(set(&tri), set(&growth.triangles));
        for (e, &f) in he.iter().enumerate() {
            if f != NONE {
                assert_eq!(he[f as usize], e as u32);
            }
        }
    }

    #[test]
    fn out_of_range_coordinates_are_declined() {
        assert!(!accepts(&[[0.0, 0.0], [1e-300, 0.0], [0.0, 1.0]]));
        assert!(accepts(&[[0.0, 0.0], [1e-30, 0.0], [0.0, 1e30]]));
    }
}
