//! A streamed tiled run split into stages that may run in different processes on different
//! machines (`tingrow.dask`), with a *job folder* every process can see as the only state
//! between them:
//!
//! 1. The estimate and the bucketing pass of [`crate::triangulate`], in three steps:
//!    [`plan`] (once: the options checked, the inputs expanded, the grid planned from their
//!    estimated extent, into `plan.json`), [`bucket_part`] (one task per input file, any
//!    order: the file's points into chunk files of its own, `parts/k/`) and [`merge`] (once:
//!    the parts joined in input order into the job's chunk files, exactly what one pass over
//!    the files in order writes, plus `job.json`: the grid, the chunk counts, the whole set's
//!    hull, the options; every float as its IEEE bits, so a reader gets exactly the values
//!    the writer had). [`prepare`] runs the three in one process.
//! 2. [`run_tile`] (one task per tile, any order, any process): grows one tile exactly as the
//!    single-process sweep does (the same [`Sweep::tile`], halo widened until complete) and
//!    writes its mesh `{col}_{row}.ply` by renaming a complete temporary file. A tile run twice
//!    (a task re-run after its worker died) writes the same bytes to the same name: no
//!    duplicate, no gap. A window the tile had to widen also serves the other tiles complete
//!    in it: the task writes them too, with their results in the job folder's `shared/`,
//!    and their own tasks return those results instead of growing the window again (points
//!    on one circle: one task grows the set, not every task).
//! 3. [`finish`] (once, after every tile): `tiles.json`, then the job folder is removed.
//!
//! Tiles only read the job folder, so they are independent; the triangle set is the same as
//! the single-process engine's (the perturbed Delaunay triangulation is unique, and each tile
//! writes exactly the triangles it owns).

use std::path::{Path, PathBuf};

use serde_json::{json, Map, Value};
use tingrow::region::Rect;
use tingrow::{Control, Duplicates};
use tingrow_io::{Crs, IoError, ReadOptions};

use crate::bucket::{self, Bucketed};
use crate::grid::Grid;
use crate::hull::StreamingHull;
use crate::sink::{write_tile, Layout};
use crate::tiles::{self, tile_mesh, Plan, Sweep, TileInfo};
use crate::{StreamError, StreamOptions, StreamStats};

/// The state file of a job folder.
const JOB_FILE: &str = "job.json";
/// The plan of a job folder, before its parts are merged.
const PLAN_FILE: &str = "plan.json";
/// The folder of the bucketed parts (one a file) before they are merged, and a part's file.
const PARTS: &str = "parts";
const PART_FILE: &str = "part.json";
/// The folder of the chunk files inside a job folder.
const CHUNKS: &str = "chunks";
/// The layout version of `job.json`.
const VERSION: u64 = 1;

/// What [`merge`] (and so [`prepare`]) found: the tiles that hold points, what their tasks may
/// cost, and the inputs.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// `(col, row)` of every tile with points, in sweep order.
    pub tiles: Vec<(usize, usize)>,
    /// For each of `tiles`, from the chunk counts: the points it holds, and the chunks of its
    /// first window (the tile and one ring) at the data's outline: beyond the grid, empty, or
    /// holding under 1/16 of the tile's mean chunk count. Near a concave outline or a hole the
    /// triangles are far larger than a chunk and the window widens, so a scheduler can start
    /// those tiles first (`tingrow.dask`).
    pub tile_points: Vec<u64>,
    pub outline_chunks: Vec<u64>,
    /// The input files, in the order read (folders and patterns expanded).
    pub files: Vec<PathBuf>,
    /// Points read from each file.
    pub file_points: Vec<u64>,
    /// Points in all, and the tile grid's columns and rows.
    pub points: u64,
    pub columns: usize,
    pub rows: usize,
}

/// What one [`run_tile`] produced.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TileResult {
    /// The tile written, if it owns a triangle.
    pub tile: Option<TileInfo>,
    /// Triangles dropped by `max_edge`, exact duplicates merged at the tile's locations,
    /// region triangulations run and how many were widened retries, the most window points.
    pub dropped_by_max_edge: u64,
    pub duplicates: u64,
    pub windows: u64,
    pub widened: u64,
    pub peak_window_points: u64,
}

fn bits(v: f64) -> Value {
    json!(v.to_bits())
}

fn corrupt(dir: &Path, what: &str) -> StreamError {
    IoError::new(
        tingrow_io::IoErrorKind::Corrupt,
        &dir.join(JOB_FILE),
        format!("not a tingrow job file ({what})"),
    )
    .into()
}

/// What [`plan`] found: the input files, in the order they are read (folders and patterns
/// expanded); [`bucket_part`] takes them by their position in this list.
#[derive(Clone, Debug)]
pub struct Planned {
    pub files: Vec<PathBuf>,
}

