//! An independent implementation of the perturbed-Delaunay rule, from its documentation only
//! (`tingrow::predicates`, module docs): the lifted coordinate `w(p) = x² + y²` of every point
//! is perturbed to `w(p) + ε^r(p)`, `r` ranking the points by descending lexicographic (x, y),
//! so the lexicographically largest point of a cocircular quadruple has the dominant term.
//!
//! The incircle determinant is linear in the lifted coordinates,
//! `I = det[[x_a, y_a, w_a, 1], …, [x_d, y_d, w_d, 1]]`, so on a tie (`I = 0`) its perturbed
//! sign is the sign of the cofactor `∂I/∂w_p` of the largest point `p` whose cofactor is not
//! zero. Expanding along the `w` column, the cofactors of rows a, b, c, d are
//! `+orient(b,c,d)`, `−orient(a,c,d)`, `+orient(a,b,d)`, `−orient(a,b,c)`; the test module
//! re-derives these signs with exact integer determinants, so the oracle does not merely copy
//! the engine's table.
//!
//! Also here: the brute-force triangulation (every CCW triangle whose perturbed circle holds no
//! other point) and an exact power-of-two rescaling so that `robust` stays exact for
//! coordinates near 1e±300. This module uses only `robust` and std.

use std::collections::BTreeSet;

use robust::Coord;

pub type P = [f64; 2];

/// A triangle as three coordinate keys, rotated so that the smallest key comes first
/// (orientation kept): the same triangle gives the same value whatever its vertex indices.
pub type CoordTri = [[u64; 2]; 3];

fn c(p: P) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

/// Exact orientation sign: 1 if `r` is left of `p → q`.
pub fn orient(p: P, q: P, r: P) -> i32 {
    sign(robust::orient2d(c(p), c(q), c(r)))
}

/// Exact, unperturbed incircle sign: 1 if `d` is inside the circle of the CCW triangle `abc`.
pub fn incircle(a: P, b: P, cc: P, d: P) -> i32 {
    sign(robust::incircle(c(a), c(b), c(cc), c(d)))
}

fn sign(v: f64) -> i32 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Lexicographic "greater": `p` before `q` in the ranking of the perturbation.
pub fn lex_greater(p: P, q: P) -> bool {
    p[0] > q[0] || (p[0] == q[0] && p[1] > q[1])
}

/// Sign of the cofactor of `w` of row `row` (0 = a … 3 = d) in `det[[x, y, w, 1]]`.
pub fn lift_cofactor(rows: [P; 4], row: usize) -> i32 {
    let others: Vec<P> = (0..4).filter(|&k| k != row).map(|k| rows[k]).collect();
    // Laplace expansion along column 2 (0-based): sign (−1)^(row + 2) times the minor, and the
    // minor det[[x, y, 1]] of the remaining rows, in order, is their orientation.
    let parity = if row % 2 == 0 { 1 } else { -1 };
    parity * orient(others[0], others[1], others[2])
}

/// Perturbed incircle: is `d` inside the circle of the strictly CCW triangle `abc`? Never a
/// tie for four distinct points.
pub fn perturbed_in_circle(a: P, b: P, cc: P, d: P) -> bool {
    match incircle(a, b, cc, d) {
        1 => true,
        -1 => false,
        _ => {
            let rows = [a, b, cc, d];
            let mut order = [0usize, 1, 2, 3];
            order.sort_by(|&i, &j| {
                if lex_greater(rows[i], rows[j]) {
                    std::cmp::Ordering::Less
                } else if lex_greater(rows[j], rows[i]) {
                    std::cmp::Ordering::Greater
                } else {
                    std::cmp::Ordering::Equal
                }
            });
            for row in order {
                let s = lift_cofactor(rows, row);
                if s != 0 {
                    return s > 0;
                }
            }
            panic!("perturbed incircle undecided for {a:?} {b:?} {cc:?} {d:?}: points not distinct or abc flat");
        }
    }
}

