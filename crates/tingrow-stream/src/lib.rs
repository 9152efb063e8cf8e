//! # tingrow-stream — Delaunay TINs larger than memory
//!
//! The streaming engine of tingrow, on the core's public [`tingrow::region`] API (growth over a
//! subset of the points that knows which of its triangles are final for the whole set):
//!
//! 1. **Estimate** the extent and count of the inputs (LAS/LAZ headers; text and PLY are read
//!    for it) and lay out a grid of *chunks* of about [`StreamOptions::chunk_points`] points,
//!    grouped into square *tiles* of `m × m` chunks (`m` from the memory limit, or the tiles of
//!    [`StreamOptions::tile_size`]).
//! 2. **Bucket**, in one pass over the inputs in order: each point goes as a 35-byte record to
//!    its chunk's file in a temporary folder (removed on success, on error and on
//!    cancellation), with the exact bounding box and the hull of the whole set kept on the way.
//! 3. **Grow tiles** in row-major sweep order. A tile loads its chunks and a ring of
//!    neighbouring chunks (the halo), merges exact duplicates by the one
//!    [`tingrow::Duplicates`] policy (duplicates share a chunk, and a chunk keeps input order),
//!    and triangulates them with [`tingrow::region::triangulate_region_threads`] (on
//!    [`StreamOptions::threads`] threads). The tile is *done* when every point in it has only
//!    final triangles in the window and either a closed fan or, on the window's hull, the same
//!    two hull neighbours as in the whole set's hull: then every point's window fan is its
//!    whole fan in the full triangulation. A triangle whose disk may meet a few chunks outside
//!    the window is proven final by their points when none is inside it; the few points still
//!    short of their stars are finished by a small patch window. Otherwise the window widens
//!    and the tile is grown again (at worst the window is the whole set, where every triangle
//!    is final): no triangle is ever dropped. A tile **owns** the triangles
//!    whose lexicographically smallest vertex lies in it and writes them at once.
//! 4. **Write**: one binary PLY (vertices numbered in the order written, each with its
//!    source file and point number; the vertex of a point is kept in memory only until all
//!    its triangles are out), or one PLY per tile plus `tiles.json`.
//!
//! The perturbed Delaunay triangulation is unique, so the result is the same triangle set as
//! the in-memory engine's, for any tile size and memory limit.
//!
//! **Memory** (stated, not guessed: [`StreamStats::estimated_peak_bytes`] is this model with the
//! run's counts): while bucketing, one input file's cloud ([`FILE_BYTES_PER_POINT`] a point)
//! plus the chunk buffers (a quarter of the limit); while growing, the window's points
//! ([`WINDOW_BYTES_PER_POINT`] each: records, distinct coordinates, the region engine's
//! arrays and the tile's flags) plus the vertices of the front (written, with triangles still
//! to come; [`FRONT_BYTES`] each) plus the hull of the whole set. For a fixed density the
//! window does not grow with `n`; the front grows with the width of the sweep (one tile row).

mod bucket;
pub mod check;
mod grid;
mod hull;
pub mod job;
mod lines;
mod peek;
mod sink;
mod tiles;

use std::path::{Path, PathBuf};
use std::time::Instant;

use tingrow::{Control, Duplicates};
use tingrow_io::{Crs, IoError, ReadOptions};

pub use tiles::TileInfo;

/// Bytes a point of a tile's window costs while it is grown (measured: see ARCHITECTURE.md).
pub const WINDOW_BYTES_PER_POINT: u64 = 256;
/// Bytes a point of the file being bucketed costs (its cloud and the hull's sort).
pub const FILE_BYTES_PER_POINT: u64 = 48;
/// Bytes a front vertex costs (its hash-map entry).
pub const FRONT_BYTES: u64 = 48;

