//! The public result type, the options, and the pipeline that connects the modules:
//! working copy → index (with duplicate merging) → hull → growth → output in input indices.

use std::fmt;
use std::str::FromStr;
use std::time::Instant;

use crate::error::Error;
use crate::growth::{self, Discipline, Engine};
use crate::hull::convex_hull;
use crate::index::GridIndex;
use crate::input::{PointSet, MAX_POINTS};
use crate::paper;
use crate::predicates::Predicates;
use crate::stats::{PhaseTimes, Stats};
use crate::{Control, NoControl};

/// Which algorithm builds the triangulation. All four give the same (perturbed-Delaunay)
/// triangle set; they differ in speed and in the paper's counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// The production engine: priority-point growth with an adaptive grid index (default).
    #[default]
    Growth,
    /// The paper's Algorithm A: nearest-neighbour start edge, brute-force third point, duplicate
    /// triangles found by searching the triangle list.
    PaperA,
    /// The paper's Algorithm B: hull start edge and the §2.1 reverse-edge rule.
    PaperB,
    /// The paper's Algorithm C: B plus priority points and closed-point removal.
    PaperC,
}

impl Algorithm {
    /// All algorithms, production engine first.
    pub const ALL: [Algorithm; 4] = [
        Algorithm::Growth,
        Algorithm::PaperA,
        Algorithm::PaperB,
        Algorithm::PaperC,
    ];

    /// The name used by the CLI and Python: `growth`, `paper-a`, `paper-b`, `paper-c`.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::Growth => "growth",
            Algorithm::PaperA => "paper-a",
            Algorithm::PaperB => "paper-b",
            Algorithm::PaperC => "paper-c",
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Error of parsing a name that is not one of the allowed values.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// The name given.
    pub given: String,
    /// The allowed names.
    pub allowed: &'static [&'static str],
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown value '{}' (expected one of: {})",
            self.given,
            self.allowed.join(", ")
        )
    }
}

impl std::error::Error for UnknownName {}

impl FromStr for Algorithm {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Algorithm::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| UnknownName {
                given: s.to_string(),
                allowed: &["growth", "paper-a", "paper-b", "paper-c"],
            })
    }
}

/// Which input index represents a set of points with identical (x, y).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Duplicates {
    /// The smallest input index (default).
    #[default]
    First,
    /// The largest input index.
    Last,
    /// The point with the highest z (ties: the smallest index). Needs z.
    Highest,
    /// The point with the lowest z (ties: the smallest index). Needs z.
    Lowest,
}

impl Duplicates {
    /// All policies.
    pub const ALL: [Duplicates; 4] = [
        Duplicates::First,
        Duplicates::Last,
        Duplicates::Highest,
        Duplicates::Lowest,
    ];

    /// The name used by the CLI and Python: `first`, `last`, `highest`, `lowest`.
    pub fn name(self) -> &'static str {
        match self {
            Duplicates::First => "first",
            Duplicates::Last => "last",
            Duplicates::Highest => "highest",
            Duplicates::Lowest => "lowest",
        }
    }

    /// True if the policy compares z.
    pub fn needs_z(self) -> bool {
        matches!(self, Duplicates::Highest | Duplicates::Lowest)
    }
}

impl fmt::Display for Duplicates {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Duplicates {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Duplicates::ALL
            .into_iter()
            .find(|d| d.name() == s)
            .ok_or_else(|| UnknownName {
                given: s.to_string(),
                allowed: &["first", "last", "highest", "lowest"],
            })
    }
}

/// A Delaunay triangulation, in the indices of the input array.
///
/// * `triangles`: 3 vertex indices per triangle (`u32`), counter-clockwise in y-up coordinates
///   (`orient2d > 0`). Triangle `t` is `triangles[3t..3t + 3]`.
/// * `halfedges`: half-edge `e` belongs to triangle `e / 3` and runs from `triangles[e]` to
///   `triangles[next(e)]`, with `next(e) = e − e % 3 + (e + 1) % 3`; `halfedges[e]` is the
///   opposite half-edge in the neighbouring triangle, or [`NONE`] (`u32::MAX`) on the hull.
///   (This is Delaunator's layout, but counter-clockwise in y-up coordinates.)
/// * `hull`: the convex hull's vertices, counter-clockwise, collinear boundary points included.
/// * `vertex_of[i]`: the input index whose point represents input point `i` (`i` itself unless
///   `i` was an exact duplicate merged into another point).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Triangulation {
    /// Vertex indices, 3 per triangle, counter-clockwise.
    pub triangles: Vec<u32>,
    /// Twin half-edge of each half-edge, or [`NONE`] on the hull.
    pub halfedges: Vec<u32>,
    /// Hull vertices, counter-clockwise.
    pub hull: Vec<u32>,
    /// Representative input index of every input point.
    pub vertex_of: Vec<u32>,
    /// Counters and timings.
    pub stats: Stats,
}

