//! Multi-core growth: tiles with halos in parallel, then one growth over the rest.
//!
//! 1. The domain is split into a grid of tiles with half-open bounds computed once.
//! 2. Each tile, in parallel, loads every point of its tile grown by a halo (from the global
//!    index), triangulates them, and keeps the triangles that are **final** (closed circumdisk,
//!    clipped to the domain, inside the loaded box: see [`crate::region`]) and **owned** by the
//!    tile: the tile holding the triangle's lexicographically smallest vertex. Final triangles
//!    are triangles of the full triangulation and each has exactly one owner, so the union of
//!    the kept triangles is a duplicate-free subset of the result.
//! 3. The rest is grown by the ordinary engine over the full index, starting from the kept
//!    triangles: their twin-less non-hull edges are pending, points with complete fans are
//!    closed (enlarging halos alone may never finish long hull slivers; this pass always does).
//!
//! The perturbed Delaunay triangulation is unique, so the result is the same triangle set as
//! the single-threaded run for every thread count and tile size.
//!
//! **Work budget.** On the shapes where exact growth is quadratic (points on one circle,
//! nearly collinear hull runs: [`crate::fallback`]) a tile's growth is quadratic in its points
//! and the final pass in all of them. With [`Split::budgeted`], each tile's growth gets
//! [`crate::fallback::tile_budget`] of its loaded points and the final pass
//! [`crate::fallback::budget`]`(n)`; the first tile past its budget stops the others (a shared
//! flag, seen after their next triangle) and no further tile starts, and the output says
//! [`ParallelOutput::over_budget`]: the caller then triangulates the whole set with the second
//! engine. The work spent before giving way is at most the sum of those budgets (plus one
//! search per run), linear in `n`. Loading, keeping and stitching are linear in the loaded
//! points and the kept triangles whatever the shape.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use crate::error::Error;
use crate::finality::final_triangle;
use crate::geometry::Rect;
use crate::growth::{Engine, GrowthCounters, Setup};
use crate::hull::convex_hull;
use crate::index::{CellVisitor, GridIndex};
use crate::mesh::{next_halfedge, TwinMap, NONE};
use crate::predicates::{lex_less, Point, Predicates};
use crate::stats::ParallelStats;
use crate::Control;

/// How to split the work.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Split {
    /// Worker threads.
    pub threads: usize,
    /// Tiles per thread.
    pub tiles_per_thread: usize,
    /// Halo width in mean point spacings.
    pub halo_spacings: f64,
    /// Give the tiles and the final pass work budgets (see the module notes); only when the
    /// second engine can take the points ([`crate::fallback::accepts`]).
    pub budgeted: bool,
}

/// Tile layout: `nx × ny` tiles over the domain, half-open except at the far edges.
struct Tiles {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Tiles {
    /// About `count` tiles of about square shape over `domain`.
    fn new(domain: Rect, count: usize) -> Tiles {
        let w = domain.width().max(f64::MIN_POSITIVE);
        let h = domain.height().max(f64::MIN_POSITIVE);
        let nx = ((count as f64 * w / h).sqrt().round() as usize).clamp(1, count.max(1));
        let ny = count.div_ceil(nx).max(1);
        let edges = |lo: f64, hi: f64, k: usize| -> Vec<f64> {
            (0..=k)
                .map(|i| {
                    if i == k {
                        hi
                    } else {
                        lo + (hi - lo) * (i as f64 / k as f64)
                    }
                })
                .collect()
        };
        Tiles {
            x: edges(domain.min[0], domain.max[0], nx),
            y: edges(domain.min[1], domain.max[1], ny),
        }
    }

    fn nx(&self) -> usize {
        self.x.len() - 1
    }

    fn count(&self) -> usize {
        self.nx() * (self.y.len() - 1)
    }

