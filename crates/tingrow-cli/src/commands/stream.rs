//! `tingrow triangulate --stream` (and `--tile-size`, and inputs too big for memory): the
//! streaming engine of `tingrow-stream`, with the same INPUTs, point options, duplicate policy,
//! `--max-edge` and `--crs` as the in-memory run.

use std::path::Path;

use serde_json::json;
use tingrow::Algorithm;
use tingrow_io::MeshFormat;
use tingrow_stream::{Output, StreamError, StreamOptions};

use crate::commands::triangulate::{mesh_format, print_stats, Args};
use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::label_of;

/// Bytes a point costs in memory without streaming: the engine's peak (about 77) and the
/// loaded cloud (x, y, z, classification, intensity: 27).
pub const IN_MEMORY_BYTES_PER_POINT: u64 = 104;

/// `1.5 GiB`, `64.0 MiB`.
fn size(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= (1u64 << 30) as f64 {
        format!("{:.1} GiB", b / (1u64 << 30) as f64)
    } else {
        format!("{:.1} MiB", b / (1u64 << 20) as f64)
    }
}

/// Why the in-memory engine would exceed the memory limit, when it would: the estimated
/// peak (LAS/LAZ header counts; other files at one point per 24 bytes) against the limit.
/// `None` when it fits, or when the run is not one the streaming engine does (mesh inputs,
/// a paper algorithm, a format other than PLY, standard output).
pub fn too_big_for_memory(args: &Args) -> Result<Option<String>, CliError> {
    if args.algorithm != Algorithm::Growth || tingrow_io::is_stdout(&args.output) {
        return Ok(None);
    }
    if !matches!(
        mesh_format(&args.output, args.format.as_deref()),
        Ok(MeshFormat::Ply)
    ) {
        return Ok(None);
    }
    let paths = tingrow_io::expand_inputs(&args.inputs)?;
    let read = args.points.read_options()?;
    let mut n = 0u64;
    for p in &paths {
        if !p.is_file() || tingrow_io::is_mesh_file(p)? {
            return Ok(None);
        }
        n += match tingrow_io::point_extent(p, &read)? {
            Some(e) => e.count,
            None => std::fs::metadata(p).map(|m| m.len() / 24).unwrap_or(0),
        };
    }
    let limit = args
        .memory_limit
        .unwrap_or_else(tingrow_stream::default_memory_limit);
    let peak = n.saturating_mul(IN_MEMORY_BYTES_PER_POINT);
    Ok((peak > limit).then(|| {
        format!(
            "streamed: the in-memory peak for about {} points is estimated at {}, over the memory limit of {}",
            thousands(n),
            size(peak),
            size(limit)
        )
    }))
}

fn stream_error(label: &str, e: StreamError) -> CliError {
    match e {
        StreamError::Io(e) => e.into(),
        StreamError::Core(tingrow::Error::Cancelled) => CliError::new("interrupted"),
        StreamError::Core(e) => CliError::core_at(label, e),
        StreamError::Options(m) => CliError::new(m),
    }
}

/// True if `-o` names a folder: it ends with a separator or is one.
fn is_folder(p: &Path) -> bool {
    p.is_dir()
        || p.as_os_str()
            .to_string_lossy()
            .ends_with(std::path::MAIN_SEPARATOR)
}

