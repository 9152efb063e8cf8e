//! Finality: whether a triangle of a triangulation of *part* of the points is a triangle of
//! the triangulation of the whole set.
//!
//! Load every point of a closed rectangle `loaded` (and possibly more) and triangulate what is
//! loaded. A triangle of that triangulation is **final** when its closed circumdisk, clipped to
//! the bounding box of the whole set (the *domain*), lies inside `loaded`: any point of the
//! whole set inside or on that disk lies in the domain, hence in `loaded`, hence was loaded,
//! and the loaded triangulation found the disk empty under the same perturbed predicate the
//! full run uses. The test uses the rigorous float enclosure of the circumdisk
//! ([`Disk::enclosing`]), so "final" is never claimed wrongly; a triangle too flat for the
//! float bound is simply not final. Used by [`crate::region`] (the public API) and by the
//! multi-core tiles ([`crate::parallel`]).

use crate::geometry::{Disk, Rect};
use crate::predicates::{Point, U};

/// The one finality decision (used by [`crate::region::is_final`],
/// by [`crate::region::triangulate_region`] and by the multi-core tiles): the cheap sufficient test
/// [`surely_inside`] first, then the circumdisk enclosure against the clipped box.
#[inline]
pub(crate) fn final_triangle(a: Point, b: Point, c: Point, loaded: &Rect, domain: &Rect) -> bool {
    surely_inside(a, b, c, loaded)
        || Disk::enclosing(a, b, c).is_some_and(|d| final_box(&d, loaded, domain))
}

/// `bbox(disk) ∩ domain ⊂ loaded`, which implies `disk ∩ domain ⊂ loaded`.
fn final_box(disk: &Disk, loaded: &Rect, domain: &Rect) -> bool {
    loaded.contains_rect(&disk.bounds().intersection(*domain))
}

