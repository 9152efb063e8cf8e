//! Exact geometric predicates and the one symbolic perturbation the whole crate uses.
//!
//! **Orientation convention (the only place it is fixed):** the plane is y-up and
//! counter-clockwise (CCW) is positive. [`orient2d`]`(a, b, c) > 0` means `c` lies strictly to
//! the *left* of the directed line `a → b`, i.e. `(a, b, c)` is a CCW triangle. Every triangle
//! the crate emits is CCW in this sense.
//!
//! **Exactness:** signs come from Shewchuk's adaptive predicates (the `robust` crate). A cheap
//! floating-point filter with Shewchuk's stage-A error bound runs first so that the statistics
//! can count how often the exact stage was needed; when the filter cannot certify the sign the
//! call goes to `robust`, whose answer is exact. Both are valid only while no intermediate value
//! underflows or overflows; [`crate::input`] rescales the coordinates by a power of two so that
//! this holds.
//!
//! **Symbolic perturbation (tie-break for cocircular points):** the lifted coordinate
//! `w(p) = x² + y²` of every point is perturbed to `w(p) + ε^(r(p))`, where `r` ranks the points
//! by *descending* lexicographic `(x, y)` order (the lexicographically largest point gets the
//! dominant perturbation) and `ε` is infinitesimal. The plane coordinates are not perturbed, so
//! [`orient2d`] stays exact and unperturbed: no zero-area triangle is ever made and collinear
//! hull points stay hull vertices. Because the rank depends only on coordinates, the result
//! does not depend on input order. See [`in_circle`] for the resulting rule.

use robust::Coord;

pub use crate::stats::PredicateCounts;

/// A point of the plane, `[x, y]`.
pub type Point = [f64; 2];

/// Unit roundoff of `f64` (2⁻⁵³).
pub(crate) const U: f64 = f64::EPSILON * 0.5;

/// Shewchuk's stage-A bound for orient2d: `(3 + 16u)u`.
const CCW_BOUND_A: f64 = (3.0 + 16.0 * U) * U;
/// Shewchuk's stage-A bound for incircle: `(10 + 96u)u`.
const ICC_BOUND_A: f64 = (10.0 + 96.0 * U) * U;

#[inline(always)]
fn coord(p: Point) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Exact orientation: positive if `c` is strictly left of `a → b` (CCW), negative if strictly
/// right, zero if the three points are collinear. Only the sign is meaningful.
#[inline]
pub fn orient2d(a: Point, b: Point, c: Point) -> f64 {
    robust::orient2d(coord(a), coord(b), coord(c))
}

/// Exact incircle: positive if `d` lies strictly inside the circle through the CCW triangle
/// `(a, b, c)`, negative if strictly outside, zero if on it. Unperturbed.
#[inline]
pub fn incircle(a: Point, b: Point, c: Point, d: Point) -> f64 {
    robust::incircle(coord(a), coord(b), coord(c), coord(d))
}

/// Lexicographic `(x, y)` order of points, the order that ranks the perturbation.
#[inline]
pub fn lex_less(p: Point, q: Point) -> bool {
    p[0] < q[0] || (p[0] == q[0] && p[1] < q[1])
}

/// The perturbed incircle the engines decide with ([`Predicates::in_circle`]), without the
/// counters: is `d` inside the circle through the CCW triangle `(a, b, c)`? Never "on": an
/// exact tie is decided by the symbolic perturbation of the module docs. Requires `(a, b, c)`
/// strictly CCW and `d` distinct from `a`, `b` and `c`; in the engine's working units (see
/// [`crate::PointSet::working_coords`]) it is exact.
pub fn in_circle_perturbed(a: Point, b: Point, c: Point, d: Point) -> bool {
    Predicates::default().in_circle(a, b, c, d)
}

/// Predicate evaluator that counts calls. All geometric decisions of the engines go through it.
#[derive(Clone, Debug, Default)]
pub(crate) struct Predicates {
    pub counts: PredicateCounts,
}

