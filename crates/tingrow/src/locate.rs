//! Point location in a triangulation: which triangle contains a query point.
//!
//! A [`Locator`] borrows the points and a [`Triangulation`] of them and answers "which
//! triangle contains `q`?" with exact [`orient2d`] signs only:
//!
//! * **Start**: a uniform grid over the points' box with about one cell per two triangles;
//!   each cell remembers one triangle whose first vertex lies in it (empty cells borrow the nearest
//!   filled cell of their row, then of their column). Built in `O(n)` time, 4 bytes a cell.
//! * **Walk**: the visibility walk (Devillers, Pion & Teillaud, "Walking in a triangulation",
//!   IJFCS 13(2), 2002): from the start triangle, cross any edge that has `q` strictly on its
//!   other side, until no edge does (then the closed triangle contains `q`) or the edge is a
//!   hull edge (then `q` is strictly outside a supporting line of the convex hull, hence
//!   outside the hull). In a Delaunay triangulation — also the perturbed-Delaunay one tingrow
//!   builds, which is a regular triangulation — the walk cannot cycle (Edelsbrunner's
//!   acyclicity theorem, "An acyclicity theorem for cell complexes in d dimensions",
//!   Combinatorica 10, 1990). For any other triangulation a step cap of `2 × triangles` turns a
//!   cycling walk into an exhaustive scan, so every query ends.
//! * **Ties**: a query on an edge (or a vertex) is in every triangle that has it; the one the
//!   walk reaches first is returned.
//!
//! Queries outside the points' bounding box are rejected without a predicate; NaN queries are
//! outside. Exactness: the predicates are exact on the points as given when their coordinates
//! lie in `[2⁻¹⁴⁷, 2¹⁰⁰]` in magnitude (or are zero), as for the triangulation; other point
//! sets are rescaled by the same power of two as [`crate::PointSet`] does (a private copy),
//! and queries are scaled alike. A query coordinate whose magnitude after that scaling is
//! below `2⁻²⁰⁰` (and not zero) could make an exact stage underflow; no real data set is near
//! that.

use std::borrow::Cow;

use crate::geometry::Rect;
use crate::input::{scale, PointSet};
use crate::predicates::{orient2d, Point, U};
use crate::triangulation::Triangulation;
use crate::NONE;

/// Finds the triangle containing query points (see the module docs).
#[derive(Clone, Debug)]
pub struct Locator<'a> {
    pub(crate) points: Cow<'a, [Point]>,
    pub(crate) triangles: &'a [u32],
    pub(crate) halfedges: &'a [u32],
    /// Power of two applied to the points (and to each query).
    scale_exponent: i32,
    /// Box of the (scaled) triangle vertices.
    bbox: Rect,
    grid: StartGrid,
}

#[derive(Clone, Debug)]
struct StartGrid {
    cols: usize,
    rows: usize,
    x0: f64,
    y0: f64,
    inv_w: f64,
    inv_h: f64,
    start: Vec<u32>,
}

impl StartGrid {
    fn cell_of(&self, q: Point) -> usize {
        let c = (((q[0] - self.x0) * self.inv_w) as usize).min(self.cols - 1);
        let r = (((q[1] - self.y0) * self.inv_h) as usize).min(self.rows - 1);
        r * self.cols + c
    }
}

/// Where a query is in the triangle [`Locator::locate_detail`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Location {
    /// The triangle (index into `triangles / 3`).
    pub triangle: u32,
    /// For each edge `i` (from vertex `i` to vertex `i + 1`), whether the query is on its line
    /// (exactly: `orient2d = 0`). Two `true`s mean the query is the vertex they share.
    pub on_edge: [bool; 3],
}

