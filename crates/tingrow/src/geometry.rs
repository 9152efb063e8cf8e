//! The geometry vocabulary of the search and of finality: closed boxes ([`Rect`]) and float
//! disks with proven error bounds ([`Disk`]).
//!
//! Nothing here decides a predicate: a box or disk is a *conservative enclosure* used to skip
//! work (cells, points, triangles that surely do not matter). Every float bound carries its
//! proof next to the code; the exact decisions are made in [`crate::predicates`].

use crate::predicates::{Point, U};

/// A closed axis-aligned rectangle `[min[0], max[0]] × [min[1], max[1]]`.
///
/// Inside the crate every box is one: index cells, query boxes, tiles, the data's domain.
/// A box with `min > max` on an axis (the bounding box of nothing) is empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Lower-left corner.
    pub min: [f64; 2],
    /// Upper-right corner.
    pub max: [f64; 2],
}

impl Rect {
    /// The rectangle with the given corners.
    pub fn new(min: [f64; 2], max: [f64; 2]) -> Rect {
        Rect { min, max }
    }

    /// The bounding box of `points` (`None` if empty or not finite).
    pub fn bounding(points: &[[f64; 2]]) -> Option<Rect> {
        let b = Rect::of_points(points);
        let finite = b.min.iter().chain(&b.max).all(|v| v.is_finite());
        (b.min[0] <= b.max[0] && b.min[1] <= b.max[1] && finite).then_some(b)
    }

    /// True if `p` lies in the closed rectangle.
    #[inline(always)]
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= self.min[0] && p[0] <= self.max[0] && p[1] >= self.min[1] && p[1] <= self.max[1]
    }

    /// The exact bounding box of `points` (empty, `min = +∞`, `max = −∞`, for no points).
    pub(crate) fn of_points(points: &[Point]) -> Rect {
        points.iter().fold(Rect::EMPTY, |b, &p| b.including(p))
    }

    /// The box of nothing (`min = +∞`, `max = −∞`).
    pub(crate) const EMPTY: Rect = Rect {
        min: [f64::INFINITY, f64::INFINITY],
        max: [f64::NEG_INFINITY, f64::NEG_INFINITY],
    };

    /// The smallest box holding this one and `p`.
    #[inline(always)]
    pub(crate) fn including(self, p: Point) -> Rect {
        Rect::new(
            [self.min[0].min(p[0]), self.min[1].min(p[1])],
            [self.max[0].max(p[0]), self.max[1].max(p[1])],
        )
    }

    /// The whole plane.
    pub(crate) const PLANE: Rect = Rect {
        min: [f64::NEG_INFINITY, f64::NEG_INFINITY],
        max: [f64::INFINITY, f64::INFINITY],
    };

    /// Width (`max[0] − min[0]`, rounded).
    #[inline(always)]
    pub(crate) fn width(&self) -> f64 {
        self.max[0] - self.min[0]
    }

    /// Height (`max[1] − min[1]`, rounded).
    #[inline(always)]
    pub(crate) fn height(&self) -> f64 {
        self.max[1] - self.min[1]
    }

    /// True if `inner` lies in this closed rectangle.
    #[inline(always)]
    pub(crate) fn contains_rect(&self, inner: &Rect) -> bool {
        self.min[0] <= inner.min[0]
            && self.min[1] <= inner.min[1]
            && self.max[0] >= inner.max[0]
            && self.max[1] >= inner.max[1]
    }

    /// True if the two closed rectangles share a point.
    #[inline(always)]
    pub(crate) fn meets(&self, other: &Rect) -> bool {
        self.min[0] <= other.max[0]
            && self.max[0] >= other.min[0]
            && self.min[1] <= other.max[1]
            && self.max[1] >= other.min[1]
    }

    /// The smallest rectangle holding both.
    #[inline(always)]
    pub(crate) fn union(self, other: Rect) -> Rect {
        Rect::new(
            [self.min[0].min(other.min[0]), self.min[1].min(other.min[1])],
            [self.max[0].max(other.max[0]), self.max[1].max(other.max[1])],
        )
    }

    /// The common part (empty when they do not meet).
    #[inline(always)]
    pub(crate) fn intersection(self, other: Rect) -> Rect {
        Rect::new(
            [self.min[0].max(other.min[0]), self.min[1].max(other.min[1])],
            [self.max[0].min(other.max[0]), self.max[1].min(other.max[1])],
        )
    }

    /// Grown by `dx` left and right and `dy` below and above (rounded).
    #[inline(always)]
    pub(crate) fn grown(self, dx: f64, dy: f64) -> Rect {
        Rect::new(
            [self.min[0] - dx, self.min[1] - dy],
            [self.max[0] + dx, self.max[1] + dy],
        )
    }

    /// True unless the box surely lies in the closed half-plane right of `a → b` (where no
    /// candidate third point of the edge can be).
    ///
    /// `orient(a, b, q) = ex·(qy − ay) − ey·(qx − ax)` is largest over the box at the corner
    /// picked below. The computed terms carry at most ~4u relative error each; `8u` is a safe
    /// margin.
    #[inline(always)]
    pub(crate) fn may_reach_left_of(&self, a: Point, b: Point) -> bool {
        let ex = b[0] - a[0];
        let ey = b[1] - a[1];
        let qy = if ex > 0.0 { self.max[1] } else { self.min[1] };
        let qx = if ey > 0.0 { self.min[0] } else { self.max[0] };
        let t1 = ex * (qy - a[1]);
        let t2 = ey * (qx - a[0]);
        t1 - t2 >= -8.0 * U * (t1.abs() + t2.abs())
    }
}

