//! `tingrow render MESH -o picture.png|svg`: a shaded-relief picture of a TIN with legend,
//! scale bar and the edges that are long enough to see.

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::builder::PossibleValuesParser;
use tingrow_io::{Crs, Mesh, MeshFormat};

use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load_inputs, PointOptions};
use crate::render::{self, encode, MeshView, Style};

const EXAMPLES: &str = "\
Examples:
  tingrow render tin.ply -o tin.png
  tingrow render tin.ply -o tin.svg --width 1200
  tingrow render dtm.ply -o dtm.png --z-factor 3          (exaggerate relief in the hillshade)
  tingrow render triangles.csv --points tile.laz -o tin.png
  tingrow render tin.ply -o tin.png --edges all

The hillshade is lit from azimuth 315 (north-west) at 45 degrees altitude and multiplied into a
colour ramp (viridis) spanning the 2nd to 98th percentile of z. Edges are drawn only where they
are at least --min-edge-px pixels long (--edges auto), so dense areas stay readable.";

/// Options of `render`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// The mesh: .ply, .obj, .off, .geojson, .node/.ele (or an index .csv with --points).
    pub mesh: PathBuf,

    /// Picture to write: .png or .svg.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,

    /// Width of the picture in pixels (the height follows the mesh's aspect ratio).
    #[arg(long, value_name = "PX", default_value_t = 1600)]
    pub width: u32,

    /// Which triangle edges to draw: auto (those at least --min-edge-px long), all, none.
    #[arg(long, value_name = "WHICH", default_value = "auto", value_parser = PossibleValuesParser::new(["auto", "all", "none"]))]
    pub edges: String,

    /// Shortest edge, in pixels, drawn by --edges auto.
    #[arg(long, value_name = "PX", default_value_t = 12.0)]
    pub min_edge_px: f64,

    /// Vertical exaggeration of the hillshade.
    #[arg(long, value_name = "F", default_value_t = 1.0)]
    pub z_factor: f64,

    /// Title at the top (default: the file name and triangle count).
    #[arg(long, value_name = "TEXT")]
    pub title: Option<String>,

    /// Mesh format instead of its extension.
    #[arg(long, value_name = "FORMAT")]
    pub mesh_format: Option<String>,

    /// Point files of an index-CSV mesh (the triangles are rows of their points, read in this order).
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub points: Vec<PathBuf>,

    #[command(flatten)]
    pub input: PointOptions,
}

/// Picture formats.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum PictureFormat {
    Png,
    Svg,
}

pub fn picture_format(path: &Path) -> Result<PictureFormat, CliError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("png") => Ok(PictureFormat::Png),
        Some("svg") => Ok(PictureFormat::Svg),
        Some(ext) => Err(CliError::new(format!(
            "{}: unknown picture extension '.{ext}' (known: .png, .svg)",
            path.display()
        ))),
        None => Err(CliError::new(format!(
            "{}: the picture needs a .png or .svg extension",
            path.display()
        ))),
    }
}

/// The unit label of the scale bar: metres for a projected CRS, nothing when unknown.
pub fn unit_of(crs: Option<&Crs>, bbox_looks_geographic: bool) -> String {
    match crs {
        Some(_) if !bbox_looks_geographic => "m".to_string(),
        Some(_) => "deg".to_string(),
        None => String::new(),
    }
}

/// Renders and writes a picture; returns (seconds, edges drawn).
pub fn render_to_file(
    xy: &[[f64; 2]],
    z: &[f64],
    triangles: &[u32],
    style: &Style,
    output: &Path,
) -> Result<(f64, usize), CliError> {
    render_with_lines(xy, z, triangles, style, &[], output)
}

/// [`render_to_file`] with polylines (contours) drawn over the map.
pub fn render_with_lines(
    xy: &[[f64; 2]],
    z: &[f64],
    triangles: &[u32],
    style: &Style,
    lines: &[Vec<[f64; 2]>],
    output: &Path,
) -> Result<(f64, usize), CliError> {
    let format = picture_format(output)?;
    let t = Instant::now();
    let mut rendered = render::render(&MeshView { xy, z, triangles }, style);
    if !lines.is_empty() {
        rendered.overlay_lines(lines, [40, 24, 16]);
    }
    tingrow_io::write_file_atomically(output, |w| match format {
        PictureFormat::Png => encode::write_png(&rendered, w),
        PictureFormat::Svg => encode::write_svg(&rendered, w),
    })?;
    Ok((t.elapsed().as_secs_f64(), rendered.edges_drawn))
}

