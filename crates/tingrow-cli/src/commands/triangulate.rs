//! `tingrow triangulate INPUT... -o OUTPUT`: read points, build the Delaunay TIN with the
//! chosen algorithm and duplicate policy, optionally drop long-edged triangles, write the mesh.
//! A mesh INPUT is converted as it is (its triangles are kept).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::builder::PossibleValuesParser;
use serde_json::json;
use tingrow::{Algorithm, Duplicates, Triangulation};
use tingrow_io::{MeshFormat, MeshRef, PointCloud};

use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load_inputs, Input, PointOptions};
use crate::options::{check_max_edge, named, TinOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow triangulate tile.laz -o tin.ply
  tingrow triangulate tile.laz --class 2 --duplicates lowest -o dtm.ply
  tingrow triangulate tile.laz --class 2,9 --max-edge 5 -o dtm.geojson
  tingrow triangulate points.csv --columns E,N,H -o tin.obj
  tingrow triangulate points.xyz -o mesh.node             (writes mesh.node and mesh.ele)
  tingrow triangulate tile.laz -o tin.ply --stats json > stats.json
  tingrow triangulate a.laz b.laz --class ground -o dtm.gpkg   (points of both, in that order)
  tingrow triangulate tile.laz --format ply -o - | other-tool  (standard output; stats go to stderr)
  tingrow triangulate dtm.ply -o dtm.gpkg                      (a mesh input: converted as it is)
  tingrow triangulate tile.laz --class ground --breaklines kerbs.geojson -o dtm.ply  (constrained TIN)
  tingrow triangulate tiles/ -o tin.ply --stream --memory-limit 1GiB   (a folder of LAZ tiles, streamed)
  tingrow triangulate 'tiles/*.laz' --tile-size 1000 -o tin/   (one PLY per 1 km tile + tin/tiles.json)

Breaklines (--breaklines, GeoJSON, GeoPackage or Shapefile LineStrings and Polygons): every segment is an
edge of the TIN, or a union of edges where it passes through points (the constrained Delaunay
triangulation). The line vertices join the points; a vertex at the same (x, y) as a point
replaces it: the line's z wins (2-D lines take z from the points' TIN). Crossing lines are an
error (constraints-cross), or with --crossings split both are split at the crossing rounded to
the nearest double, a new vertex (z interpolated along both lines) written after the points. PLY marks the constrained edges in an `edge` element, GeoPackage in
the attribute `constrained_edges` (bit k: the edge from the ring's vertex k to k + 1).

Output formats (from the extension or --format):
  ply       binary PLY, x/y/z as double; LAS classification and intensity; CRS comment
  obj       Wavefront OBJ (1-based faces); CRS as WKT in a .prj file beside it
  off       Object File Format
  geojson   FeatureCollection of counter-clockwise triangle Polygons, full precision; CRS member
  triangle  Triangle's .node (z as attribute) and .ele pair, 1-based
  csv       triangle indices a,b,c: 0-based rows of the input (after --class)
  gpkg      OGC GeoPackage: layer `tin` of PolygonZ features, CRS, R-tree spatial index

`-o -` writes ply, obj (no .prj), off, geojson or csv to standard output (give --format).
Vertex formats store only points used by a triangle, in input order.";

/// Options of `triangulate`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Point files (.las, .laz, .csv, .txt, .xyz, .ply), folders (their .las/.laz files by name) or quoted patterns ('tiles/*.laz'), read in this order; or mesh files (PLY with faces, .obj, .off, .node/.ele, .gpkg), converted as they are.
    #[arg(required = true, num_args = 1.., value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,

    /// Mesh file to write: .ply, .obj, .off, .geojson, .node/.ele, .csv, .gpkg; `-` for standard output.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,

    /// Mesh format instead of the output's extension: ply, obj, off, geojson, triangle, csv, gpkg.
    #[arg(long, value_name = "FORMAT")]
    pub format: Option<String>,

    #[command(flatten)]
    pub points: PointOptions,

    #[command(flatten)]
    pub tin: TinOptions,

    /// Drop triangles with an edge longer than L (in x/y units) to follow a concave boundary.
    #[arg(long, value_name = "L")]
    pub max_edge: Option<f64>,

    /// Triangulation algorithm: growth (production engine) or the paper's paper-a, paper-b, paper-c.
    #[arg(long, value_name = "NAME", default_value_t = Algorithm::Growth,
          value_parser = named(&Algorithm::ALL, Algorithm::name))]
    pub algorithm: Algorithm,

    /// The CRS of the points, as EPSG:n (instead of the one the files name, or when they name none).
    #[arg(long, value_name = "EPSG:N", value_parser = parse_crs)]
    pub crs: Option<u32>,

    /// Print the run's statistics to stdout (to stderr with `-o -`): json.
    #[arg(long, value_name = "FORMAT", value_parser = PossibleValuesParser::new(["json"]))]
    pub stats: Option<String>,

    /// Stream: bucket the points into chunk files, grow tiles with halos one after another and write each triangle as soon as it is final (binary PLY; with --tile-size and `-o DIR/`, one PLY per tile and DIR/tiles.json). For inputs larger than memory; the same triangles as without.
    #[arg(long)]
    pub stream: bool,

    /// The streaming engine's working set, e.g. 64MiB, 1GiB (default: half the RAM). Without --stream, inputs whose in-memory peak is estimated above it (about 104 bytes a point) are streamed.
    #[arg(long, value_name = "SIZE", value_parser = parse_memory)]
    pub memory_limit: Option<u64>,

    /// Folder for the streaming engine's chunk files (default: the system's temporary folder); removed when done, also on error or Ctrl-C.
    #[arg(long, value_name = "DIR")]
    pub temp_dir: Option<PathBuf>,

    /// Streaming in square tiles of side S (x/y units), aligned to multiples of S; with `-o DIR/` one mesh per tile `DIR/{col}_{row}.ply`. Implies --stream.
    #[arg(long, value_name = "S")]
    pub tile_size: Option<f64>,

    /// Streaming: points a chunk holds (the halo is one ring of chunks).
    #[arg(long, value_name = "K", default_value_t = 4096, hide = true)]
    pub chunk_points: usize,
}