impl Predicates {
    /// Sign of orient2d(a, b, c): `1` left (CCW), `-1` right, `0` collinear.
    #[inline]
    pub fn orient(&mut self, a: Point, b: Point, c: Point) -> i32 {
        self.counts.orient += 1;
        let left = (a[0] - c[0]) * (b[1] - c[1]);
        let right = (a[1] - c[1]) * (b[0] - c[0]);
        let det = left - right;
        let bound = CCW_BOUND_A * (left.abs() + right.abs());
        if det > bound {
            1
        } else if -det > bound {
            -1
        } else if bound == 0.0 {
            // Both products are exactly zero, so det is exactly zero.
            0
        } else if left.abs() < 2f64.powi(52)
            && right.abs() < 2f64.powi(52)
            && [a, b, c]
                .iter()
                .all(|p| p[0] == p[0].trunc() && p[1] == p[1].trunc())
        {
            // Integer coordinates: the differences are exact integers, the products are below
            // 2^52 (so exact), and so is their difference.
            sign(det)
        } else {
            self.counts.orient_exact += 1;
            sign(orient2d(a, b, c))
        }
    }

    /// True if `c` is strictly left of `a → b`.
    #[inline]
    pub fn left_of(&mut self, a: Point, b: Point, c: Point) -> bool {
        self.orient(a, b, c) > 0
    }

    /// Sign of the unperturbed incircle test.
    #[inline]
    pub fn incircle_sign(&mut self, a: Point, b: Point, c: Point, d: Point) -> i32 {
        self.counts.incircle += 1;
        let adx = a[0] - d[0];
        let bdx = b[0] - d[0];
        let cdx = c[0] - d[0];
        let ady = a[1] - d[1];
        let bdy = b[1] - d[1];
        let cdy = c[1] - d[1];
        let bc1 = bdx * cdy;
        let bc2 = cdx * bdy;
        let alift = adx * adx + ady * ady;
        let ca1 = cdx * ady;
        let ca2 = adx * cdy;
        let blift = bdx * bdx + bdy * bdy;
        let ab1 = adx * bdy;
        let ab2 = bdx * ady;
        let clift = cdx * cdx + cdy * cdy;
        let det = alift * (bc1 - bc2) + blift * (ca1 - ca2) + clift * (ab1 - ab2);
        let permanent = (bc1.abs() + bc2.abs()) * alift
            + (ca1.abs() + ca2.abs()) * blift
            + (ab1.abs() + ab2.abs()) * clift;
        let bound = ICC_BOUND_A * permanent;
        if det > bound {
            1
        } else if -det > bound {
            -1
        } else if integers(&[a, b, c, d]) && small(&[adx, ady, bdx, bdy, cdx, cdy]) {
            // All coordinates are integers, so the differences are exact; they are below 2^12,
            // so every product and sum above stays an integer below 2^53: `det` is exact.
            // Integer grids and lattices tie often; this spares them the adaptive stages.
            sign(det)
        } else {
            self.counts.incircle_exact += 1;
            sign(incircle(a, b, c, d))
        }
    }

    /// Perturbed incircle: is `d` inside the circle through the CCW triangle `(a, b, c)`?
    ///
    /// Never "on": an exact tie is decided by the symbolic perturbation of the module docs.
    /// Requires `(a, b, c)` strictly CCW and `d` distinct from `a`, `b` and `c`.
    #[inline]
    pub fn in_circle(&mut self, a: Point, b: Point, c: Point, d: Point) -> bool {
        match self.incircle_sign(a, b, c, d) {
            1 => true,
            -1 => false,
            _ => self.perturbed_tie(a, b, c, d),
        }
    }

