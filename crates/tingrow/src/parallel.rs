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

use rustc_hash::FxHashMap;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::Instant;

use crate::error::Error;
use crate::growth::{Discipline, Engine, GrowthCounters};
use crate::hull::convex_hull;
use crate::index::{CellVisitor, GridIndex, NONE};
use crate::predicates::{lex_less, Point, Predicates};
use crate::region::final_triangle;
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
}

/// Tile layout: `nx × ny` tiles over the domain, half-open except at the far edges.
struct Tiles {
    x: Vec<f64>,
    y: Vec<f64>,
}

impl Tiles {
    fn new(domain: [f64; 4], n: usize, count: usize) -> Tiles {
        let w = (domain[2] - domain[0]).max(f64::MIN_POSITIVE);
        let h = (domain[3] - domain[1]).max(f64::MIN_POSITIVE);
        let nx = ((count as f64 * w / h).sqrt().round() as usize).clamp(1, count.max(1));
        let ny = count.div_ceil(nx).max(1);
        let _ = n;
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
            x: edges(domain[0], domain[2], nx),
            y: edges(domain[1], domain[3], ny),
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

    fn bounds(&self, t: usize) -> [f64; 4] {
        let (i, j) = (t % self.nx(), t / self.nx());
        [self.x[i], self.y[j], self.x[i + 1], self.y[j + 1]]
    }
}

/// Collects the ids of all points inside a closed box.
struct Gather<'a> {
    pts: &'a [Point],
    b: [f64; 4],
    ids: Vec<u32>,
}

