//! The pipeline that connects the modules, in steps with one job each:
//!
//! 1. [`prepare`]: the working copy's arrays, the index (which finds exact duplicates), the
//!    duplicate policy, the hull and the triangle count `2V − H − 2`;
//! 2. [`grow`]: one engine makes the triangles, in working ids: one thread (with the second
//!    engine past the work budget, [`crate::fallback`]), tiles on several threads
//!    ([`crate::parallel`], with the same second engine past its budgets), a growth from a seed edge (for [`crate::region`]) or one of the
//!    paper's algorithms ([`crate::paper`]);
//! 3. with constraint segments, [`crate::constrain`] inserts them into the grown mesh (the
//!    constrained Delaunay triangulation, still in working ids);
//! 4. an observer may see the finished mesh in working ids ([`WorkingMesh`]);
//! 5. [`finish`]: the output mapped to input indices, `vertex_of`, and the [`Stats`] (the
//!    engines' counters are copied into them in one place, [`record_counters`]).

use std::time::Instant;

use crate::error::{Error, Invariant};
use crate::growth::{Engine, GrowthCounters, Setup};
use crate::hull::convex_hull;
use crate::index::GridIndex;
use crate::input::{PointSet, MAX_POINTS};
use crate::options::{Algorithm, Duplicates, RunOptions};
use crate::paper;
use crate::predicates::{Point, Predicates};
use crate::stats::{ConstraintStats, MadeBy, ParallelStats, PhaseTimes, Stats};
use crate::triangulation::Triangulation;
use crate::Control;

/// Smallest input for which `threads(0)` (all cores) splits the work: below it the tiles'
/// halos and the stitching cost more than a second core saves.
pub const PARALLEL_MIN_POINTS: usize = 100_000;

/// Runs the pipeline on `set`; `seed`: grow from the known Delaunay edge between these two
/// input points (duplicates resolve to their representatives) instead of from the hull.
pub(crate) fn run(
    set: PointSet,
    options: &RunOptions<'_>,
    seed: Option<(u32, u32)>,
) -> Result<Triangulation, Error> {
    run_observed(set, options, seed, |_| ()).map(|(tri, ())| tri)
}

/// The finished mesh in the engine's own numbering, lent to an observer before [`finish`]
/// maps it to input indices ([`crate::TriangulationBuilder::build_point_set_observed`]).
/// Working points are the distinct points, in the index's order (spatially coherent, so a pass
/// over them or over the triangles reads memory near the previous access), in working units
/// (the input times `2^scale_exponent`, exact).
#[derive(Clone, Copy, Debug)]
pub struct WorkingMesh<'a> {
    /// The working points.
    pub coords: &'a [Point],
    /// Counter-clockwise triangles, in working ids.
    pub triangles: &'a [u32],
    /// The twin of each half-edge ([`crate::NONE`] on the hull).
    pub halfedges: &'a [u32],
    /// The input index of each working point.
    pub input_ids: &'a [u32],
}

/// [`run`], lending the finished mesh to `observe` (see [`WorkingMesh`]) before the mapping
/// to input indices; returns what it made beside the triangulation.
pub(crate) fn run_observed<R: Send>(
    set: PointSet,
    options: &RunOptions<'_>,
    seed: Option<(u32, u32)>,
    observe: impl FnOnce(WorkingMesh<'_>) -> R + Send,
) -> Result<(Triangulation, R), Error> {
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
            .map_err(|_| Error::ThreadPool { threads })?;
        pool.install(|| run_steps(set, options, seed, threads, observe))
    } else {
        run_steps(set, options, seed, 1, observe)
    }
}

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

