//! The public entry points: [`TriangulationBuilder`] and [`triangulate`].

use std::fmt;

use crate::error::Error;
use crate::input::PointSet;
use crate::options::{Algorithm, Crossings, Duplicates, RunOptions};
use crate::pipeline::{self, WorkingMesh};
use crate::triangulation::Triangulation;
use crate::Control;

impl Triangulation {
    /// Starts a builder with default options.
    pub fn builder<'c>() -> TriangulationBuilder<'c> {
        TriangulationBuilder::default()
    }
}

/// Options of a triangulation run, set with chained calls.
///
/// ```
/// use tingrow::{Algorithm, Duplicates, Triangulation};
/// # fn main() -> Result<(), tingrow::Error> {
/// let points = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 1.0]];
/// let z = [5.0, 6.0, 7.0, 8.0, 9.0];
/// let tri = Triangulation::builder()
///     .algorithm(Algorithm::Growth)
///     .duplicates(Duplicates::Highest)
///     .build_with_z(&points, &z)?;
/// assert_eq!(tri.num_triangles(), 2);
/// assert_eq!(tri.vertex_of[3], 4); // the higher of the two points at (1, 1) represents both
/// # Ok(()) }
/// ```
#[derive(Clone, Copy, Default)]
pub struct TriangulationBuilder<'c> {
    options: RunOptions<'c>,
}

impl fmt::Debug for TriangulationBuilder<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TriangulationBuilder")
            .field("algorithm", &self.options.algorithm)
            .field("duplicates", &self.options.duplicates)
            .field("threads", &self.options.threads)
            .field("constraints", &self.options.constraints.len())
            .field("crossings", &self.options.crossings)
            .finish()
    }
}

impl<'c> TriangulationBuilder<'c> {
    /// Chooses the algorithm (default [`Algorithm::Growth`]).
    pub fn algorithm(mut self, algorithm: Algorithm) -> Self {
        self.options.algorithm = algorithm;
        self
    }

    /// Chooses which input point represents a set of exact duplicates (default first).
    pub fn duplicates(mut self, duplicates: Duplicates) -> Self {
        self.options.duplicates = duplicates;
        self
    }

    /// Number of threads for the production engine (default 1). `0` means all cores for
    /// inputs of at least [`PARALLEL_MIN_POINTS`](crate::PARALLEL_MIN_POINTS) points (one thread below). The
    /// result is the same triangle set for every thread count.
    pub fn threads(mut self, threads: usize) -> Self {
        self.options.threads = threads;
        self
    }

    /// Tiles per thread of the multi-core engine (default 16). More tiles balance the load
    /// better and hold less memory (each worker holds about one tile's arrays: at 4M uniform
    /// points on two threads the peak is about 83 B/pt with 16, 91–97 with 4), and leave
    /// more triangles to the final serial pass and more halo points to load twice. Mostly for
    /// tests and benchmarks.
    pub fn tiles_per_thread(mut self, tiles: usize) -> Self {
        self.options.tiles_per_thread = tiles.max(1);
        self
    }

    /// Halo of the multi-core engine's tiles, in mean point spacings of the whole set
    /// (default 6). Triangles whose circumcircle reaches past the halo are left to the final
    /// serial pass; the result does not depend on it. Mostly for tests and benchmarks.
    pub fn halo(mut self, spacings: f64) -> Self {
        self.options.halo = if spacings.is_finite() {
            spacings.max(0.0)
        } else {
            RunOptions::default().halo
        };
        self
    }

    /// Constraint segments (breaklines) as pairs of input indices: the result is the
    /// constrained Delaunay triangulation, in which every segment is a union of edges (a
    /// segment through input points is split at them) and every other edge is locally
    /// Delaunay under the same perturbed incircle, so it is unique (see
    /// [`Triangulation::constrained`]). Endpoints that are exact duplicates resolve to their
    /// representative under the duplicate policy. Errors: [`Error::ConstraintOutOfRange`],
    /// [`Error::ZeroLengthConstraint`], [`Error::ConstraintsCross`].
    ///
    /// ```
    /// # fn main() -> Result<(), tingrow::Error> {
    /// // A square with a point near the middle: the diagonal 1–3 is not Delaunay.
    /// let points = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.9, 0.9]];
    /// let tri = tingrow::Triangulation::builder()
    ///     .constraints(&[[1, 3]])
    ///     .build(&points)?;
    /// assert!(tri.has_edge(1, 3));
    /// assert!(tingrow::check_constrained_flat(&points, &tri.triangles, &[[1, 3]]).is_valid());
    /// # Ok(()) }
    /// ```
    pub fn constraints(mut self, segments: &'c [[u32; 2]]) -> Self {
        self.options.constraints = segments;
        self
    }