impl CellVisitor for Gather<'_> {
    fn may_meet(&self, c: &[f64; 4]) -> bool {
        c[0] <= self.b[2] && c[2] >= self.b[0] && c[1] <= self.b[3] && c[3] >= self.b[1]
    }
    fn scan(&mut self, start: u32, end: u32) {
        for i in start..end {
            let p = self.pts[i as usize];
            if p[0] >= self.b[0] && p[0] <= self.b[2] && p[1] >= self.b[1] && p[1] <= self.b[3] {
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
    open: FxHashMap<u64, u32>,
    counters: GrowthCounters,
    loaded: usize,
    made: usize,
    error: Option<Error>,
    /// Tile seconds: preparation, growth, keeping, hand-over.
    seconds: [f64; 4],
    /// Emptied output arrays of committed tiles, for the workers to reuse (at most
    /// `spare_max`, one per worker: more would only hold memory).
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
                let v = self.seeds[crate::growth::next_halfedge(e) as usize];
                match self.open.remove(&(((v as u64) << 32) | u as u64)) {
                    Some(g) => {
                        self.halfedges[e as usize] = g;
                        self.halfedges[g as usize] = e;
                    }
                    None => {
                        self.open.insert(((u as u64) << 32) | v as u64, e);
                    }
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
            let c = &out.counters;
            self.counters.points_evaluated += c.points_evaluated;
            self.counters.cells_visited += c.cells_visited;
            self.counters.searches += c.searches;
            self.counters.search_rounds += c.search_rounds;
            self.counters.predicates.add(&c.predicates);
            self.counters.pending_peak = self.counters.pending_peak.max(c.pending_peak);
        }
    }
}

/// Arrays a worker reuses from one tile to the next. Fresh arrays of this size come straight
/// from the system and are page-faulted in again for every tile; reused ones are not.
#[derive(Default)]
struct TileBuffers {
    ids: Vec<u32>,
    coords: Vec<Point>,
    /// Scratch of the tile's index build, then the tile engine's output triangles.
    triangles: Vec<u32>,
    halfedges: Vec<u32>,
    slot: Vec<u32>,
    /// Output arrays of a committed tile, for the next tile's kept triangles and twins.
    kept: Vec<u32>,
    twins: Vec<u32>,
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
    /// Seconds of preparation, growth and keeping.
    seconds: [f64; 3],
}

/// Triangulates the working points (distinct, in index order) on `threads` threads.
/// `hull` and `expected` are those of the whole set. Returns triangles and half-edges in working
/// ids, the engine counters, and the split statistics.
pub(crate) fn triangulate(
    pts: &[Point],
    index: GridIndex,
    hull: &[u32],
    expected: usize,
    split: Split,
    control: &dyn Control,
    mut seeds: Vec<u32>,
) -> Result<(Vec<u32>, Vec<u32>, GrowthCounters, ParallelStats), Error> {
    let Split {
        threads,
        tiles_per_thread,
        halo_spacings,
    } = split;
    let n = pts.len();
    let domain = index.root_box();
    let tile_count = (threads * tiles_per_thread).clamp(1, (n / 16).max(1));
    let tiles = Tiles::new(domain, n, tile_count);
    // Halo: a few mean point spacings of the tile's own density (at least of the domain's).
    let area = ((domain[2] - domain[0]) * (domain[3] - domain[1])).max(f64::MIN_POSITIVE);
    let spacing = (area / n as f64).sqrt();
    let mut stats = ParallelStats {
        threads,
        tiles: tiles.count(),
        ..ParallelStats::default()
    };

    let t0 = Instant::now();
    // Runs on the caller's rayon pool (the pipeline installs one with `threads` threads).
    seeds.clear();
    seeds.reserve(3 * expected);
    let halfedges: Vec<u32> = Vec::with_capacity(3 * expected);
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
        halfedges,
        open: FxHashMap::default(),
        counters: GrowthCounters::default(),
        loaded: 0,
        made: 0,
        error: None,
        seconds: [0.0; 4],
        spare: Vec::new(),
        spare_max: threads,
    });
    let next_tile = AtomicUsize::new(0);
    let halo = halo_spacings * spacing;
    rayon::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|_| {
                let mut buffers = TileBuffers::default();
                loop {
                    let t = next_tile.fetch_add(1, Ordering::Relaxed);
                    if t >= tiles.count() {
                        break;
                    }
                    let tile_control = TileControl {
                        shared: &progress,
                        last: AtomicU64::new(0),
                    };
                    let out = tile_work(
                        pts,
                        &index,
                        &tiles,
                        t,
                        domain,
                        halo,
                        &tile_control,
                        &mut buffers,
                    );
                    let handover = Instant::now();
                    let mut m = merge.lock().unwrap_or_else(|e| e.into_inner());
                    if m.error.is_some() {
                        break;
                    }
                    m.waiting.insert(t, out);
                    m.commit_ready();
                    if let Some((kept, twins)) = m.spare.pop() {
                        (buffers.kept, buffers.twins) = (kept, twins);
                    }
                    m.seconds[3] += handover.elapsed().as_secs_f64();
                }
            });
        }
    });
    let mut m = merge.into_inner().unwrap_or_else(|e| e.into_inner());
    if let Some(e) = m.error.take() {
        return Err(e);
    }
    stats.tile_seconds = t0.elapsed().as_secs_f64();
    let t1 = Instant::now();
    let Merge {
        seeds,
        halfedges,
        open,
        mut counters,
        loaded,
        made,
        seconds,
        ..
    } = m;
    [
        stats.tile_prep_seconds,
        stats.tile_growth_seconds,
        stats.tile_keep_seconds,
        stats.tile_merge_seconds,
    ] = seconds;
    drop(open);
    stats.loaded_points = loaded;
    stats.tile_triangles_made = made;
    stats.tile_triangles = seeds.len() / 3;
    let mut engine = Engine::with_mesh(
        pts,
        index,
        hull,
        expected,
        Discipline::Priority,
        seeds,
        halfedges,
    )?;
    stats.stitch_seconds = t1.elapsed().as_secs_f64();

    let t2 = Instant::now();
    if stats.tile_triangles == 0 {
        // Nothing was final anywhere (for example points on one circle): grow it all.
        engine.run(hull, control)?;
    } else {
        engine.grow(control)?;
    }
    stats.final_pass_seconds = t2.elapsed().as_secs_f64();
    let (triangles, halfedges, c) = engine.into_output();
    stats.final_pass_triangles = triangles.len() / 3 - stats.tile_triangles;
    counters.points_evaluated += c.points_evaluated;
    counters.cells_visited += c.cells_visited;
    counters.searches += c.searches;
    counters.search_rounds += c.search_rounds;
    counters.closed_points = c.closed_points;
    counters.predicates.add(&c.predicates);
    counters.pending_peak = counters.pending_peak.max(c.pending_peak);
    Ok((triangles, halfedges, counters, stats))
}