/// A `--memory-limit` value.
fn parse_memory(s: &str) -> Result<u64, String> {
    tingrow_stream::parse_size(s).ok_or_else(|| {
        format!(
            "'{}' is not a size (write it as 64MiB, 1GiB, 512MB or a number of bytes)",
            tingrow_io::shorten(s)
        )
    })
}

/// Options of one triangulation, as the commands that triangulate share them.
pub struct Build {
    pub algorithm: Algorithm,
    pub duplicates: Duplicates,
    pub threads: usize,
    /// Constraint segments (point indices; from `--breaklines`).
    pub constraints: Vec<[u32; 2]>,
    /// What crossing segments do (`--crossings`).
    pub crossings: tingrow::Crossings,
}

impl Build {
    /// The production engine with the shared TIN options.
    pub fn growth(tin: &TinOptions) -> Build {
        Build::new(Algorithm::Growth, tin)
    }

    pub fn new(algorithm: Algorithm, tin: &TinOptions) -> Build {
        Build {
            algorithm,
            duplicates: tin.duplicates,
            threads: tin.threads,
            constraints: Vec::new(),
            crossings: tin.crossings,
        }
    }
}

/// Triangulates `cloud` with a progress bar; returns the triangulation and its seconds.
pub fn triangulate(
    ctx: &Context,
    path: &Path,
    cloud: &PointCloud,
    build: &Build,
) -> Result<(Triangulation, f64), CliError> {
    if build.duplicates.needs_z() && !cloud.has_z {
        return Err(CliError::new(format!(
            "{}: --duplicates {} compares z, but the file has no z",
            path.display(),
            build.duplicates.name()
        )));
    }
    let t = Instant::now();
    let progress = ctx.progress("triangulating");
    let builder = Triangulation::builder()
        .algorithm(build.algorithm)
        .duplicates(build.duplicates)
        .threads(build.threads)
        .constraints(&build.constraints)
        .crossings(build.crossings)
        .control(&progress);
    // Split crossings get z for their new vertices from the points' z.
    let split = build.crossings == tingrow::Crossings::Split && !build.constraints.is_empty();
    let result = if build.duplicates.needs_z() || (split && cloud.has_z) {
        builder.build_with_z(&cloud.xy, &cloud.z)
    } else {
        builder.build(&cloud.xy)
    };
    progress.finish();
    let at = |v: u32| {
        let p = cloud.xy[v as usize];
        format!("({}, {})", p[0], p[1])
    };
    let tri = result.map_err(|e| match e {
        tingrow::Error::Cancelled => CliError::new("interrupted"),
        tingrow::Error::ConstraintsCross { first, second } => CliError::new(format!(
            "{}: breaklines cross: the segment {} - {} crosses {} - {} away from a vertex (constraints-cross)",
            path.display(),
            at(first[0]),
            at(first[1]),
            at(second[0]),
            at(second[1])
        )),
        e => CliError::core(path, e),
    })?;
    Ok((tri, t.elapsed().as_secs_f64()))
}