/// How to stream.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct StreamOptions {
    /// Which point a repeated (x, y) keeps.
    pub duplicates: Duplicates,
    /// The working set to stay within, in bytes.
    pub memory_limit: u64,
    /// Where the chunk files go (default: the system's temporary folder).
    pub temp_dir: Option<PathBuf>,
    /// Square tiles of this side, aligned to its multiples (needed for tiled output).
    pub tile_size: Option<f64>,
    /// Drop triangles with an edge longer than this (2-D length).
    pub max_edge: Option<f64>,
    /// The CRS to write instead of the inputs'.
    pub crs: Option<Crs>,
    /// Points a chunk should hold (the halo is one ring of chunks).
    pub chunk_points: usize,
    /// Breaklines: the constrained Delaunay triangulation of the points and these segments
    /// (their vertices join the points; see the crate documentation).
    pub breaklines: Option<std::sync::Arc<tingrow_io::Breaklines>>,
    /// Threads each window's growth runs on (default 1; `0`: all cores for windows of at
    /// least [`tingrow::PARALLEL_MIN_POINTS`] points). The triangle set, and so every output
    /// byte, is the same for any count.
    pub threads: usize,
}

impl Default for StreamOptions {
    fn default() -> Self {
        StreamOptions {
            duplicates: Duplicates::First,
            memory_limit: 1 << 30,
            temp_dir: None,
            tile_size: None,
            max_edge: None,
            crs: None,
            chunk_points: 4096,
            breaklines: None,
            threads: 1,
        }
    }
}

impl StreamOptions {
    pub fn duplicates(mut self, d: Duplicates) -> Self {
        self.duplicates = d;
        self
    }
    pub fn memory_limit(mut self, bytes: u64) -> Self {
        self.memory_limit = bytes;
        self
    }
    pub fn temp_dir(mut self, dir: Option<PathBuf>) -> Self {
        self.temp_dir = dir;
        self
    }
    pub fn tile_size(mut self, size: Option<f64>) -> Self {
        self.tile_size = size;
        self
    }
    pub fn max_edge(mut self, l: Option<f64>) -> Self {
        self.max_edge = l;
        self
    }
    pub fn crs(mut self, crs: Option<Crs>) -> Self {
        self.crs = crs;
        self
    }
    pub fn chunk_points(mut self, k: usize) -> Self {
        self.chunk_points = k;
        self
    }
    pub fn breaklines(mut self, lines: Option<std::sync::Arc<tingrow_io::Breaklines>>) -> Self {
        self.breaklines = lines;
        self
    }
    pub fn threads(mut self, threads: usize) -> Self {
        self.threads = threads;
        self
    }
}

/// Where the mesh goes.
#[derive(Clone, Debug)]
pub enum Output {
    /// One binary PLY file.
    Mesh(PathBuf),
    /// A folder of `{col}_{row}.ply` tiles and `tiles.json` (needs a tile size).
    Tiles(PathBuf),
}

/// What went wrong.
#[derive(Debug)]
pub enum StreamError {
    /// Reading an input or writing an output or a chunk.
    Io(IoError),
    /// The points themselves (too few, all collinear, ...) or cancellation.
    Core(tingrow::Error),
    /// Options that do not fit.
    Options(String),
}

impl From<IoError> for StreamError {
    fn from(e: IoError) -> Self {
        StreamError::Io(e)
    }
}

impl From<tingrow::Error> for StreamError {
    fn from(e: tingrow::Error) -> Self {
        StreamError::Core(e)
    }
}

impl std::fmt::Display for StreamError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StreamError::Io(e) => write!(f, "{e}"),
            StreamError::Core(e) => write!(f, "{e}"),
            StreamError::Options(m) => write!(f, "{m}"),
        }
    }
}

impl std::error::Error for StreamError {}

