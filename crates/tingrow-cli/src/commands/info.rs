//! `tingrow info FILE`: what a point or mesh file holds (like `lasinfo` or `pdal info`):
//! format, point count, bounding box, z range, classes and CRS. It reads every point.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use clap::builder::PossibleValuesParser;
use serde_json::json;
use tingrow_io::{MeshFormat, PointFormat};

use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load, PointOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow info tile.laz
  tingrow info points.csv --format json
  tingrow info tin.ply --mesh                 (vertices and triangles of a mesh file)";

/// Options of `info`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// A point file (.las, .laz, .csv, .txt, .xyz, .ply) or, with --mesh, a mesh file.
    pub file: PathBuf,

    /// Read FILE as a mesh (.ply, .obj, .off, .geojson, .node/.ele).
    #[arg(long)]
    pub mesh: bool,

    #[command(flatten)]
    pub points: PointOptions,

    /// Output format on stdout: text or json.
    #[arg(long, value_name = "FORMAT", default_value = "text", value_parser = PossibleValuesParser::new(["text", "json"]))]
    pub format: String,
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    let t = Instant::now();
    if args.mesh
        || (MeshFormat::from_path(&args.file).is_some()
            && PointFormat::from_path(&args.file).is_none())
    {
        let mesh = tingrow_io::read_mesh(&args.file, None)?;
        let value = json!({
            "file": args.file.display().to_string(),
            "vertices": mesh.xy.len(),
            "triangles": mesh.num_triangles(),
            "has_z": mesh.z.is_some(),
            "crs": mesh.crs.as_ref().map(|c| c.to_string()),
        });
        if args.format == "json" {
            println!(
                "{}",
                serde_json::to_string_pretty(&value).expect("JSON of plain values")
            );
        } else {
            println!("file        {}", args.file.display());
            println!("vertices    {}", thousands(mesh.xy.len() as u64));
            println!("triangles   {}", thousands(mesh.num_triangles() as u64));
            println!(
                "crs         {}",
                mesh.crs
                    .as_ref()
                    .map(|c| c.to_string())
                    .unwrap_or_else(|| "none".into())
            );
        }
        ctx.summary(&format!(
            "{}: read in {}",
            args.file.display(),
            seconds(t.elapsed().as_secs_f64())
        ));
        return Ok(0);
    }
    let (cloud, t_read) = load(ctx, &args.file, &args.points)?;
    if cloud.is_empty() {
        return Err(CliError::new(format!("{}: no points", args.file.display())));
    }
    let bb = cloud.bbox();
    let zr = cloud.z_range();
    let mut classes: BTreeMap<u8, u64> = BTreeMap::new();
    if let Some(c) = &cloud.classification {
        for &v in c {
            *classes.entry(v).or_default() += 1;
        }
    }
    let src = &cloud.source;
    if args.format == "json" {
        let value = json!({
            "file": args.file.display().to_string(),
            "format": src.format.map(|f| f.name()),
            "las_version": src.las_version,
            "las_point_format": src.las_point_format,
            "points": cloud.len(),
            "points_in_file": src.points_in_file,
            "bbox": bb,
            "z_range": if cloud.has_z { Some(zr) } else { None },
            "classes": classes.iter().map(|(k, v)| (k.to_string(), *v)).collect::<BTreeMap<_, _>>(),
            "has_intensity": cloud.intensity.is_some(),
            "crs": cloud.crs.as_ref().map(|c| json!({"epsg": c.epsg, "horizontal_epsg": c.horizontal_epsg, "name": c.name})),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).expect("JSON of plain values")
        );
    } else {
        println!("file        {}", args.file.display());
        let mut format = src.format.map(|f| f.name().to_string()).unwrap_or_default();
        if let (Some(v), Some(pf)) = (&src.las_version, src.las_point_format) {
            format.push_str(&format!(" (LAS {v}, point format {pf})"));
        }
        println!("format      {format}");
        println!("points      {}", thousands(cloud.len() as u64));
        println!(
            "x           {} to {}  ({:.3} wide)",
            bb[0],
            bb[2],
            bb[2] - bb[0]
        );
        println!(
            "y           {} to {}  ({:.3} high)",
            bb[1],
            bb[3],
            bb[3] - bb[1]
        );
        if cloud.has_z {
            println!("z           {} to {}", zr[0], zr[1]);
        }
        if !classes.is_empty() {
            let list: Vec<String> = classes
                .iter()
                .map(|(k, v)| format!("{k}: {}", thousands(*v)))
                .collect();
            println!("classes     {}", list.join(", "));
        }
        println!(
            "crs         {}",
            cloud
                .crs
                .as_ref()
                .map(|c| c.to_string())
                .unwrap_or_else(|| "none".into())
        );
    }
    ctx.summary(&format!(
        "{}: {} points read in {}",
        args.file.display(),
        thousands(cloud.len() as u64),
        seconds(t_read)
    ));
    Ok(0)
}
