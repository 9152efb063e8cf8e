//! The tile sweep: each tile's window grown with `region`, checked complete (else widened),
//! its owned triangles written.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rayon::prelude::*;
use rustc_hash::{FxHashMap, FxHashSet};
use tingrow::predicates::lex_less;
use tingrow::region::{triangulate_region_threads, Rect, Seed};
use tingrow::{Control, Duplicates, NONE};

use crate::bucket::{read_chunk, Bucketed, Rec};
use crate::grid::Grid;
use crate::hull::{key, lex_key, HullNeighbours, Key};
use crate::lines::Lines;
use crate::peek::{Allowance, Peek};
use crate::sink::{write_tile, Layout, MeshSink};
use crate::{
    Output, StreamError, StreamOptions, StreamStats, StreamSummary, FILE_BYTES_PER_POINT,
    FRONT_BYTES, WINDOW_BYTES_PER_POINT,
};

/// The sweep's pool of `threads` threads (`0`: every core).
fn sweep_pool(threads: usize) -> Result<rayon::ThreadPool, StreamError> {
    let threads = match threads {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        t => t,
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|_| tingrow::Error::ThreadPool { threads }.into())
}

/// One tile of a tiled output.
#[derive(Clone, Debug, PartialEq)]
pub struct TileInfo {
    pub col: usize,
    pub row: usize,
    pub path: PathBuf,
    pub vertices: u64,
    pub triangles: u64,
}

/// The points a window may hold: a window of `(m + 2)²` chunks must fit three quarters of
/// the memory limit.
fn window_points(limit: u64) -> usize {
    (limit.max(1 << 16) / 4 * 3 / WINDOW_BYTES_PER_POINT).max(64) as usize
}

/// The grid and budgets of a run.
pub(crate) struct Plan {
    pub grid: Grid,
    pub bucket_budget: u64,
    pub chunk_points: usize,
}

impl Plan {
    pub fn new(options: &StreamOptions, extent: [f64; 4], n: u64) -> Plan {
        let limit = options.memory_limit.max(1 << 16);
        let window_points = window_points(limit) as u64;
        let k = options.chunk_points.clamp(1, (window_points / 9) as usize);
        let m = match options.tile_size {
            Some(s) => {
                // Chunks per tile side: about k points a chunk at the mean density.
                let area = ((extent[2] - extent[0]) * (extent[3] - extent[1])).max(0.0);
                let per_tile = if area > 0.0 {
                    n as f64 * s * s / area
                } else {
                    n as f64
                };
                ((per_tile / k as f64).sqrt().round() as usize).clamp(1, 64)
            }
            None => {
                let side = ((window_points as f64 / k as f64).sqrt().floor() as usize).max(3);
                (side - 2).clamp(1, 256)
            }
        };
        Plan {
            grid: Grid::new(extent, n, k, m, options.tile_size),
            bucket_budget: limit / 4,
            chunk_points: k,
        }
    }
}

/// A vertex of the front: written (its number) or not yet, and the triangles still to come
/// once its own tile has counted them.
#[derive(Clone, Copy)]
struct Front {
    id: u32,
    remaining: i64,
    done: bool,
}

impl Default for Front {
    fn default() -> Self {
        Front {
            id: NONE,
            remaining: 0,
            done: false,
        }
    }
}

/// The `file` number that marks a hull vertex added to a window.
pub(crate) const EXTRA: u32 = u32::MAX;

/// The distinct points of a window's records: exact duplicates merged by the policy
/// (records of one location come in input order, as their chunk holds them); an added hull
/// vertex ([`EXTRA`]) only stands for a location no loaded record has.
///
/// With a `pool`, the pairs are made and sorted on its threads (the pairs are distinct, so
/// the order, and everything after it, is the one a single thread gives).
pub(crate) fn distinct(
    records: &[Rec],
    policy: Duplicates,
    pool: Option<&rayon::ThreadPool>,
) -> (Vec<Rec>, u64) {
    // (key, index) pairs sorted whole: by key, records of one location in input order (the
    // order a stable sort by key gives, without its indirect key reads).
    let pair = |(i, r): (usize, &Rec)| (key(r.xy), i as u32);
    let order: Vec<(Key, u32)> = match pool {
        Some(pool) => pool.install(|| {
            let mut order: Vec<(Key, u32)> = records.par_iter().enumerate().map(pair).collect();
            order.par_sort_unstable();
            order
        }),
        None => {
            let mut order: Vec<(Key, u32)> = records.iter().enumerate().map(pair).collect();
            order.sort_unstable();
            order
        }
    };
    let mut reps = Vec::with_capacity(records.len());
    let mut merged = 0u64;
    let mut s = 0;
    let mut run: Vec<u32> = Vec::new();
    while s < order.len() {
        let k = order[s].0;
        let mut e = s + 1;
        while e < order.len() && order[e].0 == k {
            e += 1;
        }
        if e == s + 1 {
            reps.push(records[order[s].1 as usize]);
            s = e;
            continue;
        }
        // `order[s..e]` is in input order, added hull vertices last.
        run.clear();
        run.extend(order[s..e].iter().map(|o| o.1));
        let real = run
            .iter()
            .take_while(|&&i| records[i as usize].file != EXTRA)
            .count();
        let run = if real > 0 { &run[..real] } else { &run[..] };
        let pick = run[policy.representative(run.len(), |k| records[run[k] as usize].z)];
        reps.push(records[pick as usize]);
        merged += (run.len() - 1) as u64;
        s = e;
    }
    (reps, merged)
}

/// Triangles a tile owns, with their vertices' records, from its complete window.
pub(crate) struct Owned {
    /// Window vertices (distinct points), and for each whether it lies in the tile.
    reps: Vec<Rec>,
    in_tile: Vec<bool>,
    /// The full degree of each window vertex in the tile.
    degree: Vec<u32>,
    pub triangles: Vec<[u32; 3]>,
    /// The constrained edges the tile lists: `(k, [u, v])` for the edge `u → v` of
    /// `triangles[k]`, each edge of the whole TIN once (see [`Sweep::tile`]).
    edges: Vec<(usize, [u32; 2])>,
    pub duplicates: u64,
}

/// The vertices a share is taken from: a window's distinct points, and for a patched tile
/// the patch's vertices that the window lacks (numbered after it) and the window's added hull
/// vertices the patch loaded (their loaded records).
struct Reps<'a> {
    base: &'a [Rec],
    added: &'a [Rec],
    replaced: Option<&'a FxHashMap<u32, Rec>>,
}

impl<'a> Reps<'a> {
    fn of(base: &'a [Rec]) -> Reps<'a> {
        Reps {
            base,
            added: &[],
            replaced: None,
        }
    }

    fn len(&self) -> usize {
        self.base.len() + self.added.len()
    }

    fn get(&self, v: u32) -> Rec {
        let v = v as usize;
        match self.base.get(v) {
            Some(r) if r.file == EXTRA => self
                .replaced
                .and_then(|m| m.get(&(v as u32)))
                .map_or(*r, |q| *q),
            Some(r) => *r,
            None => self.added[v - self.base.len()],
        }
    }
}

/// A tile's first window as [`Sweep::patch`] reads it: its distinct points, triangulation,
/// which points lie in the tile, and each point's degree there.
struct Starts<'w> {
    reps: &'w [Rec],
    /// Their coordinates (read in the patch's pass over the window's triangles).
    xy: &'w [[f64; 2]],
    tri: &'w tingrow::Triangulation,
    in_tile: &'w [bool],
    degree: &'w [u32],
}

/// Rounds a patch window may widen before the tile's whole window widens instead.
const PATCH_ROUNDS: u32 = 4;

/// What tile growth shares.
pub(crate) struct Sweep<'a> {
    plan: &'a Plan,
    b: &'a Bucketed,
    dir: &'a Path,
    domain: Rect,
    hull: HullNeighbours,
    /// The whole set's hull vertices as window records, and the tiles that hold one.
    extras: Vec<Rec>,
    hull_tiles: FxHashSet<usize>,
    policy: Duplicates,
    /// Threads of each window's growth.
    threads: usize,
    /// A pool of that many threads for the sweep's own sorts and key maps (a window's
    /// distinct points, a share's canonical order): parallel sorts of distinct keys, so the
    /// same bytes for any thread count. Its parallel iterators run inside `install`, so they
    /// use these threads, not every core of rayon's global pool.
    pool: rayon::ThreadPool,
    /// Chunks outside a window read to prove a triangle final point by point.
    peek: Peek,
    /// The breaklines, when the TIN is constrained.
    lines: Option<&'a Lines>,
    /// The window the last tile had to widen, until [`Sweep::tiles_from_kept`] takes the
    /// tiles it serves ([`Kept`]).
    kept: Option<Kept>,
    pub stats: StreamStats,
}

/// A widened window, kept after its tile was complete, with what another tile needs to
/// take its own share from it: the triangles at each vertex, the vertices of each tile, and
/// each triangle's finality, decided once.
///
/// **Why another tile may use it.** Finality is a property of a triangle, not of the tile
/// that asks: a triangle of `DT(W)` marked final by `region` (its disk clipped to the domain
/// inside the rectangle given to `region`, every point of which was loaded) or by the chunk
/// test against `W` is a triangle of `DT(S)` whichever tile reads it. So a tile whose
/// point-holding chunks are all in `W` is complete in `DT(W)` by the same test as in a
/// window of its own (every triangle at its points final, every open fan ending at the two
/// hull neighbours of the whole set), and then its stars, its owned triangles and its
/// degrees are those of `DT(S)`.
///
/// **Why it keeps the sweep linear.** A window widens when disks are large, and then the
/// tiles around it widen to about the same window (points on one circle: every window to
/// the whole set; nearly collinear hull runs: the same; several circles: each to its
/// circle). Without reuse each such tile grew that window again, `tiles × n` work; with it
/// the window is grown once and every tile it serves costs its own share (its stars through
/// the index below; each triangle's finality tested once). Only widened windows are kept: a
/// tile-and-ring window never holds another tile's chunks unless tiles are one chunk wide,
/// and its index would be wasted work.
struct Kept {
    /// The window's point-holding chunks; `full` when they are all of them.
    window: FxHashSet<usize>,
    full: bool,
    reps: Vec<Rec>,
    tri: tingrow::Triangulation,
    /// Per triangle: [`UNKNOWN`], [`FINAL`] or [`OPEN`].
    state: Vec<u8>,
    /// The triangles at vertex `v`: `star[start[v]..start[v + 1]]`, ascending.
    start: Vec<u32>,
    star: Vec<u32>,
    /// The vertices in tile `t` (`ty * columns + tx`): `by_tile[tile_start[t]..tile_start[t + 1]]`.
    tile_start: Vec<u32>,
    by_tile: Vec<u32>,
    /// A vertex of the window's hull: its two neighbours on it (previous, next).
    hull_nb: FxHashMap<u32, (u32, u32)>,
    /// Whether the whole set's hull vertices were loaded, and the rectangle `region` was
    /// given (its points all loaded): what a widened round of the window starts from.
    with_extras: bool,
    region: Rect,
    near: Near,
}