/// Counters of a streamed run.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct StreamStats {
    /// Input files, points read (after the class filter), points in the files, filtered out.
    pub files: usize,
    pub points: u64,
    pub points_in_file: u64,
    pub filtered_out: u64,
    /// Exact duplicates merged.
    pub duplicates: u64,
    /// Chunk grid and tiles.
    pub chunks: usize,
    pub chunk_points: usize,
    pub chunks_per_tile_side: usize,
    pub tile_columns: usize,
    pub tile_rows: usize,
    pub tiles_with_points: u64,
    /// Region triangulations run, and how many of them were a widened retry.
    pub windows: u64,
    pub widened: u64,
    /// Points triangulated, summed over every window run (the sweep's growth work: about
    /// `n` times the ring's overlap for data whose windows never widen far), and the tiles
    /// taken from the last widened window without a triangulation of their own.
    pub window_points: u64,
    pub tiles_reused: u64,
    /// Tiles finished by a small patch window instead of a widened one, and the window
    /// triangles proven final by the points of the chunks their disks may meet.
    pub patched: u64,
    pub proven_by_points: u64,
    /// The most points a window held, and the most front vertices held at once.
    pub peak_window_points: u64,
    pub peak_front_vertices: u64,
    /// Hull vertices of the whole set.
    pub hull_vertices: u64,
    /// Triangles and vertices written; triangles dropped by `max_edge`.
    pub triangles: u64,
    pub vertices: u64,
    pub dropped_by_max_edge: u64,
    /// Bytes of chunk files written (the peak temporary disk use), the most bytes the chunk
    /// buffers held, and the largest input file's points.
    pub chunk_bytes: u64,
    pub peak_buffer_bytes: u64,
    pub largest_file_points: u64,
    /// The memory model's peak for this run, and the limit it was planned for.
    pub estimated_peak_bytes: u64,
    pub memory_limit: u64,
    /// Seconds: estimate, bucketing, tiles (growth and writing), final write.
    pub seconds: [f64; 4],
    /// The process's peak resident set (Linux `VmHWM`), when known.
    pub peak_rss_bytes: Option<u64>,
}

/// What a streamed run produced.
#[derive(Clone, Debug)]
pub struct StreamSummary {
    pub stats: StreamStats,
    pub crs: Option<Crs>,
    pub has_z: bool,
    /// The files written (the mesh, or the tiles and `tiles.json`).
    pub outputs: Vec<PathBuf>,
    /// The tiles written (tiled output).
    pub tiles: Vec<TileInfo>,
}

/// The z of a breakline vertex `q` without z, linear on the triangle `tri` (counter-clockwise,
/// closed, containing `q`) of the points' Delaunay TIN with vertex values `z`: one formula,
/// independent of the triangle's rotation (it starts at the lexicographically smallest
/// vertex), so the in-memory and the streamed run give the same bits. On an edge (exact
/// `orient2d` zero) the value depends on that edge only (both triangles of the edge agree):
/// along its longer axis from its smaller end; at a vertex, that vertex's value.
pub fn linear_z(tri: [[f64; 2]; 3], z: [f64; 3], q: [f64; 2]) -> f64 {
    use tingrow::predicates::{lex_less, orient2d};
    let first = (0..3)
        .min_by(|&i, &j| {
            if lex_less(tri[i], tri[j]) {
                std::cmp::Ordering::Less
            } else {
                std::cmp::Ordering::Greater
            }
        })
        .unwrap_or(0);
    let p = [0, 1, 2].map(|k| tri[(first + k) % 3]);
    let w = [0, 1, 2].map(|k| z[(first + k) % 3]);
    // Edge k runs from vertex k to k + 1; `on[k]`: q is on its line.
    let on = [0, 1, 2].map(|k| orient2d(p[k], p[(k + 1) % 3], q) == 0.0);
    for k in 0..3 {
        if on[k] && on[(k + 2) % 3] {
            return w[k];
        }
    }
    if let Some(k) = (0..3).find(|&k| on[k]) {
        let (mut a, mut b, mut za, mut zb) = (p[k], p[(k + 1) % 3], w[k], w[(k + 1) % 3]);
        if lex_less(b, a) {
            std::mem::swap(&mut a, &mut b);
            std::mem::swap(&mut za, &mut zb);
        }
        let axis = usize::from((b[1] - a[1]).abs() > (b[0] - a[0]).abs());
        let t = (q[axis] - a[axis]) / (b[axis] - a[axis]);
        return za + t * (zb - za);
    }
    let area =
        |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
    let (la, lb, lc) = (area(p[1], p[2]), area(p[2], p[0]), area(p[0], p[1]));
    (la * w[0] + lb * w[1] + lc * w[2]) / (la + lb + lc)
}