    /// The tile holding `p`: `x[i] ≤ px < x[i+1]` (the last tile also takes `px = x[nx]`).
    fn of(&self, p: Point) -> usize {
        let find = |edges: &[f64], v: f64| edges[1..edges.len() - 1].partition_point(|&e| e <= v);
        find(&self.y, p[1]) * self.nx() + find(&self.x, p[0])
    }

    fn bounds(&self, t: usize) -> Rect {
        let (i, j) = (t % self.nx(), t / self.nx());
        Rect::new([self.x[i], self.y[j]], [self.x[i + 1], self.y[j + 1]])
    }
}

/// Collects the ids of all points inside a closed box.
struct Gather<'a> {
    pts: &'a [Point],
    b: Rect,
    ids: Vec<u32>,
}

impl CellVisitor for Gather<'_> {
    fn may_meet(&self, c: &Rect) -> bool {
        c.meets(&self.b)
    }
    fn scan(&mut self, start: u32, end: u32) {
        for i in start..end {
            if self.b.contains(self.pts[i as usize]) {
                self.ids.push(i);
            }
        }
    }
}

/// Progress over all tiles, reported to the caller's control.
struct SharedProgress<'c> {
    inner: &'c dyn Control,
    done: AtomicU64,
    total: u64,
}

/// The control a tile's engine sees: adds its progress to the shared count.
struct TileControl<'s, 'c> {
    shared: &'s SharedProgress<'c>,
    last: AtomicU64,
}

impl Control for TileControl<'_, '_> {
    fn keep_going(&self, done: u64, _total: u64) -> bool {
        let step = done.saturating_sub(self.last.swap(done, Ordering::Relaxed));
        let all = self.shared.done.fetch_add(step, Ordering::Relaxed) + step;
        self.shared
            .inner
            .keep_going(all.min(self.shared.total), self.shared.total)
    }
}

/// Tile outputs committed in tile order into the final arrays.
struct Merge {
    next: usize,
    waiting: BTreeMap<usize, Result<TileOutput, Error>>,
    seeds: Vec<u32>,
    halfedges: Vec<u32>,
    /// Open half-edges (no twin inside their tile) by directed edge, to meet across tiles.
    open: TwinMap,
    counters: GrowthCounters,
    loaded: usize,
    made: usize,
    error: Option<Error>,
    /// Tile seconds: preparation, growth, keeping, hand-over.
    seconds: [f64; 4],
    /// Emptied output arrays of committed tiles (a tile's own triangle and half-edge arrays,
    /// compacted to what it kept), for the workers' next tiles (at most `spare_max`, one per
    /// worker: more would only hold memory).
    spare: Vec<(Vec<u32>, Vec<u32>)>,
    spare_max: usize,
}

impl Merge {
    fn commit_ready(&mut self) {
        while let Some(out) = self.waiting.remove(&self.next) {
            self.next += 1;
            let out = match out {
                Ok(out) => out,
                Err(e) => {
                    self.error.get_or_insert(e);
                    self.waiting.clear();
                    return;
                }
            };
            let base = self.seeds.len() as u32;
            self.seeds.extend_from_slice(&out.kept);
            self.halfedges.extend(
                out.twins
                    .iter()
                    .map(|&f| if f == NONE { NONE } else { base + f }),
            );
            for (k, &f) in out.twins.iter().enumerate() {
                if f != NONE {
                    continue;
                }
                let e = base + k as u32;
                let u = self.seeds[e as usize];
                let v = self.seeds[next_halfedge(e) as usize];
                if let Some(g) = self.open.meet(e, u, v) {
                    self.halfedges[e as usize] = g;
                    self.halfedges[g as usize] = e;
                }
            }
            let (mut kept, mut twins) = (out.kept, out.twins);
            if self.spare.len() < self.spare_max {
                kept.clear();
                twins.clear();
                self.spare.push((kept, twins));
            }
            self.loaded += out.loaded;
            self.made += out.made;
            for k in 0..3 {
                self.seconds[k] += out.seconds[k];
            }
            self.counters.add_work(&out.counters);
        }
    }
}