impl Triangulation {
    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len() / 3
    }

    /// The three vertices of triangle `t`, counter-clockwise.
    pub fn triangle(&self, t: usize) -> [u32; 3] {
        [
            self.triangles[3 * t],
            self.triangles[3 * t + 1],
            self.triangles[3 * t + 2],
        ]
    }

    /// Iterator over all triangles as vertex triples.
    pub fn triangle_iter(&self) -> impl ExactSizeIterator<Item = [u32; 3]> + '_ {
        self.triangles.chunks_exact(3).map(|c| [c[0], c[1], c[2]])
    }

    /// The next half-edge in the same triangle (counter-clockwise).
    pub fn next_halfedge(e: u32) -> u32 {
        growth::next_halfedge(e)
    }

    /// The previous half-edge in the same triangle.
    pub fn prev_halfedge(e: u32) -> u32 {
        growth::prev_halfedge(e)
    }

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
#[derive(Clone, Copy)]
pub struct TriangulationBuilder<'c> {
    algorithm: Algorithm,
    duplicates: Duplicates,
    threads: usize,
    tiles_per_thread: usize,
    halo: f64,
    control: &'c dyn Control,
}

impl Default for TriangulationBuilder<'_> {
    fn default() -> Self {
        TriangulationBuilder {
            algorithm: Algorithm::Growth,
            duplicates: Duplicates::First,
            threads: 1,
            tiles_per_thread: 4,
            halo: 6.0,
            control: &NoControl,
        }
    }
}

impl fmt::Debug for TriangulationBuilder<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("TriangulationBuilder")
            .field("algorithm", &self.algorithm)
            .field("duplicates", &self.duplicates)
            .field("threads", &self.threads)
            .finish()
    }
}

impl<'c> TriangulationBuilder<'c> {
    /// Chooses the algorithm (default [`Algorithm::Growth`]).
    pub fn algorithm(mut self, algorithm: Algorithm) -> Self {
        self.algorithm = algorithm;
        self
    }

    /// Chooses which input point represents a set of exact duplicates (default first).
    pub fn duplicates(mut self, duplicates: Duplicates) -> Self {
        self.duplicates = duplicates;
        self
    }

    /// Number of threads for the production engine (default 1). `0` means all cores for
    /// inputs of at least [`PARALLEL_MIN_POINTS`] points (one thread below). The
    /// result is the same triangle set for every thread count.
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = threads;
        self
    }

    /// Tiles per thread of the multi-core engine (default 4; more tiles balance load better and
    /// leave more triangles to the final serial pass). Mostly for tests and benchmarks.
    pub fn tiles_per_thread(mut self, tiles: usize) -> Self {
        self.tiles_per_thread = tiles.max(1);
        self
    }

    /// Halo of the multi-core engine's tiles, in mean point spacings of the whole set
    /// (default 6). Triangles whose circumcircle reaches past the halo are left to the final
    /// serial pass; the result does not depend on it. Mostly for tests and benchmarks.
    pub fn halo(mut self, spacings: f64) -> Self {
        self.halo = if spacings.is_finite() {
            spacings.max(0.0)
        } else {
            6.0
        };
        self
    }

    /// Progress reporting and cancellation.
    pub fn control(mut self, control: &'c dyn Control) -> Self {
        self.control = control;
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
        if self.duplicates.needs_z() && set.z.is_none() {
            return Err(Error::MissingZ);
        }
        run_pipeline(set, self, None)
    }
}