impl<'a> Locator<'a> {
    /// A locator over `tri`, a triangulation of `points` (the array it was built from).
    ///
    /// # Panics
    /// If `tri` refers to points that `points` does not have.
    pub fn new(points: &'a [[f64; 2]], tri: &'a Triangulation) -> Locator<'a> {
        Locator::from_parts(points, &tri.triangles, &tri.halfedges)
    }

    /// A locator over flat arrays: 3 vertex indices per counter-clockwise triangle and their
    /// twin half-edges ([`NONE`] on the boundary), in [`Triangulation`]'s layout. The
    /// triangles must cover a convex region (a full triangulation) for "outside" to be exact.
    pub fn from_parts(
        points: &'a [[f64; 2]],
        triangles: &'a [u32],
        halfedges: &'a [u32],
    ) -> Locator<'a> {
        assert_eq!(triangles.len(), halfedges.len(), "one twin per half-edge");
        let (points, scale_exponent) = working_points(points);
        // The box of the triangles' vertices: the points' box when every point is a vertex
        // (a sequential scan, far cheaper than visiting the vertices in triangle order); a
        // point that is no vertex (a duplicate, a point left out of a mesh) only makes the
        // box larger, which changes no answer (the box only rejects queries that are surely
        // outside, and places the start grid).
        let bbox = if triangles.is_empty() {
            Rect::EMPTY
        } else {
            Rect::of_points(&points)
        };
        let grid = build_grid(&points, triangles, bbox);
        Locator {
            points,
            triangles,
            halfedges,
            scale_exponent,
            bbox,
            grid,
        }
    }

    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len() / 3
    }

    /// The query in the locator's working units.
    #[inline]
    pub(crate) fn working(&self, q: Point) -> Point {
        if self.scale_exponent == 0 {
            [q[0] + 0.0, q[1] + 0.0]
        } else {
            [
                scale(q[0], self.scale_exponent),
                scale(q[1], self.scale_exponent),
            ]
        }
    }

    /// The working coordinates of vertex `v`.
    #[inline]
    pub(crate) fn point(&self, v: u32) -> Point {
        self.points[v as usize]
    }

    /// A triangle containing `q` (closed), or `None` outside the triangulation.
    pub fn locate(&self, q: [f64; 2]) -> Option<u32> {
        self.locate_detail(q, None).map(|l| l.triangle)
    }

    /// Locates many queries; `-1` marks a query outside (`i32` as in the Python binding).
    /// Consecutive queries start from the previous answer, so raster-ordered queries walk
    /// a step or two each.
    pub fn locate_many(&self, queries: &[[f64; 2]]) -> Vec<i32> {
        let mut hint = None;
        queries
            .iter()
            .map(|&q| match self.locate_detail(q, hint) {
                Some(l) => {
                    hint = Some(l.triangle);
                    l.triangle as i32
                }
                None => -1,
            })
            .collect()
    }

    /// Locates `q` (original units), starting the walk at `hint` if given (else at the grid's
    /// start triangle), and tells which edges `q` lies on.
    pub fn locate_detail(&self, q: [f64; 2], hint: Option<u32>) -> Option<Location> {
        let q = self.working(q);
        self.locate_working(q, hint)
    }

    pub(crate) fn locate_working(&self, q: Point, hint: Option<u32>) -> Option<Location> {
        // Outside the box (or NaN): outside the hull, no predicate needed.
        if !self.bbox.contains(q) {
            return None;
        }
        if self.triangles.is_empty() {
            return None;
        }
        let start = self.start(q, hint);
        match self.walk(q, start) {
            Walk::Found(l) => Some(l),
            Walk::Outside => None,
            Walk::Cycled => self.scan(q),
        }
    }

    /// Where a walk for `q` starts ([`Locator::start`]), or `None` when `q` is outside the
    /// points' box (or NaN) or there are no triangles: then it is outside the triangulation.
    #[inline]
    pub(crate) fn walk_start(&self, q: Point, hint: Option<u32>) -> Option<u32> {
        if !self.bbox.contains(q) || self.triangles.is_empty() {
            return None;
        }
        Some(self.start(q, hint))
    }

    /// The walk's start: the hint (the previous query's triangle) is a good start only near
    /// q: raster-ordered queries walk a step from it, random ones would walk O(√n) steps. It
    /// is used when its first vertex is within two grid cells of q each way (a float test:
    /// only the start depends on it, and the walk is exact from any start), else the grid's
    /// start.
    #[inline]
    fn start(&self, q: Point, hint: Option<u32>) -> u32 {
        match hint {
            Some(t)
                if (t as usize) < self.num_triangles() && {
                    let v = self.points[self.triangles[3 * t as usize] as usize];
                    ((v[0] - q[0]) * self.grid.inv_w).abs() <= 2.0
                        && ((v[1] - q[1]) * self.grid.inv_h).abs() <= 2.0
                } =>
            {
                t
            }
            _ => self.grid.start[self.grid.cell_of(q)],
        }
    }

    /// Like [`Locator::locate_working`], and also the three edge determinants of the triangle
    /// found: `det[i]` is `orient2d(vᵢ, vᵢ₊₁, q)` in floating point (twice the signed area
    /// of `(vᵢ, vᵢ₊₁, q)`), with `accurate` bit `i` set when it is within a relative `2⁻⁴⁰`
    /// of the true value or exactly zero (the barycentric weights of `linear`).
    ///
    /// The same visibility walk, with the three orientations of a triangle computed together
    /// in floating point. A sign is taken from the float determinant only when it exceeds
    /// Shewchuk's stage-A bound `(3u + 16u²)(|l| + |r|)` (`l`, `r` the two products; the
    /// bound of [`crate::predicates`]), else from the exact [`orient2d`]; an exact zero
    /// makes the determinant exactly `0`. A determinant is *accurate* when
    /// `|det|·2⁻⁴⁰ ≥ bound` (then its relative error is below `2⁻⁴⁰`, as in
    /// `interpolate::area2`). The walk crosses the first edge (in index order) with `q`
    /// strictly on its other side: any such choice ends in a regular triangulation (the
    /// acyclicity of the module docs); a walk past the step cap falls back to
    /// [`Locator::locate_working`].
    #[inline]
    pub(crate) fn locate_areas(
        &self,
        q: Point,
        hint: Option<u32>,
    ) -> Option<(Location, [f64; 3], u8)> {
        if !self.bbox.contains(q) || self.triangles.is_empty() {
            return None;
        }
        let points: &[Point] = &self.points;
        let (triangles, halfedges) = (self.triangles, self.halfedges);
        let mut t = self.start(q, hint) as usize;
        let cap = 2 * self.num_triangles() + 8;
        for _ in 0..cap {
            let v = [
                points[triangles[3 * t] as usize],
                points[triangles[3 * t + 1] as usize],
                points[triangles[3 * t + 2] as usize],
            ];
            let mut det = [0.0; 3];
            let mut accurate = 0u8;
            let mut on_edge = [false; 3];
            let mut next = None;
            for i in 0..3 {
                let (a, b) = (v[i], v[(i + 1) % 3]);
                let (sign, d, bound) = filtered_orient(a, b, q);
                if sign < 0.0 {
                    next = Some(3 * t + i);
                    break;
                }
                if sign == 0.0 {
                    on_edge[i] = true;
                    accurate |= 1 << i;
                } else {
                    det[i] = d;
                    if d.abs() * 2f64.powi(-40) >= bound {
                        accurate |= 1 << i;
                    }
                }
            }
            match next {
                None => {
                    let location = Location {
                        triangle: t as u32,
                        on_edge,
                    };
                    return Some((location, det, accurate));
                }
                Some(e) => {
                    let twin = halfedges[e];
                    if twin == NONE {
                        return None;
                    }
                    t = twin as usize / 3;
                }
            }
        }
        self.locate_working(q, hint).map(|l| {
            let t = l.triangle as usize;
            let v = [0, 1, 2].map(|i| points[triangles[3 * t + i] as usize]);
            let mut det = [0.0; 3];
            for i in 0..3 {
                if !l.on_edge[i] {
                    det[i] = orient2d(v[i], v[(i + 1) % 3], q);
                }
            }
            (
                l,
                det,
                l.on_edge
                    .iter()
                    .enumerate()
                    .fold(0, |m, (i, &z)| m | (u8::from(z) << i)),
            )
        })
    }

    fn walk(&self, q: Point, start: u32) -> Walk {
        let cap = 2 * self.num_triangles() + 8;
        let mut t = start as usize;
        // The half-edge we entered through (q is strictly left of it): not tested again.
        let mut entered = NONE;
        for _ in 0..cap {
            let v = [
                self.points[self.triangles[3 * t] as usize],
                self.points[self.triangles[3 * t + 1] as usize],
                self.points[self.triangles[3 * t + 2] as usize],
            ];
            let mut on_edge = [false; 3];
            let mut next = None;
            for i in 0..3 {
                let e = (3 * t + i) as u32;
                if e == entered {
                    continue;
                }
                let o = orient2d(v[i], v[(i + 1) % 3], q);
                if o < 0.0 {
                    next = Some(e);
                    break;
                }
                on_edge[i] = o == 0.0;
            }
            match next {
                None => {
                    return Walk::Found(Location {
                        triangle: t as u32,
                        on_edge,
                    })
                }
                Some(e) => {
                    let twin = self.halfedges[e as usize];
                    if twin == NONE {
                        return Walk::Outside;
                    }
                    entered = twin;
                    t = twin as usize / 3;
                }
            }
        }
        Walk::Cycled
    }

    /// Exhaustive fallback for triangulations on which the walk cycles (never a Delaunay one).
    fn scan(&self, q: Point) -> Option<Location> {
        (0..self.num_triangles()).find_map(|t| {
            let mut on_edge = [false; 3];
            for (i, flag) in on_edge.iter_mut().enumerate() {
                let a = self.points[self.triangles[3 * t + i] as usize];
                let b = self.points[self.triangles[3 * t + (i + 1) % 3] as usize];
                let o = orient2d(a, b, q);
                if o < 0.0 {
                    return None;
                }
                *flag = o == 0.0;
            }
            Some(Location {
                triangle: t as u32,
                on_edge,
            })
        })
    }
}