/// The constrained edges of a window's CDT at each vertex (none without breaklines).
struct Near {
    at: FxHashMap<u32, Vec<[u32; 2]>>,
}

impl Near {
    fn of(tri: &tingrow::Triangulation) -> Near {
        let mut at: FxHashMap<u32, Vec<[u32; 2]>> = FxHashMap::default();
        for (e, &c) in tri.constrained.iter().enumerate() {
            if !c {
                continue;
            }
            let (u, w) = (
                tri.triangles[e],
                tri.triangles[3 * (e / 3) + (e % 3 + 1) % 3],
            );
            // Each edge once (its twin, when it has one, has the same two ends).
            if tri.halfedges[e] != NONE && u > w {
                continue;
            }
            at.entry(u).or_default().push([u, w]);
            at.entry(w).or_default().push([u, w]);
        }
        Near { at }
    }

    /// The constrained edges at the vertices of triangle `t` and at the apexes of its three
    /// neighbours, as coordinates.
    fn blockers(
        &self,
        tri: &tingrow::Triangulation,
        t: usize,
        xy: impl Fn(u32) -> [f64; 2],
    ) -> Vec<[[f64; 2]; 2]> {
        if self.at.is_empty() {
            return Vec::new();
        }
        let mut verts: Vec<u32> = tri.triangle(t).to_vec();
        for i in 0..3 {
            let twin = tri.halfedges[3 * t + i];
            if twin != NONE {
                let twin = twin as usize;
                verts.push(tri.triangles[3 * (twin / 3) + (twin % 3 + 2) % 3]);
            }
        }
        let mut edges: Vec<[u32; 2]> = verts
            .iter()
            .filter_map(|v| self.at.get(v))
            .flatten()
            .copied()
            .collect();
        edges.sort_unstable();
        edges.dedup();
        edges.into_iter().map(|[u, w]| [xy(u), xy(w)]).collect()
    }
}

/// What the tiles that failed in a kept window need: the chunks their non-final disks may
/// meet or their open fans end near, a disk without a float bound, a fan open at a vertex
/// whose hull neighbours are not the whole set's.
#[derive(Default)]
struct Need {
    chunks: Vec<usize>,
    unbounded: bool,
    open_fan: bool,
}

const UNKNOWN: u8 = 0;
const FINAL: u8 = 1;
const OPEN: u8 = 2;

impl Kept {
    fn new(
        g: &Grid,
        window: FxHashSet<usize>,
        full: bool,
        reps: Vec<Rec>,
        part: tingrow::region::RegionTriangulation,
        with_extras: bool,
        region: Rect,
    ) -> Kept {
        let tri = part.triangulation;
        let nv = reps.len();
        let state = part
            .is_final
            .iter()
            .map(|&f| if f || full { FINAL } else { UNKNOWN })
            .collect();
        let mut start = vec![0u32; nv + 1];
        for &v in &tri.triangles {
            start[v as usize + 1] += 1;
        }
        for v in 0..nv {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut star = vec![0u32; tri.triangles.len()];
        for (e, &v) in tri.triangles.iter().enumerate() {
            star[fill[v as usize] as usize] = (e / 3) as u32;
            fill[v as usize] += 1;
        }
        let (cols, rows) = g.tiles();
        let tile_of = |r: &Rec| {
            let (cx, cy) = g.chunk_of(r.xy);
            (cy / g.m) * cols + cx / g.m
        };
        let mut tile_start = vec![0u32; cols * rows + 1];
        for r in &reps {
            tile_start[tile_of(r) + 1] += 1;
        }
        for t in 0..cols * rows {
            tile_start[t + 1] += tile_start[t];
        }
        let mut fill = tile_start.clone();
        let mut by_tile = vec![0u32; nv];
        for (v, r) in reps.iter().enumerate() {
            let t = tile_of(r);
            by_tile[fill[t] as usize] = v as u32;
            fill[t] += 1;
        }
        let h = &tri.hull;
        let hull_nb = (0..h.len())
            .map(|k| (h[k], (h[(k + h.len() - 1) % h.len()], h[(k + 1) % h.len()])))
            .collect();
        let near = Near::of(&tri);
        Kept {
            near,
            window,
            full,
            reps,
            tri,
            state,
            start,
            star,
            tile_start,
            by_tile,
            hull_nb,
            with_extras,
            region,
        }
    }

    fn star(&self, v: u32) -> &[u32] {
        &self.star[self.start[v as usize] as usize..self.start[v as usize + 1] as usize]
    }
}

impl<'a> Sweep<'a> {
    /// The sweep over the chunks of `b` in `dir`; an error when the points cannot make a
    /// triangulation or the policy needs a z they lack.
    pub fn new(
        plan: &'a Plan,
        b: &'a Bucketed,
        dir: &'a Path,
        options: &StreamOptions,
    ) -> Result<Sweep<'a>, StreamError> {
        let Some(domain) = b.domain else {
            return Err(tingrow::Error::TooFewPoints { distinct: 0 }.into());
        };
        if options.duplicates.needs_z() && !b.has_z {
            return Err(tingrow::Error::MissingZ.into());
        }
        let g = &plan.grid;
        let (cols, rows) = g.tiles();
        let hull = b.hull.neighbours();
        let mut stats = StreamStats {
            points: b.points,
            points_in_file: b.points_in_file,
            filtered_out: b.filtered_out,
            chunks: g.chunks(),
            chunk_points: plan.chunk_points,
            chunks_per_tile_side: g.m,
            tile_columns: cols,
            tile_rows: rows,
            chunk_bytes: b.chunk_bytes,
            peak_buffer_bytes: b.peak_buffer_bytes,
            largest_file_points: b.largest_file,
            memory_limit: options.memory_limit,
            ..StreamStats::default()
        };
        stats.hull_vertices = hull.len() as u64;
        Ok(Sweep {
            plan,
            b,
            dir,
            domain,
            hull,
            hull_tiles: hull_tiles(g, &b.hull.records()),
            extras: b.hull.records(),
            policy: options.duplicates,
            threads: options.threads,
            pool: sweep_pool(options.threads)?,
            peek: Peek::new(window_points(options.memory_limit) / 2),
            lines: None,
            kept: None,
            stats,
        })
    }