/// Arrays a worker reuses from one tile to the next. Fresh arrays of this size come straight
/// from the system and are page-faulted in again for every tile; reused ones are not.
#[derive(Default)]
struct TileBuffers {
    ids: Vec<u32>,
    coords: Vec<Point>,
    /// Scratch of the tile's index build, then the tile engine's output triangles; handed
    /// over as the tile's kept triangles and their twins (compacted in place), and replaced by
    /// the arrays of a committed tile.
    triangles: Vec<u32>,
    halfedges: Vec<u32>,
    slot: Vec<u32>,
}

/// What one tile produced.
struct TileOutput {
    /// Kept triangles (global working ids, 3 per triangle).
    kept: Vec<u32>,
    /// Twin of each kept half-edge among this tile's kept half-edges, or `NONE`.
    twins: Vec<u32>,
    loaded: usize,
    made: usize,
    counters: GrowthCounters,
    /// The tile's growth stopped at its work budget (or because another tile's did): it kept
    /// nothing.
    over_budget: bool,
    /// Seconds of preparation, growth and keeping.
    seconds: [f64; 3],
}

/// What the multi-core engine returns: triangles and half-edges in working ids, the engine
/// counters, and how the work was split.
pub(crate) struct ParallelOutput {
    pub triangles: Vec<u32>,
    pub halfedges: Vec<u32>,
    pub counters: GrowthCounters,
    pub stats: ParallelStats,
    /// A tile or the final pass exceeded its work budget: `triangles` and `halfedges` are
    /// incomplete and the caller must triangulate the points another way.
    pub over_budget: bool,
}

/// Triangulates the working points (distinct, in index order) on `split.threads` threads:
/// the tiles in parallel, then the final pass. `hull` and `expected` are those of the whole
/// set; `seeds` is a lent array that becomes the output triangles.
pub(crate) fn triangulate(
    pts: &[Point],
    index: GridIndex,
    hull: &[u32],
    expected: usize,
    split: Split,
    control: &dyn Control,
    seeds: Vec<u32>,
) -> Result<ParallelOutput, Error> {
    let n = pts.len();
    let domain = index.root_box();
    let tile_count = (split.threads * split.tiles_per_thread).clamp(1, (n / 16).max(1));
    let tiles = Tiles::new(domain, tile_count);
    // Halo: a few mean point spacings of the whole set.
    let area = (domain.width() * domain.height()).max(f64::MIN_POSITIVE);
    let spacing = (area / n as f64).sqrt();
    let mut stats = ParallelStats {
        threads: split.threads,
        tiles: tiles.count(),
        ..ParallelStats::default()
    };
    let stop = AtomicBool::new(false);
    let context = TileContext {
        pts,
        index: &index,
        tiles: &tiles,
        domain,
        halo: split.halo_spacings * spacing,
        budgeted: split.budgeted,
        stop: &stop,
    };
    let t0 = Instant::now();
    let merged = context.run_all(split.threads, expected, control, seeds)?;
    stats.tile_seconds = t0.elapsed().as_secs_f64();
    let tiles_over_budget = stop.load(Ordering::Relaxed);
    let t1 = Instant::now();
    let Merge {
        seeds,
        halfedges,
        mut counters,
        loaded,
        made,
        seconds,
        spare,
        open,
        ..
    } = merged;
    // Freed before the final pass allocates its own arrays (a partly moved value would keep
    // them to the end of the call).
    drop((spare, open));
    [
        stats.tile_prep_seconds,
        stats.tile_growth_seconds,
        stats.tile_keep_seconds,
        stats.tile_merge_seconds,
    ] = seconds;
    stats.loaded_points = loaded;
    stats.tile_triangles_made = made;
    stats.tile_triangles = seeds.len() / 3;
    if tiles_over_budget {
        return Ok(ParallelOutput {
            triangles: seeds,
            halfedges,
            counters,
            stats,
            over_budget: true,
        });
    }
    let mut engine = Engine::with_mesh(Setup {
        pts,
        index,
        hull,
        limit: expected,
        triangles: seeds,
        halfedges,
    })?;
    stats.stitch_seconds = t1.elapsed().as_secs_f64();
    if split.budgeted {
        engine.set_budget(crate::fallback::budget(n));
    }

    let t2 = Instant::now();
    if stats.tile_triangles == 0 {
        // Nothing was final anywhere (for example points on one circle): grow it all.
        engine.run(control)?;
    } else {
        engine.grow(control)?;
    }
    stats.final_pass_seconds = t2.elapsed().as_secs_f64();
    let over_budget = engine.over_budget();
    let (triangles, halfedges, c) = engine.into_output();
    stats.final_pass_triangles = triangles.len() / 3 - stats.tile_triangles;
    counters.add_work(&c);
    counters.closed_points = c.closed_points;
    Ok(ParallelOutput {
        triangles,
        halfedges,
        counters,
        stats,
        over_budget,
    })
}