fn run_steps<R>(
    set: PointSet,
    options: &RunOptions<'_>,
    seed: Option<(u32, u32)>,
    threads: usize,
    observe: impl FnOnce(WorkingMesh<'_>) -> R,
) -> Result<(Triangulation, R), Error> {
    let mut preds = Predicates::default();
    let (work, engine_input) = prepare(set, options.duplicates, threads > 1, &mut preds)?;
    let mut grown = grow(&work, engine_input, options, seed, threads, &mut preds)
        .map_err(|e| e.map_points(|v| work.ids[v as usize]))?;
    self_check(&work.coords, &grown.triangles, options.algorithm)?;
    let (constrained, constraint_stats) = if options.constraints.is_empty() {
        (Vec::new(), None)
    } else {
        let started = Instant::now();
        let inserted = constrain(&work, &mut grown, options.constraints, &mut preds)
            .map_err(|e| e.map_points(|v| work.ids[v as usize]))?;
        let stats = ConstraintStats {
            segments: options.constraints.len(),
            pieces: options.constraints.len(),
            constrained_edges: inserted.edges,
            edges_crossed: inserted.crossed,
            triangles_remade: inserted.remade,
            seconds: started.elapsed().as_secs_f64(),
            ..ConstraintStats::default()
        };
        (inserted.flags, Some(stats))
    };
    let observed = observe(WorkingMesh {
        coords: &work.coords,
        triangles: &grown.triangles,
        halfedges: &grown.halfedges,
        input_ids: &work.ids,
    });
    let mut tri = finish(work, grown, options.algorithm, preds, constrained);
    tri.stats.constraints = constraint_stats;
    Ok((tri, observed))
}

/// Inserts the constraint segments (input indices) into the grown mesh; returns the flag of
/// every half-edge.
fn constrain(
    work: &Working,
    grown: &mut Grown,
    constraints: &[[u32; 2]],
    preds: &mut Predicates,
) -> Result<crate::constrain::Inserted, Error> {
    let mut pos_of_input = vec![crate::NONE; work.input_points];
    for (p, &i) in work.ids.iter().enumerate() {
        pos_of_input[i as usize] = p as u32;
    }
    for &(dup, rep) in &work.merged {
        pos_of_input[dup as usize] = pos_of_input[rep as usize];
    }
    let segments = crate::constrain::to_working(constraints, &pos_of_input)?;
    drop(pos_of_input);
    let inserted = crate::constrain::insert(
        &work.coords,
        &mut grown.triangles,
        &mut grown.halfedges,
        &segments,
        constraints,
        preds,
    )?;
    self_check_constrained(&work.coords, &grown.triangles, &segments)?;
    Ok(inserted)
}

/// The exact constrained validator on every constrained result in self-check builds.
#[cfg(any(debug_assertions, feature = "self-check"))]
fn self_check_constrained(
    coords: &[Point],
    triangles: &[u32],
    segments: &[[u32; 2]],
) -> Result<(), Error> {
    let report = crate::check::check_constrained_flat(coords, triangles, segments);
    if !report.is_valid() {
        return Err(Error::Internal {
            algorithm: Algorithm::Growth,
            invariant: Invariant::NotDelaunay {
                problems: report.problem_count,
            },
        });
    }
    Ok(())
}

#[cfg(not(any(debug_assertions, feature = "self-check")))]
fn self_check_constrained(_: &[Point], _: &[u32], _: &[[u32; 2]]) -> Result<(), Error> {
    Ok(())
}

/// The working points after [`prepare`]: distinct, in index order (working ids are
/// positions).
struct Working {
    coords: Vec<Point>,
    /// Input index of each working point.
    ids: Vec<u32>,
    /// `(duplicate, representative)` input indices of the merged points.
    merged: Vec<(u32, u32)>,
    /// CCW convex hull, collinear boundary points included (working ids).
    hull: Vec<u32>,
    /// The triangle count of every triangulation of the points, `2V − H − 2`.
    expected: usize,
    input_points: usize,
    scale_exponent: i32,
    /// When the index build began, and when it and the hull were done.
    started: Instant,
    indexed: Instant,
    hulled: Instant,
}

/// What the engine consumes: the index and a lent array for its output triangles.
struct EngineInput {
    index: GridIndex,
    buffer: Vec<u32>,
}

/// Step 1: index (with duplicate merging by `policy`), hull, triangle count. `parallel`: build
/// the index on the current rayon pool.
fn prepare(
    set: PointSet,
    policy: Duplicates,
    parallel: bool,
    preds: &mut Predicates,
) -> Result<(Working, EngineInput), Error> {
    let n = set.len();
    let PointSet {
        mut coords,
        z,
        scale_exponent,
        bbox,
    } = set;
    let mut ids: Vec<u32> = (0..n as u32).collect();

    let started = Instant::now();
    // One buffer serves as the index build's scratch (5 words a point) and then as the output
    // triangle array (at most 3·(2n − 5) words), so neither allocates the other's size again.
    let mut buffer: Vec<u32> = Vec::with_capacity((3 * (2 * n).saturating_sub(5)).max(5 * n));
    let mut built = GridIndex::build_split(&mut coords, &mut ids, bbox, &mut buffer, parallel);
    let Merged { removed, merged } =
        merge_duplicates(&built.duplicate_runs, policy, z.as_deref(), &mut ids)?;
    drop(z);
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
    let indexed = Instant::now();

    let hull = convex_hull(&coords, &index, preds)?;
    let expected = 2 * vertices - hull.len() - 2;
    let work = Working {
        coords,
        ids,
        merged,
        hull,
        expected,
        input_points: n,
        scale_exponent,
        started,
        indexed,
        hulled: Instant::now(),
    };
    Ok((work, EngineInput { index, buffer }))
}

/// The exact duplicates the policy merges.
struct Merged {
    /// Positions to remove from the index order (sorted).
    removed: Vec<u32>,
    /// `(duplicate, representative)` input indices.
    merged: Vec<(u32, u32)>,
}

/// The duplicate policy: for each run of exact duplicates (positions `s..e` in index order)
/// moves the representative's input index to the front of the run.
fn merge_duplicates(
    runs: &[(u32, u32)],
    policy: Duplicates,
    z: Option<&[f64]>,
    ids: &mut [u32],
) -> Result<Merged, Error> {
    let mut removed: Vec<u32> = Vec::new();
    let mut merged: Vec<(u32, u32)> = Vec::new();
    for &(s, e) in runs {
        let run = s as usize..e as usize;
        let zs = match z {
            Some(zs) => zs,
            None if policy.needs_z() => return Err(Error::MissingZ),
            None => &[],
        };
        let rep = run.start + policy.representative(run.len(), |k| zs[ids[run.start + k] as usize]);
        ids.swap(run.start, rep);
        for p in run.start + 1..run.end {
            removed.push(p as u32);
            merged.push((ids[p], ids[run.start]));
        }
    }
    removed.sort_unstable();
    Ok(Merged { removed, merged })
}

/// What an engine made, in working ids.
struct Grown {
    triangles: Vec<u32>,
    halfedges: Vec<u32>,
    counters: GrowthCounters,
    /// Bytes of the index and engine structures at their peak.
    engine_bytes: usize,
    parallel: Option<ParallelStats>,
    made_by: MadeBy,
}

/// Step 2: the engine the options choose. Broken invariants name working ids (the caller maps
/// them to input indices).
fn grow(
    work: &Working,
    input: EngineInput,
    options: &RunOptions<'_>,
    seed: Option<(u32, u32)>,
    threads: usize,
    preds: &mut Predicates,
) -> Result<Grown, Error> {
    // Every point a strict hull corner (points on one circle): Chew's expected-linear
    // algorithm instead of a growth search that would be quadratic (crate::convex); past its
    // work budget, the engines below.
    let convex = if options.algorithm == Algorithm::Growth
        && seed.is_none()
        && crate::convex::is_strictly_convex(&work.coords, &work.hull, preds)
    {
        grow_convex(work, preds)?
    } else {
        None
    };
    let grown = match (convex, options.algorithm) {
        (Some(grown), _) => grown,
        (None, Algorithm::Growth) if threads > 1 => {
            grow_tiles(work, input, options, threads, preds)?
        }
        (None, Algorithm::Growth) => grow_one_thread(work, input, seed, options.control, preds)?,
        (None, paper_algorithm) => {
            drop(input);
            return grow_paper(work, paper_algorithm, options.control);
        }
    };
    count_check(options.algorithm, grown.triangles.len() / 3, work.expected)?;
    Ok(grown)
}

/// Points in strictly convex position: [`crate::convex`] (one thread, expected linear);
/// `None` past its work budget.
fn grow_convex(work: &Working, preds: &mut Predicates) -> Result<Option<Grown>, Error> {
    let made =
        crate::convex::triangulate(&work.coords, &work.hull, preds).map_err(|invariant| {
            Error::Internal {
                algorithm: Algorithm::Growth,
                invariant,
            }
        })?;
    let Some((triangles, halfedges)) = made else {
        return Ok(None);
    };
    // Its working lists: 20 B a point beside the output.
    let engine_bytes = 20 * work.coords.len();
    Ok(Some(Grown {
        triangles,
        halfedges,
        counters: GrowthCounters::default(),
        engine_bytes,
        parallel: None,
        made_by: MadeBy::Convex,
    }))
}

/// The production engine on one thread, from the hull or from a seed edge; a hull run that
/// exceeds its work budget is finished by the second engine ([`crate::fallback`]).
fn grow_one_thread(
    work: &Working,
    input: EngineInput,
    seed: Option<(u32, u32)>,
    control: &dyn Control,
    preds: &mut Predicates,
) -> Result<Grown, Error> {
    let coords = &work.coords;
    let index_bytes = input.index.heap_bytes();
    let mut engine = Engine::new(Setup {
        pts: coords,
        index: input.index,
        hull: &work.hull,
        limit: work.expected,
        triangles: input.buffer,
        halfedges: Vec::new(),
    });
    match seed {
        None => {
            if crate::fallback::accepts(coords) {
                engine.set_budget(crate::fallback::budget(coords.len()));
                engine.set_rate(crate::fallback::RATE, crate::fallback::RATE_FLOOR);
            }
            engine.run(control)?;
        }
        Some((a, b)) => grow_from_seed(&mut engine, work, a, b, control, preds)?,
    }
    let engine_bytes = engine.heap_bytes().max(index_bytes);
    let over_budget = engine.over_budget();
    let (mut triangles, mut halfedges, counters) = engine.into_output();
    if over_budget {
        // A shape where exact growth is quadratic (crate::fallback): the second engine.
        (triangles, halfedges) = crate::fallback::triangulate(coords, work.expected, preds)
            .map_err(|f| f.into_error(work.expected))?;
    }
    Ok(Grown {
        triangles,
        halfedges,
        counters,
        engine_bytes,
        parallel: None,
        made_by: MadeBy::growth_unless(over_budget),
    })
}

/// Grows from the Delaunay edge between input points `a` and `b`, after checking that it is
/// one ([`Error::InvalidSeed`] otherwise).
fn grow_from_seed(
    engine: &mut Engine<'_>,
    work: &Working,
    a: u32,
    b: u32,
    control: &dyn Control,
    preds: &mut Predicates,
) -> Result<(), Error> {
    let rep = |v: u32| work.merged.iter().find(|m| m.0 == v).map_or(v, |m| m.1);
    let (a, b) = (rep(a), rep(b));
    let find = |v: u32| work.ids.iter().position(|&i| i == v).map(|p| p as u32);
    let (Some(wa), Some(wb)) = (find(a), find(b)) else {
        return Err(Error::InvalidSeed { a, b });
    };
    // A point on the open segment makes it a non-edge that the engine's incircle check cannot
    // see (the point is on neither side; issue 13).
    let coords = &work.coords;
    let (pa, pb) = (coords[wa as usize], coords[wb as usize]);
    let through = coords
        .iter()
        .any(|&c| crate::predicates::on_open_segment(preds, pa, pb, c));
    if wa == wb || through || !engine.is_delaunay_edge(wa, wb) {
        return Err(Error::InvalidSeed { a, b });
    }
    engine.seed_edge(wa, wb)?;
    engine.grow(control)
}

/// The multi-core engine: tiles with halos, then one final pass; a run where a tile or the
/// final pass exceeds its work budget is finished by the second engine ([`crate::fallback`]),
/// as on one thread.
fn grow_tiles(
    work: &Working,
    input: EngineInput,
    options: &RunOptions<'_>,
    threads: usize,
    preds: &mut Predicates,
) -> Result<Grown, Error> {
    let engine_bytes = input.index.heap_bytes();
    let coords = &work.coords;
    let mut out = crate::parallel::triangulate(
        &work.coords,
        input.index,
        &work.hull,
        work.expected,
        crate::parallel::Split {
            threads,
            tiles_per_thread: options.tiles_per_thread,
            halo_spacings: options.halo,
            budgeted: crate::fallback::accepts(coords),
        },
        options.control,
        input.buffer,
    )?;
    if out.over_budget {
        // A shape where exact growth is quadratic (crate::fallback): the second engine (the
        // incomplete mesh is freed first).
        drop((
            std::mem::take(&mut out.triangles),
            std::mem::take(&mut out.halfedges),
        ));
        (out.triangles, out.halfedges) = crate::fallback::triangulate(coords, work.expected, preds)
            .map_err(|f| f.into_error(work.expected))?;
        // Every output triangle comes from the pass after the tiles (here the second engine).
        out.stats.tile_triangles = 0;
        out.stats.final_pass_triangles = out.triangles.len() / 3;
    }
    Ok(Grown {
        triangles: out.triangles,
        halfedges: out.halfedges,
        counters: out.counters,
        engine_bytes,
        parallel: Some(out.stats),
        made_by: MadeBy::growth_unless(out.over_budget),
    })
}

/// One of the paper's algorithms (brute force; they check their own result).
fn grow_paper(work: &Working, algorithm: Algorithm, control: &dyn Control) -> Result<Grown, Error> {
    let variant = match algorithm {
        Algorithm::PaperA => paper::Variant::A,
        Algorithm::PaperB => paper::Variant::B,
        _ => paper::Variant::C,
    };
    let out = paper::run(variant, &work.coords, &work.hull, work.expected, control)?;
    Ok(Grown {
        triangles: out.triangles,
        halfedges: out.halfedges,
        counters: out.counters,
        engine_bytes: 0,
        parallel: None,
        made_by: MadeBy::Growth,
    })
}

/// The count check every growth run ends with: more triangles than `2V − H − 2` is
/// [`Error::TriangleLimit`] (the engines stop there themselves), fewer is [`Error::Internal`].
fn count_check(algorithm: Algorithm, made: usize, expected: usize) -> Result<(), Error> {
    if made > expected {
        return Err(Error::TriangleLimit { limit: expected });
    }
    if made < expected {
        return Err(Error::Internal {
            algorithm,
            invariant: Invariant::TooFewTriangles { made, expected },
        });
    }
    Ok(())
}

/// Builds with debug assertions (and the test suite, through the `self-check` feature) validate
/// every result exactly before returning it: a wrong mesh is a bug, reported as
/// [`Error::Internal`], never returned.
#[cfg(any(debug_assertions, feature = "self-check"))]
fn self_check(coords: &[Point], triangles: &[u32], algorithm: Algorithm) -> Result<(), Error> {
    let report = crate::check::check_flat(coords, triangles);
    if !report.is_valid() {
        return Err(Error::Internal {
            algorithm,
            invariant: Invariant::NotDelaunay {
                problems: report.problems.len(),
            },
        });
    }
    Ok(())
}

/// Release builds without the `self-check` feature trust the engines' own checks.
#[cfg(not(any(debug_assertions, feature = "self-check")))]
fn self_check(_: &[Point], _: &[u32], _: Algorithm) -> Result<(), Error> {
    Ok(())
}

/// Step 3: the output in input indices, `vertex_of`, and the statistics.
fn finish(
    work: Working,
    grown: Grown,
    algorithm: Algorithm,
    preds: Predicates,
    constrained: Vec<bool>,
) -> Triangulation {
    let ended = Instant::now();
    let Working {
        coords,
        ids,
        merged,
        hull,
        input_points,
        scale_exponent,
        started,
        indexed,
        hulled,
        ..
    } = work;
    let vertices = coords.len();
    drop(coords);
    let Grown {
        mut triangles,
        mut halfedges,
        counters,
        engine_bytes,
        parallel,
        made_by,
    } = grown;
    for v in triangles.iter_mut() {
        *v = ids[*v as usize];
    }
    let hull: Vec<u32> = hull.iter().map(|&v| ids[v as usize]).collect();
    drop(ids);
    let mut vertex_of: Vec<u32> = (0..input_points as u32).collect();
    for &(dup, rep) in &merged {
        vertex_of[dup as usize] = rep;
    }
    triangles.shrink_to_fit();
    halfedges.shrink_to_fit();
    let mut stats = Stats {
        algorithm,
        made_by,
        input_points,
        vertices,
        duplicates: merged.len(),
        hull_vertices: hull.len(),
        triangles: triangles.len() / 3,
        predicates: preds.counts,
        scale_exponent,
        engine_bytes,
        parallel,
        ..Stats::default()
    };
    record_counters(&mut stats, &counters);
    stats.seconds = PhaseTimes {
        index: (indexed - started).as_secs_f64(),
        hull: (hulled - indexed).as_secs_f64(),
        growth: (ended - hulled).as_secs_f64(),
        output: ended.elapsed().as_secs_f64(),
    };
    Triangulation {
        triangles,
        halfedges,
        hull,
        vertex_of,
        constrained,
        stats,
        ..Triangulation::default()
    }
}

/// The one place the engines' counters are copied into [`Stats`] (the predicate counts are
/// added to those of the hull and the seed check).
fn record_counters(stats: &mut Stats, c: &GrowthCounters) {
    stats.pending_peak = c.pending_peak;
    stats.points_evaluated = c.points_evaluated;
    stats.cells_visited = c.cells_visited;
    stats.cells_bounded = c.cells_bounded;
    stats.searches = c.searches;
    stats.search_rounds = c.search_rounds;
    stats.closed_points = c.closed_points;
    stats.predicates.add(&c.predicates);
}