    /// The sweep of a constrained TIN with the segments of `lines`.
    pub fn with_lines(mut self, lines: Option<&'a Lines>) -> Sweep<'a> {
        self.lines = lines;
        self
    }

    /// Whether tile `(cx0..cx1, cy0..cy1)` (chunk ranges) holds chunk `(cx, cy)`.
    fn in_tile(&self, p: [f64; 2], cx: Span, cy: Span) -> bool {
        self.plan.grid.in_chunks(p, cx, cy)
    }

    /// The non-empty chunks that the circumdisk of `(a, b, c)`, clipped to the domain, may
    /// meet and that are not in `window`; `false` when the disk has no float bound.
    ///
    /// `constrained[i]`: the edge from vertex `i` to vertex `i + 1` is a constrained edge. Then
    /// only the part of the disk on the triangle's own side of that edge matters, and when
    /// that part is the minor cap it is held in the small box of [`FloatDisk::cap_box`]: a
    /// chunk counts only if it may meet the disk and every such box. Why the points beyond
    /// the edge's line do not matter: the closed disk meets that line in the chord (the
    /// edge) only, so the segment from a point inside the triangle (inside the disk) to a
    /// point of the disk beyond the line crosses the line inside the disk, that is through
    /// the edge's interior: such a point is not visible from the triangle, in the loaded CDT
    /// and in the whole set's alike (a constrained edge of the loaded CDT whose chord holds
    /// no unloaded point is a constraint of the whole set; a chord point is in the box, so
    /// its chunk counts), and Chew's condition for a CDT triangle only asks that no visible
    /// point lies inside the circle. A flat triangle on a breakline, its apex millimetres
    /// off the line, has a disk of kilometres but a cap of millimetres: without the cap its
    /// window widened to the whole set (ARCHITECTURE.md, "Streaming beyond memory").
    ///
    /// `blockers`: constrained edges of the window's CDT near the triangle; a chunk whose
    /// box lies behind one of them, seen from the triangle ([`hidden_behind`]), holds no
    /// visible point, so it does not count either.
    fn disk_misses(
        &self,
        abc: [[f64; 2]; 3],
        constrained: [bool; 3],
        blockers: &[[[f64; 2]; 2]],
        window: &FxHashSet<usize>,
        out: &mut Vec<usize>,
    ) -> bool {
        let g = &self.plan.grid;
        let Some(disk) = FloatDisk::of(abc) else {
            return false;
        };
        let mut range = [
            (disk.centre[0] - disk.reach).max(self.domain.min[0]),
            (disk.centre[1] - disk.reach).max(self.domain.min[1]),
            (disk.centre[0] + disk.reach).min(self.domain.max[0]),
            (disk.centre[1] + disk.reach).min(self.domain.max[1]),
        ];
        let mut caps: Vec<Rect> = Vec::new();
        for i in 0..3 {
            if constrained[i] {
                if let Some(cap) = disk.cap_box(abc[i], abc[(i + 1) % 3], abc[(i + 2) % 3]) {
                    range[0] = range[0].max(cap.min[0]);
                    range[1] = range[1].max(cap.min[1]);
                    range[2] = range[2].min(cap.max[0]);
                    range[3] = range[3].min(cap.max[1]);
                    caps.push(cap);
                }
            }
        }
        if !(range[0] <= range[2] && range[1] <= range[3]) {
            return true; // the cap misses the domain: no point can be in it
        }
        let (x0, y0) = g.chunk_of([range[0], range[1]]);
        let (x1, y1) = g.chunk_of([range[2], range[3]]);
        for cy in y0..=y1 {
            for cx in x0..=x1 {
                let id = g.chunk_id(cx, cy);
                if self.b.counts[id] == 0 || window.contains(&id) {
                    continue;
                }
                let bx = g.loaded_box((cx, cx + 1), (cy, cy + 1), &self.domain);
                if disk.may_meet(&bx)
                    && caps.iter().all(|c| boxes_meet(c, &bx))
                    && !blockers.iter().any(|&s| hidden_behind(abc, s, &bx))
                {
                    out.push(id);
                }
            }
        }
        true
    }

    /// [`Sweep::disk_misses`], then the point test ([`Peek`]) on the chunks it found: when no
    /// point of theirs is inside the disk they are taken back out of `out` (the triangle is
    /// final). Without breaklines only; within the run's `allowance`; not for a triangle with
    /// an added hull vertex (`extra`: one not loaded with its chunk, whose record has no
    /// attributes and may not be its location's representative): its chunk is loaded first.
    #[allow(clippy::too_many_arguments)]
    fn disk_needs(
        &self,
        abc: [[f64; 2]; 3],
        extra: bool,
        constrained: [bool; 3],
        blockers: &[[[f64; 2]; 2]],
        window: &FxHashSet<usize>,
        allowance: &mut Allowance,
        out: &mut Vec<usize>,
    ) -> Result<bool, StreamError> {
        let before = out.len();
        if !self.disk_misses(abc, constrained, blockers, window, out) {
            return Ok(false);
        }
        if out.len() == before || self.lines.is_some() || extra {
            return Ok(true);
        }
        let disk = FloatDisk::of(abc).expect("disk_misses found the disk");
        let may_hold = |p: [f64; 2]| disk.may_meet(&Rect::new(p, p));
        let ids = &out[before..];
        if self
            .peek
            .try_disk_empty(self.dir, abc, ids, &self.b.counts, allowance, may_hold)?
        {
            out.truncate(before);
        }
        Ok(true)
    }

    /// The point-holding chunks outside `window` around an open fan at `v` whose window-hull
    /// neighbours `nb` are not its hull neighbours in the whole set: the chunk rectangles
    /// from `v`'s to each neighbour's, one chunk wider on every side.
    fn fan_chunks(
        &self,
        v: [f64; 2],
        nb: [[f64; 2]; 2],
        window: &FxHashSet<usize>,
        out: &mut Vec<usize>,
    ) {
        let g = &self.plan.grid;
        let (x, y) = g.chunk_of(v);
        for q in [nb[0], v, nb[1]] {
            let (qx, qy) = g.chunk_of(q);
            let sx = (x.min(qx).saturating_sub(1), (x.max(qx) + 2).min(g.nx()));
            let sy = (y.min(qy).saturating_sub(1), (y.max(qy) + 2).min(g.ny()));
            for yy in sy.0..sy.1 {
                for xx in sx.0..sx.1 {
                    let id = g.chunk_id(xx, yy);
                    if self.b.counts[id] > 0 && !window.contains(&id) {
                        out.push(id);
                    }
                }
            }
        }
    }

    /// The segments a window loads, into `segments`, and their endpoints outside the window's
    /// chunks as added records ([`EXTRA`]) in `records`.
    ///
    /// **Which segments, and why that is enough.** The window loads every segment registered
    /// in a chunk of `B`, the rectangle of chunk columns and rows its chunks span (empty
    /// chunks included; [`Lines::index`] registers a segment in every chunk it may meet). A
    /// triangle `t` written by a tile is final by one of two tests: its circumdisk `D`
    /// clipped to the domain lies in the tile-and-ring rectangle `R ⊂ B`, or no point-holding
    /// chunk outside the window meets `D`. Either way each vertex of `t` is in a chunk of the
    /// window (a vertex is a point of a point-holding chunk, inside `D`), so `t`, the convex
    /// hull of its vertices, lies in `B`'s closed box and in the domain; a segment meeting
    /// `t`'s interior meets it in a chunk of `B`, where it is registered: every segment that
    /// can cross `t` was loaded. Every point inside `D` was loaded (the point test, as
    /// without segments), and one the loaded CDT found hidden behind a loaded segment is
    /// hidden in the whole set too. So `t` is a triangle of the whole CDT
    /// ([`tingrow::region::triangulate_region_constrained`] has the argument). A segment
    /// passing through an unloaded point (split there only in the whole CDT) or ending far
    /// away only changes triangles whose disk reaches an unloaded point-holding chunk: never
    /// final here. The endpoints outside the window are "possibly more" points for `region`
    /// (like the hull vertices); their chunks hold points (the vertex's own record), so no
    /// triangle whose disk reaches them is final, and widening works as without segments: at
    /// the whole set every triangle is final.
    fn window_segments(
        &self,
        lines: &Lines,
        ids: &[usize],
        window: &FxHashSet<usize>,
        segments: &mut Vec<u32>,
        records: &mut Vec<Rec>,
    ) {
        let g = &self.plan.grid;
        let (mut x, mut y) = ((usize::MAX, 0), (usize::MAX, 0));
        for &id in ids {
            let (cx, cy) = (id % g.nx(), id / g.nx());
            x = (x.0.min(cx), x.1.max(cx + 1));
            y = (y.0.min(cy), y.1.max(cy + 1));
        }
        if x.0 == usize::MAX {
            segments.clear();
            return;
        }
        lines.in_chunks(g, x, y, segments);
        let mut seen: FxHashSet<Key> = FxHashSet::default();
        for &s in segments.iter() {
            for v in lines.segments[s as usize] {
                let p = lines.xy(v);
                let (cx, cy) = g.chunk_of(p);
                if window.contains(&g.chunk_id(cx, cy)) || !seen.insert(key(p)) {
                    continue;
                }
                records.push(Rec {
                    xy: p,
                    z: 0.0,
                    file: EXTRA,
                    point: 0,
                    class: 0,
                    intensity: 0,
                });
            }
        }
    }

    /// Grows tile `(tx, ty)` until its window is complete; `None` if it has no points.
    ///
    /// The window is a set of chunks (not always a rectangle: a corner tile needs the strips
    /// along two sides of the domain). A triangle is final when the region engine says so for
    /// the tile-and-ring rectangle, or when no point-holding chunk outside the window may meet
    /// its circumdisk ([`FloatDisk::may_meet`], conservative): then every point of the whole set
    /// in the disk was loaded, and the window's triangulation found the disk empty.
    pub fn tile(&mut self, tx: usize, ty: usize) -> Result<Option<Owned>, StreamError> {
        let g = &self.plan.grid;
        let m = g.m;
        let (cx, cy) = ((tx * m, (tx + 1) * m), (ty * m, (ty + 1) * m));
        let own = g.tile_points(&self.b.counts, tx, ty);
        if own == 0 {
            return Ok(None);
        }
        self.stats.tiles_with_points += 1;
        // A window not taken by [`Sweep::tiles_from_kept`] is dropped before the next one.
        self.kept = None;
        self.peek.clear();
        // The tile and one ring of chunks: always loaded, the rectangle given to `region`.
        let (rx, ry) = g.tile_and_ring(tx, ty);
        let mut window: FxHashSet<usize> = FxHashSet::default();
        add_rect(&mut window, rx, ry, g, &self.b.counts);
        let mut more: Vec<usize> = Vec::new();
        // A tile with a hull vertex of the whole set has fans that end at hull edges: its
        // first window has the hull vertices already (else the first run finds those fans
        // open and is grown again with them).
        let mut with_extras = self.hull_tiles.contains(&(ty * g.tiles().0 + tx));
        let mut runs = 0u32;
        let region = g.loaded_box(rx, ry, &self.domain);
        loop {
            runs += 1;
            let Some((reps, part, full)) = self.grow(&window, with_extras, &region)? else {
                grow_window(&mut window, g, &self.b.counts);
                self.stats.widened += 1;
                continue;
            };
            let xy: Vec<[f64; 2]> = reps.iter().map(|r| r.xy).collect();
            let in_tile: Vec<bool> = reps.iter().map(|r| self.in_tile(r.xy, cx, cy)).collect();
            let tri = &part.triangulation;
            let nv = xy.len();
            let mut degree = vec![0u32; nv];
            let mut open = vec![false; nv];
            for (e, &v) in tri.triangles.iter().enumerate() {
                degree[v as usize] += 1;
                if tri.halfedges[e] == NONE {
                    open[v as usize] = true;
                }
            }
            if !full {
                // Every triangle at a point of the tile must be final.
                let near = Near::of(tri);
                more.clear();
                let mut unbounded = false;
                let mut allowance = Allowance::new(4 * nv);
                // The tile vertices whose window star is not surely their whole star.
                let mut bad: Vec<u32> = Vec::new();
                for (t, tv) in tri.triangles.chunks_exact(3).enumerate() {
                    if part.is_final[t] || !tv.iter().any(|&v| in_tile[v as usize]) {
                        continue;
                    }
                    let abc = [0, 1, 2].map(|k| xy[tv[k] as usize]);
                    let before = more.len();
                    let constrained = constrained_edges(tri, t);
                    let blockers = near.blockers(tri, t, |w| xy[w as usize]);
                    let extra = tv.iter().any(|&v| reps[v as usize].file == EXTRA);
                    let bounded = self.disk_needs(
                        abc,
                        extra,
                        constrained,
                        &blockers,
                        &window,
                        &mut allowance,
                        &mut more,
                    )?;
                    if !bounded {
                        unbounded = true;
                    } else if more.len() == before {
                        continue; // final: no point-holding chunk outside may meet the disk
                    }
                    bad.extend(tv.iter().copied().filter(|&v| in_tile[v as usize]));
                }
                // A window-hull point of the tile must be a hull vertex of the whole set with
                // the same two neighbours; else load the chunks around it.
                let h = &tri.hull;
                let extras_before = with_extras;
                let mut open_fan = false;
                for k in 0..h.len() {
                    let v = h[k] as usize;
                    if !(in_tile[v] && open[v]) {
                        continue;
                    }
                    let prev = xy[h[(k + h.len() - 1) % h.len()] as usize];
                    let next = xy[h[(k + 1) % h.len()] as usize];
                    if self.hull.get(&key(xy[v])) != Some(&(key(prev), key(next))) {
                        open_fan = true;
                        bad.push(v as u32);
                        if !extras_before {
                            continue;
                        }
                        self.fan_chunks(xy[v], [prev, next], &window, &mut more);
                    }
                }
                if !more.is_empty() || unbounded || open_fan {
                    // A few tile vertices short of their stars (slivers along the data's
                    // edge, mostly): a small patch window finishes them, else the whole
                    // window widens.
                    let patchable = runs == 1
                        && !unbounded
                        && self.lines.is_none()
                        && (!open_fan || extras_before);
                    if patchable {
                        bad.sort_unstable();
                        bad.dedup();
                        let starts = Starts {
                            reps: &reps,
                            xy: &xy,
                            tri,
                            in_tile: &in_tile,
                            degree: &degree,
                        };
                        if let Some(share) = self.patch(&starts, &bad, &more, with_extras, own)? {
                            self.stats.patched += 1;
                            return Ok(Some(share));
                        }
                    }
                    let before = window.len();
                    window.extend(more.iter().copied());
                    // The first open fan brings the hull vertices in; later ones widen.
                    let first_extras = open_fan && !extras_before;
                    with_extras |= open_fan;
                    if unbounded || (window.len() == before && !first_extras) {
                        grow_window(&mut window, g, &self.b.counts);
                    }
                    self.stats.widened += 1;
                    continue;
                }
            }
            let owned: Vec<usize> = tri
                .triangle_iter()
                .enumerate()
                .filter(|(_, t)| in_tile[smallest(*t, |v| xy[v as usize]) as usize])
                .map(|(k, _)| k)
                .collect();
            let tile_vertices: Vec<u32> = (0..nv as u32).filter(|&v| in_tile[v as usize]).collect();
            let share = self.share(
                &Reps::of(&reps),
                &tri.triangles,
                &tri.constrained,
                &tile_vertices,
                |v| degree[v as usize],
                &owned,
                own,
            );
            if runs > 1 {
                self.kept = Some(Kept::new(g, window, full, reps, part, with_extras, region));
            }
            return Ok(Some(share));
        }
    }

    /// The tile from its first window `w` and a small *patch* window for the tile vertices
    /// `bad` whose stars there are not surely whole (`more`: the chunks their disks asked
    /// for); `None` when the patch does not settle within [`PATCH_ROUNDS`] rounds and half of
    /// `w`'s points in all (the caller then widens the whole window, as without patches).
    ///
    /// **Why the tile is the same.** The patch `P` holds the chunks around every bad vertex
    /// (its chunk and their ring), the chunks asked for, and the whole set's hull vertices
    /// when `w` had them. A bad vertex `v` is settled when every triangle at `v` in `DT(P)`
    /// is final (no point-holding chunk outside `P` may meet its disk, or their points are
    /// all outside it: [`Sweep::disk_needs`]; `region`'s rectangle test is not used) and its
    /// fan in `DT(P)` is closed or ends at its two hull neighbours in the whole set: then, by
    /// the argument at [`Sweep::tile`], `v`'s star in `DT(P)` is its star in `DT(S)`. The
    /// other tile vertices have their whole stars in `DT(w)`. A triangle is owned by its
    /// lexicographically smallest vertex, so taking the owned triangles from the star of
    /// their smallest vertex (in `DT(P)` for a bad one, `DT(w)` else) gives each owned
    /// triangle of `DT(S)` exactly once, and the degrees are the stars' sizes: the share is
    /// the one a widened window would give, the same bytes after the canonical order of
    /// [`Sweep::share`]. Not with breaklines (their patch would need the segments too).
    fn patch(
        &mut self,
        w: &Starts<'_>,
        bad: &[u32],
        more: &[usize],
        with_extras: bool,
        own: u64,
    ) -> Result<Option<Owned>, StreamError> {
        let g = &self.plan.grid;
        let nv = w.reps.len();
        let mut pw: FxHashSet<usize> = FxHashSet::default();
        for &v in bad {
            let (x, y) = g.chunk_of(w.reps[v as usize].xy);
            let sx = (x.saturating_sub(1), (x + 2).min(g.nx()));
            let sy = (y.saturating_sub(1), (y + 2).min(g.ny()));
            add_rect(&mut pw, sx, sy, g, &self.b.counts);
        }
        pw.extend(more.iter().copied());
        // No rectangle is loaded whole: finality by the chunk and point tests only.
        let nowhere = Rect::new(self.domain.min, self.domain.min);
        // The patch's rounds together grow at most half the first window (so a tile costs at
        // most 1.5 times its window more than without patches, whatever the shape: shapes
        // whose windows widen far, points on one circle, are left to widening and
        // [`Kept`]), and one round fits the quarter of the limit that the bucket buffers had.
        let extras = if with_extras { self.extras.len() } else { 0 };
        let mut spent = 0;
        for _ in 0..PATCH_ROUNDS {
            let points = pw.iter().map(|&id| self.b.counts[id]).sum::<u64>() as usize + extras;
            spent += points;
            let quarter = (self.plan.bucket_budget / WINDOW_BYTES_PER_POINT) as usize;
            if spent > nv / 2 || points > quarter {
                return Ok(None);
            }
            let Some((preps, part, _)) = self.grow(&pw, with_extras, &nowhere)? else {
                return Ok(None);
            };
            self.stats.peak_window_points =
                self.stats.peak_window_points.max((nv + preps.len()) as u64);
            let ptri = &part.triangulation;
            let np = preps.len();
            // The bad vertices in P, by exact key (both windows hold their chunk; distinct
            // points are in key order, [`distinct`]).
            let mut slot = vec![NONE; np];
            let mut at = Vec::with_capacity(bad.len());
            for (i, &v) in bad.iter().enumerate() {
                let k = key(w.reps[v as usize].xy);
                let Ok(u) = preps.binary_search_by_key(&k, |r| key(r.xy)) else {
                    return Ok(None);
                };
                slot[u] = i as u32;
                at.push(u as u32);
            }
            // Each bad vertex's star in P.
            let mut stars: Vec<Vec<u32>> = vec![Vec::new(); bad.len()];
            for (t, tv) in ptri.triangles.chunks_exact(3).enumerate() {
                for &u in tv {
                    if slot[u as usize] != NONE {
                        stars[slot[u as usize] as usize].push(t as u32);
                    }
                }
            }
            let h = &ptri.hull;
            let mut hull_nb: FxHashMap<u32, (u32, u32)> = FxHashMap::default();
            for k in 0..h.len() {
                if slot[h[k] as usize] != NONE {
                    let nb = (h[(k + h.len() - 1) % h.len()], h[(k + 1) % h.len()]);
                    hull_nb.insert(h[k], nb);
                }
            }
            let mut state = vec![UNKNOWN; ptri.triangles.len() / 3];
            let mut need: Vec<usize> = Vec::new();
            let mut allowance = Allowance::new(4 * np);
            for (i, star) in stars.iter().enumerate() {
                for &t in star {
                    let t = t as usize;
                    if state[t] != UNKNOWN {
                        continue;
                    }
                    let tv = ptri.triangle(t);
                    let abc = tv.map(|u| preps[u as usize].xy);
                    let extra = tv.iter().any(|&u| preps[u as usize].file == EXTRA);
                    let before = need.len();
                    let bounded = self.disk_needs(
                        abc,
                        extra,
                        [false; 3],
                        &[],
                        &pw,
                        &mut allowance,
                        &mut need,
                    )?;
                    if !bounded {
                        return Ok(None);
                    }
                    state[t] = if need.len() == before { FINAL } else { OPEN };
                }
                let u = at[i];
                if let Some(&(prev, next)) = hull_nb.get(&u) {
                    let p = |q: u32| preps[q as usize].xy;
                    if self.hull.get(&key(p(u))) != Some(&(key(p(prev)), key(p(next)))) {
                        // An open fan that no chunk outside `P` can close: widen instead.
                        let before = need.len();
                        self.fan_chunks(p(u), [p(prev), p(next)], &pw, &mut need);
                        if need.len() == before {
                            return Ok(None);
                        }
                    }
                }
            }
            if !need.is_empty() {
                let before = pw.len();
                pw.extend(need);
                if pw.len() == before {
                    return Ok(None);
                }
                continue;
            }
            // Settled: the owned triangles from the stars of their smallest vertices.
            let mut bad_slot = vec![NONE; nv];
            for (i, &v) in bad.iter().enumerate() {
                bad_slot[v as usize] = i as u32;
            }
            let mut triangles: Vec<u32> = Vec::new();
            for t in w.tri.triangle_iter() {
                let v = smallest(t, |u| w.xy[u as usize]) as usize;
                if w.in_tile[v] && bad_slot[v] == NONE {
                    triangles.extend_from_slice(&t);
                }
            }
            // `w`'s points are its distinct points in key order ([`distinct`]).
            let find = |k: Key| w.reps.binary_search_by_key(&k, |r| key(r.xy)).ok();
            let mut added: Vec<Rec> = Vec::new();
            let mut replaced: FxHashMap<u32, Rec> = FxHashMap::default();
            let mut merged = vec![NONE; np];
            for (i, star) in stars.iter().enumerate() {
                for &t in star {
                    let tv = ptri.triangle(t as usize);
                    if smallest(tv, |u| preps[u as usize].xy) != at[i] {
                        continue;
                    }
                    for u in tv {
                        let m = &mut merged[u as usize];
                        if *m == NONE {
                            let r = preps[u as usize];
                            *m = match find(key(r.xy)) {
                                Some(v) => {
                                    // An added hull vertex of `w` whose chunk `P` loaded:
                                    // the loaded record (the policy's representative).
                                    if w.reps[v].file == EXTRA && r.file != EXTRA {
                                        replaced.insert(v as u32, r);
                                    }
                                    v as u32
                                }
                                None => {
                                    added.push(r);
                                    (nv + added.len() - 1) as u32
                                }
                            };
                        }
                        triangles.push(*m);
                    }
                }
            }
            let tile_vertices: Vec<u32> =
                (0..nv as u32).filter(|&v| w.in_tile[v as usize]).collect();
            let degree = |v: u32| match bad_slot[v as usize] {
                NONE => w.degree[v as usize],
                i => stars[i as usize].len() as u32,
            };
            let owned: Vec<usize> = (0..triangles.len() / 3).collect();
            let reps = Reps {
                base: w.reps,
                added: &added,
                replaced: Some(&replaced),
            };
            return Ok(Some(self.share(
                &reps,
                &triangles,
                &[],
                &tile_vertices,
                degree,
                &owned,
                own,
            )));
        }
        Ok(None)
    }

    /// Loads the chunks of `window` (with the whole set's hull vertices when `with_extras`,
    /// and the segments it needs) and triangulates them with `region` as the rectangle whose
    /// points are all loaded: the window's distinct points, the triangulation, and whether
    /// the window is the whole set. `None` when the window has too few points or all are
    /// collinear, and is not the whole set (it must widen).
    fn grow(
        &mut self,
        window: &FxHashSet<usize>,
        with_extras: bool,
        region: &Rect,
    ) -> Result<Option<(Vec<Rec>, tingrow::region::RegionTriangulation, bool)>, StreamError> {
        let mut segments: Vec<u32> = Vec::new();
        let mut ids: Vec<usize> = window.iter().copied().collect();
        ids.sort_unstable();
        // Sized once from the chunk counts (growing by doubling copies the window's records
        // several times and touches twice their memory).
        let loaded: u64 = ids.iter().map(|&id| self.b.counts[id]).sum();
        let mut records = Vec::with_capacity(loaded as usize + self.extras.len());
        for &id in &ids {
            read_chunk(self.dir, id, &mut records)?;
        }
        let full = records.len() as u64 == self.b.points;
        // The hull vertices of the whole set join every window (after its own records,
        // marked, never representatives of a loaded point): then the window's hull is the
        // whole set's, and every fan of a tile point is closed or ends at hull edges of the
        // whole set. They are outside the loaded chunks or duplicates of loaded points, so
        // `region`'s finality and the chunk test stay sound ("the loaded points and possibly
        // more"), and a final triangle never has one as a vertex unless loaded. (Only once a
        // fan was found open: far hull vertices make long slivers, slow to grow, and interior
        // tiles never need them.)
        if !full && with_extras {
            records.extend(self.extras.iter().copied());
        }
        if let Some(lines) = self.lines {
            self.window_segments(lines, &ids, window, &mut segments, &mut records);
        }
        let (reps, _) = distinct(&records, self.policy, Some(&self.pool));
        self.stats.peak_window_points = self.stats.peak_window_points.max(records.len() as u64);
        self.stats.windows += 1;
        self.stats.window_points += records.len() as u64;
        drop(records);
        let xy: Vec<[f64; 2]> = reps.iter().map(|r| r.xy).collect();
        let pairs = match self.lines {
            None => Vec::new(),
            Some(lines) => constraint_pairs(lines, &segments, &reps)?,
        };
        let result =
            triangulate_region_threads(&xy, &pairs, region, &self.domain, Seed::Hull, self.threads);
        match result {
            Ok(part) => Ok(Some((reps, part, full))),
            Err(tingrow::Error::TooFewPoints { .. } | tingrow::Error::AllCollinear { .. })
                if !full =>
            {
                Ok(None)
            }
            Err(e) => Err(e.into()),
        }
    }

    /// The other tiles not yet `done` that are complete in the window the last tile had to
    /// widen (its chunks hold all their points), each with its share, in row-major order;
    /// marked done. The window is dropped after. This is what keeps a sweep over windows that
    /// widen far linear ([`Kept`]): the tiles a widened window serves are taken from it at
    /// once, out of the sweep's order (the front and the tiles' files do not depend on the
    /// order), without keeping any window beyond its tile.
    pub fn tiles_from_kept(
        &mut self,
        done: &mut [bool],
    ) -> Result<Vec<(usize, usize, Owned)>, StreamError> {
        let mut out = Vec::new();
        let Some(mut kept) = self.kept.take() else {
            return Ok(out);
        };
        let g = &self.plan.grid;
        let (cols, rows) = g.tiles();
        for round in 1.. {
            let (mut x, mut y) = ((usize::MAX, 0), (usize::MAX, 0));
            for &id in &kept.window {
                let (cx, cy) = (id % g.nx(), id / g.nx());
                x = (x.0.min(cx / g.m), x.1.max(cx / g.m + 1));
                y = (y.0.min(cy / g.m), y.1.max(cy / g.m + 1));
            }
            let mut need = Need::default();
            let mut allowance = Allowance::new(4 * kept.reps.len());
            self.peek.clear();
            for ty in y.0..y.1.min(rows) {
                for tx in x.0..x.1.min(cols) {
                    if done[ty * cols + tx] {
                        continue;
                    }
                    let own = g.tile_points(&self.b.counts, tx, ty);
                    if own == 0 {
                        continue;
                    }
                    if let Some(share) =
                        self.kept_share(&mut kept, tx, ty, own, &mut need, &mut allowance)?
                    {
                        done[ty * cols + tx] = true;
                        self.stats.tiles_with_points += 1;
                        self.stats.tiles_reused += 1;
                        out.push((tx, ty, share));
                    }
                }
            }
            // Tiles inside the window that are not complete in it (their disks reach beyond
            // it: the shapes that widen far) widen it together, one triangulation for all of
            // them, as a tile's own window widens; from the third round on it also doubles,
            // so the rounds are logarithmic. At the whole set every tile is complete.
            if kept.full || (need.chunks.is_empty() && !need.unbounded && !need.open_fan) {
                break;
            }
            let mut window = kept.window.clone();
            let before = window.len();
            window.extend(need.chunks.iter().copied());
            let first_extras = need.open_fan && !kept.with_extras;
            let with_extras = kept.with_extras || need.open_fan;
            if need.unbounded || (window.len() == before && !first_extras) || round >= 3 {
                grow_window(&mut window, g, &self.b.counts);
            }
            self.stats.widened += 1;
            let region = kept.region;
            drop(kept);
            let Some((reps, part, full)) = self.grow(&window, with_extras, &region)? else {
                break; // too few points to grow: the tiles left load their own windows
            };
            kept = Kept::new(g, window, full, reps, part, with_extras, region);
        }
        Ok(out)
    }

    /// Tile `(tx, ty)` from the kept window, when its chunks are in it and it is complete
    /// there (the argument is at [`Kept`]); `None` otherwise. Each triangle's finality is
    /// tested once, whichever tile asks first.
    fn kept_share(
        &self,
        kept: &mut Kept,
        tx: usize,
        ty: usize,
        own: u64,
        need: &mut Need,
        allowance: &mut Allowance,
    ) -> Result<Option<Owned>, StreamError> {
        let g = &self.plan.grid;
        let m = g.m;
        if !kept.full {
            for cy in ty * m..(ty + 1) * m {
                for cx in tx * m..(tx + 1) * m {
                    let id = g.chunk_id(cx, cy);
                    if self.b.counts[id] > 0 && !kept.window.contains(&id) {
                        return Ok(None);
                    }
                }
            }
        }
        let t = ty * g.tiles().0 + tx;
        let verts = &kept.by_tile[kept.tile_start[t] as usize..kept.tile_start[t + 1] as usize];
        // Only a tile whose own first window (the tile and its ring) is inside this one says
        // what it needs: one at the window's edge fails for want of its ring, and widening
        // the window for it would grow it over tiles that need no more than their own.
        let mut scratch = Need::default();
        let (rx, ry) = g.tile_and_ring(tx, ty);
        let inside = (ry.0..ry.1).all(|cy| {
            (rx.0..rx.1).all(|cx| {
                let id = g.chunk_id(cx, cy);
                self.b.counts[id] == 0 || kept.window.contains(&id)
            })
        });
        let need = if inside { need } else { &mut scratch };
        if !kept.full {
            // Every triangle at a point of the tile is tested (each once per window, whichever
            // tile asks first; what a non-final one needs is recorded then), so that a failed
            // tile tells the next round all it needs.
            let mut complete = true;
            for &v in verts {
                for i in kept.start[v as usize]..kept.start[v as usize + 1] {
                    let k = kept.star[i as usize] as usize;
                    match kept.state[k] {
                        FINAL => continue,
                        OPEN => {
                            complete = false;
                            continue;
                        }
                        _ => {}
                    }
                    let abc = kept.tri.triangle(k).map(|w| kept.reps[w as usize].xy);
                    let constrained = constrained_edges(&kept.tri, k);
                    let blockers = kept
                        .near
                        .blockers(&kept.tri, k, |w| kept.reps[w as usize].xy);
                    let before = need.chunks.len();
                    let extra = kept
                        .tri
                        .triangle(k)
                        .iter()
                        .any(|&w| kept.reps[w as usize].file == EXTRA);
                    let bounded = self.disk_needs(
                        abc,
                        extra,
                        constrained,
                        &blockers,
                        &kept.window,
                        allowance,
                        &mut need.chunks,
                    )?;
                    need.unbounded |= !bounded;
                    let fin = bounded && need.chunks.len() == before;
                    kept.state[k] = if fin { FINAL } else { OPEN };
                    complete &= fin;
                }
                if let Some(&(prev, next)) = kept.hull_nb.get(&v) {
                    let at = |w: u32| kept.reps[w as usize].xy;
                    let whole = (key(at(prev)), key(at(next)));
                    if self.hull.get(&key(at(v))) != Some(&whole) {
                        complete = false;
                        need.open_fan = true;
                        if kept.with_extras {
                            self.fan_chunks(
                                at(v),
                                [at(prev), at(next)],
                                &kept.window,
                                &mut need.chunks,
                            );
                        }
                    }
                }
            }
            if !complete {
                return Ok(None);
            }
        }
        let mut owned: Vec<usize> = Vec::new();
        for &v in verts {
            let p = kept.reps[v as usize].xy;
            for &k in kept.star(v) {
                let tv = kept.tri.triangle(k as usize);
                if tv
                    .iter()
                    .all(|&w| w == v || lex_less(p, kept.reps[w as usize].xy))
                {
                    owned.push(k as usize);
                }
            }
        }
        owned.sort_unstable();
        let degree = |v: u32| kept.star(v).len() as u32;
        Ok(Some(self.share(
            &Reps::of(&kept.reps),
            &kept.tri.triangles,
            &kept.tri.constrained,
            verts,
            degree,
            &owned,
            own,
        )))
    }

    /// A tile's share of a complete window, renumbered compactly: the tile's vertices first
    /// (`tile_vertices`, window indices, with their full degrees), then the other vertices of
    /// the owned triangles (`owned`, window triangle indices); the constrained
    /// edges the tile lists; the duplicates merged in the tile, which holds `own` records
    /// (each distinct location of the tile is one tile vertex: the tile's chunks are loaded,
    /// so no added record stands for a location there).
    #[allow(clippy::too_many_arguments)]
    fn share(
        &self,
        reps: &Reps<'_>,
        triangles: &[u32],
        constrained: &[bool],
        tile_vertices: &[u32],
        degree: impl Fn(u32) -> u32,
        owned: &[usize],
        own: u64,
    ) -> Owned {
        // Window vertex → share vertex (a dense table: 4 bytes a window point, fewer than a
        // hash map's entries for the tile's vertices).
        let mut local: Vec<u32> = vec![NONE; reps.len()];
        let mut out = Owned {
            reps: Vec::with_capacity(tile_vertices.len()),
            in_tile: Vec::with_capacity(tile_vertices.len()),
            degree: Vec::with_capacity(tile_vertices.len()),
            triangles: Vec::with_capacity(owned.len()),
            edges: Vec::new(),
            duplicates: own - tile_vertices.len() as u64,
        };
        for &v in tile_vertices {
            local[v as usize] = out.reps.len() as u32;
            out.reps.push(reps.get(v));
            out.in_tile.push(true);
            out.degree.push(degree(v));
        }
        let mut id = |v: u32, out: &mut Owned| {
            let slot = &mut local[v as usize];
            if *slot == NONE {
                *slot = out.reps.len() as u32;
                out.reps.push(reps.get(v));
                out.in_tile.push(false);
                out.degree.push(0);
            }
            *slot
        };
        // One order whichever window the tile came from (so a tile's file is the same bytes
        // from its own window, from a widened neighbour's, or from a job's task): each
        // triangle from its lexicographically smallest vertex, the triangles by their
        // vertices' coordinates in that order, lexicographically. The vertices are ranked
        // once (sorted by [`lex_key`], whose order is the lexicographic order of the exact
        // coordinates), so a triangle's smallest vertex is the one of smallest rank and the
        // triangles sort by ranks, the same order as by the coordinates themselves. (Before
        // 2026-12-25 the vertices were ranked by [`key`], whose order differs for negative
        // coordinates: such tiles list their triangles in another order now, the same set.)
        let mut rank: Vec<u32> = vec![NONE; reps.len()];
        let mut vertices: Vec<u32> = Vec::with_capacity(tile_vertices.len());
        for &k in owned {
            for &v in &triangles[3 * k..3 * k + 3] {
                if rank[v as usize] == NONE {
                    rank[v as usize] = 0;
                    vertices.push(v);
                }
            }
        }
        // The keys are read and sorted on the sweep's threads (one random record read a
        // vertex); distinct vertices have distinct keys, so the order is one thread's.
        let keyed = |v: &u32| (lex_key(reps.get(*v).xy), *v);
        let used: Vec<(Key, u32)> = self.pool.install(|| {
            let mut used: Vec<(Key, u32)> = vertices.par_iter().map(keyed).collect();
            used.par_sort_unstable();
            used
        });
        drop(vertices);
        for (r, &(_, v)) in used.iter().enumerate() {
            rank[v as usize] = r as u32;
        }
        drop(used);
        // Each triangle as (its smallest rank and the next one in CCW order, the triangle,
        // the rotation that starts it there). A directed edge belongs to one triangle, so
        // the two ranks are a unique key: sorted on the sweep's threads, one order.
        let ranked = |&k: &usize| {
            let rk = [0, 1, 2].map(|i| rank[triangles[3 * k + i] as usize]);
            let r = if rk[0] < rk[1] && rk[0] < rk[2] {
                0
            } else if rk[1] < rk[2] {
                1
            } else {
                2
            };
            (
                (rk[r] as u64) << 32 | rk[(r + 1) % 3] as u64,
                k as u32,
                r as u8,
            )
        };
        let order: Vec<(u64, u32, u8)> = self.pool.install(|| {
            let mut order: Vec<(u64, u32, u8)> = owned.par_iter().map(ranked).collect();
            order.par_sort_unstable_by_key(|o| o.0);
            order
        });
        drop(rank);
        for (slot, &(_, k, r)) in order.iter().enumerate() {
            let (k, r) = (k as usize, r as usize);
            let e = |i: usize| 3 * k + (r + i) % 3;
            let t = [0, 1, 2].map(|i| id(triangles[e(i)], &mut out));
            out.triangles.push(t);
            // A constrained edge is listed by the triangle on its left when it runs from its
            // lexicographically smaller end, or else (a hull edge of the whole set, with no
            // triangle on that side) by its one triangle: each edge once, by the owner of
            // that triangle.
            if constrained.is_empty() {
                continue;
            }
            for i in 0..3 {
                if !constrained[e(i)] {
                    continue;
                }
                let (u, v) = (t[i], t[(i + 1) % 3]);
                let (pu, pv) = (out.reps[u as usize].xy, out.reps[v as usize].xy);
                let hull_edge = self.hull.get(&key(pu)).is_some_and(|h| h.1 == key(pv));
                if lex_less(pu, pv) || hull_edge {
                    out.edges.push((slot, [u, v]));
                }
            }
        }
        out
    }
}

type Span = (usize, usize);

/// The lexicographically smallest vertex of `t` (the one whose tile owns it), with `at`
/// giving coordinates.
fn smallest(t: [u32; 3], at: impl Fn(u32) -> [f64; 2]) -> u32 {
    t.into_iter()
        .reduce(|a, b| if lex_less(at(b), at(a)) { b } else { a })
        .expect("three vertices")
}

/// Which edges of triangle `t` are constrained (edge `i`: from its vertex `i` to `i + 1`).
fn constrained_edges(tri: &tingrow::Triangulation, t: usize) -> [bool; 3] {
    if tri.constrained.is_empty() {
        return [false; 3];
    }
    [0, 1, 2].map(|i| tri.constrained[3 * t + i])
}

/// The window's segments as pairs of indices into its distinct points `reps` (every endpoint
/// is one: loaded with its chunk, or added by [`Sweep::window_segments`]).
fn constraint_pairs(
    lines: &Lines,
    segments: &[u32],
    reps: &[Rec],
) -> Result<Vec<[u32; 2]>, StreamError> {
    let mut at: FxHashMap<Key, u32> = FxHashMap::default();
    for &s in segments {
        for v in lines.segments[s as usize] {
            at.insert(key(lines.xy(v)), NONE);
        }
    }
    for (i, r) in reps.iter().enumerate() {
        if let Some(slot) = at.get_mut(&key(r.xy)) {
            *slot = i as u32;
        }
    }
    segments
        .iter()
        .map(|&s| {
            let [a, b] = lines.segments[s as usize];
            let (ia, ib) = (at[&key(lines.xy(a))], at[&key(lines.xy(b))]);
            if ia == NONE || ib == NONE {
                return Err(StreamError::Core(tingrow::Error::Internal {
                    algorithm: tingrow::Algorithm::Growth,
                    invariant: tingrow::Invariant::ConstraintWalk { a, b },
                }));
            }
            Ok([ia, ib])
        })
        .collect()
}

/// The tiles (`ty * columns + tx`) that hold a record of `hull`.
fn hull_tiles(g: &Grid, hull: &[Rec]) -> FxHashSet<usize> {
    let cols = g.tiles().0;
    hull.iter()
        .map(|r| {
            let (cx, cy) = g.chunk_of(r.xy);
            (cy / g.m) * cols + cx / g.m
        })
        .collect()
}

/// Adds the point-holding chunks of a rectangle of chunks to a window.
fn add_rect(window: &mut FxHashSet<usize>, x: Span, y: Span, g: &Grid, counts: &[u64]) {
    for cy in y.0..y.1 {
        for cx in x.0..x.1 {
            let id = g.chunk_id(cx, cy);
            if counts[id] > 0 {
                window.insert(id);
            }
        }
    }
}

/// Grows a window to the chunk rectangle around it, enlarged by its own size on every side.
fn grow_window(window: &mut FxHashSet<usize>, g: &Grid, counts: &[u64]) {
    let (mut x, mut y) = ((usize::MAX, 0), (usize::MAX, 0));
    for &id in window.iter() {
        let (cx, cy) = (id % g.nx(), id / g.nx());
        x = (x.0.min(cx), x.1.max(cx + 1));
        y = (y.0.min(cy), y.1.max(cy + 1));
    }
    if x.0 == usize::MAX {
        x = (0, g.nx());
        y = (0, g.ny());
    }
    let k = (x.1 - x.0).max(y.1 - y.0).max(1);
    let x = (x.0.saturating_sub(k), (x.1 + k).min(g.nx()));
    let y = (y.0.saturating_sub(k), (y.1 + k).min(g.ny()));
    add_rect(window, x, y, g, counts);
}

/// A float enclosure of a triangle's closed circumdisk: the computed centre, the computed
/// distance from it to the first vertex, and the centre's proven error bound `e`
/// ([`tingrow::circumcentre`]).
struct FloatDisk {
    centre: [f64; 2],
    radius: f64,
    error: f64,
    /// A bound on the true disk's reach from `centre` (for choosing chunks only).
    reach: f64,
}

/// Relative slack covering the roundings below (a few units of 2⁻⁵³, taken far larger).
const SLACK: f64 = 1e-12;

impl FloatDisk {
    fn of([a, b, c]: [[f64; 2]; 3]) -> Option<FloatDisk> {
        let cc = tingrow::circumcentre(a, b, c);
        let radius = (cc.centre[0] - a[0]).hypot(cc.centre[1] - a[1]);
        let reach = (radius + 2.0 * cc.error) * (1.0 + SLACK);
        (cc.error.is_finite() && reach.is_finite()).then_some(FloatDisk {
            centre: cc.centre,
            radius,
            error: cc.error,
            reach,
        })
    }