/// Estimates and buckets `inputs` into the job folder `dir` (created; it must not hold a job
/// already) for tiles of `options.tile_size`, in this process: [`plan`], [`bucket_part`] of
/// every file in order, [`merge`]. On error the folder is removed.
pub fn prepare<P: AsRef<Path>>(
    inputs: &[P],
    read: &ReadOptions,
    options: &StreamOptions,
    dir: &Path,
    control: &dyn Control,
) -> Result<Prepared, StreamError> {
    let planned = plan(inputs, read, options, dir, control)?;
    let result = (0..planned.files.len())
        .try_for_each(|k| bucket_part(dir, k, read, control))
        .and_then(|()| merge(dir));
    if result.is_err() {
        let _ = std::fs::remove_dir_all(dir);
    }
    result
}

/// Stage 1a (once): checks the options, expands the inputs and plans the grid from the
/// inputs' estimated extent and count (LAS/LAZ headers; text and PLY files are read for it),
/// into `plan.json` of the new job folder `dir` (it must not hold a job already). On error
/// the folder is removed.
pub fn plan<P: AsRef<Path>>(
    inputs: &[P],
    read: &ReadOptions,
    options: &StreamOptions,
    dir: &Path,
    control: &dyn Control,
) -> Result<Planned, StreamError> {
    let Some(size) = options.tile_size else {
        return Err(StreamError::Options(
            "a distributed run needs a tile size".into(),
        ));
    };
    if !(size.is_finite() && size > 0.0) {
        return Err(StreamError::Options(format!(
            "tile_size: {size} is not a positive length"
        )));
    }
    if options.breaklines.is_some() {
        // The job folder does not carry the segments yet; a tile task could not load them.
        return Err(StreamError::Options(
            "breaklines: the distributed run makes Delaunay TINs only (stream with tingrow triangulate --tile-size --breaklines)".into(),
        ));
    }
    let paths = tingrow_io::expand_inputs(inputs)?;
    if paths.is_empty() {
        return Err(StreamError::Options("no input".into()));
    }
    if dir.join(JOB_FILE).exists() || dir.join(PLAN_FILE).exists() {
        return Err(StreamError::Options(format!(
            "{}: holds a job already",
            dir.display()
        )));
    }
    let chunks = dir.join(CHUNKS);
    std::fs::create_dir_all(&chunks).map_err(|e| IoError::from_io(&chunks, e))?;
    let result = (|| {
        let (extent, n_est) = bucket::estimate(&paths, read, control)?;
        let plan = Plan::new(options, extent, n_est);
        let doc = plan_doc(&plan, options, &paths);
        tingrow_io::write_file_atomically(&dir.join(PLAN_FILE), |w| {
            serde_json::to_writer(&mut *w, &doc).map_err(std::io::Error::other)
        })?;
        Ok(Planned { files: paths })
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(dir);
    }
    result
}

/// Stage 1b (one task per input file, any order, any process): buckets file `k` of the plan
/// into chunk files of its own, `parts/k/`, with what it learnt (counts, box, hull, CRS,
/// attributes) in `parts/k/part.json`. The part is made in a folder of its own and renamed
/// into place once complete, so a task re-run after its worker died finds it done or makes
/// it again: never half a part.
pub fn bucket_part(
    dir: &Path,
    k: usize,
    read: &ReadOptions,
    control: &dyn Control,
) -> Result<(), StreamError> {
    let (plan, _, files) = load_plan(dir)?;
    let Some(path) = files.get(k) else {
        return Err(StreamError::Options(format!(
            "file {k} is outside the job's {} input files",
            files.len()
        )));
    };
    let parts = dir.join(PARTS);
    let done = parts.join(k.to_string());
    if done.join(PART_FILE).exists() {
        return Ok(());
    }
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    let tmp = parts.join(format!("{k}.{}-{nanos}.tmp", std::process::id()));
    std::fs::create_dir_all(&tmp).map_err(|e| IoError::from_io(&tmp, e))?;
    let result = (|| {
        let b = bucket::bucket(
            std::slice::from_ref(path),
            k,
            read,
            &plan.grid,
            &tmp,
            plan.bucket_budget,
            None,
            control,
        )?;
        let doc = Value::Object(bucketed_doc(&b, true));
        tingrow_io::write_file_atomically(&tmp.join(PART_FILE), |w| {
            serde_json::to_writer(&mut *w, &doc).map_err(std::io::Error::other)
        })?;
        match std::fs::rename(&tmp, &done) {
            Ok(()) => Ok(()),
            // Another run of this task finished first: its part is the same.
            Err(_) if done.join(PART_FILE).exists() => {
                let _ = std::fs::remove_dir_all(&tmp);
                Ok(())
            }
            Err(e) => Err(IoError::from_io(&done, e).into()),
        }
    })();
    if result.is_err() {
        let _ = std::fs::remove_dir_all(&tmp);
    }
    result
}

/// Stage 1c (once, after every [`bucket_part`]): joins the parts in input order, as one
/// bucketing pass over the files in that order would have made them. The inputs' metadata
/// go through `tingrow_io::concatenate`'s checks (one CRS, all with z or none: the same
/// errors); each chunk's records are its parts' records in file order (a part's file is
/// renamed into place when it is the chunk's first, else appended), so a chunk holds the
/// records of one location in input order, as the duplicate policy needs; counts and
/// sizes add up, the box is the union of the boxes and the hull the hull of the parts'
/// hulls (the same vertices: a vertex of the whole hull is one of its own file's hull, and
/// collinear boundary points are kept throughout). Then the single-process run's refusals,
/// and `job.json`.
pub fn merge(dir: &Path) -> Result<Prepared, StreamError> {
    let (plan, options, files) = load_plan(dir)?;
    let g = &plan.grid;
    let chunks = dir.join(CHUNKS);
    let parts = dir.join(PARTS);
    let mut b = Bucketed {
        counts: vec![0; g.chunks()],
        domain: None,
        hull: StreamingHull::default(),
        crs: None,
        has_z: false,
        classification: false,
        intensity: false,
        points: 0,
        points_in_file: 0,
        filtered_out: 0,
        peak_buffer_bytes: 0,
        largest_file: 0,
        chunk_bytes: 0,
        file_points: Vec::with_capacity(files.len()),
    };
    let mut stubs = Vec::with_capacity(files.len());
    for (k, path) in files.iter().enumerate() {
        let part_dir = parts.join(k.to_string());
        let file = part_dir.join(PART_FILE);
        let v = read_json(dir, &file, "a part is not JSON")?;
        let part = bucketed_from(&v, dir, g.chunks(), true)?;
        for (c, n) in b.counts.iter_mut().zip(&part.counts) {
            *c += n;
        }
        b.domain = match (b.domain, part.domain) {
            (Some(a), Some(p)) => Some(Rect::new(
                [a.min[0].min(p.min[0]), a.min[1].min(p.min[1])],
                [a.max[0].max(p.max[0]), a.max[1].max(p.max[1])],
            )),
            (a, p) => a.or(p),
        };
        b.hull.add(part.hull.vertices());
        b.points += part.points;
        b.peak_buffer_bytes = b.peak_buffer_bytes.max(part.peak_buffer_bytes);
        b.largest_file = b.largest_file.max(part.largest_file);
        b.chunk_bytes += part.chunk_bytes;
        b.file_points.extend_from_slice(&part.file_points);
        stubs.push((path.clone(), part.stub()));
        let entries = std::fs::read_dir(&part_dir).map_err(|e| IoError::from_io(&part_dir, e))?;
        for entry in entries {
            let entry = entry.map_err(|e| IoError::from_io(&part_dir, e))?;
            let name = entry.file_name();
            if name == PART_FILE {
                continue;
            }
            let from = entry.path();
            let to = chunks.join(&name);
            if to.exists() {
                let mut src = std::fs::File::open(&from).map_err(|e| IoError::from_io(&from, e))?;
                let mut dst = std::fs::OpenOptions::new()
                    .append(true)
                    .open(&to)
                    .map_err(|e| IoError::from_io(&to, e))?;
                std::io::copy(&mut src, &mut dst).map_err(|e| IoError::from_io(&to, e))?;
            } else {
                std::fs::rename(&from, &to).map_err(|e| IoError::from_io(&to, e))?;
            }
        }
    }
    let all = tingrow_io::concatenate(stubs)?;
    b.crs = all.crs;
    b.has_z = all.has_z;
    b.classification = all.classification.is_some();
    b.intensity = all.intensity.is_some();
    b.points_in_file = all.source.points_in_file;
    b.filtered_out = all.source.filtered_out;
    remove(&parts)?;
    // The same refusals as the single-process run, before any tile is started.
    Sweep::new(&plan, &b, &chunks, &options)?;
    let crs = options.crs.clone().or_else(|| b.crs.clone());
    let mut doc = plan_doc(&plan, &options, &files);
    doc.extend(bucketed_doc(&b, false));
    doc.insert("crs".into(), crs_doc(crs.as_ref()));
    tingrow_io::write_file_atomically(&dir.join(JOB_FILE), |w| {
        serde_json::to_writer(&mut *w, &Value::Object(doc)).map_err(std::io::Error::other)
    })?;
    let (columns, rows) = g.tiles();
    let (mut tiles, mut tile_points, mut outline_chunks) = (Vec::new(), Vec::new(), Vec::new());
    for ty in 0..rows {
        for tx in 0..columns {
            let own = g.tile_points(&b.counts, tx, ty);
            if own > 0 {
                tiles.push((tx, ty));
                tile_points.push(own);
                outline_chunks.push(g.outline_chunks(&b.counts, tx, ty));
            }
        }
    }
    Ok(Prepared {
        tiles,
        tile_points,
        outline_chunks,
        files,
        file_points: b.file_points.clone(),
        points: b.points,
        columns,
        rows,
    })
}

/// The plan's part of `plan.json` and `job.json`: the grid, the buffers, the inputs and the
/// options.
fn plan_doc(plan: &Plan, options: &StreamOptions, paths: &[PathBuf]) -> Map<String, Value> {
    let g = &plan.grid;
    let doc = json!({
        "version": VERSION,
        "grid": {
            "xs": g.xs.iter().map(|&v| v.to_bits()).collect::<Vec<_>>(),
            "ys": g.ys.iter().map(|&v| v.to_bits()).collect::<Vec<_>>(),
            "m": g.m,
            "tile_size": g.tile_size.map(bits),
            "origin": [bits(g.origin[0]), bits(g.origin[1])],
        },
        "bucket_budget": plan.bucket_budget,
        "chunk_points": plan.chunk_points,
        "files": paths.iter().map(|p| p.to_string_lossy().into_owned()).collect::<Vec<_>>(),
        "duplicates": options.duplicates.name(),
        "max_edge": options.max_edge.map(bits),
        "memory_limit": options.memory_limit,
        // The CRS given for the output, if any (`job.json`: the output's CRS, given or read).
        "crs": crs_doc(options.crs.as_ref()),
    });
    object(doc)
}

/// What a bucketing pass learnt, for `job.json` (`sparse`: for a part, only the chunks it
/// holds points of, as `[id, count]` pairs).
fn bucketed_doc(b: &Bucketed, sparse: bool) -> Map<String, Value> {
    let counts = if sparse {
        json!(b
            .counts
            .iter()
            .enumerate()
            .filter(|(_, &n)| n > 0)
            .map(|(id, &n)| [id as u64, n])
            .collect::<Vec<_>>())
    } else {
        json!(b.counts)
    };
    let doc = json!({
        "counts": counts,
        "domain": b.domain.map(|r| [bits(r.min[0]), bits(r.min[1]), bits(r.max[0]), bits(r.max[1])]),
        "hull": b.hull.vertices().iter().map(|p| [p[0].to_bits(), p[1].to_bits()]).collect::<Vec<_>>(),
        "file_crs": crs_doc(b.crs.as_ref()),
        "has_z": b.has_z,
        "classification": b.classification,
        "intensity": b.intensity,
        "points": b.points,
        "points_in_file": b.points_in_file,
        "filtered_out": b.filtered_out,
        "peak_buffer_bytes": b.peak_buffer_bytes,
        "largest_file": b.largest_file,
        "chunk_bytes": b.chunk_bytes,
        "file_points": b.file_points,
    });
    object(doc)
}

/// The fields of a JSON object made with `json!({...})`.
fn object(doc: Value) -> Map<String, Value> {
    match doc {
        Value::Object(m) => m,
        _ => unreachable!("a JSON object"),
    }
}

fn crs_doc(crs: Option<&Crs>) -> Value {
    crs.map_or(Value::Null, |c| {
        json!({ "epsg": c.epsg, "horizontal_epsg": c.horizontal_epsg, "name": c.name, "wkt": c.wkt })
    })
}

fn crs_from(v: &Value) -> Option<Crs> {
    match v {
        Value::Null => None,
        c => {
            let mut crs = Crs::default();
            crs.epsg = c["epsg"].as_u64().map(|e| e as u32);
            crs.horizontal_epsg = c["horizontal_epsg"].as_u64().map(|e| e as u32);
            crs.name = c["name"].as_str().map(str::to_string);
            crs.wkt = c["wkt"].as_str().map(str::to_string);
            Some(crs)
        }
    }
}

fn u64_of(dir: &Path, v: &Value, what: &str) -> Result<u64, StreamError> {
    v.as_u64().ok_or_else(|| corrupt(dir, what))
}

fn float_of(dir: &Path, v: &Value, what: &str) -> Result<f64, StreamError> {
    u64_of(dir, v, what).map(f64::from_bits)
}

/// The array `v`, each element read by `item`.
fn array_of<T>(
    dir: &Path,
    v: &Value,
    what: &str,
    item: fn(&Path, &Value, &str) -> Result<T, StreamError>,
) -> Result<Vec<T>, StreamError> {
    v.as_array()
        .ok_or_else(|| corrupt(dir, what))?
        .iter()
        .map(|x| item(dir, x, what))
        .collect()
}

fn floats_of(dir: &Path, v: &Value, what: &str) -> Result<Vec<f64>, StreamError> {
    array_of(dir, v, what, float_of)
}

fn ints_of(dir: &Path, v: &Value, what: &str) -> Result<Vec<u64>, StreamError> {
    array_of(dir, v, what, u64_of)
}

/// The plan of `plan.json` or `job.json`: the grid and buffers, the options, the inputs.
fn plan_from(v: &Value, dir: &Path) -> Result<(Plan, StreamOptions, Vec<PathBuf>), StreamError> {
    if v["version"].as_u64() != Some(VERSION) {
        return Err(corrupt(dir, "unknown version"));
    }
    let gv = &v["grid"];
    let origin = floats_of(dir, &gv["origin"], "origin")?;
    if origin.len() != 2 {
        return Err(corrupt(dir, "origin"));
    }
    let grid = Grid {
        xs: floats_of(dir, &gv["xs"], "xs")?,
        ys: floats_of(dir, &gv["ys"], "ys")?,
        m: u64_of(dir, &gv["m"], "m")? as usize,
        tile_size: if gv["tile_size"].is_null() {
            None
        } else {
            Some(float_of(dir, &gv["tile_size"], "tile_size")?)
        },
        origin: [origin[0], origin[1]],
    };
    if grid.xs.len() < 2 || grid.ys.len() < 2 || grid.m == 0 {
        return Err(corrupt(dir, "grid"));
    }
    let duplicates = v["duplicates"]
        .as_str()
        .and_then(|name| Duplicates::ALL.iter().copied().find(|d| d.name() == name))
        .ok_or_else(|| corrupt(dir, "duplicates"))?;
    let max_edge = if v["max_edge"].is_null() {
        None
    } else {
        Some(float_of(dir, &v["max_edge"], "max_edge")?)
    };
    let files = v["files"]
        .as_array()
        .ok_or_else(|| corrupt(dir, "files"))?
        .iter()
        .map(|f| {
            f.as_str()
                .map(PathBuf::from)
                .ok_or_else(|| corrupt(dir, "files"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let plan = Plan {
        grid,
        bucket_budget: u64_of(dir, &v["bucket_budget"], "bucket_budget")?,
        chunk_points: u64_of(dir, &v["chunk_points"], "chunk_points")? as usize,
    };
    let options = StreamOptions::default()
        .duplicates(duplicates)
        .max_edge(max_edge)
        .memory_limit(u64_of(dir, &v["memory_limit"], "memory_limit")?)
        .tile_size(plan.grid.tile_size)
        .crs(crs_from(&v["crs"]));
    Ok((plan, options, files))
}

/// The bucketing pass's part of `job.json` or of a `part.json` (`sparse` counts).
fn bucketed_from(
    v: &Value,
    dir: &Path,
    chunks: usize,
    sparse: bool,
) -> Result<Bucketed, StreamError> {
    let counts = if sparse {
        let mut counts = vec![0u64; chunks];
        for pair in v["counts"]
            .as_array()
            .ok_or_else(|| corrupt(dir, "counts"))?
        {
            let p = ints_of(dir, pair, "counts")?;
            match p[..] {
                [id, n] if (id as usize) < chunks => counts[id as usize] = n,
                _ => return Err(corrupt(dir, "counts")),
            }
        }
        counts
    } else {
        ints_of(dir, &v["counts"], "counts")?
    };
    if counts.len() != chunks {
        return Err(corrupt(dir, "counts"));
    }
    let domain = if v["domain"].is_null() {
        None
    } else {
        let d = floats_of(dir, &v["domain"], "domain")?;
        if d.len() != 4 {
            return Err(corrupt(dir, "domain"));
        }
        Some(Rect::new([d[0], d[1]], [d[2], d[3]]))
    };
    let hull = v["hull"]
        .as_array()
        .ok_or_else(|| corrupt(dir, "hull"))?
        .iter()
        .map(|p| {
            let xy = floats_of(dir, p, "hull")?;
            if xy.len() == 2 {
                Ok([xy[0], xy[1]])
            } else {
                Err(corrupt(dir, "hull"))
            }
        })
        .collect::<Result<Vec<_>, _>>()?;
    let flag = |k: &str| v[k].as_bool().ok_or_else(|| corrupt(dir, k));
    let u = |k: &str| u64_of(dir, &v[k], k);
    Ok(Bucketed {
        counts,
        domain,
        hull: StreamingHull::from_vertices(hull),
        crs: crs_from(&v["file_crs"]),
        has_z: flag("has_z")?,
        classification: flag("classification")?,
        intensity: flag("intensity")?,
        points: u("points")?,
        points_in_file: u("points_in_file")?,
        filtered_out: u("filtered_out")?,
        peak_buffer_bytes: u("peak_buffer_bytes")?,
        largest_file: u("largest_file")?,
        chunk_bytes: u("chunk_bytes")?,
        file_points: ints_of(dir, &v["file_points"], "file_points")?,
    })
}

/// A JSON file of the job folder `dir` (`what` says what is wrong when it is not JSON).
fn read_json(dir: &Path, path: &Path, what: &str) -> Result<Value, StreamError> {
    let text = std::fs::read(path).map_err(|e| IoError::from_io(path, e))?;
    serde_json::from_slice(&text).map_err(|_| corrupt(dir, what))
}

fn load_plan(dir: &Path) -> Result<(Plan, StreamOptions, Vec<PathBuf>), StreamError> {
    plan_from(&read_json(dir, &dir.join(PLAN_FILE), "not JSON")?, dir)
}

/// A job read back from its folder.
struct Job {
    plan: Plan,
    b: Bucketed,
    crs: Option<Crs>,
    options: StreamOptions,
}

fn load(dir: &Path) -> Result<Job, StreamError> {
    let v = read_json(dir, &dir.join(JOB_FILE), "not JSON")?;
    let (plan, options, _) = plan_from(&v, dir)?;
    let b = bucketed_from(&v, dir, plan.grid.chunks(), false)?;
    let crs = options.crs.clone();
    Ok(Job {
        plan,
        b,
        crs,
        options,
    })
}

/// Grows tile `(col, row)` of the job in `dir` and writes its mesh to `out/{col}_{row}.ply`
/// (atomically; nothing when the tile owns no triangle).
pub fn run_tile(dir: &Path, col: usize, row: usize, out: &Path) -> Result<TileResult, StreamError> {
    let job = load(dir)?;
    let (columns, rows) = job.plan.grid.tiles();
    if col >= columns || row >= rows {
        return Err(StreamError::Options(format!(
            "tile ({col}, {row}) is outside the job's {columns} × {rows} tiles"
        )));
    }
    if let Some(result) = read_shared(dir, col, row)? {
        return Ok(result);
    }
    let chunks = dir.join(CHUNKS);
    let mut sweep = Sweep::new(&job.plan, &job.b, &chunks, &job.options)?;
    let Some(owned) = sweep.tile(col, row)? else {
        return Ok(TileResult::default());
    };
    let s = &sweep.stats;
    let (windows, widened, peak) = (s.windows, s.widened, s.peak_window_points);
    let mut result = write_share(&job, &owned, col, row, out)?;
    (result.windows, result.widened, result.peak_window_points) = (windows, widened, peak);
    // A window this tile had to widen also serves the tiles complete in it (points on one
    // circle: every tile): they are written now, each with its result in the job folder, so
    // that their own tasks return that result instead of growing the window again. A task
    // running at the same time writes the same bytes (tiles are in one canonical order), by
    // rename; either way each tile's result is reported once, by its own task.
    let (columns, _) = job.plan.grid.tiles();
    let mut done = vec![false; job.plan.grid.tiles().0 * job.plan.grid.tiles().1];
    done[row * columns + col] = true;
    for (tx, ty, share) in sweep.tiles_from_kept(&mut done)? {
        let shared = write_share(&job, &share, tx, ty, out)?;
        write_shared(dir, tx, ty, &shared)?;
    }
    Ok(result)
}

/// Writes a tile's share to `out/{col}_{row}.ply` (atomically; nothing when it keeps no
/// triangle); its result without the window counters.
fn write_share(
    job: &Job,
    owned: &tiles::Owned,
    col: usize,
    row: usize,
    out: &Path,
) -> Result<TileResult, StreamError> {
    let (verts, faces, edges) = tile_mesh(owned, job.options.max_edge);
    let mut result = TileResult {
        tile: None,
        dropped_by_max_edge: owned.triangles.len() as u64 - faces.len() as u64,
        duplicates: owned.duplicates,
        ..TileResult::default()
    };
    if faces.is_empty() {
        return Ok(result);
    }
    std::fs::create_dir_all(out).map_err(|e| IoError::from_io(out, e))?;
    let name = format!("{col}_{row}.ply");
    let path = out.join(&name);
    let layout = Layout {
        classification: job.b.classification,
        intensity: job.b.intensity,
        crs: job.crs.clone(),
    };
    write_tile(&path, &layout, job.b.has_z, &verts, &faces, &edges)?;
    result.tile = Some(TileInfo {
        col,
        row,
        path,
        vertices: verts.len() as u64,
        triangles: faces.len() as u64,
    });
    Ok(result)
}

/// The folder, inside a job folder, of the results of tiles written by another tile's task.
const SHARED: &str = "shared";

fn shared_path(dir: &Path, col: usize, row: usize) -> PathBuf {
    dir.join(SHARED).join(format!("{col}_{row}.json"))
}

/// Records the result of tile `(col, row)`, written by another tile's task (atomically, after
/// its mesh).
fn write_shared(dir: &Path, col: usize, row: usize, r: &TileResult) -> Result<(), StreamError> {
    let folder = dir.join(SHARED);
    std::fs::create_dir_all(&folder).map_err(|e| IoError::from_io(&folder, e))?;
    let value = json!({
        "tile": r.tile.as_ref().map(|t| json!({
            "path": t.path.to_string_lossy(),
            "vertices": t.vertices,
            "triangles": t.triangles,
        })),
        "dropped_by_max_edge": r.dropped_by_max_edge,
        "duplicates": r.duplicates,
    });
    let path = shared_path(dir, col, row);
    tingrow_io::write_file_atomically(&path, |w| {
        serde_json::to_writer(&mut *w, &value).map_err(std::io::Error::other)
    })?;
    Ok(())
}

/// The recorded result of tile `(col, row)` if another tile's task wrote it.
fn read_shared(dir: &Path, col: usize, row: usize) -> Result<Option<TileResult>, StreamError> {
    let path = shared_path(dir, col, row);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(IoError::from_io(&path, e).into()),
    };
    let bad = || -> StreamError {
        IoError::new(
            tingrow_io::IoErrorKind::Corrupt,
            &path,
            "not a tingrow tile result".to_string(),
        )
        .into()
    };
    let v: Value = serde_json::from_str(&text).map_err(|_| bad())?;
    let u = |v: &Value, k: &str| v.get(k).and_then(Value::as_u64).ok_or_else(bad);
    let tile = match v.get("tile") {
        Some(Value::Null) | None => None,
        Some(t) => Some(TileInfo {
            col,
            row,
            path: PathBuf::from(t.get("path").and_then(Value::as_str).ok_or_else(bad)?),
            vertices: u(t, "vertices")?,
            triangles: u(t, "triangles")?,
        }),
    };
    Ok(Some(TileResult {
        tile,
        dropped_by_max_edge: u(&v, "dropped_by_max_edge")?,
        duplicates: u(&v, "duplicates")?,
        ..TileResult::default()
    }))
}

/// Writes `out/tiles.json` for the `results` of every tile of the job in `dir`, then removes
/// the job folder. Returns the path of `tiles.json`.
pub fn finish(dir: &Path, out: &Path, results: &[TileResult]) -> Result<PathBuf, StreamError> {
    let job = load(dir)?;
    let mut stats = StreamStats {
        points: job.b.points,
        ..StreamStats::default()
    };
    let mut tiles: Vec<TileInfo> = results.iter().filter_map(|r| r.tile.clone()).collect();
    tiles.sort_by_key(|t| (t.row, t.col));
    for r in results {
        stats.dropped_by_max_edge += r.dropped_by_max_edge;
        stats.duplicates += r.duplicates;
    }
    for t in &tiles {
        stats.triangles += t.triangles;
        stats.vertices += t.vertices;
    }
    if stats.triangles == 0 && stats.dropped_by_max_edge == 0 {
        return Err(tingrow::Error::AllCollinear {
            distinct: (job.b.points - stats.duplicates) as usize,
        }
        .into());
    }
    std::fs::create_dir_all(out).map_err(|e| IoError::from_io(out, e))?;
    let index = tiles::tiles_json(&job.plan.grid, &job.crs, &tiles, &stats);
    let path = out.join("tiles.json");
    tingrow_io::write_file_atomically(&path, |w| {
        serde_json::to_writer_pretty(&mut *w, &index).map_err(std::io::Error::other)
    })?;
    remove(dir)?;
    Ok(path)
}

/// Removes a job folder (its chunk files and `job.json`).
pub fn remove(dir: &Path) -> Result<(), StreamError> {
    match std::fs::remove_dir_all(dir) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(IoError::from_io(dir, e).into()),
    }
}

/// A tile file read back: the source `(file, point)` of every vertex, and the triangles in
/// those vertex numbers.
pub type TileSources = (Vec<[u32; 2]>, Vec<[u32; 3]>);

/// Reads a tile written by [`run_tile`] (or by the single-process tiled run).
pub fn read_tile(path: &Path) -> Result<TileSources, StreamError> {
    let bytes = std::fs::read(path).map_err(|e| IoError::from_io(path, e))?;
    let bad = |what: &str| -> StreamError {
        IoError::new(tingrow_io::IoErrorKind::Corrupt, path, what.to_string()).into()
    };
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .ok_or_else(|| bad("not a tingrow tile (no PLY header)"))?
        + 11;
    let header =
        std::str::from_utf8(&bytes[..end]).map_err(|_| bad("a PLY header that is not text"))?;
    let (mut nv, mut nf, mut ne, mut stride) = (0usize, 0usize, 0usize, 0usize);
    let (mut file_at, mut point_at) = (None, None);
    let mut in_vertex = false;
    for line in header.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.as_slice() {
            ["format", f, _] if *f != "binary_little_endian" => {
                return Err(bad("not a binary little-endian PLY"))
            }
            ["element", "vertex", n] => {
                nv = n.parse().map_err(|_| bad("bad vertex count"))?;
                in_vertex = true;
            }
            ["element", "face", n] => {
                nf = n.parse().map_err(|_| bad("bad face count"))?;
                in_vertex = false;
            }
            // The constrained edges of a TIN with breaklines (two ints each), after the faces.
            ["element", "edge", n] => {
                ne = n.parse().map_err(|_| bad("bad edge count"))?;
                in_vertex = false;
            }
            ["property", t, name] if in_vertex => {
                let size = match *t {
                    "double" => 8,
                    "uint" => 4,
                    "ushort" => 2,
                    "uchar" => 1,
                    _ => return Err(bad("an unexpected vertex property type")),
                };
                match *name {
                    "source_file" => file_at = Some(stride),
                    "source_point" => point_at = Some(stride),
                    _ => {}
                }
                stride += size;
            }
            _ => {}
        }
    }
    let (Some(fo), Some(po)) = (file_at, point_at) else {
        return Err(bad("a PLY without source_file and source_point"));
    };
    let faces_at = end + nv * stride;
    if bytes.len() != faces_at + 13 * nf + 8 * ne {
        return Err(bad("the file's size does not match its header"));
    }
    let u = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
    let sources = (0..nv)
        .map(|v| [u(end + v * stride + fo), u(end + v * stride + po)])
        .collect();
    let mut faces = Vec::with_capacity(nf);
    for t in 0..nf {
        let o = faces_at + 13 * t;
        if bytes[o] != 3 {
            return Err(bad("a face that is not a triangle"));
        }
        let f = [u(o + 1), u(o + 5), u(o + 9)];
        if f.iter().any(|&v| v as usize >= nv) {
            return Err(bad("a vertex index out of range"));
        }
        faces.push(f);
    }
    Ok((sources, faces))
}

/// The triangulation of `xy` (the points in input order: file after file, `file_points[f]`
/// of file `f`) that the `tiles` hold together, with its half-edges, hull and each point's
/// representative (a duplicate's is the vertex at its place). Tiles that do not fit together
/// (a directed edge twice, a boundary that is not one cycle, a point at no vertex's place)
/// are an error, never a partial triangulation.
pub fn gather(
    xy: &[[f64; 2]],
    file_points: &[u64],
    tiles: &[PathBuf],
) -> Result<tingrow::Triangulation, StreamError> {
    use rustc_hash::FxHashMap;
    use tingrow::NONE;
    let n = xy.len();
    let total: u64 = file_points.iter().sum();
    if total != n as u64 {
        return Err(StreamError::Options(format!(
            "the sources hold {n} points now, {total} when the job ran"
        )));
    }
    let mut offsets = Vec::with_capacity(file_points.len());
    let mut acc = 0u64;
    for &c in file_points {
        offsets.push(acc);
        acc += c;
    }
    let mut triangles: Vec<u32> = Vec::new();
    for path in tiles {
        let (sources, faces) = read_tile(path)?;
        let mut ids = Vec::with_capacity(sources.len());
        for [f, p] in sources {
            let (f, p) = (f as usize, u64::from(p));
            if f >= file_points.len() || p >= file_points[f] {
                return Err(IoError::new(
                    tingrow_io::IoErrorKind::Corrupt,
                    path,
                    format!("a vertex from file {f}, point {p}, not in the sources"),
                )
                .into());
            }
            ids.push((offsets[f] + p) as u32);
        }
        for t in faces {
            triangles.extend(t.map(|v| ids[v as usize]));
        }
    }
    let broken = |what: String| -> StreamError {
        IoError::new(
            tingrow_io::IoErrorKind::Corrupt,
            tiles.first().map_or(Path::new("tiles"), |p| p.as_path()),
            format!("the tiles do not make one triangulation: {what}"),
        )
        .into()
    };
    let next = |e: usize| tingrow::Triangulation::next_halfedge(e as u32) as usize;
    let mut directed: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    directed.reserve(triangles.len());
    for e in 0..triangles.len() {
        if directed
            .insert((triangles[e], triangles[next(e)]), e as u32)
            .is_some()
        {
            return Err(broken(format!(
                "the edge {} → {} is in two triangles",
                triangles[e],
                triangles[next(e)]
            )));
        }
    }
    let mut halfedges = vec![NONE; triangles.len()];
    let mut boundary_from: FxHashMap<u32, u32> = FxHashMap::default();
    for e in 0..triangles.len() {
        let (a, b) = (triangles[e], triangles[next(e)]);
        match directed.get(&(b, a)) {
            Some(&t) => halfedges[e] = t,
            None => {
                boundary_from.insert(a, b);
            }
        }
    }
    drop(directed);
    // The hull: the boundary edges chained, counter-clockwise (the triangles are on their left).
    let mut hull = Vec::with_capacity(boundary_from.len());
    if let Some(&start) = boundary_from.keys().min() {
        let mut v = start;
        loop {
            hull.push(v);
            v = *boundary_from
                .get(&v)
                .ok_or_else(|| broken(format!("the boundary breaks at point {v}")))?;
            if v == start || hull.len() > boundary_from.len() {
                break;
            }
        }
        if v != start || hull.len() != boundary_from.len() {
            return Err(broken("the boundary is not one cycle".into()));
        }
    }
    // Each point's representative: itself when it is a vertex, else the vertex at its place.
    let mut used = vec![false; n];
    for &v in &triangles {
        used[v as usize] = true;
    }
    let bits = |p: [f64; 2]| ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits());
    let mut at: FxHashMap<(u64, u64), u32> = FxHashMap::default();
    for (v, &u) in used.iter().enumerate() {
        if u && at.insert(bits(xy[v]), v as u32).is_some() {
            return Err(broken(format!("two vertices at the place of point {v}")));
        }
    }
    let mut vertex_of = Vec::with_capacity(n);
    for (i, &p) in xy.iter().enumerate() {
        match at.get(&bits(p)) {
            Some(&v) => vertex_of.push(v),
            None => return Err(broken(format!("point {i} is in no triangle"))),
        }
    }
    let stats = tingrow::Stats {
        input_points: n,
        vertices: at.len(),
        duplicates: n - at.len(),
        hull_vertices: hull.len(),
        triangles: triangles.len() / 3,
        ..tingrow::Stats::default()
    };
    Ok(tingrow::Triangulation {
        triangles,
        halfedges,
        hull,
        vertex_of,
        stats,
        // No constraints, so no constrained flags, added vertices or segments.
        ..tingrow::Triangulation::default()
    })
}