/// A circumcentre computed in floating point, with a proven bound on its error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circumcentre {
    /// The computed centre `a + o` (for a flat triangle still the value of the formula).
    pub centre: [f64; 2],
    /// The computed offset `o` of the centre from the triangle's first vertex `a`.
    pub offset: [f64; 2],
    /// A bound on the distance between `centre` and the exact circumcentre; `+∞` when the
    /// triangle is too flat for a float bound (the sign of its determinant is not certain).
    pub error: f64,
}

/// The circumcentre of the triangle `(a, b, c)`: the one construction of circle centres, for
/// the search's disks ([`Disk::enclosing`]), the Voronoi vertices of the Python package and the
/// natural-neighbour weights.
///
/// Computed relative to `a`. Error analysis (u = 2⁻⁵³; all bounds are applied to computed
/// magnitudes and inflated well past the first-order constants so that the rounding of the
/// bounds themselves is covered): with `X1 = bx − ax`, … the differences carry relative error
/// `u`; the lifted lengths `L = X² + Y²` carry `4u`; the numerators `Nx = Y2·L1 − Y1·L2`,
/// `Ny = X1·L2 − X2·L1` have absolute error below `8u·(|Y2·L1| + |Y1·L2|)` (resp.), taken here
/// as `16u·…`; the determinant `D = X1·Y2 − Y1·X2` has absolute error
/// `eD ≤ 4u·(|X1·Y2| + |Y1·X2|)`, taken as `8u·…`. When `|D| > 4·eD` the centre offset
/// `o = N / 2D` is off by at most `(eN + |N|·eD/(|D| − eD)) / (2(|D| − eD)) + 4u|o|` per axis
/// (`eox`, `eoy`), and adding `a` rounds once more (`2u·(|cx| + |cy|)` covers both axes): the
/// returned `error` is `2·(eox + eoy) + 2u·(|cx| + |cy|)` (the Euclidean distance is at most
/// the sum of the two axes' errors; the factor 2 leaves room for the rounding of this sum).
/// Otherwise (or on overflow) the error is `+∞`.
#[inline(always)]
pub fn circumcentre(a: Point, b: Point, c: Point) -> Circumcentre {
    let x1 = b[0] - a[0];
    let y1 = b[1] - a[1];
    let x2 = c[0] - a[0];
    let y2 = c[1] - a[1];
    let [ox, oy] = circumcentre_offset([x1, y1], [x2, y2]);
    // The same subexpressions again for the bound (the compiler computes them once).
    let d = x1 * y2 - y1 * x2;
    let ed = 8.0 * U * ((x1 * y2).abs() + (y1 * x2).abs());
    let l1 = x1 * x1 + y1 * y1;
    let l2 = x2 * x2 + y2 * y2;
    let nx = y2 * l1 - y1 * l2;
    let ny = x1 * l2 - x2 * l1;
    let centre = [a[0] + ox, a[1] + oy];
    // (Written so that a NaN also gives +∞: no bound without a certain sign.)
    let error = if d.abs().partial_cmp(&(4.0 * ed)) == Some(std::cmp::Ordering::Greater) {
        let enx = 16.0 * U * ((y2 * l1).abs() + (y1 * l2).abs());
        let eny = 16.0 * U * ((x1 * l2).abs() + (x2 * l1).abs());
        let dd = d.abs() - ed;
        let eox = (enx + (nx.abs() + enx) * ed / dd) / (2.0 * dd) + 4.0 * U * ox.abs();
        let eoy = (eny + (ny.abs() + eny) * ed / dd) / (2.0 * dd) + 4.0 * U * oy.abs();
        let e_centre = 2.0 * U * (centre[0].abs() + centre[1].abs());
        let e = 2.0 * (eox + eoy) + e_centre;
        if e.is_finite() {
            e
        } else {
            f64::INFINITY
        }
    } else {
        f64::INFINITY
    };
    Circumcentre {
        centre,
        offset: [ox, oy],
        error,
    }
}