    /// A box holding the part of the exact closed disk on `r`'s side of the line through
    /// `p` and `q` (vertices of the triangle, `r` the third), when that part is surely a
    /// minor cap (or a half-disk); `None` otherwise.
    ///
    /// Proof: the cap on `r`'s side is at most a half-disk when the angle at `r` is not
    /// acute (the inscribed angle over the chord `pq`), that is when
    /// `(p − r)·(q − r) ≤ 0`; the computed dot product is within `SLACK·(|dx₁dx₂| + |dy₁dy₂|)`
    /// of the exact one (two rounded differences per factor, two products, a sum: a few
    /// units of 2⁻⁵³), so "computed + that ≤ 0" proves it. Every point of such a cap lies at
    /// most its height `h` from the line, and projects into the chord (the cap's slices
    /// parallel to the chord are chords of the disk no longer than `pq`, centred on the
    /// foot of the centre, the chord's midpoint); with `L = |pq|` and radius `R`,
    /// `h (2R − h) = (L/2)²` (intersecting chords) and `h ≤ R`, so `h ≤ L² / (4R)`. A lower
    /// bound of `R` is `ρ(1 − SLACK) − e` (`ρ` within `1 ± SLACK` of `|c − a|`, and
    /// `|c − c*| ≤ e`; see [`FloatDisk::may_meet`]), an upper bound of `L²` is its computed
    /// value times `1 + SLACK`; so the cap lies in the box of `p` and `q` widened by
    /// `h̄ = L²(1 + SLACK)² / (4(ρ(1 − SLACK) − e))` on every side, computed here with one
    /// more relative `SLACK` on each side's coordinate for the rounding of the sums.
    fn cap_box(&self, p: [f64; 2], q: [f64; 2], r: [f64; 2]) -> Option<Rect> {
        let (dx1, dy1, dx2, dy2) = (p[0] - r[0], p[1] - r[1], q[0] - r[0], q[1] - r[1]);
        let dot = dx1 * dx2 + dy1 * dy2;
        let slack = SLACK * ((dx1 * dx2).abs() + (dy1 * dy2).abs());
        let not_acute = dot + slack <= 0.0; // false on NaN
        if !not_acute {
            return None;
        }
        let r_low = self.radius * (1.0 - SLACK) - self.error;
        let bounded = r_low > 0.0; // false on NaN
        if !bounded {
            return None;
        }
        let l2 = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
        let h = l2 * (1.0 + SLACK) * (1.0 + SLACK) / (4.0 * r_low);
        let lo = |a: f64, b: f64| {
            let v = a.min(b) - h;
            v - v.abs() * SLACK
        };
        let hi = |a: f64, b: f64| {
            let v = a.max(b) + h;
            v + v.abs() * SLACK
        };
        let cap = Rect::new(
            [lo(p[0], q[0]), lo(p[1], q[1])],
            [hi(p[0], q[0]), hi(p[1], q[1])],
        );
        (h.is_finite()
            && cap.min[0].is_finite()
            && cap.max[0].is_finite()
            && cap.min[1].is_finite()
            && cap.max[1].is_finite())
        .then_some(cap)
    }