    /// What crossing constraint segments do (default [`Crossings::Error`]: refused with
    /// [`Error::ConstraintsCross`]). [`Crossings::Split`] splits them at their crossing rounded
    /// to the nearest double, added as a new vertex (or an input point at exactly those
    /// coordinates, reused): the result's indices then run over the points followed by
    /// [`Triangulation::added_points`], and [`Triangulation::segments`] lists the pieces it
    /// contains. Overlapping collinear segments are merged in both modes (their union is
    /// covered by constrained edges).
    ///
    /// ```
    /// use tingrow::{Crossings, Triangulation};
    /// # fn main() -> Result<(), tingrow::Error> {
    /// let points = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
    /// let tri = Triangulation::builder()
    ///     .constraints(&[[0, 2], [1, 3]]) // the two diagonals cross at (1, 1)
    ///     .crossings(Crossings::Split)
    ///     .build(&points)?;
    /// assert_eq!(tri.added_points, vec![[1.0, 1.0]]);
    /// assert_eq!(tri.num_triangles(), 4);
    /// let all = tri.points(&points); // the input points followed by the added ones
    /// assert!(tingrow::check_constrained_flat(&all, &tri.triangles, &tri.segments).is_valid());
    /// # Ok(()) }
    /// ```
    pub fn crossings(mut self, crossings: Crossings) -> Self {
        self.options.crossings = crossings;
        self
    }

    /// Progress reporting and cancellation.
    pub fn control(mut self, control: &'c dyn Control) -> Self {
        self.options.control = control;
        self
    }

    /// Triangulates `points` (copied once into the engine's working arrays).
    pub fn build(&self, points: &[[f64; 2]]) -> Result<Triangulation, Error> {
        self.build_point_set(PointSet::new(points)?)
    }

    /// Triangulates `points`, with `z` for the duplicate policy.
    pub fn build_with_z(&self, points: &[[f64; 2]], z: &[f64]) -> Result<Triangulation, Error> {
        self.build_point_set(PointSet::new(points)?.with_z(z.to_vec())?)
    }

    /// Triangulates a prepared working copy (consumed: its arrays become the engine's).
    pub fn build_point_set(&self, set: PointSet) -> Result<Triangulation, Error> {
        self.build_point_set_observed(set, |_| ())
            .map(|(tri, ())| tri)
    }

    /// [`Self::build_point_set`], lending the finished mesh in the engine's own numbering to
    /// `observe` before it is mapped to input indices: for structures derived from the mesh
    /// (the Voronoi dual of the Python package) that run faster over the working points' order,
    /// which is spatially coherent, than over the input's. Returns what `observe` made too.
    /// With crossings split, the mesh is that of the points and the added vertices.
    ///
    /// ```
    /// # fn main() -> Result<(), tingrow::Error> {
    /// let set = tingrow::PointSet::new(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])?;
    /// let (tri, working) = tingrow::Triangulation::builder()
    ///     .build_point_set_observed(set, |mesh| mesh.triangles.len() / 3)?;
    /// assert_eq!(working, tri.num_triangles());
    /// # Ok(()) }
    /// ```
    pub fn build_point_set_observed<R: Send>(
        &self,
        set: PointSet,
        observe: impl FnOnce(WorkingMesh<'_>) -> R + Send,
    ) -> Result<(Triangulation, R), Error> {
        if self.options.duplicates.needs_z() && set.z.is_none() {
            return Err(Error::MissingZ);
        }
        let constraints = self.options.constraints;
        if constraints.is_empty() {
            return pipeline::run_observed(set, &self.options, None, observe);
        }
        if self.options.crossings == Crossings::Split {
            let split = crate::crossings::split(
                &set.coords,
                set.z.as_deref(),
                set.scale_exponent,
                constraints,
            )?;
            if let Some(split) = split {
                return self.build_split(set, split, observe);
            }
        }
        let (mut tri, observed) = pipeline::run_observed(set, &self.options, None, observe)?;
        tri.segments = constraints.to_vec();
        Ok((tri, observed))
    }

    /// Triangulates the points and the added vertices of `split` with its pieces (a new
    /// working copy: the added vertices may change the scale).
    fn build_split<R: Send>(
        &self,
        set: PointSet,
        split: crate::crossings::Split,
        observe: impl FnOnce(WorkingMesh<'_>) -> R + Send,
    ) -> Result<(Triangulation, R), Error> {
        let e = set.scale_exponent;
        let mut raw: Vec<[f64; 2]> = set
            .coords
            .iter()
            .map(|p| [crate::input::scale(p[0], -e), crate::input::scale(p[1], -e)])
            .collect();
        raw.extend_from_slice(&split.points);
        let z = set.z.map(|mut z| {
            z.extend_from_slice(&split.z);
            z
        });
        let mut all = PointSet::new(&raw)?;
        drop(raw);
        if let Some(z) = z {
            all = all.with_z(z)?;
        }
        let mut options = self.options;
        options.constraints = &split.pieces;
        let (mut tri, observed) = pipeline::run_observed(all, &options, None, observe)?;
        if let Some(c) = tri.stats.constraints.as_mut() {
            c.segments = self.options.constraints.len();
            c.crossings = split.crossings;
            c.added_vertices = split.points.len();
            c.seconds += split.seconds;
        }
        tri.added_points = split.points;
        tri.added_z = split.z;
        tri.segments = split.pieces;
        Ok((tri, observed))
    }
}

/// Triangulates `points` with the default options (production engine, first duplicate kept).
///
/// ```
/// # fn main() -> Result<(), tingrow::Error> {
/// let tri = tingrow::triangulate(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])?;
/// assert_eq!(tri.num_triangles(), 2);
/// assert!(tingrow::check_flat(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]], &tri.triangles).is_valid());
/// # Ok(()) }
/// ```
pub fn triangulate(points: &[[f64; 2]]) -> Result<Triangulation, Error> {
    TriangulationBuilder::default().build(points)
}