/// The process's peak resident set in bytes (Linux), for reports.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Half the machine's memory (Linux `MemTotal`), the default limit; 4 GiB when unknown.
pub fn default_memory_limit() -> u64 {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|m| {
        let line = m.lines().find(|l| l.starts_with("MemTotal:"))?.to_string();
        line.split_whitespace().nth(1)?.parse::<u64>().ok()
    });
    total.map_or(4 << 30, |kb| kb * 1024 / 2)
}

/// Parses a size: `64MiB`, `1GiB`, `512MB`, `2G`, `100000` (bytes).
pub fn parse_size(s: &str) -> Option<u64> {
    let t = s.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(split);
    let v: f64 = num.parse().ok()?;
    let mult: f64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1.0,
        "k" | "kb" => 1e3,
        "kib" => 1024.0,
        "m" | "mb" => 1e6,
        "mib" => 1024.0 * 1024.0,
        "g" | "gb" => 1e9,
        "gib" => 1024.0 * 1024.0 * 1024.0,
        "t" | "tb" => 1e12,
        "tib" => 1024.0f64.powi(4),
        _ => return None,
    };
    let bytes = v * mult;
    (1.0..1.8e19).contains(&bytes).then_some(bytes as u64)
}

/// Streams the points of `inputs` (files, folders, patterns: [`tingrow_io::expand_inputs`])
/// into the Delaunay TIN at `output`. See the crate documentation.
pub fn triangulate<P: AsRef<Path>>(
    inputs: &[P],
    read: &ReadOptions,
    options: &StreamOptions,
    output: &Output,
    control: &dyn Control,
) -> Result<StreamSummary, StreamError> {
    let paths = tingrow_io::expand_inputs(inputs)?;
    if paths.is_empty() {
        return Err(StreamError::Options("no input".into()));
    }
    if let Some(s) = options.tile_size {
        if !(s.is_finite() && s > 0.0) {
            return Err(StreamError::Options(format!(
                "--tile-size: {s} is not a positive length"
            )));
        }
    }
    if matches!(output, Output::Tiles(_)) && options.tile_size.is_none() {
        return Err(StreamError::Options(
            "a tiled output (a folder) needs --tile-size".into(),
        ));
    }
    let t0 = Instant::now();
    let (extent, n_est) = bucket::estimate(&paths, read, control)?;
    let t_estimate = t0.elapsed().as_secs_f64();
    let plan = tiles::Plan::new(options, extent, n_est);
    let temp = match &options.temp_dir {
        Some(d) => tempfile::Builder::new()
            .prefix("tingrow-stream-")
            .tempdir_in(d),
        None => tempfile::Builder::new().prefix("tingrow-stream-").tempdir(),
    }
    .map_err(|e| {
        IoError::from_io(
            options.temp_dir.as_deref().unwrap_or(&std::env::temp_dir()),
            e,
        )
    })?;
    let t1 = Instant::now();
    let mut lines = match &options.breaklines {
        Some(b) => Some(lines::Lines::new(b)?),
        None => None,
    };
    let bucketed = bucket::bucket(
        &paths,
        0,
        read,
        &plan.grid,
        temp.path(),
        plan.bucket_budget,
        lines.as_mut(),
        control,
    )?;
    let mut bucketed = bucketed;
    if let Some(l) = lines.as_mut() {
        // The vertices that met no point join the chunks (z of 2-D ones from the points' TIN).
        l.add_vertices(&mut bucketed, &plan.grid, temp.path(), paths.len() as u32)?;
        l.index(&plan.grid);
    }
    let t_bucket = t1.elapsed().as_secs_f64();
    let mut summary = tiles::run(
        &plan,
        &bucketed,
        temp.path(),
        options,
        lines.as_ref(),
        output,
        control,
    )?;
    let s = &mut summary.stats;
    s.files = paths.len();
    s.seconds[0] = t_estimate;
    s.seconds[1] = t_bucket;
    s.peak_rss_bytes = peak_rss_bytes();
    temp.close()
        .map_err(|e| IoError::from_io(Path::new("temporary folder"), e))?;
    Ok(summary)
}