    /// False only if the exact closed circumdisk surely misses the closed box `r`.
    ///
    /// Proof: let `c*` be the exact centre, `R = |c* − a|` the exact radius, `c` the computed
    /// centre with `|c − c*| ≤ e`. The computed radius `ρ` (a difference, a square root of a sum
    /// of squares: each step relative error ≤ 2⁻⁵³) is within `(1 ± SLACK)` of `|c − a|`, so
    /// `R ≤ ρ(1 + SLACK) + e`. The computed distance `d` from `c` to the box (clamped
    /// differences, then `hypot`) is within `(1 ± SLACK)` of the exact distance from `c`, so the
    /// distance from `c*` to the box is at least `d(1 − SLACK) − e`. The disk misses the box
    /// when that exceeds `R`, which `d(1 − SLACK) − 2e > ρ(1 + SLACK)` guarantees. A NaN
    /// anywhere makes the comparison false, hence "may meet".
    fn may_meet(&self, r: &Rect) -> bool {
        let dx = (r.min[0] - self.centre[0])
            .max(self.centre[0] - r.max[0])
            .max(0.0);
        let dy = (r.min[1] - self.centre[1])
            .max(self.centre[1] - r.max[1])
            .max(0.0);
        let d = dx.hypot(dy);
        let misses = d * (1.0 - SLACK) - 2.0 * self.error > self.radius * (1.0 + SLACK);
        !misses
    }
}

/// True if every point of the closed box `bx` is hidden from the interior of the triangle
/// `abc` by the segment `s` (a constrained edge): every segment from a point inside the
/// triangle to a point of the box crosses the relative interior of `s`. Exact (`orient2d`).
///
/// Proof. Let `s = uw`, and let the triangle lie on the closed *near* side of the line `uw`
/// (its interior then strictly on it). For a point `q` strictly on the far side, the points
/// `p` strictly on the near side whose segment `pq` crosses the open segment `(u, w)` form an
/// open convex wedge `C_q` (apex `q`, bounded by the lines `qu`, `qw`). The interior of the
/// triangle lies in `C_q` iff the closed triangle lies in its closure, that is iff each vertex
/// `v` is on the closed near side and the line `vq` meets the line `uw` in the closed segment
/// `[u, w]`, which is `orient(v, q, u) · orient(v, q, w) ≤ 0` (a vertex on `uw` meets it at
/// itself: inside `[u, w]` exactly when the product is zero or negative). For a fixed `v`,
/// the far points `q` that pass are a convex set (the open far half-plane cut by the closed
/// cone from `v` through `[u, w]`, or the whole half-plane when `v ∈ [u, w]`), so the box
/// passes when its four corners do. A point of the whole set that splits `s` but was not
/// loaded lies on the line `uw`: the box that holds it is not strictly on the far side, so it
/// is never discounted, and a sightline within the disk through it needs it in the disk,
/// where its chunk counts.
fn hidden_behind(abc: [[f64; 2]; 3], [u, w]: [[f64; 2]; 2], bx: &Rect) -> bool {
    use tingrow::predicates::orient2d;
    let sides = abc.map(|v| orient2d(u, w, v));
    let near = if sides.iter().all(|&o| o >= 0.0) && sides.iter().any(|&o| o > 0.0) {
        1.0
    } else if sides.iter().all(|&o| o <= 0.0) && sides.iter().any(|&o| o < 0.0) {
        -1.0
    } else {
        return false;
    };
    let corners = [
        [bx.min[0], bx.min[1]],
        [bx.max[0], bx.min[1]],
        [bx.max[0], bx.max[1]],
        [bx.min[0], bx.max[1]],
    ];
    corners.iter().all(|&q| {
        let far = orient2d(u, w, q) * near < 0.0;
        far && abc.iter().all(|&v| {
            let (a, b) = (orient2d(v, q, u), orient2d(v, q, w));
            !((a > 0.0 && b > 0.0) || (a < 0.0 && b < 0.0))
        })
    })
}

/// Whether two closed boxes meet.
fn boxes_meet(a: &Rect, b: &Rect) -> bool {
    a.min[0] <= b.max[0] && b.min[0] <= a.max[0] && a.min[1] <= b.max[1] && b.min[1] <= a.max[1]
}

/// True if a triangle survives `max_edge`.
fn short_enough(reps: &[Rec], t: [u32; 3], max_edge: Option<f64>) -> bool {
    let Some(l) = max_edge else { return true };
    let d2 = |a: u32, b: u32| {
        let (p, q) = (reps[a as usize].xy, reps[b as usize].xy);
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
    };
    let lim = l * l;
    d2(t[0], t[1]) <= lim && d2(t[1], t[2]) <= lim && d2(t[2], t[0]) <= lim
}

/// Runs the sweep over every tile and writes the output.
pub(crate) fn run(
    plan: &Plan,
    b: &Bucketed,
    dir: &Path,
    options: &StreamOptions,
    lines: Option<&Lines>,
    output: &Output,
    control: &dyn Control,
) -> Result<StreamSummary, StreamError> {
    let g = &plan.grid;
    let (cols, rows) = g.tiles();
    let crs = options.crs.clone().or_else(|| b.crs.clone());
    let layout = Layout {
        classification: b.classification,
        intensity: b.intensity,
        crs: crs.clone(),
    };
    let mut sweep = Sweep::new(plan, b, dir, options)?.with_lines(lines);
    let t0 = Instant::now();
    let mut sink = match output {
        Output::Mesh(_) => Some(MeshSink::new(dir, b.has_z)?),
        Output::Tiles(_) => None,
    };
    let staging = match output {
        Output::Tiles(out) => {
            std::fs::create_dir_all(out).map_err(|e| tingrow_io::IoError::from_io(out, e))?;
            Some(
                tempfile::Builder::new()
                    .prefix(".tingrow-tiles-")
                    .tempdir_in(out)
                    .map_err(|e| tingrow_io::IoError::from_io(out, e))?,
            )
        }
        Output::Mesh(_) => None,
    };
    let mut front: FxHashMap<(u64, u64), Front> = FxHashMap::default();
    let mut tiles: Vec<TileInfo> = Vec::new();
    let total = (cols * rows) as u64;
    let mut done = vec![false; cols * rows];
    for ty in 0..rows {
        for tx in 0..cols {
            if done[ty * cols + tx] {
                continue;
            }
            if !control.keep_going((ty * cols + tx) as u64, total) {
                return Err(tingrow::Error::Cancelled.into());
            }
            let Some(owned) = sweep.tile(tx, ty)? else {
                continue;
            };
            done[ty * cols + tx] = true;
            let mut batch = vec![(tx, ty, owned)];
            batch.extend(sweep.tiles_from_kept(&mut done)?);
            for (tx, ty, owned) in batch {
                sweep.stats.duplicates += owned.duplicates;
                let reps = &owned.reps;
                let kept = |t: &&[u32; 3]| short_enough(reps, **t, options.max_edge);
                let n_kept = owned.triangles.iter().filter(kept).count() as u64;
                sweep.stats.dropped_by_max_edge += owned.triangles.len() as u64 - n_kept;
                sweep.stats.triangles += n_kept;
                match &mut sink {
                    Some(sink) => {
                        // One front lookup a vertex of the share (not one a corner): its
                        // number so far, its full degree if the tile holds it; the corners
                        // written are subtracted after the triangles.
                        let keys: Vec<Key> = reps.iter().map(|r| key(r.xy)).collect();
                        let mut uses = vec![0i64; keys.len()];
                        for t in &owned.triangles {
                            for &v in t {
                                uses[v as usize] += 1;
                            }
                        }
                        // A tile vertex whose triangles are all in this share (its full
                        // degree) is in no other share (each triangle is owned by one
                        // tile), so it never enters the front: it is numbered when written
                        // here. The others are looked up (written before?) and stay until
                        // their last triangle is out.
                        let complete =
                            |v: usize| owned.in_tile[v] && uses[v] == i64::from(owned.degree[v]);
                        let mut ids: Vec<u32> = Vec::with_capacity(keys.len());
                        for (v, &k) in keys.iter().enumerate() {
                            if complete(v) {
                                ids.push(NONE);
                                continue;
                            }
                            let f = front.entry(k).or_default();
                            if owned.in_tile[v] {
                                f.done = true;
                                f.remaining += i64::from(owned.degree[v]);
                            }
                            ids.push(f.id);
                        }
                        sweep.stats.peak_front_vertices =
                            sweep.stats.peak_front_vertices.max(front.len() as u64);
                        let mut next_edge = 0;
                        for (slot, t) in owned.triangles.iter().enumerate() {
                            let keep = short_enough(reps, *t, options.max_edge);
                            let mut face = [0u32; 3];
                            for (out, &v) in face.iter_mut().zip(t) {
                                let v = v as usize;
                                if keep && ids[v] == NONE {
                                    ids[v] = sink.vertex(&layout, &reps[v])?;
                                }
                                *out = ids[v];
                            }
                            if keep {
                                sink.face(face)?;
                            }
                            // This triangle's listed edges (in triangle order).
                            while let Some(&(k, [u, v])) = owned.edges.get(next_edge) {
                                if k != slot {
                                    break;
                                }
                                next_edge += 1;
                                if keep {
                                    sink.edge([ids[u as usize], ids[v as usize]])?;
                                }
                            }
                        }
                        for (v, k) in keys.iter().enumerate() {
                            if complete(v) {
                                continue;
                            }
                            let f = front.get_mut(k).expect("entered above");
                            f.id = ids[v];
                            f.remaining -= uses[v];
                            if f.done && f.remaining == 0 {
                                front.remove(k);
                            }
                        }
                    }
                    None => {
                        let staging = staging.as_ref().expect("tiled output");
                        let (verts, faces, edges) = tile_mesh(&owned, options.max_edge);
                        if faces.is_empty() {
                            continue;
                        }
                        let name = format!("{tx}_{ty}.ply");
                        write_tile(
                            &staging.path().join(&name),
                            &layout,
                            b.has_z,
                            &verts,
                            &faces,
                            &edges,
                        )?;
                        sweep.stats.vertices += verts.len() as u64;
                        tiles.push(TileInfo {
                            col: tx,
                            row: ty,
                            path: PathBuf::from(name),
                            vertices: verts.len() as u64,
                            triangles: faces.len() as u64,
                        });
                    }
                }
            }
        }
    }
    // Tiles taken from a widened window came out of the sweep's order.
    tiles.sort_by_key(|t| (t.row, t.col));
    sweep.stats.seconds[2] = t0.elapsed().as_secs_f64();
    sweep.stats.proven_by_points = sweep.peek.proven();
    let t1 = Instant::now();
    if sweep.stats.triangles == 0 && sweep.stats.dropped_by_max_edge == 0 {
        return Err(tingrow::Error::AllCollinear {
            distinct: (b.points - sweep.stats.duplicates) as usize,
        }
        .into());
    }
    // The sweep is over: no window reads a chunk again. Their disk goes before the output is
    // assembled (at 500M points the chunks are 17.5 GB beside the bodies and the PLY).
    for id in 0..g.chunks() {
        let path = crate::bucket::chunk_path(dir, id);
        match std::fs::remove_file(&path) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(tingrow_io::IoError::from_io(&path, e).into()),
        }
    }
    let mut outputs = Vec::new();
    match output {
        Output::Mesh(out) => {
            let sink = sink.expect("one mesh");
            sweep.stats.vertices = sink.vertex_count;
            sink.finish(out, &layout)?;
            outputs.push(out.clone());
        }
        Output::Tiles(out) => {
            let staging = staging.expect("tiled output");
            for t in &mut tiles {
                let to = out.join(&t.path);
                let from = staging.path().join(&t.path);
                std::fs::rename(&from, &to).map_err(|e| tingrow_io::IoError::from_io(&to, e))?;
                t.path = to.clone();
                outputs.push(to);
            }
            let index = tiles_json(g, &crs, &tiles, &sweep.stats);
            let path = out.join("tiles.json");
            tingrow_io::write_file_atomically(&path, |w| {
                serde_json::to_writer_pretty(&mut *w, &index).map_err(std::io::Error::other)
            })?;
            outputs.push(path);
        }
    }
    sweep.stats.seconds[3] = t1.elapsed().as_secs_f64();
    let s = &mut sweep.stats;
    s.estimated_peak_bytes =
        (s.peak_buffer_bytes + s.largest_file_points * FILE_BYTES_PER_POINT).max(
            s.peak_window_points * WINDOW_BYTES_PER_POINT
                + s.peak_front_vertices * FRONT_BYTES
                + s.hull_vertices * FRONT_BYTES,
        ) + lines.map_or(0, Lines::bytes);
    Ok(StreamSummary {
        stats: sweep.stats,
        crs,
        has_z: b.has_z,
        outputs,
        tiles,
    })
}

