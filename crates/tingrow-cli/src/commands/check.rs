//! `tingrow check POINTS... MESH`: the exact validator (`tingrow::check`) on a mesh file
//! against point files. The mesh's vertices must be exactly the distinct points (matched by
//! exact coordinates), and its triangles a Delaunay triangulation of them. With `--subset`
//! (`tingrow::check_subset`) the mesh may hold only some of the triangles (a TIN trimmed by
//! `--max-edge`): each must be a triangle of the Delaunay triangulation of all the points.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use clap::builder::PossibleValuesParser;
use serde_json::json;
use tingrow_io::MeshFormat;

use crate::context::{thousands, Context};
use crate::error::{CliError, CliResult, EXIT_NOT_DELAUNAY};
use crate::input::{load_inputs, PointOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow check tile.laz tin.ply
  tingrow check tile.laz dtm.ply --class 2          (the mesh was made with --class 2)
  tingrow check points.csv triangles.csv            (index CSV: rows of points.csv)
  tingrow check points.csv mesh.ele --format json
  tingrow check tile.laz dtm.gpkg --class ground --subset   (a TIN trimmed by --max-edge)
  tingrow check a.laz b.laz tin.ply                         (the points of both files)
  tingrow check tile.laz dtm.ply --class ground --breaklines kerbs.geojson   (a constrained TIN)
  tingrow check --stream tiles/ tin.ply                     (bounded memory; MESH may be a tile folder)

Exit status: 0 if the mesh is a Delaunay triangulation of the points, 3 if not (the problems
are listed), 1 if a file cannot be read. Every test is exact (orientation and incircle signs
by Shewchuk's adaptive predicates): no tolerance.";

/// Options of `check`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// The point files the mesh was made from (in the same order; folders and quoted patterns as for triangulate), then the mesh: .ply, .obj, .off, .geojson, .node/.ele, .gpkg, or an index .csv (rows of the points).
    #[arg(required = true, num_args = 2.., value_name = "POINTS... MESH")]
    pub files: Vec<PathBuf>,

    /// The mesh may be part of the triangulation: check only that every triangle in it is a
    /// triangle of the Delaunay triangulation of the points (and that none repeats).
    #[arg(long)]
    pub subset: bool,

    /// Mesh format instead of its extension: ply, obj, off, geojson, triangle, csv.
    #[arg(long, value_name = "FORMAT")]
    pub mesh_format: Option<String>,

    #[command(flatten)]
    pub input: PointOptions,

    #[arg(long, value_name = "LINES", num_args = 1.., help = crate::breaklines::HELP)]
    pub breaklines: Vec<PathBuf>,

    #[arg(long, value_name = "MODE", default_value_t = tingrow::Crossings::Error,
          value_parser = crate::options::named(&tingrow::Crossings::ALL, tingrow::Crossings::name),
          help = crate::breaklines::CROSSINGS_HELP)]
    pub crossings: tingrow::Crossings,

    /// Check in bounded memory (MESH a binary PLY or a folder of tiles with tiles.json): points and the mesh's vertices and edges bucketed into temporary files, each chunk checked exactly (local Delaunay under the perturbation, edge pairing, hull, counts).
    #[arg(long)]
    pub stream: bool,

    /// --stream: the memory to stay within (e.g. 256MiB; default half the RAM).
    #[arg(long, value_name = "SIZE", value_parser = |s: &str| tingrow_stream::parse_size(s).ok_or_else(|| format!("'{s}' is not a size (64MiB, 1GiB, ...)")))]
    pub memory_limit: Option<u64>,

    /// --stream: folder for the temporary files (default: the system's temporary folder).
    #[arg(long, value_name = "DIR")]
    pub temp_dir: Option<PathBuf>,

    /// How to print the verdict on stdout: text or json.
    #[arg(long, value_name = "FORMAT", default_value = "text", value_parser = PossibleValuesParser::new(["text", "json"]))]
    pub format: String,
}

/// Problems printed in text mode.
const TEXT_PROBLEMS: usize = 12;

