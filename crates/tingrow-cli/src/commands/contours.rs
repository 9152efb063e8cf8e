//! `tingrow contours INPUT... -o contours.gpkg --interval I [--base B]`: contour lines of the
//! TIN of the points (or of a mesh INPUT as it is), by [`tingrow::contours`]: maximal
//! LineStrings, closed where they close, with the attribute `elevation`.

use std::path::PathBuf;
use std::time::Instant;

use clap::builder::PossibleValuesParser;
use serde_json::json;
use tingrow_io::LineFormat;

use crate::commands::triangulate::{drop_long_edges, parse_crs, print_stats, triangulate, Build};
use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load_inputs, PointOptions};
use crate::options::{check_max_edge, TinOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow contours tile.laz --class ground --duplicates lowest --interval 0.5 -o contours.gpkg
  tingrow contours dtm.ply --interval 1 --base 0.25 -o contours.geojson   (a TIN as it is)
  tingrow contours a.laz b.laz --class 2 --max-edge 5 --interval 2 -o contours.gpkg

Levels are base + k * interval for every integer k within the z range. A vertex exactly at a
level counts as above it, so every edge crossing is decided exactly and lines never branch;
each line has the higher ground on its right. Output: layer `contours` (GeoPackage) or a
FeatureCollection (GeoJSON, `-o -` for standard output) of LineStrings with `elevation`.";

/// At most this many levels.
const MAX_LEVELS: usize = 100_000;

/// Options of `contours`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Point files, folders (their .las/.laz files by name) or quoted patterns ('tiles/*.laz'), read in this order, or mesh files (their triangles are used as they are).
    #[arg(required = true, num_args = 1.., value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,

    /// Line file to write: .gpkg or .geojson (`-` for GeoJSON on standard output).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,

    /// Format instead of the output's extension: gpkg, geojson.
    #[arg(long, value_name = "FORMAT")]
    pub format: Option<String>,

    /// Contour interval (in z units).
    #[arg(long, value_name = "I", allow_negative_numbers = true)]
    pub interval: f64,

    /// A level that the others are whole intervals from.
    #[arg(
        long,
        value_name = "B",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    pub base: f64,

    #[command(flatten)]
    pub points: PointOptions,

    #[command(flatten)]
    pub tin: TinOptions,

    /// Drop triangles with an edge longer than L (in x/y units) first.
    #[arg(long, value_name = "L")]
    pub max_edge: Option<f64>,

    /// The CRS of the points, as EPSG:n.
    #[arg(long, value_name = "EPSG:N", value_parser = parse_crs)]
    pub crs: Option<u32>,

    /// Print the run's statistics to stdout (to stderr with `-o -`): json.
    #[arg(long, value_name = "FORMAT", value_parser = PossibleValuesParser::new(["json"]))]
    pub stats: Option<String>,
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    let format = match &args.format {
        Some(f) => LineFormat::from_name(f).ok_or_else(|| {
            CliError::new(format!(
                "--format: unknown line format '{}' (expected gpkg or geojson)",
                tingrow_io::shorten(f)
            ))
        })?,
        None if tingrow_io::is_stdout(&args.output) => LineFormat::GeoJson,
        None => LineFormat::from_path(&args.output).ok_or_else(|| {
            CliError::new(format!(
                "{}: unknown output extension (known: .gpkg .geojson; or give --format)",
                args.output.display()
            ))
        })?,
    };
    if tingrow_io::is_stdout(&args.output) && format == LineFormat::GeoPackage {
        return Err(CliError::new(
            "-o -: a GeoPackage (a database) cannot be written to standard output; give a file name",
        ));
    }
    tingrow_io::check_output_path(&args.output)?;
    if !(args.interval.is_finite() && args.interval > 0.0) {
        return Err(CliError::new(format!(
            "--interval: {} is not a positive number",
            args.interval
        )));
    }
    if !args.base.is_finite() {
        return Err(CliError::new(format!(
            "--base: {} is not a finite number",
            args.base
        )));
    }
    check_max_edge(args.max_edge)?;
    let mut build = Build::growth(&args.tin);
    let mut input = load_inputs(ctx, &args.inputs, &args.points, args.tin.threads)?;
    if let Some(code) = args.crs {
        input.cloud.crs = Some(tingrow_io::Crs::from_epsg(code));
    }
    crate::breaklines::apply(
        &args.tin.breaklines,
        &mut input.cloud,
        input.triangles.is_some(),
        &input.label,
        &mut build,
    )?;
    if !input.cloud.has_z {
        return Err(CliError::new(format!(
            "{}: contours need z, and the input has none",
            input.label
        )));
    }
    let mesh_input = input.triangles.is_some();
    let (all, t_tri) = match input.triangles.take() {
        Some(t) => (t, 0.0),
        None => {
            let (tri, t) = triangulate(ctx, &input.first, &input.cloud, &build)?;
            crate::breaklines::add_crossing_vertices(&mut input.cloud, &tri);
            (tri.triangles, t)
        }
    };
    let cloud = &input.cloud;
    let triangles = match args.max_edge {
        Some(l) => drop_long_edges(&cloud.xy, &all, l),
        None => all,
    };
    let t = Instant::now();
    let [zmin, zmax] = used_z_range(&cloud.z, &triangles);
    let levels = tingrow::contour_levels(zmin, zmax, args.interval, args.base, MAX_LEVELS)
        .map_err(|e| CliError::new(format!("--interval: {e}")))?;
    let lines = tingrow::contours(&cloud.xy, &cloud.z, &triangles, &levels)
        .map_err(|e| CliError::core(&input.first, e))?;
    let t_contour = t.elapsed().as_secs_f64();
    let t = Instant::now();
    tingrow_io::write_contours(&args.output, Some(format), &lines, cloud.crs.as_ref())?;
    let t_write = t.elapsed().as_secs_f64();
    let closed = lines.iter().filter(|l| l.closed).count();
    let vertices: usize = lines.iter().map(|l| l.points.len()).sum();
    if args.stats.is_some() {
        let value = json!({
            "inputs": args.inputs.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
            "output": args.output.display().to_string(),
            "format": format.name(),
            "points": cloud.len(),
            "triangles": triangles.len() / 3,
            "levels": levels.len(),
            "lines": lines.len(),
            "closed_lines": closed,
            "line_vertices": vertices,
            "interval": args.interval,
            "base": args.base,
            "crs": cloud.crs.as_ref().map(|c| json!({"epsg": c.epsg, "name": c.name})),
            "seconds": {"read": input.seconds, "triangulate": t_tri, "contours": t_contour, "write": t_write},
        });
        print_stats(&args.output, &value);
    }
    ctx.summary(&format!(
        "{} -> {}: {} lines ({} closed) at {} levels from {} triangles{}; read {}, {}, contours {}, write {}",
        input.label,
        args.output.display(),
        thousands(lines.len() as u64),
        thousands(closed as u64),
        thousands(levels.len() as u64),
        thousands(triangles.len() as u64 / 3),
        match &cloud.crs {
            Some(crs) => format!(", CRS {crs}"),
            None => ", no CRS".to_string(),
        },
        seconds(input.seconds),
        if mesh_input {
            "mesh input".to_string()
        } else {
            format!("triangulate {}", seconds(t_tri))
        },
        seconds(t_contour),
        seconds(t_write)
    ));
    Ok(0)
}

/// The z range of the vertices the triangles use.
fn used_z_range(z: &[f64], triangles: &[u32]) -> [f64; 2] {
    triangles
        .iter()
        .fold([f64::INFINITY, f64::NEG_INFINITY], |r, &v| {
            let z = z[v as usize];
            [r[0].min(z), r[1].max(z)]
        })
}