/// Triangles with no edge longer than `max_edge` (2-D length).
pub fn drop_long_edges(xy: &[[f64; 2]], triangles: &[u32], max_edge: f64) -> Vec<u32> {
    let limit = max_edge * max_edge;
    let d2 = |a: u32, b: u32| {
        let (p, q) = (xy[a as usize], xy[b as usize]);
        (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)
    };
    triangles
        .chunks_exact(3)
        .filter(|t| d2(t[0], t[1]) <= limit && d2(t[1], t[2]) <= limit && d2(t[2], t[0]) <= limit)
        .flatten()
        .copied()
        .collect()
}

/// An `EPSG:n` (or plain `n`) CRS option.
pub fn parse_crs(s: &str) -> Result<u32, String> {
    let code = s
        .strip_prefix("EPSG:")
        .or_else(|| s.strip_prefix("epsg:"))
        .unwrap_or(s);
    code.parse::<u32>().ok().filter(|&c| c > 0).ok_or_else(|| {
        format!(
            "'{}' is not an EPSG code (write it as EPSG:28992)",
            tingrow_io::shorten(s)
        )
    })
}

pub fn mesh_format(output: &Path, format: Option<&str>) -> Result<MeshFormat, CliError> {
    let format = match format {
        Some(name) => MeshFormat::from_name(name).ok_or_else(|| {
            CliError::new(format!("--format: unknown mesh format '{}' (expected ply, obj, off, geojson, triangle, csv or gpkg)", tingrow_io::shorten(name)))
        })?,
        None if tingrow_io::is_stdout(output) => {
            return Err(CliError::new(
                "-o -: give --format (ply, obj, off, geojson or csv) to write to standard output",
            ))
        }
        None => MeshFormat::from_path(output).ok_or_else(|| {
            let what = match output.extension().and_then(|e| e.to_str()) {
                Some(ext) => format!("unknown output extension '.{ext}'"),
                None => "the output has no extension".to_string(),
            };
            CliError::new(format!(
                "{}: {what} (known: .ply .obj .off .geojson .node/.ele .csv .gpkg; or give --format)",
                output.display()
            ))
        })?,
    };
    if tingrow_io::is_stdout(output) && !format.streams() {
        return Err(CliError::new(format!(
            "-o -: {} cannot be written to standard output; give a file name",
            match format {
                MeshFormat::GeoPackage => "a GeoPackage (a database)",
                _ => "Triangle's .node/.ele pair (two files)",
            }
        )));
    }
    Ok(format)
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    if args.stream || args.tile_size.is_some() {
        return crate::commands::stream::run(ctx, args, None);
    }
    if let Some(reason) = crate::commands::stream::too_big_for_memory(args)? {
        return crate::commands::stream::run(ctx, args, Some(reason));
    }
    let format = mesh_format(&args.output, args.format.as_deref())?;
    tingrow_io::check_output_path(&args.output)?;
    check_max_edge(args.max_edge)?;
    let mut build = Build::new(args.algorithm, &args.tin);
    let Input {
        mut cloud,
        triangles: given,
        label,
        first,
        seconds: t_read,
    } = load_inputs(ctx, &args.inputs, &args.points, args.tin.threads)?;
    let joined = crate::breaklines::apply(
        &args.tin.breaklines,
        &mut cloud,
        given.is_some(),
        &label,
        &mut build,
    )?;
    if let Some(code) = args.crs {
        cloud.crs = Some(tingrow_io::Crs::from_epsg(code));
    }
    let (tri, t_tri) = match given {
        Some(_) => (None, 0.0),
        None => {
            let (tri, t) = triangulate(ctx, &first, &cloud, &build)?;
            crate::breaklines::add_crossing_vertices(&mut cloud, &tri);
            (Some(tri), t)
        }
    };
    let all: &[u32] = match (&tri, &given) {
        (Some(tri), _) => &tri.triangles,
        (None, Some(g)) => g,
        (None, None) => unreachable!("one of the two"),
    };
    let kept: Vec<u32>;
    let triangles: &[u32] = match args.max_edge {
        Some(l) => {
            kept = drop_long_edges(&cloud.xy, all, l);
            &kept
        }
        None => all,
    };
    let t = Instant::now();
    let mesh = MeshRef {
        xy: &cloud.xy,
        z: cloud.has_z.then_some(&cloud.z[..]),
        triangles,
        classification: cloud.classification.as_deref(),
        intensity: cloud.intensity.as_deref(),
        crs: cloud.crs.as_ref(),
    };
    let edges = tri
        .as_ref()
        .map(|t| t.constrained_edges())
        .unwrap_or_default();
    let progress = ctx.progress("writing");
    let written =
        tingrow_io::write_mesh_with_edges(&args.output, Some(format), &mesh, &edges, &progress)?;
    progress.finish();
    let t_write = t.elapsed().as_secs_f64();

    let dropped = all.len() / 3 - triangles.len() / 3;
    let outputs: Vec<String> = written
        .paths
        .iter()
        .map(|p| p.display().to_string())
        .collect();
    let mut value = json!({
        "inputs": args.inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
        "outputs": outputs,
        "format": format.name(),
        "triangles_written": triangles.len() / 3,
        "triangles_dropped_by_max_edge": dropped,
    });
    let mut line = format!("{label} -> {}: ", outputs.join(" + "));
    let times = match tri.as_ref() {
        None => {
            line.push_str(&format!(
                "mesh input, {} vertices, {} triangles kept as they are",
                thousands(cloud.len() as u64),
                thousands(triangles.len() as u64 / 3)
            ));
            extend(
                &mut value,
                json!({
                    "mesh_input": true,
                    "vertices": cloud.len(),
                    "seconds": {"read": t_read, "write": t_write},
                }),
            );
            format!("read {}, write {}", seconds(t_read), seconds(t_write))
        }
        Some(tri) => {
            let s = &tri.stats;
            line.push_str(&format!("{} points, ", thousands(cloud.len() as u64)));
            if cloud.source.filtered_out > 0 {
                line.truncate(line.len() - 2);
                line.push_str(&format!(
                    " ({} not in class {}), ",
                    thousands(cloud.source.filtered_out),
                    args.points.classes.join(",")
                ));
            }
            if s.duplicates > 0 {
                line.push_str(&format!(
                    "{} duplicate xy merged (kept {}), ",
                    thousands(s.duplicates as u64),
                    build.duplicates.name()
                ));
            }
            if let Some(j) = &joined {
                line.push_str(&format!("{}, ", j.describe()));
                extend(&mut value, json!({ "breaklines": j.stats() }));
                if let Some(c) = s.constraints.filter(|c| c.crossings > 0) {
                    line.push_str(&format!(
                        "{} crossings split ({} vertices added), ",
                        thousands(c.crossings as u64),
                        thousands(c.added_vertices as u64)
                    ));
                }
            }
            line.push_str(&format!(
                "{} triangles",
                thousands(triangles.len() as u64 / 3)
            ));
            extend(&mut value, run_stats(s));
            extend(
                &mut value,
                json!({
                    "input": label,
                    "duplicate_policy": build.duplicates.name(),
                    "points_in_file": cloud.source.points_in_file,
                    "points": cloud.len(),
                    "filtered_out": cloud.source.filtered_out,
                    "max_edge": args.max_edge,
                    "crs": cloud.crs.as_ref().map(|c| json!({"epsg": c.epsg, "name": c.name})),
                    "seconds": {"read": t_read, "triangulate": t_tri, "write": t_write},
                }),
            );
            // The engine, when it is not growth: points in convex position, or a shape past
            // growth's work budget (the same triangles, another engine's time).
            let engine = match s.made_by {
                tingrow::MadeBy::Growth => String::new(),
                other => format!(" ({other})"),
            };
            format!(
                "read {}, {} {}{engine}, write {}",
                seconds(t_read),
                s.algorithm.name(),
                seconds(t_tri),
                seconds(t_write)
            )
        }
    };
    if args.max_edge.is_some() {
        line.push_str(&format!(
            " ({} dropped by --max-edge)",
            thousands(dropped as u64)
        ));
    }
    match &cloud.crs {
        Some(crs) => line.push_str(&format!(", CRS {crs}")),
        None => line.push_str(", no CRS"),
    }
    line.push_str(&format!("; {times}"));
    if args.stats.is_some() {
        print_stats(&args.output, &value);
    }
    ctx.summary(&line);
    Ok(0)
}

