//! `tingrow info INPUT...`: what point or mesh files hold (like `lasinfo` or `pdal info`):
//! format, point count, bounding box, z range, classes and CRS. It reads every point. Several
//! INPUTs are described together, as the other commands would read them (concatenated in the
//! order given, one CRS).

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::builder::PossibleValuesParser;
use serde_json::json;

use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load, Input, PointOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow info tile.laz
  tingrow info points.csv --format json
  tingrow info tin.ply                        (vertices and triangles of a mesh file)
  tingrow info a.laz b.laz                    (both together, as triangulate reads them)";

/// Options of `info`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Point files (.las, .laz, .csv, .txt, .xyz, .ply) or mesh files (PLY with faces, .obj, .off, .geojson, .node/.ele, .gpkg).
    #[arg(required = true, num_args = 1.., value_name = "INPUT")]
    pub files: Vec<PathBuf>,

    /// Read every INPUT as a mesh (a PLY without faces: its vertices).
    #[arg(long)]
    pub mesh: bool,

    #[command(flatten)]
    pub points: PointOptions,

    /// Output format on stdout: text or json.
    #[arg(long, value_name = "FORMAT", default_value = "text", value_parser = PossibleValuesParser::new(["text", "json"]))]
    pub format: String,
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    let Input {
        cloud,
        triangles,
        label,
        seconds: t_read,
        ..
    } = load(ctx, &args.files, &args.points, args.mesh, 0)?;
    let files: Vec<String> = args.files.iter().map(|p| p.display().to_string()).collect();
    if let Some(triangles) = triangles {
        let value = json!({
            "file": label,
            "files": files,
            "vertices": cloud.len(),
            "triangles": triangles.len() / 3,
            "has_z": cloud.has_z,
            "crs": cloud.crs.as_ref().map(|c| c.to_string()),
        });
        if args.format == "json" {
            println!(
                "{}",
                serde_json::to_string_pretty(&value).expect("JSON of plain values")
            );
        } else {
            println!("file        {label}");
            println!("vertices    {}", thousands(cloud.len() as u64));
            println!("triangles   {}", thousands(triangles.len() as u64 / 3));
            println!(
                "crs         {}",
                cloud
                    .crs
                    .as_ref()
                    .map(|c| c.to_string())
                    .unwrap_or_else(|| "none".into())
            );
        }
        ctx.summary(&format!("{label}: read in {}", seconds(t_read)));
        return Ok(0);
    }
    if cloud.is_empty() {
        return Err(CliError::new(format!("{label}: no points")));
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
            "file": label,
            "files": files,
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
        println!("file        {label}");
        let mut format = src
            .format
            .map(|f| f.name().to_string())
            .unwrap_or_else(|| "mixed".into());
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
        "{label}: {} points read in {}",
        thousands(cloud.len() as u64),
        seconds(t_read)
    ));
    Ok(0)
}