enum Walk {
    Found(Location),
    Outside,
    Cycled,
}

/// The points as the predicates may use them: borrowed when in the safe range, else a copy
/// rescaled by one power of two (the same rule as [`PointSet`]).
fn working_points(points: &[[f64; 2]]) -> (Cow<'_, [Point]>, i32) {
    let (mut largest, mut smallest) = (0.0f64, f64::INFINITY);
    for p in points {
        for v in p {
            let a = v.abs();
            largest = largest.max(a);
            if a != 0.0 {
                smallest = smallest.min(a);
            }
        }
    }
    let in_range =
        largest <= 2f64.powi(100) && (smallest == f64::INFINITY || smallest >= 2f64.powi(-147));
    if in_range {
        return (Cow::Borrowed(points), 0);
    }
    match PointSet::new(points) {
        Ok(set) => {
            let e = set.scale_exponent;
            (Cow::Owned(set.coords), e)
        }
        // Non-finite or unscalable points: the triangulation could not have been built from
        // them; use them as given (the predicates then decide what they can).
        Err(_) => (Cow::Borrowed(points), 0),
    }
}

fn build_grid(points: &[Point], triangles: &[u32], bbox: Rect) -> StartGrid {
    let m = triangles.len() / 3;
    let (w, h) = (bbox.width(), bbox.height());
    let cells = (m / 2).clamp(1, 1 << 26) as f64;
    let (cols, rows) = if m == 0 || !(w > 0.0 && h > 0.0) || !(w * h).is_finite() {
        (1, 1)
    } else {
        let side = (w * h / cells).sqrt();
        let cols = ((w / side).ceil() as usize).clamp(1, 1 << 14);
        let rows = ((h / side).ceil() as usize).clamp(1, 1 << 14);
        (cols, rows)
    };
    let mut grid = StartGrid {
        cols,
        rows,
        x0: bbox.min[0],
        y0: bbox.min[1],
        inv_w: if w > 0.0 { cols as f64 / w } else { 0.0 },
        inv_h: if h > 0.0 { rows as f64 / h } else { 0.0 },
        start: vec![NONE; cols * rows],
    };
    for t in 0..m {
        // The triangle's first vertex (any point of or near the triangle would do: it only
        // picks a start; one vertex is a third of the memory traffic of the centroid).
        let cell = grid.cell_of(points[triangles[3 * t] as usize]);
        if grid.start[cell] == NONE {
            grid.start[cell] = t as u32;
        }
    }
    // Fill empty cells from the nearest filled cell of the row, then of the column.
    for r in 0..rows {
        let row = &mut grid.start[r * cols..(r + 1) * cols];
        fill_gaps(row.iter_mut());
    }
    let mut column = vec![NONE; rows];
    for c in 0..cols {
        for (r, slot) in column.iter_mut().enumerate() {
            *slot = grid.start[r * cols + c];
        }
        fill_gaps(column.iter_mut());
        for (r, &v) in column.iter().enumerate() {
            grid.start[r * cols + c] = v;
        }
    }
    for s in grid.start.iter_mut() {
        if *s == NONE {
            *s = 0;
        }
    }
    grid
}