/// Two meshes rendered side by side into one PNG (the demo's plain and constrained TINs),
/// each with `lines` drawn over it in `colour`. Returns the seconds taken.
pub fn render_pair_png(
    left: (MeshView<'_>, &Style),
    right: (MeshView<'_>, &Style),
    lines: &[Vec<[f64; 2]>],
    colour: [u8; 3],
    output: &Path,
) -> Result<f64, CliError> {
    let t = Instant::now();
    let mut a = render::render(&left.0, left.1);
    a.overlay_lines(lines, colour);
    let mut b = render::render(&right.0, right.1);
    b.overlay_lines(lines, colour);
    let picture = render::side_by_side(&a.picture, &b.picture, 24);
    tingrow_io::write_file_atomically(output, |w| {
        let bytes = encode::png_bytes(&picture).map_err(std::io::Error::other)?;
        std::io::Write::write_all(w, &bytes)
    })?;
    Ok(t.elapsed().as_secs_f64())
}

pub fn looks_geographic(xy: &[[f64; 2]]) -> bool {
    xy.iter().all(|p| p[0].abs() <= 180.0 && p[1].abs() <= 90.0)
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    picture_format(&args.output)?;
    tingrow_io::check_output_path(&args.output)?;
    if args.width < 320 || args.width > 20_000 {
        return Err(CliError::new(format!(
            "--width: {} is outside 320..20000",
            args.width
        )));
    }
    if !(args.z_factor.is_finite() && args.z_factor > 0.0) {
        return Err(CliError::new(format!(
            "--z-factor: {} is not a positive number",
            args.z_factor
        )));
    }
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
    let t = Instant::now();
    let mut mesh: Mesh = tingrow_io::read_mesh(&args.mesh, format)?;
    if mesh.indices_only {
        if args.points.is_empty() {
            return Err(CliError::new(format!(
                "{}: an index CSV has no coordinates; give the point file with --points",
                args.mesh.display()
            )));
        }
        let cloud = load_inputs(ctx, &args.points, &args.input, 0)?.cloud;
        if let Some(&bad) = mesh.triangles.iter().find(|&&v| v as usize >= cloud.len()) {
            return Err(CliError::new(format!(
                "{}: index {bad} is out of range ({} points)",
                args.mesh.display(),
                cloud.len()
            )));
        }
        mesh.z = Some(cloud.z);
        mesh.xy = cloud.xy;
        mesh.crs = cloud.crs;
    }
    if mesh.triangles.is_empty() {
        return Err(CliError::new(format!(
            "{}: the mesh has no triangles",
            args.mesh.display()
        )));
    }
    let t_read = t.elapsed().as_secs_f64();
    let z = mesh.z.take().unwrap_or_else(|| vec![0.0; mesh.xy.len()]);
    let name = args
        .mesh
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let crs_label = mesh
        .crs
        .as_ref()
        .and_then(|c| c.epsg_label())
        .map(|l| format!(", {l}"))
        .unwrap_or_default();
    let style = Style {
        width: args.width,
        min_edge_px: match args.edges.as_str() {
            "all" => 0.0,
            "none" => f64::INFINITY,
            _ => args.min_edge_px,
        },
        z_factor: args.z_factor,
        title: args.title.clone().unwrap_or_else(|| {
            format!(
                "{name}: {} triangles{crs_label}",
                thousands(mesh.num_triangles() as u64)
            )
        }),
        unit: unit_of(mesh.crs.as_ref(), looks_geographic(&mesh.xy)),
    };
    let (t_render, edges) = render_to_file(&mesh.xy, &z, &mesh.triangles, &style, &args.output)?;
    ctx.summary(&format!(
        "{} -> {}: {} triangles, {} edges drawn; read {}, render {}",
        args.mesh.display(),
        args.output.display(),
        thousands(mesh.num_triangles() as u64),
        thousands(edges as u64),
        seconds(t_read),
        seconds(t_render)
    ));
    Ok(0)
}