/// The circumcentre's offset `o` from the first vertex of a triangle given relative to that
/// vertex (`b − a`, `c − a`): the formula of [`circumcentre`] (`o = N / 2D`, the same
/// operations in the same order), without its error bound, for callers that need none (the
/// Sibson pieces of natural-neighbour interpolation, whose weights are float sums anyway).
#[inline(always)]
pub(crate) fn circumcentre_offset(b: Point, c: Point) -> Point {
    let (x1, y1, x2, y2) = (b[0], b[1], c[0], c[1]);
    let d = x1 * y2 - y1 * x2;
    let l1 = x1 * x1 + y1 * y1;
    let l2 = x2 * x2 + y2 * y2;
    let inv = 0.5 / d;
    [(y2 * l1 - y1 * l2) * inv, (x1 * l2 - x2 * l1) * inv]
}

/// A closed disk computed in floating point that surely contains a given exact closed disk
/// (a circumdisk, the diametral disk of an edge, or a pencil circle of the third-point
/// search): the exact disk lies within distance `radius` of the float centre `(cx, cy)`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Disk {
    /// Centre (float approximation).
    pub cx: f64,
    /// Centre (float approximation).
    pub cy: f64,
    /// Radius bound `R`: the exact closed disk lies within distance `R` of `(cx, cy)`.
    pub radius: f64,
    /// Threshold on the *computed* squared distance: a point `p` with
    /// `fl((px − cx)² + (py − cy)²) > reject` is surely outside the exact closed disk.
    pub reject: f64,
    /// Bound on how far the exact circle can be from the computed one (`radius` minus the
    /// computed radius): the exact centre is within `slack` of `(cx, cy)`.
    pub slack: f64,
}

impl Disk {
    /// The disk about `(cx, cy)` of radius bound `radius` (see the fields).
    ///
    /// `reject = R²·(1 + 32u)`: the computed squared distance of a point at true distance at
    /// most `R` is below `R²(1 + 4u)(1 + u)²…`, far under the factor `1 + 32u`, which also covers
    /// the rounding of `R²` itself.
    #[inline(always)]
    pub fn with_radius(cx: f64, cy: f64, radius: f64, slack: f64) -> Disk {
        Disk {
            cx,
            cy,
            radius,
            reject: radius * radius * (1.0 + 32.0 * U),
            slack,
        }
    }

    /// Encloses the closed circumdisk of the triangle `(a, b, c)`, or `None` when the triangle
    /// is too flat for a useful float bound (then callers must not prune with it).
    ///
    /// With the centre `a + o` of [`circumcentre`] and its error bound `E`, the true disk lies
    /// inside the disk about the computed centre whose radius is `|o| + E`, computed as
    /// `(|o|·(1 + 4u) + E)·(1 + 16u)` to cover the rounding of the radius itself.
    pub fn enclosing(a: Point, b: Point, c: Point) -> Option<Disk> {
        Disk::enclosing_with_inner(a, b, c).map(|(d, _)| d)
    }