/// Replaces each `NONE` by the nearest non-`NONE` entry (ties: the earlier one).
fn fill_gaps<'s>(items: impl DoubleEndedIterator<Item = &'s mut u32> + ExactSizeIterator) {
    let items: Vec<&mut u32> = items.collect();
    let n = items.len();
    let mut dist = vec![usize::MAX; n];
    let mut value = vec![NONE; n];
    let mut last: Option<(usize, u32)> = None;
    for i in 0..n {
        if *items[i] != NONE {
            last = Some((i, *items[i]));
        }
        if let Some((j, v)) = last {
            dist[i] = i - j;
            value[i] = v;
        }
    }
    let mut last: Option<(usize, u32)> = None;
    for i in (0..n).rev() {
        if *items[i] != NONE {
            last = Some((i, *items[i]));
        }
        if let Some((j, v)) = last {
            if j - i < dist[i] {
                dist[i] = j - i;
                value[i] = v;
            }
        }
    }
    for (slot, v) in items.into_iter().zip(value) {
        *slot = v;
    }
}

/// The sign of `orient2d(a, b, q)` (positive: `q` left of `a → b`), with the float value `d`
/// of the determinant and the bound used: the products `l = (a−q)ₓ(b−q)ᵧ` and
/// `r = (a−q)ᵧ(b−q)ₓ` in `f64`, `d = l − r`, decided when `|d|` exceeds
/// `(3 + 16u)·u·(|l| + |r|)` (Shewchuk's stage-A bound for this form, which covers the roundings
/// of the differences, the products and the subtraction), else by the exact predicate. The
/// walks of [`Locator::locate_areas`] and of the natural-neighbour records share it.
#[inline(always)]
pub(crate) fn filtered_orient(a: Point, b: Point, q: Point) -> (f64, f64, f64) {
    const BOUND: f64 = (3.0 + 16.0 * U) * U;
    let l = (a[0] - q[0]) * (b[1] - q[1]);
    let r = (a[1] - q[1]) * (b[0] - q[0]);
    let d = l - r;
    let bound = BOUND * (l.abs() + r.abs());
    let sign = if d > bound {
        1.0
    } else if -d > bound {
        -1.0
    } else {
        orient2d(a, b, q)
    };
    (sign, d, bound)
}