pub fn run(ctx: &Context, args: &Args, reason: Option<String>) -> CliResult {
    if args.algorithm != Algorithm::Growth {
        return Err(CliError::new(format!(
            "--stream runs the growth engine, not {}",
            args.algorithm.name()
        )));
    }
    if tingrow_io::is_stdout(&args.output) {
        return Err(CliError::new(
            "--stream writes files: give a .ply file or, with --tile-size, a folder",
        ));
    }
    crate::options::check_max_edge(args.max_edge)?;
    let output = if is_folder(&args.output) {
        if args.tile_size.is_none() {
            return Err(CliError::new(format!(
                "{}: a folder output is one mesh per tile: give --tile-size",
                args.output.display()
            )));
        }
        Output::Tiles(args.output.clone())
    } else {
        let format = mesh_format(&args.output, args.format.as_deref())?;
        if format != MeshFormat::Ply {
            return Err(CliError::new(format!(
                "{}: the streaming engine writes binary PLY (a .ply file, or a folder with --tile-size)",
                args.output.display()
            )));
        }
        tingrow_io::check_output_path(&args.output)?;
        Output::Mesh(args.output.clone())
    };
    let paths = tingrow_io::expand_inputs(&args.inputs)?;
    for p in &paths {
        if tingrow_io::is_mesh_file(p)? {
            return Err(CliError::new(format!(
                "{}: a mesh; --stream triangulates point files",
                p.display()
            )));
        }
    }
    let label = label_of(&paths);
    // LAZ decodes on the run's threads, as in memory.
    let read = args.points.read_options()?.threads(args.tin.threads);
    let breaklines = if args.tin.breaklines.is_empty() {
        None
    } else {
        if args.tin.crossings == tingrow::Crossings::Split {
            return Err(CliError::new(
                "--crossings split: the streaming engine takes breaklines that meet only at their vertices; split crossings in memory (without --stream)",
            ));
        }
        Some(std::sync::Arc::new(tingrow_io::read_breaklines(
            &args.tin.breaklines,
        )?))
    };
    let segments = breaklines.as_ref().map(|b| (b.lines, b.segments.len()));
    let limit = args
        .memory_limit
        .unwrap_or_else(tingrow_stream::default_memory_limit);
    let options = StreamOptions::default()
        .duplicates(args.tin.duplicates)
        .memory_limit(limit)
        .temp_dir(args.temp_dir.clone())
        .tile_size(args.tile_size)
        .max_edge(args.max_edge)
        .crs(args.crs.map(tingrow_io::Crs::from_epsg))
        .chunk_points(args.chunk_points.max(1))
        .threads(args.tin.threads)
        .breaklines(breaklines);
    let progress = ctx.progress("streaming");
    let result = tingrow_stream::triangulate(&paths, &read, &options, &output, &progress);
    progress.finish();
    let summary = result.map_err(|e| stream_error(&label, e))?;
    let s = &summary.stats;
    let outputs: Vec<String> = match &output {
        Output::Mesh(p) => vec![p.display().to_string()],
        Output::Tiles(d) => vec![format!(
            "{} ({} tiles + tiles.json)",
            d.display(),
            summary.tiles.len()
        )],
    };
    let mut line = format!(
        "{label} -> {}: {} points, ",
        outputs.join(" + "),
        thousands(s.points)
    );
    if s.duplicates > 0 {
        line.push_str(&format!(
            "{} duplicate xy merged (kept {}), ",
            thousands(s.duplicates),
            args.tin.duplicates.name()
        ));
    }
    if let Some((lines, segments)) = segments {
        line.push_str(&format!(
            "{} breaklines ({} segments), ",
            thousands(lines as u64),
            thousands(segments as u64)
        ));
    }
    line.push_str(&format!("{} triangles", thousands(s.triangles)));
    if args.max_edge.is_some() {
        line.push_str(&format!(
            " ({} dropped by --max-edge)",
            thousands(s.dropped_by_max_edge)
        ));
    }
    match &summary.crs {
        Some(crs) => line.push_str(&format!(", CRS {crs}")),
        None => line.push_str(", no CRS"),
    }
    line.push_str(&format!(
        "; {}: {} × {} tiles, peak window {} points, working set about {} (limit {}){}; read and bucket {}, tiles {}, write {}",
        reason.as_deref().unwrap_or("streamed"),
        s.tile_columns,
        s.tile_rows,
        thousands(s.peak_window_points),
        size(s.estimated_peak_bytes),
        size(limit),
        s.peak_rss_bytes.map(|b| format!(", peak RSS {}", size(b))).unwrap_or_default(),
        seconds(s.seconds[0] + s.seconds[1]),
        seconds(s.seconds[2]),
        seconds(s.seconds[3]),
    ));
    if args.stats.is_some() {
        let value = json!({
            "inputs": paths.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "outputs": summary.outputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "format": "ply",
            "streamed": true,
            "stream_reason": reason,
            "duplicate_policy": args.tin.duplicates.name(),
            "files": s.files,
            "points_in_file": s.points_in_file,
            "points": s.points,
            "filtered_out": s.filtered_out,
            "duplicates": s.duplicates,
            "breaklines": segments.map(|(lines, segments)| json!({"lines": lines, "segments": segments})),
            "triangles_written": s.triangles,
            "vertices_written": s.vertices,
            "triangles_dropped_by_max_edge": s.dropped_by_max_edge,
            "chunks": s.chunks,
            "chunk_points": s.chunk_points,
            "chunks_per_tile_side": s.chunks_per_tile_side,
            "tile_columns": s.tile_columns,
            "tile_rows": s.tile_rows,
            "tiles_with_points": s.tiles_with_points,
            "windows": s.windows,
            "widened": s.widened,
            "window_points": s.window_points,
            "patched": s.patched,
            "proven_by_points": s.proven_by_points,
            "tiles_reused": s.tiles_reused,
            "peak_window_points": s.peak_window_points,
            "peak_front_vertices": s.peak_front_vertices,
            "hull_vertices": s.hull_vertices,
            "chunk_bytes": s.chunk_bytes,
            "estimated_peak_bytes": s.estimated_peak_bytes,
            "memory_limit": s.memory_limit,
            "peak_rss_bytes": s.peak_rss_bytes,
            "crs": summary.crs.as_ref().map(|c| json!({"epsg": c.epsg, "name": c.name})),
            "seconds": {
                "estimate": s.seconds[0],
                "bucket": s.seconds[1],
                "tiles": s.seconds[2],
                "write": s.seconds[3],
            },
        });
        print_stats(&args.output, &value);
    }
    ctx.summary(&line);
    Ok(0)
}
