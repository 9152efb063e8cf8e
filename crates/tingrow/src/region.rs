//! Growth over a subset of the points, and which of its triangles are final for the whole set.
//!
//! Load every point of a closed rectangle `R` (and possibly more) and triangulate what is
//! loaded. A triangle of that triangulation is **final** — a triangle of the Delaunay
//! triangulation of the *whole* set, whatever points lie outside `R` — when its closed
//! circumdisk, clipped to the bounding box of the whole set (the *domain*), lies inside `R`:
//! any point of the whole set inside or on that disk lies in the domain, hence in `R`, hence
//! was loaded, and the loaded triangulation found the disk empty under the same perturbed
//! predicate the full run uses. The test is done with the rigorous float enclosure of the
//! circumdisk ([`crate::predicates`]), so "final" is never claimed wrongly; a triangle too flat
//! for the float bound is simply not final.
//!
//! This is the basis of multi-core (tiles with halos), out-of-core (streamed chunks) and
//! distributed triangulation: the union of the final triangles of several regions is a subset
//! of the full triangulation, and the rest is finished by growth from their open edges.

use crate::error::Error;
use crate::input::{scale, PointSet};
use crate::predicates::{CircumDisk, Point, U};
use crate::triangulation::{Triangulation, TriangulationBuilder};

/// A closed axis-aligned rectangle `[min[0], max[0]] × [min[1], max[1]]`.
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
        let b = crate::input::bounding_box(points);
        (b[0] <= b[2] && b[1] <= b[3] && b.iter().all(|v| v.is_finite()))
            .then(|| Rect::new([b[0], b[1]], [b[2], b[3]]))
    }

    /// True if `p` lies in the closed rectangle.
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] >= self.min[0] && p[0] <= self.max[0] && p[1] >= self.min[1] && p[1] <= self.max[1]
    }

    fn as_box(&self) -> [f64; 4] {
        [self.min[0], self.min[1], self.max[0], self.max[1]]
    }
}

/// True if the triangle `(a, b, c)` (CCW) is surely final: its closed circumdisk, clipped to
/// `domain`, lies inside `loaded`. Conservative: `false` when the float enclosure cannot show
/// it. All inputs must be in the same units as the predicates use (see [`PointSet`]).
pub fn is_final(a: Point, b: Point, c: Point, loaded: &Rect, domain: &Rect) -> bool {
    final_triangle(a, b, c, &loaded.as_box(), &domain.as_box())
}

/// The one finality decision, on boxes `[x0, y0, x1, y1]` (used by [`is_final`], by
/// [`triangulate_region`] and by the multi-core tiles): the cheap sufficient test
/// [`surely_inside`] first, then the circumdisk enclosure against the clipped box.
#[inline]
pub(crate) fn final_triangle(
    a: Point,
    b: Point,
    c: Point,
    loaded: &[f64; 4],
    domain: &[f64; 4],
) -> bool {
    surely_inside(a, b, c, loaded)
        || CircumDisk::enclosing(a, b, c).is_some_and(|d| final_box(&d, loaded, domain))
}

/// `bbox(disk) ∩ domain ⊂ loaded`, which implies `disk ∩ domain ⊂ loaded`.
fn final_box(disk: &CircumDisk, loaded: &[f64; 4], domain: &[f64; 4]) -> bool {
    let r = disk.radius;
    let x0 = (disk.cx - r).max(domain[0]);
    let y0 = (disk.cy - r).max(domain[1]);
    let x1 = (disk.cx + r).min(domain[2]);
    let y1 = (disk.cy + r).min(domain[3]);
    x0 >= loaded[0] && y0 >= loaded[1] && x1 <= loaded[2] && y1 <= loaded[3]
}

/// A cheaper sufficient condition for [`final_box`], tried first on every triangle: the
/// closed circumdisk lies within `2R` of the vertex `a` (the centre is at distance `R` from
/// it), so it is inside `loaded` when `2R ≤ m`, `m` the distance from `a` to the nearest side
/// of `loaded`. With `D` twice the signed area, `4R² = |ab|²·|bc|²·|ca|² / D²`, so the test is
/// `|ab|²·|bc|²·|ca|² ≤ m²·D²`: no division, no root.
///
/// Rounding (u = 2⁻⁵³): each computed difference has relative error ≤ u, each squared length
/// ≤ 4u after its own roundings, so the computed length product is within (1 + 18u) of the true
/// one; `|D| ≥ |d| − eD` with the bound `eD` of [`CircumDisk::enclosing`]; the computed `m` is
/// within (1 + u) of the true distance. The comparison carries a factor `1 ± 64u` on each side,
/// which covers all of these and the roundings of the products themselves. `false` (then the
/// caller uses [`final_box`]) whenever a value is not finite or the triangle is too flat.
#[inline]
fn surely_inside(a: Point, b: Point, c: Point, loaded: &[f64; 4]) -> bool {
    let m = (a[0] - loaded[0])
        .min(a[1] - loaded[1])
        .min(loaded[2] - a[0])
        .min(loaded[3] - a[1]);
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
    let lengths = (x1 * x1 + y1 * y1) * (x2 * x2 + y2 * y2) * (x3 * x3 + y3 * y3);
    let room = (m * m) * (dl * dl);
    room.is_finite() && lengths * (1.0 + 64.0 * U) <= room * (1.0 - 64.0 * U)
}

