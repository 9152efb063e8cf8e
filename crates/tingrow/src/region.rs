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
use crate::finality::final_triangle;
pub use crate::geometry::Rect;
use crate::input::{scale, PointSet};
use crate::options::RunOptions;
use crate::predicates::Point;
use crate::triangulation::Triangulation;

/// True if the triangle `(a, b, c)` (CCW) is surely final: its closed circumdisk, clipped to
/// `domain`, lies inside `loaded`. Conservative: `false` when the float enclosure cannot show
/// it. All inputs must be in the same units as the predicates use (see [`PointSet`]).
pub fn is_final(a: Point, b: Point, c: Point, loaded: &Rect, domain: &Rect) -> bool {
    final_triangle(a, b, c, loaded, domain)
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
    triangulate_region_threads(loaded, &[], region, domain, seed, 1)
}

/// [`triangulate_region`] with constraint segments: the constrained Delaunay triangulation
/// (CDT) of the `loaded` points and `constraints` (index pairs into `loaded`, as
/// [`TriangulationBuilder::constraints`](crate::TriangulationBuilder::constraints) takes them;
/// crossing segments are [`Error::ConstraintsCross`]), with the triangles that are final for
/// the CDT of the whole set and all its segments.
///
/// The caller's contract grows by one clause: `loaded` holds every point of the whole set in
/// the closed rectangle `region` (and possibly more), and `constraints` holds **every segment
/// of the whole set that meets `region`** (and possibly more, each with both endpoints
/// loaded, wherever they lie).
///
/// **Why the same finality test is sound.** A triangle `t` is in the CDT of points `P` and
/// segments `S` iff its interior meets no segment of `S` and no point of `P` visible from its
/// interior (no segment of `S` crossing between them) lies inside its circumcircle — under
/// the one perturbed incircle, which makes the CDT unique (Chew 1989, "Constrained Delaunay
/// triangulations", Algorithmica 4:97–108; the perturbation as in [`crate::constrain`]). Let
/// `t` be a triangle of the loaded CDT whose closed circumdisk `D`, clipped to the domain,
/// lies inside `region`. Then `t ⊂ D ∩ domain ⊂ region`, so every segment of `S` meeting `t`'s
/// interior meets `region` and was loaded: none crosses `t`. Every point of `P` inside `D` is
/// in the domain, hence in `region`, hence loaded; the loaded CDT found each of them invisible
/// from `t` behind a loaded segment, and that segment blocks it in `S` too (more segments only
/// hide more). So `t` is a triangle of the CDT of `P` and `S`. (A segment through an unloaded
/// point is split there only in the whole CDT; as a set it is the same, and the point is
/// outside every final disk.)
pub fn triangulate_region_constrained(
    loaded: &[[f64; 2]],
    constraints: &[[u32; 2]],
    region: &Rect,
    domain: &Rect,
    seed: Seed,
) -> Result<RegionTriangulation, Error> {
    triangulate_region_threads(loaded, constraints, region, domain, seed, 1)
}

/// [`triangulate_region_constrained`] on `threads` threads (`0`: all cores for inputs of at
/// least [`crate::PARALLEL_MIN_POINTS`] points). The loaded points are triangulated by the
/// multi-core engine when growth starts from the hull ([`Seed::Hull`]; from a given edge it
/// runs on one thread), which gives the same triangle set for any thread count, so the
/// result's triangles and their finality are those of one thread (maybe in another order).
pub fn triangulate_region_threads(
    loaded: &[[f64; 2]],
    constraints: &[[u32; 2]],
    region: &Rect,
    domain: &Rect,
    seed: Seed,
    threads: usize,
) -> Result<RegionTriangulation, Error> {
    let set = PointSet::new(loaded)?;
    let e = set.scale_exponent();
    let working: Vec<Point> = set.working_coords().to_vec();
    let seed = match seed {
        Seed::Hull => None,
        Seed::Edge(a, b) => Some((a, b)),
    };
    let options = RunOptions {
        constraints,
        threads,
        ..RunOptions::default()
    };
    let triangulation = crate::pipeline::run(set, &options, seed)?;
    let sc = |r: &Rect| {
        Rect::new(
            [scale(r.min[0], e), scale(r.min[1], e)],
            [scale(r.max[0], e), scale(r.max[1], e)],
        )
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