/// The mesh of a tile's owned triangles (those `max_edge` keeps): its vertices, numbered in
/// the order the triangles first use them, the triangles in those numbers, and the listed
/// constrained edges of the kept triangles.
pub(crate) fn tile_mesh(
    owned: &Owned,
    max_edge: Option<f64>,
) -> (Vec<Rec>, Vec<[u32; 3]>, Vec<[u32; 2]>) {
    let reps = &owned.reps;
    let mut local: FxHashMap<u32, u32> = FxHashMap::default();
    let mut verts: Vec<Rec> = Vec::new();
    let mut faces: Vec<[u32; 3]> = Vec::new();
    let kept: Vec<bool> = owned
        .triangles
        .iter()
        .map(|t| short_enough(reps, *t, max_edge))
        .collect();
    for t in owned
        .triangles
        .iter()
        .zip(&kept)
        .filter(|(_, &k)| k)
        .map(|(t, _)| t)
    {
        let mut ids = [0u32; 3];
        for (slot, &v) in ids.iter_mut().zip(t) {
            *slot = *local.entry(v).or_insert_with(|| {
                verts.push(reps[v as usize]);
                (verts.len() - 1) as u32
            });
        }
        faces.push(ids);
    }
    let edges = owned
        .edges
        .iter()
        .filter(|(k, _)| kept[*k])
        .map(|(_, e)| e.map(|v| local[&v]))
        .collect();
    (verts, faces, edges)
}