/// The core's statistics of a run, as `--stats json` reports them: every field of
/// [`tingrow::Stats`] by the name the core's record gives it.
pub fn run_stats(s: &tingrow::Stats) -> serde_json::Value {
    record_json(&s.to_record())
}

fn record_json(r: &tingrow::StatRecord) -> serde_json::Value {
    use tingrow::StatValue;
    let object =
        r.0.iter()
            .map(|(name, v)| {
                let v = match v {
                    StatValue::Text(t) => json!(t),
                    StatValue::Count(c) => json!(c),
                    StatValue::Integer(i) => json!(i),
                    StatValue::Seconds(s) => json!(s),
                    StatValue::Record(r) => record_json(r),
                    StatValue::Absent => serde_json::Value::Null,
                };
                (name.clone(), v)
            })
            .collect();
    serde_json::Value::Object(object)
}

/// Adds the members of `more` to the object `value`, merging objects present in both (the
/// `seconds` of the core's phases and of the command's own).
fn extend(value: &mut serde_json::Value, more: serde_json::Value) {
    let (serde_json::Value::Object(to), serde_json::Value::Object(from)) = (value, more) else {
        return;
    };
    for (k, v) in from {
        match (to.get_mut(&k), v) {
            (Some(old @ serde_json::Value::Object(_)), v @ serde_json::Value::Object(_)) => {
                extend(old, v)
            }
            (_, v) => {
                to.insert(k, v);
            }
        }
    }
}

/// Prints `--stats json`: to stdout, or to stderr when the mesh itself goes to stdout.
pub fn print_stats(output: &Path, value: &serde_json::Value) {
    let text = serde_json::to_string_pretty(value).expect("JSON of plain values");
    if tingrow_io::is_stdout(output) {
        eprintln!("{text}");
    } else {
        println!("{text}");
    }
}