/// Exact-coordinate key (`-0.0` and `0.0` are one location).
fn key(p: [f64; 2]) -> (u64, u64) {
    ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    let format = match &args.mesh_format {
        Some(f) => Some(
            MeshFormat::from_name(f)
                .ok_or_else(|| CliError::new(format!(
                    "--mesh-format: unknown format '{}' (expected ply, obj, off, geojson, triangle, csv or gpkg)",
                    tingrow_io::shorten(f)
                )))?,
        ),
        None => None,
    };
    let (points_files, mesh_path) = args.files.split_at(args.files.len() - 1);
    let mesh_path: &Path = &mesh_path[0];
    if args.stream {
        if !args.breaklines.is_empty() {
            return Err(CliError::new(
                "--breaklines: the streaming validator checks Delaunay TINs only (its proof is local to a chunk, and a segment's chain of edges is not); check a constrained TIN, streamed or not, without --stream",
            ));
        }
        return run_stream(ctx, args, points_files, mesh_path);
    }
    let input = load_inputs(ctx, points_files, &args.input, 0)?;
    let mut cloud = input.cloud;
    let points_label = input.label;
    if !args.breaklines.is_empty() && (args.subset || input.triangles.is_some()) {
        return Err(CliError::new(
            "--breaklines: check a whole constrained TIN against point files (not with --subset or mesh POINTS)",
        ));
    }
    let segments = if args.breaklines.is_empty() {
        None
    } else {
        let segments = crate::breaklines::join(&args.breaklines, &mut cloud)?.segments;
        if args.crossings == tingrow::Crossings::Split {
            // The vertices the triangulation added at crossings, and the pieces.
            let split = tingrow::split_crossings(&cloud.xy, &segments)
                .map_err(|e| CliError::core(&args.breaklines[0], e))?;
            for p in split.added_points {
                cloud.xy.push(p);
                cloud.z.push(0.0);
            }
            Some(split.segments)
        } else {
            Some(segments)
        }
    };
    let mesh = tingrow_io::read_mesh(mesh_path, format)?;
    // `constraints`: the segments in the indices of `pts`.
    let run_check = |pts: &[[f64; 2]], tris: &[u32], constraints: Option<&[[u32; 2]]>| {
        if args.subset {
            let t: Vec<[u32; 3]> = tris.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
            tingrow::check_subset(pts, &t)
        } else if let Some(c) = constraints {
            tingrow::check_constrained_flat(pts, tris, c)
        } else {
            tingrow::check_flat(pts, tris)
        }
    };
    let mut problems: Vec<String> = Vec::new();
    let mut extra = 0usize;
    let report = if mesh.indices_only {
        if let Some(&bad) = mesh.triangles.iter().find(|&&v| v as usize >= cloud.len()) {
            return Err(CliError::new(format!(
                "{}: triangle index {bad} is out of range: {} has {} points{}",
                mesh_path.display(),
                points_label,
                cloud.len(),
                if args.input.classes.is_empty() {
                    ""
                } else {
                    " in the chosen classes"
                }
            )));
        }
        run_check(&cloud.xy, &mesh.triangles, segments.as_deref())
    } else if args.subset {
        // Every mesh vertex must be a point; the triangles are mapped onto the points, and
        // all the points take part in the empty-circle test.
        let mut points: HashMap<(u64, u64), u32> = HashMap::with_capacity(cloud.len());
        for (i, &p) in cloud.xy.iter().enumerate() {
            points.entry(key(p)).or_insert(i as u32);
        }
        let mut to_point = vec![u32::MAX; mesh.xy.len()];
        for (v, &p) in mesh.xy.iter().enumerate() {
            match points.get(&key(p)) {
                Some(&i) => to_point[v] = i,
                None => {
                    extra += 1;
                    if problems.len() < 10 {
                        problems.push(format!(
                            "mesh vertex {v} at ({}, {}) is not a point of {points_label}",
                            p[0], p[1]
                        ));
                    }
                }
            }
        }
        let tris: Vec<u32> = mesh
            .triangles
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&v| to_point[v as usize] != u32::MAX))
            .flatten()
            .map(|&v| to_point[v as usize])
            .collect();
        run_check(&cloud.xy, &tris, None)
    } else {
        // The vertex set must be the distinct point set, exactly.
        let mut points: HashMap<(u64, u64), usize> = HashMap::with_capacity(cloud.len());
        for (i, &p) in cloud.xy.iter().enumerate() {
            points.entry(key(p)).or_insert(i);
        }
        let mut seen: HashMap<(u64, u64), usize> = HashMap::with_capacity(mesh.xy.len());
        for (v, &p) in mesh.xy.iter().enumerate() {
            if !points.contains_key(&key(p)) {
                extra += 1;
                if problems.len() < 10 {
                    problems.push(format!(
                        "mesh vertex {v} at ({}, {}) is not a point of {points_label}",
                        p[0], p[1]
                    ));
                }
            }
            seen.entry(key(p)).or_insert(v);
        }
        let mut missing = 0usize;
        for (k, &i) in &points {
            if !seen.contains_key(k) {
                missing += 1;
                if problems.len() < 20 {
                    let p = cloud.xy[i];
                    problems.push(format!(
                        "point {i} at ({}, {}) is not a vertex of the mesh",
                        p[0], p[1]
                    ));
                }
            }
        }
        extra += missing;
        // The segments onto the mesh's vertices (an end that is no vertex is reported above).
        let on_mesh: Option<Vec<[u32; 2]>> = segments.as_ref().map(|segs| {
            segs.iter()
                .filter_map(|s| {
                    let v = |i: u32| seen.get(&key(cloud.xy[i as usize])).map(|&v| v as u32);
                    Some([v(s[0])?, v(s[1])?])
                })
                .collect()
        });
        run_check(&mesh.xy, &mesh.triangles, on_mesh.as_deref())
    };
    let valid = report.is_valid() && extra == 0;
    if args.format == "json" {
        let value = json!({
            "valid": valid,
            "subset": args.subset,
            "triangles": report.triangles,
            "distinct_points": report.distinct_points,
            "hull_points": report.hull_points,
            "interior_edges": report.interior_edges,
            "problem_count": report.problem_count + extra,
            "problems": problems.iter().cloned().chain(report.problems.iter().map(|p| p.to_string())).collect::<Vec<_>>(),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).expect("JSON of plain values")
        );
    } else if valid && args.subset {
        println!(
            "valid: all {} triangles are triangles of the Delaunay triangulation of {} points ({} distinct)",
            report.triangles,
            cloud.len(),
            report.distinct_points
        );
    } else if valid && segments.is_some() {
        println!(
            "{}",
            report
                .to_string()
                .replacen("valid Delaunay", "valid constrained Delaunay", 1)
        );
    } else if valid {
        println!("{report}");
    } else {
        // The first few problems; `--format json` lists up to a hundred.
        let total = report.problem_count + extra;
        println!(
            "not {} of {points_label}: {total} problem(s)",
            if args.subset {
                "part of the Delaunay triangulation"
            } else {
                "a Delaunay triangulation"
            }
        );
        let listed: Vec<String> = problems
            .iter()
            .cloned()
            .chain(report.problems.iter().map(|p| p.to_string()))
            .take(TEXT_PROBLEMS)
            .collect();
        for p in &listed {
            println!("  - {p}");
        }
        if total > listed.len() {
            println!("  - ... and {} more", total - listed.len());
        }
    }
    ctx.summary(&format!(
        "{} against {}: {} ({} triangles, {} points)",
        mesh_path.display(),
        points_label,
        match (valid, args.subset) {
            (true, false) if segments.is_some() => "valid constrained Delaunay triangulation",
            (false, false) if segments.is_some() => "NOT the constrained Delaunay triangulation",
            (true, false) => "valid Delaunay triangulation",
            (false, false) => "NOT a Delaunay triangulation",
            (true, true) => "every triangle is Delaunay",
            (false, true) => "NOT part of the Delaunay triangulation",
        },
        thousands(report.triangles as u64),
        thousands(cloud.len() as u64)
    ));
    Ok(if valid { 0 } else { EXIT_NOT_DELAUNAY })
}