/// `tiles.json`: the grid (origin, tile size, columns, rows), the CRS, the format and every
/// tile's file and counts.
pub(crate) fn tiles_json(
    g: &Grid,
    crs: &Option<tingrow_io::Crs>,
    tiles: &[TileInfo],
    s: &StreamStats,
) -> serde_json::Value {
    let (cols, rows) = g.tiles();
    serde_json::json!({
        "format": "ply",
        "origin": g.origin,
        "tile_size": g.tile_size,
        "columns": cols,
        "rows": rows,
        "ownership": "a tile owns the triangles whose lexicographically smallest vertex lies in it: origin + col * tile_size <= x < origin + (col + 1) * tile_size (the first and last columns and rows extend to infinity), the same for y",
        "crs": crs.as_ref().map(|c| serde_json::json!({"epsg": c.epsg, "name": c.name, "wkt": c.wkt})),
        "points": s.points,
        "triangles": s.triangles,
        "vertices": s.vertices,
        "tiles": tiles.iter().map(|t| serde_json::json!({
            "col": t.col,
            "row": t.row,
            "file": t.path.file_name().map(|f| f.to_string_lossy().into_owned()),
            "vertices": t.vertices,
            "triangles": t.triangles,
        })).collect::<Vec<_>>(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The lattice points of the circle of radius `r` about the origin.
    fn lattice_circle(r: i64) -> Vec<[i64; 2]> {
        let mut pts = Vec::new();
        for x in -r..=r {
            let y2 = r * r - x * x;
            let y = (y2 as f64).sqrt().round() as i64;
            if y * y == y2 {
                pts.push([x, y]);
                if y != 0 {
                    pts.push([x, -y]);
                }
            }
        }
        pts
    }

    fn orient(a: [i64; 2], b: [i64; 2], c: [i64; 2]) -> i128 {
        let (a, b, c) = (a.map(i128::from), b.map(i128::from), c.map(i128::from));
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Whenever [`hidden_behind`] says a box is hidden, every sampled segment from a
        /// point strictly inside the triangle to a point of the box properly crosses the
        /// segment's open interior (exact signs); and it says so for some boxes (the test is
        /// not vacuous).
        #[test]
        fn a_hidden_box_is_seen_only_through_the_segment(
            half in 0.5f64..50.0,
            tri in prop::array::uniform6(-1.0f64..1.0),
            bx in prop::array::uniform4(-1.0f64..1.0),
            angle in 0.0f64..std::f64::consts::TAU,
            shift in prop::array::uniform2(-1e5f64..1e5),
            on_end in any::<bool>(),
            weights in prop::collection::vec(prop::array::uniform3(0.01f64..1.0), 64),
            corners in prop::collection::vec(prop::array::uniform2(0.0f64..1.0), 64),
        ) {
            use tingrow::predicates::orient2d;
            // Near the usual case: the segment (−h, 0)–(h, 0), the triangle below it (one
            // vertex on its end, sometimes), a box above; then rotated and moved in floats.
            let (sn, cs) = angle.sin_cos();
            let place = |x: f64, y: f64| [shift[0] + cs * x - sn * y, shift[1] + sn * x + cs * y];
            let (u, w) = (place(-half, 0.0), place(half, 0.0));
            let mut abc = [0, 1, 2].map(|i| place(0.9 * half * tri[2 * i], -3.0 * tri[2 * i + 1].abs() - 1e-3));
            if on_end {
                abc[0] = u;
            }
            prop_assume!(orient2d(abc[0], abc[1], abc[2]) != 0.0);
            let a = place(3.0 * half * bx[0], half * (4.0 * bx[1].abs() - 0.3));
            let b = place(bx[0].mul_add(3.0 * half, 0.3 * half * bx[2]), 0.01 + 4.0 * half * bx[3].abs());
            let r = Rect::new([a[0].min(b[0]), a[1].min(b[1])], [a[0].max(b[0]), a[1].max(b[1])]);
            if !hidden_behind(abc, [u, w], &r) {
                return Ok(());
            }
            for (k, wt) in weights.iter().enumerate() {
                let sum = wt[0] + wt[1] + wt[2];
                let p = [
                    (wt[0] * abc[0][0] + wt[1] * abc[1][0] + wt[2] * abc[2][0]) / sum,
                    (wt[0] * abc[0][1] + wt[1] * abc[1][1] + wt[2] * abc[2][1]) / sum,
                ];
                let inside = {
                    let o = [0, 1, 2].map(|i| orient2d(abc[i], abc[(i + 1) % 3], p));
                    o.iter().all(|&x| x > 0.0) || o.iter().all(|&x| x < 0.0)
                };
                if !inside {
                    continue;
                }
                let c = corners[k];
                let q = [
                    r.min[0] + (r.max[0] - r.min[0]) * c[0],
                    r.min[1] + (r.max[1] - r.min[1]) * c[1],
                ];
                let q = [q[0].clamp(r.min[0], r.max[0]), q[1].clamp(r.min[1], r.max[1])];
                let (a, b) = (orient2d(u, w, p), orient2d(u, w, q));
                let (c1, c2) = (orient2d(p, q, u), orient2d(p, q, w));
                prop_assert!(
                    a * b < 0.0 && c1 * c2 < 0.0,
                    "{p:?} → {q:?} does not cross {u:?}–{w:?} ({a} {b} {c1} {c2})"
                );
            }
        }

        /// Exactly known circles (lattice points of x² + y² = R², R = 5525, shifted and
        /// scaled by exact integers): for a triangle with its apex on the minor arc, the cap
        /// box holds every point of the exact closed disk on the apex's side of the chord
        /// (lattice probes tested with integer arithmetic), and it is no higher than about
        /// `L²/4R`; with the apex on the major arc (an acute angle) there is no cap box.
        /// (Made to fail once by dividing the box's height by 4.)
        #[test]
        fn the_cap_box_holds_the_cap(
            i in 0usize..10_000, j in 0usize..10_000, k in 0usize..10_000,
            shift in prop::array::uniform2(-2_000_000i64..2_000_000),
            scale in 1i64..64,
            probes in prop::collection::vec(prop::array::uniform2(0.0f64..1.0), 64),
        ) {
            const R: i64 = 5525;
            let circle = lattice_circle(R);
            let n = circle.len();
            let (p, q, r) = (circle[i % n], circle[j % n], circle[k % n]);
            prop_assume!(p != q && q != r && r != p);
            let at = |v: [i64; 2]| [shift[0] + scale * v[0], shift[1] + scale * v[1]];
            let (pi, qi, ri) = (at(p), at(q), at(r));
            let f = |v: [i64; 2]| [v[0] as f64, v[1] as f64];
            let centre = at([0, 0]);
            let radius = scale * R;
            let disk = FloatDisk::of([f(pi), f(qi), f(ri)]).expect("a bounded disk");
            let side = orient(pi, qi, ri).signum();
            let centre_side = orient(pi, qi, centre).signum();
            let cap = disk.cap_box(f(pi), f(qi), f(ri));
            if centre_side == side {
                // The centre on the apex's side: the apex angle is acute, the part is major.
                prop_assert!(cap.is_none());
                return Ok(());
            }
            if centre_side == 0 && cap.is_none() {
                return Ok(()); // a half-disk: the right angle is not proven obtuse
            }
            prop_assert!(cap.is_some(), "apex on the minor arc: a cap box ({pi:?} {qi:?} {ri:?})");
            let cap = cap.expect("checked");
            // Lattice probes spread over the chord's box widened by the bound: those in the
            // closed disk on the apex's side (exact) must be in the cap box.
            let l2 = ((qi[0] - pi[0]) as f64).powi(2) + ((qi[1] - pi[1]) as f64).powi(2);
            let h = (l2 / (4.0 * radius as f64)).ceil() as i64 + 2;
            let (x0, x1) = (pi[0].min(qi[0]) - h, pi[0].max(qi[0]) + h);
            let (y0, y1) = (pi[1].min(qi[1]) - h, pi[1].max(qi[1]) + h);
            let in_cap = |v: [i64; 2]| {
                let (dx, dy) = (i128::from(v[0] - centre[0]), i128::from(v[1] - centre[1]));
                dx * dx + dy * dy <= i128::from(radius) * i128::from(radius)
                    && orient(pi, qi, v).signum() * side >= 0
            };
            let mut probe_points: Vec<[i64; 2]> = probes
                .iter()
                .map(|t| {
                    [
                        x0 + ((x1 - x0) as f64 * t[0]) as i64,
                        y0 + ((y1 - y0) as f64 * t[1]) as i64,
                    ]
                })
                .collect();
            // The arc's own lattice points on the apex's side, and the apex.
            probe_points.extend(
                circle.iter().map(|&v| at(v)).filter(|&v| orient(pi, qi, v).signum() == side),
            );
            probe_points.push(ri);
            for v in probe_points {
                if in_cap(v) {
                    let fv = f(v);
                    prop_assert!(
                        cap.min[0] <= fv[0] && fv[0] <= cap.max[0]
                            && cap.min[1] <= fv[1] && fv[1] <= cap.max[1],
                        "{v:?} in the cap, outside the box {cap:?}"
                    );
                }
            }
            // Small: the chord's box widened by about L²/4R (for chords not far shorter than
            // the radius, where the centre's error bound is far below the cap's height).
            if l2 >= (radius as f64 / 100.0).powi(2) {
                let bound = l2 / (4.0 * radius as f64) * 1.001 + 1e-3;
                prop_assert!(pi[0].min(qi[0]) as f64 - cap.min[0] <= bound, "{cap:?} {bound}");
                prop_assert!(cap.max[0] - pi[0].max(qi[0]) as f64 <= bound, "{cap:?} {bound}");
                prop_assert!(pi[1].min(qi[1]) as f64 - cap.min[1] <= bound, "{cap:?} {bound}");
                prop_assert!(cap.max[1] - pi[1].max(qi[1]) as f64 <= bound, "{cap:?} {bound}");
            }
        }
    }
}