/// The key of a coordinate: its bit pattern, with `-0.0` taken as `0.0` (they are the same
/// location).
pub fn coord_key(p: P) -> [u64; 2] {
    let k = |v: f64| if v == 0.0 { 0u64 } else { v.to_bits() };
    [k(p[0]), k(p[1])]
}

/// Rotation-normalised coordinate triple of a triangle.
pub fn coord_tri(a: P, b: P, cc: P) -> CoordTri {
    let v = [coord_key(a), coord_key(b), coord_key(cc)];
    let m = (0..3).min_by_key(|&k| v[k]).unwrap();
    [v[m], v[(m + 1) % 3], v[(m + 2) % 3]]
}

/// Highest and lowest set bit over all non-zero coordinates (`None` if all are zero).
pub fn bit_range(points: &[P]) -> Option<(i32, i32)> {
    let mut range: Option<(i32, i32)> = None;
    for &v in points.iter().flatten() {
        if v == 0.0 || !v.is_finite() {
            continue;
        }
        let bits = v.to_bits();
        let biased = ((bits >> 52) & 0x7ff) as i32;
        let fraction = bits & ((1u64 << 52) - 1);
        // v = significand · 2^unit exactly.
        let (significand, unit) = if biased == 0 {
            (fraction, -1074)
        } else {
            (fraction | (1u64 << 52), biased - 1075)
        };
        let top = unit + 63 - significand.leading_zeros() as i32;
        let bottom = unit + significand.trailing_zeros() as i32;
        range = Some(match range {
            None => (top, bottom),
            Some((t, b)) => (t.max(top), b.min(bottom)),
        });
    }
    range
}

/// The points times one power of two (exact) that puts the highest set bit at or below 2^100
/// and the lowest at or above 2^−200 (when the spread allows): there no degree-4 term of the
/// exact predicates can overflow or underflow. Lexicographic order and every predicate sign
/// are unchanged.
pub fn rescaled(points: &[P]) -> Vec<P> {
    let Some((top, bottom)) = bit_range(points) else {
        return points.to_vec();
    };
    let e = if top > 100 {
        100 - top
    } else if bottom < -200 {
        -200 - bottom
    } else {
        0
    };
    if e == 0 {
        return points.to_vec();
    }
    let mul = |v: f64| {
        let (mut v, mut k) = (v, e);
        while k != 0 {
            let s = k.clamp(-600, 600);
            v *= 2f64.powi(s);
            k -= s;
        }
        v
    };
    points.iter().map(|p| [mul(p[0]), mul(p[1])]).collect()
}

/// Distinct locations of `points` (IEEE equality, so `-0.0 == 0.0`), in lexicographic order.
pub fn distinct(points: &[P]) -> Vec<P> {
    let mut v: Vec<P> = points.iter().map(|p| [p[0] + 0.0, p[1] + 0.0]).collect();
    v.sort_by(|p, q| {
        p[0].partial_cmp(&q[0])
            .unwrap()
            .then(p[1].partial_cmp(&q[1]).unwrap())
    });
    v.dedup();
    v
}

/// The perturbed-Delaunay triangulation by brute force, `O(n⁴)`: every CCW triangle of
/// distinct points whose perturbed circumcircle contains no other point. For small sets only.
pub fn brute_force_triangles(points: &[P]) -> BTreeSet<CoordTri> {
    let original = distinct(points);
    let pts = rescaled(&original);
    let n = pts.len();
    let mut out = BTreeSet::new();
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let (a, mut b, mut cc) = (pts[i], pts[j], pts[k]);
                let (oa, mut ob, mut oc) = (original[i], original[j], original[k]);
                match orient(a, b, cc) {
                    0 => continue,
                    -1 => {
                        std::mem::swap(&mut b, &mut cc);
                        std::mem::swap(&mut ob, &mut oc);
                    }
                    _ => {}
                }
                let empty = (0..n)
                    .all(|m| m == i || m == j || m == k || !perturbed_in_circle(a, b, cc, pts[m]));
                if empty {
                    out.insert(coord_tri(oa, ob, oc));
                }
            }
        }
    }
    out
}