/// `check --stream`: the streaming validator of `tingrow-stream`.
fn run_stream(ctx: &Context, args: &Args, points: &[PathBuf], mesh: &Path) -> CliResult {
    let paths = tingrow_io::expand_inputs(points)?;
    let label = crate::input::label_of(&paths);
    let limit = args
        .memory_limit
        .unwrap_or_else(tingrow_stream::default_memory_limit);
    let progress = ctx.progress("checking");
    let result = tingrow_stream::check::check(
        &paths,
        &args.input.read_options()?,
        mesh,
        args.temp_dir.as_deref(),
        limit,
        &progress,
    );
    progress.finish();
    let v = result.map_err(|e| match e {
        tingrow_stream::StreamError::Io(e) => e.into(),
        tingrow_stream::StreamError::Core(tingrow::Error::Cancelled) => {
            CliError::new("interrupted")
        }
        tingrow_stream::StreamError::Core(e) => CliError::core_at(&label, e),
        tingrow_stream::StreamError::Options(m) => CliError::new(m),
    })?;
    if args.format == "json" {
        let value = json!({
            "valid": v.is_valid(),
            "streamed": true,
            "triangles": v.triangles,
            "points": v.points,
            "hull": v.hull,
            "interior_edges": v.interior_edges,
            "problem_count": v.problem_count,
            "problems": v.problems,
            "largest_chunk_points": v.largest_chunk,
            "memory_bound_bytes": v.memory_bound_bytes,
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).expect("JSON of plain values")
        );
    } else if v.is_valid() {
        println!(
            "valid Delaunay triangulation: {} triangles, {} points, {} on the hull, {} interior edges tested (streamed, memory bound {} bytes)",
            v.triangles, v.points, v.hull, v.interior_edges, v.memory_bound_bytes
        );
    } else {
        println!("NOT a Delaunay triangulation: {} problems", v.problem_count);
        for p in &v.problems {
            println!("  {p}");
        }
    }
    ctx.summary(&format!(
        "{} against {label}: {} ({} triangles, {} points; streamed in chunks of at most {} points, memory bound about {} MiB)",
        mesh.display(),
        if v.is_valid() { "valid Delaunay triangulation" } else { "NOT valid" },
        thousands(v.triangles),
        thousands(v.points),
        thousands(v.largest_chunk),
        v.memory_bound_bytes >> 20
    ));
    Ok(if v.is_valid() { 0 } else { EXIT_NOT_DELAUNAY })
}