    /// [`Disk::enclosing`] and an *inner* threshold `accept` on the computed squared distance:
    /// a point `p` with `fl((px − cx)² + (py − cy)²) < accept` is surely strictly inside the
    /// exact circumcircle (`incircle(a, b, c, p) > 0` for a CCW triangle).
    ///
    /// Proof (`C*`, `r*` the exact centre and radius, `C` the computed centre, `o` the computed
    /// offset, `ρ = fl(√fl(ox² + oy²))`, `E` the error bound of [`circumcentre`], which covers
    /// the per-axis offset errors and the rounding of `a + o`): the exact centre is within `E`
    /// of `C`. `|C − a| ≥ |o| − E` and `|o| ≥ ρ(1 − 3u)`, so `r* = |C* − a| ≥ ρ(1 − 3u) − 2E`,
    /// and `|p − C*| ≤ |p − C| + E`: `|p − C| < σ = ρ(1 − 3u) − 3E` implies `|p − C*| < r*`.
    /// The computed squared distance is at least `|p − C|²(1 − u)⁴` (the two differences, the
    /// squares and the sum round once each), so `fl(d²)·(1 + 5u) < σ²` suffices. `σ` is
    /// computed with `ρ(1 − 8u)` and `3E(1 + 8u)`, which covers its own roundings, and
    /// `accept = fl(σ²)·(1 − 32u)` covers the rounding of the square and the factor `1 + 5u`.
    /// When `σ ≤ 0`, `accept = 0` (no computed squared distance is below it). The function is
    /// inlined, so callers of [`Disk::enclosing`] do not compute `accept`.
    #[inline(always)]
    pub fn enclosing_with_inner(a: Point, b: Point, c: Point) -> Option<(Disk, f64)> {
        let cc = circumcentre(a, b, c);
        if !cc.error.is_finite() {
            return None;
        }
        let [ox, oy] = cc.offset;
        let rho = (ox * ox + oy * oy).sqrt();
        let radius = (rho * (1.0 + 4.0 * U) + cc.error) * (1.0 + 16.0 * U);
        if !radius.is_finite() {
            return None;
        }
        let slack = radius - rho * (1.0 - 4.0 * U);
        let sigma = rho * (1.0 - 8.0 * U) - 3.0 * cc.error * (1.0 + 8.0 * U);
        let accept = if sigma > 0.0 {
            sigma * sigma * (1.0 - 32.0 * U)
        } else {
            0.0
        };
        Some((
            Disk::with_radius(cc.centre[0], cc.centre[1], radius, slack),
            accept,
        ))
    }

    /// The disk with diameter `ab`, enlarged to cover rounding (used as a bound on the part of
    /// any circle through `a` and `b` that lies left of `a → b` when its centre is right of it).
    pub fn diametral(a: Point, b: Point) -> Disk {
        let cx = 0.5 * (a[0] + b[0]);
        let cy = 0.5 * (a[1] + b[1]);
        let dx = b[0] - a[0];
        let dy = b[1] - a[1];
        let half = 0.5 * (dx * dx + dy * dy).sqrt();
        let radius = (half * (1.0 + 8.0 * U) + 2.0 * U * (cx.abs() + cy.abs())) * (1.0 + 16.0 * U);
        Disk::with_radius(cx, cy, radius, radius - half * (1.0 - 8.0 * U))
    }

    /// True only if `p` is surely outside the exact closed disk.
    #[inline(always)]
    pub fn surely_excludes(&self, p: Point) -> bool {
        let dx = p[0] - self.cx;
        let dy = p[1] - self.cy;
        dx * dx + dy * dy > self.reject
    }

    /// False only if the closed box surely misses the exact closed disk: the computed squared
    /// distance from the centre to the nearest point of the box against [`Disk::reject`]
    /// (the nearest-point offsets are exact differences or zero, rounded once each).
    #[inline(always)]
    pub fn may_meet(&self, bx: &Rect) -> bool {
        let dx = (bx.min[0] - self.cx).max(self.cx - bx.max[0]).max(0.0);
        let dy = (bx.min[1] - self.cy).max(self.cy - bx.max[1]).max(0.0);
        dx * dx + dy * dy <= self.reject
    }

    /// The bounding box of the radius bound (rounded: `cx ± R`).
    #[inline(always)]
    pub fn bounds(&self) -> Rect {
        let r = self.radius;
        Rect::new([self.cx - r, self.cy - r], [self.cx + r, self.cy + r])
    }