/// Where the growth of a region starts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Seed {
    /// From an edge of the loaded points' convex hull (the default).
    #[default]
    Hull,
    /// From a known Delaunay edge of the loaded points, given as two input indices.
    Edge(u32, u32),
}

/// The triangulation of the loaded points and which of its triangles are final.
#[derive(Clone, Debug, PartialEq)]
pub struct RegionTriangulation {
    /// The Delaunay triangulation of the loaded points (indices into the loaded array).
    pub triangulation: Triangulation,
    /// `is_final[t]`: triangle `t` is a triangle of the whole set's triangulation.
    pub is_final: Vec<bool>,
}

impl RegionTriangulation {
    /// Number of final triangles.
    pub fn final_count(&self) -> usize {
        self.is_final.iter().filter(|&&f| f).count()
    }

    /// The final triangles as vertex triples (indices into the loaded array).
    pub fn final_triangles(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        self.triangulation
            .triangle_iter()
            .zip(&self.is_final)
            .filter(|(_, &f)| f)
            .map(|(t, _)| t)
    }
}

/// Triangulates the `loaded` points — which must include every point of the whole set that lies
/// in the closed rectangle `region` — and marks the triangles that are final for the whole set,
/// whose bounding box is `domain`.
///
/// ```
/// use tingrow::region::{triangulate_region, Rect, Seed};
/// # fn main() -> Result<(), tingrow::Error> {
/// // The whole set: a 10 × 10 grid. Load the points of the left half only.
/// let all: Vec<[f64; 2]> = (0..100).map(|i| [(i % 10) as f64, (i / 10) as f64]).collect();
/// let region = Rect::new([0.0, 0.0], [4.0, 9.0]);
/// let loaded: Vec<[f64; 2]> = all.iter().copied().filter(|&p| region.contains(p)).collect();
/// let domain = Rect::bounding(&all).unwrap();
/// let part = triangulate_region(&loaded, &region, &domain, Seed::Hull)?;
/// assert!(part.final_count() > 0);
/// // Every final triangle is a triangle of the full triangulation.
/// let full = tingrow::triangulate(&all)?;
/// let key = |t: [u32; 3], pts: &[[f64; 2]]| {
///     let mut v: Vec<[u64; 2]> = t.iter().map(|&i| [pts[i as usize][0].to_bits(), pts[i as usize][1].to_bits()]).collect();
///     v.sort();
///     v
/// };
/// let full_set: std::collections::HashSet<_> = full.triangle_iter().map(|t| key(t, &all)).collect();
/// assert!(part.final_triangles().all(|t| full_set.contains(&key(t, &loaded))));
/// # Ok(()) }
/// ```
pub fn triangulate_region(
    loaded: &[[f64; 2]],
    region: &Rect,
    domain: &Rect,
    seed: Seed,
) -> Result<RegionTriangulation, Error> {
    let set = PointSet::new(loaded)?;
    let e = set.scale_exponent();
    let working: Vec<Point> = set.working_coords().to_vec();
    let builder = TriangulationBuilder::default();
    let triangulation = match seed {
        Seed::Hull => builder.build_point_set(set)?,
        Seed::Edge(a, b) => crate::triangulation::run_seeded(set, &builder, a, b)?,
    };
    let sc = |r: &Rect| {
        [
            scale(r.min[0], e),
            scale(r.min[1], e),
            scale(r.max[0], e),
            scale(r.max[1], e),
        ]
    };
    let (region_box, domain_box) = (sc(region), sc(domain));
    let is_final = triangulation
        .triangle_iter()
        .map(|[a, b, c]| {
            final_triangle(
                working[a as usize],
                working[b as usize],
                working[c as usize],
                &region_box,
                &domain_box,
            )
        })
        .collect();
    Ok(RegionTriangulation {
        triangulation,
        is_final,
    })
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
        /// The fast test never says "inside" when the exact disk is not inside; and it is not
        /// vacuous: well-shaped triangles far from the sides pass it.
        #[test]
        fn surely_inside_is_conservative(
            a in prop::array::uniform2(-1000i64..1000),
            b in prop::array::uniform2(-1000i64..1000),
            c in prop::array::uniform2(-1000i64..1000),
            lo in prop::array::uniform2(-3000i64..0),
            hi in prop::array::uniform2(1i64..3000),
        ) {
            let loaded = [lo[0], lo[1], hi[0], hi[1]];
            let f = |p: [i64; 2]| [p[0] as f64, p[1] as f64];
            let box_f = loaded.map(|v| v as f64);
            let fast = surely_inside(f(a), f(b), f(c), &box_f);
            if fast {
                prop_assert!(disk_inside_exact(a, b, c, loaded));
            }
        }
    }

    #[test]
    fn surely_inside_accepts_small_triangles_deep_inside() {
        let loaded = [0.0, 0.0, 100.0, 100.0];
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