/// What every tile shares.
struct TileContext<'a> {
    /// The working points of the whole set and their index.
    pts: &'a [Point],
    index: &'a GridIndex,
    tiles: &'a Tiles,
    /// The whole set's box.
    domain: Rect,
    /// Halo width (coordinate units).
    halo: f64,
    /// Tiles grow within [`crate::fallback::tile_budget`].
    budgeted: bool,
    /// Set by the first tile past its budget: the others stop, and no tile starts.
    stop: &'a AtomicBool,
}

/// A tile's own triangulation, in its local ids.
struct TileMesh {
    triangles: Vec<u32>,
    halfedges: Vec<u32>,
    counters: GrowthCounters,
    /// The growth stopped at its budget (or at the shared stop flag): the mesh is incomplete.
    over_budget: bool,
    /// When the tile's index and hull were ready.
    growth_began: Instant,
}

impl TileContext<'_> {
    /// Runs every tile on `threads` workers of the caller's rayon pool (the pipeline installs
    /// one with that many threads) and returns the merge of their kept triangles.
    fn run_all(
        &self,
        threads: usize,
        expected: usize,
        control: &dyn Control,
        mut seeds: Vec<u32>,
    ) -> Result<Merge, Error> {
        seeds.clear();
        seeds.reserve(3 * expected);
        let progress = SharedProgress {
            inner: control,
            done: AtomicU64::new(0),
            total: expected as u64,
        };
        // Workers take tiles in order and hand finished ones to `Merge`, which commits them
        // strictly in tile order (so the output order does not depend on timing) as soon as all
        // earlier tiles are in: finished tiles wait only for earlier ones, so at most about one
        // tile per thread is held at a time, and merging overlaps the other workers' growth.
        let merge = Mutex::new(Merge {
            next: 0,
            waiting: BTreeMap::new(),
            seeds,
            halfedges: Vec::with_capacity(3 * expected),
            open: TwinMap::default(),
            counters: GrowthCounters::default(),
            loaded: 0,
            made: 0,
            error: None,
            seconds: [0.0; 4],
            spare: Vec::new(),
            spare_max: threads,
        });
        let next_tile = AtomicUsize::new(0);
        rayon::scope(|scope| {
            for _ in 0..threads {
                scope.spawn(|_| self.worker(&next_tile, &progress, &merge));
            }
        });
        let mut m = merge.into_inner().unwrap_or_else(|e| e.into_inner());
        match m.error.take() {
            Some(e) => Err(e),
            None => Ok(m),
        }
    }

    /// One worker: takes the next tile until none is left (or a tile failed).
    fn worker(&self, next_tile: &AtomicUsize, progress: &SharedProgress<'_>, merge: &Mutex<Merge>) {
        let mut buffers = TileBuffers::default();
        loop {
            if self.stop.load(Ordering::Relaxed) {
                break;
            }
            let t = next_tile.fetch_add(1, Ordering::Relaxed);
            if t >= self.tiles.count() {
                break;
            }
            let tile_control = TileControl {
                shared: progress,
                last: AtomicU64::new(0),
            };
            let out = self.work(t, &tile_control, &mut buffers);
            if out.as_ref().is_ok_and(|o| o.over_budget) {
                self.stop.store(true, Ordering::Relaxed);
            }
            let handover = Instant::now();
            let mut m = merge.lock().unwrap_or_else(|e| e.into_inner());
            if m.error.is_some() {
                break;
            }
            m.waiting.insert(t, out);
            m.commit_ready();
            if buffers.triangles.capacity() == 0 {
                if let Some((triangles, halfedges)) = m.spare.pop() {
                    (buffers.triangles, buffers.halfedges) = (triangles, halfedges);
                }
            }
            m.seconds[3] += handover.elapsed().as_secs_f64();
        }
    }

    /// Tile `t`: loads its points with the halo, triangulates them, keeps the final triangles
    /// it owns.
    fn work(
        &self,
        t: usize,
        control: &dyn Control,
        buffers: &mut TileBuffers,
    ) -> Result<TileOutput, Error> {
        let started = Instant::now();
        let own = self.tiles.bounds(t);
        let loaded_box = own.grown(self.halo, self.halo).intersection(self.domain);
        let mut gather = Gather {
            pts: self.pts,
            b: loaded_box,
            ids: std::mem::take(&mut buffers.ids),
        };
        gather.ids.clear();
        self.index.visit(&loaded_box, &mut gather);
        let mut ids = gather.ids;
        let loaded = ids.len();
        let mut coords = std::mem::take(&mut buffers.coords);
        coords.clear();
        coords.extend(ids.iter().map(|&i| self.pts[i as usize]));
        let budget = self.budgeted.then(|| {
            (
                crate::fallback::tile_budget(loaded, self.pts.len()),
                self.stop,
            )
        });
        let mesh = grow_tile(&mut coords, &mut ids, buffers, budget, control);
        let keeping = Instant::now();
        let mut out = TileOutput {
            kept: Vec::new(),
            twins: Vec::new(),
            loaded,
            made: 0,
            counters: GrowthCounters::default(),
            over_budget: false,
            seconds: [0.0; 3],
        };
        // Preparation (loading, the tile's index and hull) until its growth began.
        let mut grown = keeping;
        if let Some(mesh) = mesh? {
            grown = mesh.growth_began;
            out.counters = mesh.counters;
            out.over_budget = mesh.over_budget;
            if mesh.over_budget {
                // An incomplete mesh: its triangles may not be final. The run gives way.
                (buffers.triangles, buffers.halfedges) = (mesh.triangles, mesh.halfedges);
            } else {
                out.made = mesh.triangles.len() / 3;
                (out.kept, out.twins) = self.keep(t, &loaded_box, &coords, &ids, mesh, buffers);
            }
        }
        (buffers.ids, buffers.coords) = (ids, coords);
        out.seconds = [
            (grown - started).as_secs_f64(),
            (keeping - grown).as_secs_f64(),
            keeping.elapsed().as_secs_f64(),
        ];
        Ok(out)
    }

    /// The final triangles of tile `t`'s mesh that it owns, in global working ids, and their
    /// twins among themselves: the mesh's own two arrays, compacted in place (kept triangle
    /// `k` is at most local triangle `t ≥ k`, so each write lands where nothing is read any
    /// more), so the tile needs no second pair of arrays.
    fn keep(
        &self,
        t: usize,
        loaded_box: &Rect,
        coords: &[Point],
        ids: &[u32],
        mesh: TileMesh,
        buffers: &mut TileBuffers,
    ) -> (Vec<u32>, Vec<u32>) {
        let TileMesh {
            triangles: mut kept,
            halfedges: mut twins,
            ..
        } = mesh;
        let made = kept.len() / 3;
        // Kept triangles, renumbered densely; `slot[t]` is the new number of local triangle t.
        let mut slot = std::mem::take(&mut buffers.slot);
        slot.clear();
        slot.resize(made, NONE);
        let mut count = 0usize;
        for t_local in 0..made {
            let tri = [
                kept[3 * t_local],
                kept[3 * t_local + 1],
                kept[3 * t_local + 2],
            ];
            let (a, b, c) = (
                coords[tri[0] as usize],
                coords[tri[1] as usize],
                coords[tri[2] as usize],
            );
            let mut low = a;
            for q in [b, c] {
                if lex_less(q, low) {
                    low = q;
                }
            }
            if self.tiles.of(low) != t {
                continue;
            }
            if final_triangle(a, b, c, loaded_box, &self.domain) {
                slot[t_local] = count as u32;
                for k in 0..3 {
                    kept[3 * count + k] = ids[tri[k] as usize];
                }
                count += 1;
            }
        }
        kept.truncate(3 * count);
        // The same order for the twins: new ≤ t_local, and the three half-edges of t_local are
        // read before the slots 3·new.. are written.
        for t_local in 0..made {
            let new = slot[t_local];
            if new == NONE {
                continue;
            }
            let f3 = [
                twins[3 * t_local],
                twins[3 * t_local + 1],
                twins[3 * t_local + 2],
            ];
            for (k, f) in f3.into_iter().enumerate() {
                twins[(3 * new) as usize + k] = if f != NONE && slot[(f / 3) as usize] != NONE {
                    3 * slot[(f / 3) as usize] + f % 3
                } else {
                    NONE
                };
            }
        }
        twins.truncate(3 * count);
        buffers.slot = slot;
        (kept, twins)
    }
}