#[allow(clippy::too_many_arguments)]
fn tile_work(
    pts: &[Point],
    index: &GridIndex,
    tiles: &Tiles,
    t: usize,
    domain: [f64; 4],
    halo: f64,
    control: &dyn Control,
    buffers: &mut TileBuffers,
) -> Result<TileOutput, Error> {
    let started = Instant::now();
    let own = tiles.bounds(t);
    let loaded_box = [
        (own[0] - halo).max(domain[0]),
        (own[1] - halo).max(domain[1]),
        (own[2] + halo).min(domain[2]),
        (own[3] + halo).min(domain[3]),
    ];
    let mut gather = Gather {
        pts,
        b: loaded_box,
        ids: std::mem::take(&mut buffers.ids),
    };
    gather.ids.clear();
    index.visit(&loaded_box, &mut gather);
    let mut ids = gather.ids;
    let loaded = ids.len();
    let empty = TileOutput {
        kept: Vec::new(),
        twins: Vec::new(),
        loaded,
        made: 0,
        counters: GrowthCounters::default(),
        seconds: [started.elapsed().as_secs_f64(), 0.0, 0.0],
    };
    if loaded < 3 {
        buffers.ids = ids;
        return Ok(empty);
    }
    let mut coords = std::mem::take(&mut buffers.coords);
    coords.clear();
    coords.extend(ids.iter().map(|&i| pts[i as usize]));
    let bbox = crate::input::bounding_box(&coords);
    let mut buffer = std::mem::take(&mut buffers.triangles);
    let built = GridIndex::build(&mut coords, &mut ids, bbox, &mut buffer);
    let local_index = built.index;
    let mut preds = Predicates::default();
    let hull = match convex_hull(&coords, &local_index, &mut preds) {
        Ok(h) => h,
        // A tile whose points are collinear contributes nothing; the final pass covers it.
        Err(Error::AllCollinear { .. }) | Err(Error::TooFewPoints { .. }) => {
            (buffers.ids, buffers.coords, buffers.triangles) = (ids, coords, buffer);
            return Ok(empty);
        }
        Err(e) => return Err(e),
    };
    let expected = 2 * coords.len() - hull.len() - 2;
    let mut engine = Engine::new_reusing(
        &coords,
        local_index,
        &hull,
        expected,
        Discipline::Priority,
        buffer,
        std::mem::take(&mut buffers.halfedges),
    );
    let grown = Instant::now();
    let prep = (grown - started).as_secs_f64();
    engine.run(&hull, control)?;
    let (triangles, halfedges, counters) = engine.into_output();
    let keeping = Instant::now();
    let growth = (keeping - grown).as_secs_f64();
    let made = triangles.len() / 3;
    // Kept triangles, renumbered densely; `slot[t]` is the new number of local triangle t.
    let mut slot = std::mem::take(&mut buffers.slot);
    slot.clear();
    slot.resize(made, NONE);
    let mut kept = std::mem::take(&mut buffers.kept);
    kept.clear();
    kept.reserve(3 * made);
    for (t_local, tri) in triangles.chunks_exact(3).enumerate() {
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
        if tiles.of(low) != t {
            continue;
        }
        if final_triangle(a, b, c, &loaded_box, &domain) {
            slot[t_local] = (kept.len() / 3) as u32;
            kept.extend(tri.iter().map(|&v| ids[v as usize]));
        }
    }
    let mut twins = std::mem::take(&mut buffers.twins);
    twins.clear();
    twins.resize(kept.len(), NONE);
    for (t_local, &new) in slot.iter().enumerate() {
        if new == NONE {
            continue;
        }
        for k in 0..3 {
            let f = halfedges[3 * t_local + k];
            if f != NONE && slot[(f / 3) as usize] != NONE {
                twins[(3 * new) as usize + k] = 3 * slot[(f / 3) as usize] + f % 3;
            }
        }
    }
    (
        buffers.ids,
        buffers.coords,
        buffers.triangles,
        buffers.halfedges,
        buffers.slot,
    ) = (ids, coords, triangles, halfedges, slot);
    Ok(TileOutput {
        kept,
        twins,
        loaded,
        made,
        counters,
        seconds: [prep, growth, keeping.elapsed().as_secs_f64()],
    })
}