    /// A box containing the part of the exact closed disk that lies in the closed half-plane
    /// left of `a → b`, where `a` and `b` are on the exact circle.
    ///
    /// That part is bounded by the chord `ab` and the arc from `a` to `b`; its extreme in each
    /// axis direction is `a`, `b`, or the circle's extreme point in that direction if that
    /// point is on the arc. An extreme point of the widened disk is left out only if it lies
    /// right of `a → b` by more than `4·slack`, so the true extreme point (within `3·slack` of
    /// it) is surely right too. The box is widened by the rounding of its own corners.
    pub fn left_part_box(&self, a: Point, b: Point) -> Rect {
        let r = self.radius * (1.0 + 4.0 * U);
        let ex = b[0] - a[0];
        let ey = b[1] - a[1];
        let len = (ex * ex + ey * ey).sqrt();
        let keep = |q: Point| {
            let t1 = ex * (q[1] - a[1]);
            let t2 = ey * (q[0] - a[0]);
            t1 - t2 >= -(8.0 * U * (t1.abs() + t2.abs()) + 4.0 * self.slack * len * (1.0 + 8.0 * U))
        };
        let mut bx = Rect::new(
            [a[0].min(b[0]), a[1].min(b[1])],
            [a[0].max(b[0]), a[1].max(b[1])],
        );
        if keep([self.cx - r, self.cy]) {
            bx.min[0] = bx.min[0].min(self.cx - r);
        }
        if keep([self.cx, self.cy - r]) {
            bx.min[1] = bx.min[1].min(self.cy - r);
        }
        if keep([self.cx + r, self.cy]) {
            bx.max[0] = bx.max[0].max(self.cx + r);
        }
        if keep([self.cx, self.cy + r]) {
            bx.max[1] = bx.max[1].max(self.cy + r);
        }
        let sx = 4.0 * U * (self.cx.abs() + r) + self.slack;
        let sy = 4.0 * U * (self.cy.abs() + r) + self.slack;
        bx.grown(sx, sy)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates::Predicates;
    use proptest::prelude::*;

    #[test]
    fn enclosing_disk_contains_points_exactly_on_the_circle() {
        let mut p = Predicates::default();
        // Integer points on the circle x² + y² = 25 and triangles far from the origin.
        let on = [
            [5.0, 0.0],
            [4.0, 3.0],
            [3.0, 4.0],
            [0.0, 5.0],
            [-3.0, 4.0],
            [-4.0, -3.0],
            [0.0, -5.0],
        ];
        let off = [1.0e6 + 0.5, -3.0e6 + 0.25];
        let sh = |q: Point| [q[0] + off[0], q[1] + off[1]];
        for &a in &on {
            for &b in &on {
                for &c in &on {
                    let (a, b, c) = (sh(a), sh(b), sh(c));
                    if p.orient(a, b, c) <= 0 {
                        continue;
                    }
                    let disk = Disk::enclosing(a, b, c).expect("well-shaped triangle");
                    for q in on {
                        assert!(!disk.surely_excludes(sh(q)));
                        // The one-point box at q meets it too, and so do the disk's bounds.
                        assert!(disk.may_meet(&Rect::new(sh(q), sh(q))));
                        assert!(disk.bounds().contains(sh(q)));
                    }
                    assert!(disk.left_part_box(a, b).contains(c));
                }
            }
        }
    }

    #[test]
    fn flat_triangles_give_no_bound() {
        assert!(Disk::enclosing([0.0, 0.0], [1.0, 0.0], [0.5, 1e-300]).is_none());
    }

    /// Exact squared distance (i128) from integer point `q` to the integer box `b`.
    fn box_dist2(q: [i64; 2], b: [i64; 4]) -> i128 {
        let d = |v: i64, lo: i64, hi: i64| (lo - v).max(v - hi).max(0) as i128;
        let (dx, dy) = (d(q[0], b[0], b[2]), d(q[1], b[1], b[3]));
        dx * dx + dy * dy
    }

    /// Exact incircle sign of integer points (i128).
    fn incircle_i(a: [i64; 2], b: [i64; 2], c: [i64; 2], d: [i64; 2]) -> i128 {
        let r = |p: [i64; 2]| [(p[0] - d[0]) as i128, (p[1] - d[1]) as i128];
        let (a, b, c) = (r(a), r(b), r(c));
        let l = |p: [i128; 2]| p[0] * p[0] + p[1] * p[1];
        let det2 = |p: [i128; 2], q: [i128; 2]| p[0] * q[1] - p[1] * q[0];
        l(a) * det2(b, c) + l(b) * det2(c, a) + l(c) * det2(a, b)
    }

    #[test]
    fn inner_threshold_never_accepts_points_on_the_circle() {
        let on = [
            [5, 0],
            [4, 3],
            [3, 4],
            [0, 5],
            [-3, 4],
            [-4, -3],
            [0, -5],
            [3, -4],
        ];
        let off = [1_000_000i64, -3_000_000];
        let f = |p: [i64; 2]| [(p[0] + off[0]) as f64, (p[1] + off[1]) as f64];
        for &a in &on {
            for &b in &on {
                for &c in &on {
                    let (fa, fb, fc) = (f(a), f(b), f(c));
                    let o = (fb[0] - fa[0]) * (fc[1] - fa[1]) - (fb[1] - fa[1]) * (fc[0] - fa[0]);
                    if o <= 0.0 {
                        continue;
                    }
                    let (disk, accept) = Disk::enclosing_with_inner(fa, fb, fc).unwrap();
                    for q in on.iter().map(|&q| f(q)).chain([f([0, 0]), f([1, 1])]) {
                        let (dx, dy) = (q[0] - disk.cx, q[1] - disk.cy);
                        let d2 = dx * dx + dy * dy;
                        let centre = q == f([0, 0]) || q == f([1, 1]);
                        // Points on the circle: neither accepted nor rejected; the centre
                        // and a point near it are accepted.
                        assert_eq!(d2 < accept, centre);
                        assert!(!disk.surely_excludes(q));
                    }
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]
        /// The inner and outer thresholds of a circumdisk agree with the exact incircle
        /// whenever they decide (integer triangles far from the origin, queries near them).
        #[test]
        fn circumdisk_thresholds_are_conservative_both_ways(
            a in prop::array::uniform2(-60i64..60),
            b in prop::array::uniform2(-60i64..60),
            c in prop::array::uniform2(-60i64..60),
            d in prop::array::uniform2(-120i64..120),
            far in prop::bool::ANY,
        ) {
            let off = if far { [85_123_456i64, 447_654_321] } else { [0, 0] };
            let s = |p: [i64; 2]| [p[0] + off[0], p[1] + off[1]];
            let (a, b, c, d) = (s(a), s(b), s(c), s(d));
            let orient = (b[0] - a[0]) as i128 * (c[1] - a[1]) as i128
                - (b[1] - a[1]) as i128 * (c[0] - a[0]) as i128;
            if orient == 0 {
                return Ok(());
            }
            let (b, c) = if orient > 0 { (b, c) } else { (c, b) };
            let f = |p: [i64; 2]| [p[0] as f64, p[1] as f64];
            if let Some((disk, accept)) = Disk::enclosing_with_inner(f(a), f(b), f(c)) {
                let q = f(d);
                let (dx, dy) = (q[0] - disk.cx, q[1] - disk.cy);
                let d2 = dx * dx + dy * dy;
                let exact = incircle_i(a, b, c, d);
                if d2 < accept {
                    prop_assert!(exact > 0, "accepted a point not strictly inside");
                }
                if disk.surely_excludes(q) {
                    prop_assert!(exact < 0, "rejected a point not strictly outside");
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2048))]
        /// The box operations agree with their exact meaning on integer boxes, and the disk's
        /// box test never rejects a box that meets the exact disk (a diametral disk of integer
        /// endpoints, whose exact centre and squared radius are known in quarters).
        #[test]
        fn boxes_and_disk_box_tests_are_exact_or_conservative(
            p in prop::array::uniform4(-1000i64..1000),
            q in prop::array::uniform4(-1000i64..1000),
            a in prop::array::uniform2(-1000i64..1000),
            b in prop::array::uniform2(-1000i64..1000),
        ) {
            let norm = |v: [i64; 4]| [v[0].min(v[2]), v[1].min(v[3]), v[0].max(v[2]), v[1].max(v[3])];
            let (p, q) = (norm(p), norm(q));
            let r = |v: [i64; 4]| Rect::new([v[0] as f64, v[1] as f64], [v[2] as f64, v[3] as f64]);
            let (rp, rq) = (r(p), r(q));
            let meets = p[0] <= q[2] && q[0] <= p[2] && p[1] <= q[3] && q[1] <= p[3];
            prop_assert_eq!(rp.meets(&rq), meets);
            prop_assert!(rp.union(rq).contains_rect(&rp) && rp.union(rq).contains_rect(&rq));
            if meets {
                let i = rp.intersection(rq);
                prop_assert!(rp.contains_rect(&i) && rq.contains_rect(&i));
            }
            // Diametral disk of a–b: centre (a + b)/2, squared radius |ab|²/4. In quarters:
            // 4·dist² from the centre to the box versus |ab|².
            let f = |v: [i64; 2]| [v[0] as f64, v[1] as f64];
            let disk = Disk::diametral(f(a), f(b));
            let c2 = [a[0] + b[0], a[1] + b[1]];
            let twice = [2 * p[0], 2 * p[1], 2 * p[2], 2 * p[3]];
            let (ex, ey) = ((b[0] - a[0]) as i128, (b[1] - a[1]) as i128);
            if box_dist2(c2, twice) <= ex * ex + ey * ey {
                prop_assert!(disk.may_meet(&rp));
            }
            // And the half-plane test: a box with a corner strictly left of a → b may reach it.
            let corners = [[p[0], p[1]], [p[2], p[1]], [p[2], p[3]], [p[0], p[3]]];
            let left = corners.iter().any(|c| {
                (b[0] - a[0]) as i128 * (c[1] - a[1]) as i128
                    - (b[1] - a[1]) as i128 * (c[0] - a[0]) as i128 > 0
            });
            if left {
                prop_assert!(rp.may_reach_left_of(f(a), f(b)));
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]
        /// `circumcentre`'s error bound holds against the exact centre: for integer points the
        /// centre is `a + N / 2D` with integers `N`, `D`, and the computed centre, a float
        /// `m·2⁻ˢ`, is compared with it exactly in i128 after scaling by `2D·2ˢ` (per axis; the
        /// sum of the axes' errors bounds the Euclidean one). Also near-flat triangles, which
        /// must get either a valid bound or +∞.
        #[test]
        fn circumcentre_error_bound_holds_exactly(
            a in prop::array::uniform2(-1000i64..1000),
            b in prop::array::uniform2(-1000i64..1000),
            c in prop::array::uniform2(-1000i64..1000),
            far in prop::bool::ANY,
        ) {
            let off = if far { [85_123i64, -447_654] } else { [0, 0] };
            let (a, b, c) = (
                [a[0] + off[0], a[1] + off[1]],
                [b[0] + off[0], b[1] + off[1]],
                [c[0] + off[0], c[1] + off[1]],
            );
            let f = |p: [i64; 2]| [p[0] as f64, p[1] as f64];
            let cc = circumcentre(f(a), f(b), f(c));
            let (x1, y1) = ((b[0] - a[0]) as i128, (b[1] - a[1]) as i128);
            let (x2, y2) = ((c[0] - a[0]) as i128, (c[1] - a[1]) as i128);
            let d = x1 * y2 - y1 * x2;
            if d == 0 {
                prop_assert!(cc.error == f64::INFINITY || !cc.error.is_finite());
                return Ok(());
            }
            if !cc.error.is_finite() {
                return Ok(()); // no claim
            }
            let (l1, l2) = (x1 * x1 + y1 * y1, x2 * x2 + y2 * y2);
            let n = [y2 * l1 - y1 * l2, x1 * l2 - x2 * l1];
            // Per axis, a scale 2^S that makes the computed coordinate an integer (its ulp is
            // 2^(e−52) for 2^e ≤ |c| < 2^(e+1)) while every product below fits in i128: the
            // differences are below 2^11, so |N| < 2^34, |2D| < 2^23 and |a·2D| < 2^43.
            let mut dev = 0.0f64;
            for axis in 0..2 {
                let c = cc.centre[axis];
                prop_assume!(c == 0.0 || c.abs() >= 2f64.powi(-28));
                let e = if c == 0.0 { 0 } else { c.abs().log2().floor() as i32 };
                let s = 80.min(100 - e);
                let computed = c * 2f64.powi(s);
                prop_assert!(computed.fract() == 0.0);
                let computed = computed as i128;
                let ai = [a[0], a[1]][axis] as i128;
                // (c − (a + N/2D))·2D·2^S, exactly.
                let diff = computed * 2 * d - (ai * 2 * d + n[axis]) * (1i128 << s);
                // |diff| / |2D·2^S|, rounded up a little (the conversions round to nearest).
                dev += (diff.abs() as f64) / ((2 * d).abs() as f64 * 2f64.powi(s)) * (1.0 + 1e-12);
            }
            prop_assert!(dev <= cc.error, "deviation {dev} > bound {}", cc.error);
        }
    }
}