    /// Sign of the leading perturbation term when incircle(a, b, c, d) is exactly zero.
    ///
    /// With lifted coordinates `w`, the incircle determinant `I` has the partial derivatives
    /// `∂I/∂w_d = −orient(a,b,c)`, `∂I/∂w_a = orient(b,c,d)`, `∂I/∂w_b = −orient(a,c,d)`,
    /// `∂I/∂w_c = orient(a,b,d)`. The perturbation of the lexicographically largest point
    /// dominates; if its coefficient vanishes the next largest decides, and so on.
    /// For four distinct cocircular points no three are collinear, so the largest always
    /// decides; the loop is kept general all the same.
    #[cold]
    fn perturbed_tie(&mut self, a: Point, b: Point, c: Point, d: Point) -> bool {
        let mut order = [(a, 0u8), (b, 1), (c, 2), (d, 3)];
        // Descending lexicographic order.
        order.sort_by(|p, q| {
            if lex_less(q.0, p.0) {
                std::cmp::Ordering::Less
            } else if lex_less(p.0, q.0) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        for &(_, which) in &order {
            let coefficient = match which {
                0 => self.orient(b, c, d),
                1 => -self.orient(a, c, d),
                2 => self.orient(a, b, d),
                _ => -self.orient(a, b, c),
            };
            if coefficient != 0 {
                return coefficient > 0;
            }
        }
        // Unreachable for a strictly CCW (a, b, c): the d coefficient is nonzero.
        false
    }
}

/// True if `c` lies on the open segment `a — b` (exactly: collinear, and strictly between
/// the endpoints in x, or in y when the segment is vertical). Such a point makes `a — b` a
/// non-edge of every triangulation, and no incircle test about `a — b` can see it: it is on
/// neither side.
pub(crate) fn on_open_segment(preds: &mut Predicates, a: Point, b: Point, c: Point) -> bool {
    let between = |p: f64, q: f64, r: f64| (p < r && r < q) || (q < r && r < p);
    preds.orient(a, b, c) == 0
        && (between(a[0], b[0], c[0]) || (a[0] == b[0] && between(a[1], b[1], c[1])))
}

/// Exact comparison of squared distances: the order of `|a − p|²` and `|b − p|²`.
///
/// Only for the engine's working coordinates ([`crate::input`]): every coordinate is an integer
/// multiple of `2^−200` with magnitude at most `2^100`. Then every value below (differences, their
/// rounding errors, products and their errors, partial sums) is a multiple of `2^−400` of
/// magnitude below `2^206`, so nothing underflows or overflows and the error-free transformations
/// are exact.
///
/// A float filter decides first: each computed squared distance `D̃ = fl(fl(dx)² + fl(dy)²)` is a
/// sum of non-negative terms, each with relative error at most `(1 + u)⁴ − 1` (the difference, squared, the
/// product, the sum), so `|D̃ − D| ≤ 4.01u·D ≤ 4.02u·D̃`. The signs differ from the computed
/// difference only if `|D̃a − D̃b| ≤ 4.02u·(D̃a + D̃b)`; the test uses `8u`, which also covers the
/// rounding of the subtraction and of the bound itself. Otherwise `|a − p|² − |b − p|²` is formed
/// exactly: each difference is split into `h + l` (two-diff), each square `h² + 2hl + l²` into
/// exact product pairs (fused multiply-add gives the rounding error of a product exactly), and
/// the 24 terms are summed as a nonoverlapping expansion (Shewchuk's grow-expansion, two-sum),
/// whose sign is the sign of its largest component.
pub(crate) fn cmp_dist2(p: Point, a: Point, b: Point) -> std::cmp::Ordering {
    use std::cmp::Ordering;
    let d2 = |q: Point| {
        let dx = q[0] - p[0];
        let dy = q[1] - p[1];
        dx * dx + dy * dy
    };
    let (da, db) = (d2(a), d2(b));
    let diff = da - db;
    let bound = 8.0 * U * (da + db);
    if diff > bound {
        return Ordering::Greater;
    }
    if -diff > bound {
        return Ordering::Less;
    }
    let mut expansion: Vec<f64> = Vec::with_capacity(24);
    for (q, sign) in [(a, 1.0), (b, -1.0)] {
        for axis in 0..2 {
            let (h, l) = two_diff(q[axis], p[axis]);
            for (x, y) in [(h, h), (2.0 * h, l), (l, l)] {
                let (hi, lo) = two_product(x, y);
                grow_expansion(&mut expansion, sign * lo);
                grow_expansion(&mut expansion, sign * hi);
            }
        }
    }
    match expansion.iter().rev().find(|&&c| c != 0.0) {
        Some(&c) if c > 0.0 => Ordering::Greater,
        Some(_) => Ordering::Less,
        None => Ordering::Equal,
    }
}

/// `a + b = s + e` exactly, `s = fl(a + b)` (Knuth's two-sum; round to nearest).
#[inline]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bv = s - a;
    let av = s - bv;
    (s, (a - av) + (b - bv))
}

/// `a − b = s + e` exactly, `s = fl(a − b)`.
#[inline]
fn two_diff(a: f64, b: f64) -> (f64, f64) {
    two_sum(a, -b)
}

/// `a·b = p + e` exactly, `p = fl(a·b)` (the fused multiply-add rounds `a·b − p` once, and
/// that value is representable when nothing underflows).
#[inline]
fn two_product(a: f64, b: f64) -> (f64, f64) {
    let p = a * b;
    (p, a.mul_add(b, -p))
}

/// Adds `b` to the nonoverlapping expansion `e` (components in increasing magnitude, zeros
/// dropped), exactly (Shewchuk 1997, Grow-Expansion with zero elimination).
fn grow_expansion(e: &mut Vec<f64>, b: f64) {
    let mut q = b;
    let mut kept = 0;
    for i in 0..e.len() {
        let (s, err) = two_sum(q, e[i]);
        q = s;
        if err != 0.0 {
            e[kept] = err;
            kept += 1;
        }
    }
    e.truncate(kept);
    if q != 0.0 {
        e.push(q);
    }
}

/// True if every coordinate is an integer.
#[inline]
fn integers(points: &[Point; 4]) -> bool {
    points
        .iter()
        .all(|p| p[0] == p[0].trunc() && p[1] == p[1].trunc())
}

/// True if every value has magnitude below 2^12.
#[inline]
fn small(values: &[f64; 6]) -> bool {
    values.iter().all(|&v| v.abs() < 4096.0)
}

#[inline(always)]
fn sign(v: f64) -> i32 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// True if the angle at `k` in triangle `(a, b, k)` is surely obtuse, i.e. the circumcentre is
/// surely right of `a → b` when `k` is left of it.
#[inline]
pub(crate) fn surely_obtuse_at(a: Point, b: Point, k: Point) -> bool {
    let ux = a[0] - k[0];
    let uy = a[1] - k[1];
    let vx = b[0] - k[0];
    let vy = b[1] - k[1];
    let p1 = ux * vx;
    let p2 = uy * vy;
    let dot = p1 + p2;
    dot < -8.0 * U * (p1.abs() + p2.abs())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_convention_is_ccw_positive() {
        let mut p = Predicates::default();
        assert_eq!(p.orient([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), 1);
        assert_eq!(p.orient([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]), -1);
        assert_eq!(p.orient([0.0, 0.0], [1.0, 1.0], [2.0, 2.0]), 0);
        assert!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]) > 0.0);
    }

    #[test]
    fn filter_agrees_with_exact_on_near_collinear_points() {
        // Points on the line y = x shifted by one ulp: the filter must defer to exact.
        let mut p = Predicates::default();
        for i in 0..2000 {
            let t = 0.5 + i as f64 * 1e-3;
            let c = [t, f64::from_bits(t.to_bits() + (i % 3) as u64 - 1)];
            let expect = sign(orient2d([0.1, 0.1], [12.0, 12.0], c));
            assert_eq!(p.orient([0.1, 0.1], [12.0, 12.0], c), expect);
        }
        assert!(p.counts.orient_exact > 0);
    }

    #[test]
    fn perturbation_pushes_the_lexicographically_largest_point_out() {
        let mut p = Predicates::default();
        // Unit square: all four cocircular.
        let (a, b, c, d) = ([0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]);
        assert_eq!(p.incircle_sign(a, b, c, d), 0);
        // d = (0,1) is not the largest; the largest is c = (1,1), coefficient orient(a,b,d) > 0.
        assert!(p.in_circle(a, b, c, d));
        // Query the largest point against the circle of the other three: it is outside.
        assert!(!p.in_circle(a, b, d, c));
        // Consistency: of the two diagonals exactly one triangle pair is Delaunay.
        // Triangles (a,b,c) + (a,c,d) use diagonal ac; (a,b,d) + (b,c,d) use bd.
        let ac_ok = !p.in_circle(a, b, c, d) && !p.in_circle(a, c, d, b);
        let bd_ok = !p.in_circle(a, b, d, c) && !p.in_circle(b, c, d, a);
        assert!(
            ac_ok ^ bd_ok,
            "exactly one diagonal must be perturbed-Delaunay"
        );
    }

    #[test]
    fn perturbed_incircle_is_antisymmetric_in_the_pencil() {
        // For cocircular points on a circle, the candidate order through a fixed edge is strict.
        let mut p = Predicates::default();
        let a = [-3.0, -4.0];
        let b = [3.0, -4.0];
        let on: Vec<Point> = [
            [5.0, 0.0],
            [4.0, 3.0],
            [0.0, 5.0],
            [-4.0, 3.0],
            [-5.0, 0.0],
            [3.0, 4.0],
        ]
        .to_vec();
        for &k1 in &on {
            for &k2 in &on {
                if k1 == k2 {
                    continue;
                }
                let x = p.in_circle(a, b, k1, k2);
                let y = p.in_circle(a, b, k2, k1);
                assert!(x ^ y, "pencil order must be strict for {k1:?} {k2:?}");
            }
        }
    }

    #[test]
    fn integer_shortcut_agrees_with_the_exact_predicate() {
        // Cocircular integer quads (ties) and near misses, against robust's incircle.
        let mut p = Predicates::default();
        let pts = [
            [0.0, 0.0],
            [5.0, 0.0],
            [5.0, 5.0],
            [0.0, 5.0],
            [1.0, 7.0],
            [3.0, 4.0],
            [4.0, 3.0],
            [-3.0, 4.0],
            [0.3, 0.0],
            [1000.3, 1.0],
        ];
        for &a in &pts {
            for &b in &pts {
                for &c in &pts {
                    for &d in &pts {
                        let want = sign(incircle(a, b, c, d));
                        assert_eq!(p.incircle_sign(a, b, c, d), want, "{a:?} {b:?} {c:?} {d:?}");
                        assert_eq!(p.orient(a, b, c), sign(orient2d(a, b, c)));
                    }
                }
            }
        }
    }

    #[test]
    fn exact_distance_comparison_agrees_with_integer_arithmetic() {
        use std::cmp::Ordering;
        // Integer points (exact squared distances in i128), near ties made by swapping and
        // nudging coordinates, at the extremes of the working range (times 2^−160 and 2^40: the
        // results stay multiples of 2^−200 below 2^100).
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = |bits: u32| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> (64 - bits)) as i64 - (1i64 << (bits - 1))
        };
        let d2 = |p: [i64; 2], q: [i64; 2]| {
            let (dx, dy) = ((q[0] - p[0]) as i128, (q[1] - p[1]) as i128);
            dx * dx + dy * dy
        };
        let mut exact_stage = 0;
        for case in 0..20_000 {
            let p = [next(40), next(40)];
            let a = [next(40), next(40)];
            let b = match case % 4 {
                0 => [next(40), next(40)],
                // The same distance: a reflected about p's axes.
                1 => [2 * p[0] - a[0], a[1]],
                // A near tie: coordinates swapped about p, nudged by one.
                2 => [p[0] + (a[1] - p[1]), p[1] + (a[0] - p[0]) + next(2)],
                _ => [a[0] + next(2), a[1] + next(2)],
            };
            let want = d2(p, a).cmp(&d2(p, b));
            for e in [0, -160, 40] {
                let f = |q: [i64; 2]| [q[0] as f64 * 2f64.powi(e), q[1] as f64 * 2f64.powi(e)];
                assert_eq!(cmp_dist2(f(p), f(a), f(b)), want, "{p:?} {a:?} {b:?} 2^{e}");
                assert_eq!(cmp_dist2(f(p), f(b), f(a)), want.reverse());
            }
            let (da, db) = (d2(p, a) as f64, d2(p, b) as f64);
            if (da - db).abs() <= 8.0 * U * (da + db) {
                exact_stage += 1;
            }
        }
        assert!(
            exact_stage > 5000,
            "the near ties must reach the exact stage"
        );
        assert_eq!(
            cmp_dist2([0.0, 0.0], [3.0, 4.0], [5.0, 0.0]),
            Ordering::Equal
        );
    }

    #[test]
    fn exact_distance_comparison_sees_differences_below_rounding() {
        use std::cmp::Ordering;
        // Issue 13's smallest case: the float squared distances from (12, −12) to both points
        // are 288, but the point at 2.8e−40 on the same diagonal is nearer.
        let t = 2.7550648847397363e-40;
        let p = [12.0, -12.0];
        let d = |q: Point| (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
        assert_eq!(d([t, -t]), d([0.0, 0.0]));
        assert_eq!(cmp_dist2(p, [t, -t], [0.0, 0.0]), Ordering::Less);
        assert_eq!(cmp_dist2(p, [0.0, 0.0], [t, -t]), Ordering::Greater);
        // One unit in the last place at 2^−200 against coordinates near 2^100.
        let big = 2f64.powi(100);
        let tiny = 2f64.powi(-200);
        assert_eq!(
            cmp_dist2([big, 0.0], [0.0, tiny], [0.0, 0.0]),
            Ordering::Greater
        );
        assert_eq!(
            cmp_dist2([0.0, big], [tiny, 0.0], [-tiny, 0.0]),
            Ordering::Equal
        );
        assert_eq!(
            cmp_dist2([0.0, big], [tiny, tiny], [-tiny, 0.0]),
            Ordering::Less
        );
    }
}