/// The pipeline, but growing from the known Delaunay edge between input points `a` and `b`
/// (duplicates resolve to their representatives).
pub(crate) fn run_seeded(
    set: PointSet,
    options: &TriangulationBuilder<'_>,
    a: u32,
    b: u32,
) -> Result<Triangulation, Error> {
    run_pipeline(set, options, Some((a, b)))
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

fn run_pipeline(
    set: PointSet,
    options: &TriangulationBuilder<'_>,
    seed: Option<(u32, u32)>,
) -> Result<Triangulation, Error> {
    let threads = if options.algorithm == Algorithm::Growth && seed.is_none() {
        threads_for(options.threads, set.len())
    } else {
        1
    };
    if threads > 1 {
        // The whole pipeline runs in one pool: the index build and the tiles use it.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|_| Error::Cancelled)?;
        pool.install(|| run_stages(set, options, seed, threads))
    } else {
        run_stages(set, options, seed, 1)
    }
}

fn run_stages(
    set: PointSet,
    options: &TriangulationBuilder<'_>,
    seed: Option<(u32, u32)>,
    threads: usize,
) -> Result<Triangulation, Error> {
    let n = set.len();
    let PointSet {
        coords,
        z,
        scale_exponent,
        bbox,
    } = set;
    let mut coords = coords;
    let mut ids: Vec<u32> = (0..n as u32).collect();

    let t0 = Instant::now();
    // One buffer serves as the index build's scratch (5 words a point) and then as the output
    // triangle array (at most 3·(2n − 5) words), so neither allocates the other's size again.
    let mut buffer: Vec<u32> = Vec::with_capacity((3 * (2 * n).saturating_sub(5)).max(5 * n));
    let mut built = GridIndex::build_split(&mut coords, &mut ids, bbox, &mut buffer, threads > 1);
    let mut removed: Vec<u32> = Vec::new();
    let mut merged: Vec<(u32, u32)> = Vec::new();
    for &(s, e) in &built.duplicate_runs {
        let run = s as usize..e as usize;
        let rep = match options.duplicates {
            Duplicates::First => run.start,
            Duplicates::Last => run.end - 1,
            Duplicates::Highest | Duplicates::Lowest => {
                let zs = z.as_ref().ok_or(Error::MissingZ)?;
                let mut best = run.start;
                for p in run.clone() {
                    let (zp, zb) = (zs[ids[p] as usize], zs[ids[best] as usize]);
                    let better = if options.duplicates == Duplicates::Highest {
                        zp > zb
                    } else {
                        zp < zb
                    };
                    if better {
                        best = p;
                    }
                }
                best
            }
        };
        ids.swap(run.start, rep);
        for p in run.start + 1..run.end {
            removed.push(p as u32);
            merged.push((ids[p], ids[run.start]));
        }
    }
    drop(z);
    removed.sort_unstable();
    built
        .index
        .remove_positions(&removed, &mut coords, &mut ids);
    drop(removed);
    let index = built.index;
    let vertices = coords.len();
    if vertices > MAX_POINTS {
        return Err(Error::TooManyPoints {
            count: vertices,
            max: MAX_POINTS,
        });
    }
    let t1 = Instant::now();

    let mut preds = Predicates::default();
    let hull = convex_hull(&coords, &index, &mut preds)?;
    let expected = 2 * vertices - hull.len() - 2;
    let t2 = Instant::now();

    let mut stats = Stats {
        algorithm: options.algorithm,
        input_points: n,
        vertices,
        duplicates: merged.len(),
        hull_vertices: hull.len(),
        scale_exponent,
        ..Stats::default()
    };
    let (mut triangles, mut halfedges) = match options.algorithm {
        Algorithm::Growth if threads > 1 => {
            stats.engine_bytes = index.heap_bytes();
            let (triangles, halfedges, c, split) = crate::parallel::triangulate(
                &coords,
                index,
                &hull,
                expected,
                crate::parallel::Split {
                    threads,
                    tiles_per_thread: options.tiles_per_thread,
                    halo_spacings: options.halo,
                },
                options.control,
                buffer,
            )?;
            stats.pending_peak = c.pending_peak;
            stats.points_evaluated = c.points_evaluated;
            stats.cells_visited = c.cells_visited;
            stats.searches = c.searches;
            stats.search_rounds = c.search_rounds;
            stats.closed_points = c.closed_points;
            stats.parallel = Some(split);
            preds.counts.add(&c.predicates);
            count_check(options.algorithm, triangles.len() / 3, expected)?;
            (triangles, halfedges)
        }
        Algorithm::Growth => {
            let index_bytes = index.heap_bytes();
            let mut engine = Engine::new(
                &coords,
                index,
                &hull,
                expected,
                Discipline::Priority,
                buffer,
            );
            if seed.is_none() && crate::fallback::accepts(&coords) {
                engine.set_budget(crate::fallback::budget(coords.len()));
            }
            match seed {
                None => engine.run(&hull, options.control)?,
                Some((a, b)) => {
                    let rep = |v: u32| merged.iter().find(|m| m.0 == v).map_or(v, |m| m.1);
                    let (a, b) = (rep(a), rep(b));
                    let find = |v: u32| ids.iter().position(|&i| i == v).map(|p| p as u32);
                    let (Some(wa), Some(wb)) = (find(a), find(b)) else {
                        return Err(Error::InvalidSeed { a, b });
                    };
                    // A point on the open segment makes it a non-edge that the engine's
                    // incircle check cannot see (the point is on neither side; issue 13).
                    let (pa, pb) = (coords[wa as usize], coords[wb as usize]);
                    let through = coords
                        .iter()
                        .any(|&c| crate::predicates::on_open_segment(&mut preds, pa, pb, c));
                    if wa == wb || through || !engine.is_delaunay_edge(wa, wb) {
                        return Err(Error::InvalidSeed { a, b });
                    }
                    engine.seed_edge(wa, wb)?;
                    engine.grow(options.control)?;
                }
            }
            stats.engine_bytes = engine.heap_bytes().max(index_bytes);
            let over_budget = engine.over_budget();
            let (mut triangles, mut halfedges, c) = engine.into_output();
            if over_budget {
                // A shape where exact growth is quadratic (crate::fallback): the second engine.
                (triangles, halfedges) =
                    crate::fallback::triangulate(&coords, expected, &mut preds)
                        .map_err(|f| f.into_error(expected))?;
            }
            stats.pending_peak = c.pending_peak;
            stats.points_evaluated = c.points_evaluated;
            stats.cells_visited = c.cells_visited;
            stats.searches = c.searches;
            stats.search_rounds = c.search_rounds;
            stats.closed_points = c.closed_points;
            preds.counts.add(&c.predicates);
            count_check(options.algorithm, triangles.len() / 3, expected)?;
            (triangles, halfedges)
        }
        paper_algorithm => {
            drop(index);
            drop(buffer);
            let variant = match paper_algorithm {
                Algorithm::PaperA => paper::Variant::A,
                Algorithm::PaperB => paper::Variant::B,
                _ => paper::Variant::C,
            };
            let out = paper::run(variant, &coords, &hull, expected, options.control).map_err(
                |e| match e {
                    Error::Internal {
                        algorithm,
                        invariant,
                    } => Error::Internal {
                        algorithm,
                        invariant: invariant.map_points(|v| ids[v as usize]),
                    },
                    e => e,
                },
            )?;
            stats.pending_peak = out.pending_peak;
            stats.points_evaluated = out.points_evaluated;
            stats.searches = out.searches;
            stats.closed_points = out.closed_points;
            preds.counts.add(&out.predicates);
            (out.triangles, out.halfedges)
        }
    };
    // Builds with debug assertions (and the test suite, through the `self-check` feature)
    // validate every result exactly before returning it: a wrong mesh is a bug, reported as
    // `Error::Internal`, never returned.
    #[cfg(any(debug_assertions, feature = "self-check"))]
    {
        let report = crate::check::check_flat(&coords, &triangles);
        if !report.is_valid() {
            return Err(Error::Internal {
                algorithm: options.algorithm,
                invariant: crate::error::Invariant::NotDelaunay {
                    problems: report.problems.len(),
                },
            });
        }
    }
    let t3 = Instant::now();
    drop(coords);

    for v in triangles.iter_mut() {
        *v = ids[*v as usize];
    }
    let hull: Vec<u32> = hull.iter().map(|&v| ids[v as usize]).collect();
    drop(ids);
    let mut vertex_of: Vec<u32> = (0..n as u32).collect();
    for &(dup, rep) in &merged {
        vertex_of[dup as usize] = rep;
    }
    triangles.shrink_to_fit();
    halfedges.shrink_to_fit();
    stats.triangles = triangles.len() / 3;
    stats.predicates = preds.counts;
    stats.seconds = PhaseTimes {
        index: (t1 - t0).as_secs_f64(),
        hull: (t2 - t1).as_secs_f64(),
        growth: (t3 - t2).as_secs_f64(),
        output: t3.elapsed().as_secs_f64(),
    };
    Ok(Triangulation {
        triangles,
        halfedges,
        hull,
        vertex_of,
        stats,
    })
}

/// Smallest input for which `threads(0)` (all cores) splits the work: below it the tiles'
/// halos and the stitching cost more than a second core saves.
pub const PARALLEL_MIN_POINTS: usize = 100_000;

/// Threads to use: an explicit count as given; `0` means all cores, for inputs of at least
/// [`PARALLEL_MIN_POINTS`] points, else one.
fn threads_for(requested: usize, points: usize) -> usize {
    match requested {
        0 if points >= PARALLEL_MIN_POINTS => {
            std::thread::available_parallelism().map_or(1, |n| n.get())
        }
        0 => 1,
        t => t,
    }
}

/// The count check every run ends with: more triangles than `2V − H − 2` is
/// [`Error::TriangleLimit`] (the engines stop there themselves), fewer is [`Error::Internal`].
fn count_check(algorithm: Algorithm, made: usize, expected: usize) -> Result<(), Error> {
    if made > expected {
        return Err(Error::TriangleLimit { limit: expected });
    }
    if made < expected {
        return Err(Error::Internal {
            algorithm,
            invariant: crate::error::Invariant::TooFewTriangles { made, expected },
        });
    }
    Ok(())
}