/// Triangulates a tile's loaded points (`coords`, with their global working ids `ids`; both
/// are reordered by the tile's own index): `None` when they have no triangle (fewer than three,
/// or collinear: the final pass covers them). `budget`: the growth's work budget and the flag
/// that stops it early. A broken invariant names global working ids.
fn grow_tile(
    coords: &mut Vec<Point>,
    ids: &mut [u32],
    buffers: &mut TileBuffers,
    budget: Option<(u64, &AtomicBool)>,
    control: &dyn Control,
) -> Result<Option<TileMesh>, Error> {
    if coords.len() < 3 {
        return Ok(None);
    }
    let bbox = Rect::of_points(coords);
    let mut buffer = std::mem::take(&mut buffers.triangles);
    let built = GridIndex::build(coords, ids, bbox, &mut buffer);
    let local_index = built.index;
    let mut preds = Predicates::default();
    let hull = match convex_hull(coords, &local_index, &mut preds) {
        Ok(h) => h,
        // A tile whose points are collinear contributes nothing; the final pass covers it.
        Err(Error::AllCollinear { .. }) | Err(Error::TooFewPoints { .. }) => {
            buffers.triangles = buffer;
            return Ok(None);
        }
        Err(e) => return Err(e),
    };
    let mut engine = Engine::new(Setup {
        pts: coords,
        index: local_index,
        hull: &hull,
        limit: 2 * coords.len() - hull.len() - 2,
        triangles: buffer,
        halfedges: std::mem::take(&mut buffers.halfedges),
    });
    if let Some((work, stop)) = budget {
        engine.set_budget(work);
        engine.set_stop(stop);
    }
    let growth_began = Instant::now();
    engine
        .run(control)
        .map_err(|e| e.map_points(|v| ids[v as usize]))?;
    let over_budget = engine.over_budget();
    let (triangles, halfedges, counters) = engine.into_output();
    Ok(Some(TileMesh {
        triangles,
        halfedges,
        counters,
        over_budget,
        growth_began,
    }))
}