/// A cheaper sufficient condition for [`final_box`], tried first on every triangle: the
/// closed circumdisk lies within `2R` of the vertex `a` (the centre is at distance `R` from
/// it), so it is inside `loaded` when `2R ≤ m`, `m` the distance from `a` to the nearest side
/// of `loaded`. With `D` twice the signed area, `4R² = |ab|²·|bc|²·|ca|² / D²`, so the test is
/// `|ab|²·|bc|²·|ca|² ≤ m²·D²`: no division, no root.
///
/// Rounding (u = 2⁻⁵³): each computed difference has relative error ≤ u, each squared length
/// ≤ 4u after its own roundings, so the computed length product is within (1 + 18u) of the true
/// one; `|D| ≥ |d| − eD` with the bound `eD` of [`Disk::enclosing`]; the computed `m` is
/// within (1 + u) of the true distance. The comparison carries a factor `1 ± 64u` on each side,
/// which covers all of these and the roundings of the products themselves. `false` (then the
/// caller uses [`final_box`]) whenever a value is not finite or the triangle is too flat.
///
/// Underflow: those relative bounds hold only while no product is subnormal, and the degree-6
/// products underflow on working coordinates near `2^−192` (the smallest the rescaled input
/// has, `input`'s module docs): a length product rounded to 0 would pass the test for any
/// disk. So the test also asks each squared length and `m²` to be at least `2^−340` and `dl²`
/// at least `2^−680`: every partial product of three of them (and `m²·dl²`) is then at least
/// `2^−1020`, above the smallest normal `2^−1022`. Below that it answers `false`. (Found by
/// the fuzz check on two threads: cases scaled by `2^−1000` made wrong tiles' triangles final.)
#[inline]
fn surely_inside(a: Point, b: Point, c: Point, loaded: &Rect) -> bool {
    let m = (a[0] - loaded.min[0])
        .min(a[1] - loaded.min[1])
        .min(loaded.max[0] - a[0])
        .min(loaded.max[1] - a[1]);
    // (`m > 0` fails for NaN too.)
    if m.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return false;
    }
    let (x1, y1) = (b[0] - a[0], b[1] - a[1]);
    let (x2, y2) = (c[0] - a[0], c[1] - a[1]);
    let (x3, y3) = (c[0] - b[0], c[1] - b[1]);
    let d = x1 * y2 - y1 * x2;
    let ed = 8.0 * U * ((x1 * y2).abs() + (y1 * x2).abs());
    let dl = d.abs() - ed;
    if dl.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return false;
    }
    let (l1, l2, l3) = (x1 * x1 + y1 * y1, x2 * x2 + y2 * y2, x3 * x3 + y3 * y3);
    let (mm, dd) = (m * m, dl * dl);
    let small = f64::powi(2.0, -340);
    if l1 < small || l2 < small || l3 < small || mm < small || dd < small * small {
        return false;
    }
    let lengths = l1 * l2 * l3;
    let room = mm * dd;
    room.is_finite() && lengths * (1.0 + 64.0 * U) <= room * (1.0 - 64.0 * U)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Exact check that the circumdisk of `(a, b, c)` lies in `loaded`, for small integer
    /// coordinates: with `D = 2·area`, the centre is `a + (Nx, Ny) / (2D)` and `R² = L / (4D²)`
    /// with `L = |ab|²·|bc|²·|ca|²`; the disk is inside the box side `x ≤ X` iff
    /// `cx + R ≤ X`, i.e. `2D·(X − ax) − Nx·sign ≥ 0` and its square beats `L`. Done in i128.
    fn disk_inside_exact(a: [i64; 2], b: [i64; 2], c: [i64; 2], loaded: [i64; 4]) -> bool {
        let (x1, y1) = ((b[0] - a[0]) as i128, (b[1] - a[1]) as i128);
        let (x2, y2) = ((c[0] - a[0]) as i128, (c[1] - a[1]) as i128);
        let d = x1 * y2 - y1 * x2;
        if d == 0 {
            return false;
        }
        let l1 = x1 * x1 + y1 * y1;
        let l2 = x2 * x2 + y2 * y2;
        let nx = y2 * l1 - y1 * l2; // centre offset = (nx, ny) / (2d)
        let ny = x1 * l2 - x2 * l1;
        let (x3, y3) = (x2 - x1, y2 - y1);
        let l = l1 * l2 * (x3 * x3 + y3 * y3); // (2R·d)² · … : R² = l / (4 d²)
                                               // Side distances times 2|d| (sign-normalised): s = 2|d|·(side − centre) along the axis.
        let sd = if d > 0 { 1 } else { -1 };
        let two_d = 2 * d.abs();
        let sides = [
            two_d * (a[0] as i128 - loaded[0] as i128) + sd * nx, // centre − x0
            two_d * (a[1] as i128 - loaded[1] as i128) + sd * ny,
            two_d * (loaded[2] as i128 - a[0] as i128) - sd * nx,
            two_d * (loaded[3] as i128 - a[1] as i128) - sd * ny,
        ];
        // Need each s ≥ 2|d|·R, i.e. s ≥ 0 and s² ≥ 4d²R² = l.
        sides.iter().all(|&s| s >= 0 && s * s >= l)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]
        /// The fast test never says "inside" when the exact disk is not inside, at every
        /// power-of-two scale the working coordinates can have (lowest set bit down to
        /// `2^−200`, highest up to `2^100`: scaling is exact and keeps the answer), where its
        /// degree-6 products underflow included; and it is not vacuous: well-shaped triangles
        /// far from the sides pass it.
        #[test]
        fn surely_inside_is_conservative(
            a in prop::array::uniform2(-1000i64..1000),
            b in prop::array::uniform2(-1000i64..1000),
            c in prop::array::uniform2(-1000i64..1000),
            lo in prop::array::uniform2(-3000i64..0),
            hi in prop::array::uniform2(1i64..3000),
            k in prop_oneof![Just(0i32), -200i32..=88],
        ) {
            let loaded = [lo[0], lo[1], hi[0], hi[1]];
            let s = crate::input::scale(1.0, k);
            let f = |p: [i64; 2]| [p[0] as f64 * s, p[1] as f64 * s];
            let box_f = Rect::new(f(lo), f(hi));
            let fast = surely_inside(f(a), f(b), f(c), &box_f);
            if fast {
                prop_assert!(disk_inside_exact(a, b, c, loaded));
            }
        }
    }

    #[test]
    fn surely_inside_accepts_small_triangles_deep_inside() {
        let loaded = Rect::new([0.0, 0.0], [100.0, 100.0]);
        assert!(surely_inside(
            [50.0, 50.0],
            [51.0, 50.0],
            [50.0, 51.0],
            &loaded
        ));
        assert!(surely_inside(
            [50.0, 50.0],
            [50.0, 51.0],
            [51.0, 50.0],
            &loaded
        ));
        // A sliver with a huge circle, and a triangle touching the side, are left to the
        // full test.
        assert!(!surely_inside(
            [50.0, 50.0],
            [60.0, 50.0],
            [55.0, 50.001],
            &loaded
        ));
        assert!(!surely_inside(
            [0.0, 50.0],
            [1.0, 50.0],
            [0.0, 51.0],
            &loaded
        ));
        // Exactly on the limit (2R = m) the exact test says inside; the fast one may decline.
        assert!(disk_inside_exact(
            [2, 50],
            [4, 50],
            [2, 52],
            [0, 0, 100, 100]
        ));
    }
}
