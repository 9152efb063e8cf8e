//! `tingrow dem INPUT -o dem.tif --resolution R`: triangulate the points and write a float32
//! GeoTIFF of the surface interpolated at every cell centre (linear, natural neighbour or
//! nearest), row block by row block.

use std::path::{Path, PathBuf};
use std::time::Instant;

use tingrow::raster::max_edge_mask;
use tingrow::{Interpolator, Locator, Method, RasterGrid};
use tingrow_io::{Crs, PointCloud, RasterSpec};

use crate::commands::triangulate::{triangulate, Build};
use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load, PointOptions};
use crate::options::{check_max_edge, named, TinOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow dem tile.laz --class 2 --duplicates lowest --resolution 0.5 -o dtm.tif
  tingrow dem tile.laz --resolution 1 --method natural --max-edge 5 -o dtm.tif
  tingrow dem points.csv --resolution 2 --bounds 1000,2000,1500,2600 --crs EPSG:28992 -o dem.tif

The raster covers the data's box (or --bounds) snapped outward to multiples of the
resolution (GDAL's -tap); rows are north-up; each cell holds the value at its centre.
Cells outside the convex hull, or in triangles dropped by --max-edge, get the nodata value.
Output: single-band float32 GeoTIFF, DEFLATE-compressed strips, CRS as GeoKeys, nodata in
GDAL_NODATA; BigTIFF when the file could pass 4 GiB. At most 2^32 cells.";

/// Options of `dem`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Point file: .las, .laz, .csv, .txt, .xyz, .ply (z is the value interpolated).
    pub input: PathBuf,

    /// GeoTIFF to write (.tif or .tiff).
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,

    /// Cell size, in x/y units.
    #[arg(long, value_name = "R")]
    pub resolution: f64,

    /// Interpolation: linear (in the triangle), natural (Sibson natural neighbours), nearest (vertex).
    #[arg(long, value_name = "METHOD", default_value_t = Method::Linear,
          value_parser = named(&Method::ALL, Method::name))]
    pub method: Method,

    /// Extent instead of the data's box: xmin,ymin,xmax,ymax (snapped outward to the resolution).
    #[arg(
        long,
        value_name = "XMIN,YMIN,XMAX,YMAX",
        value_delimiter = ',',
        num_args = 1,
        allow_hyphen_values = true
    )]
    pub bounds: Vec<f64>,

    /// Value of cells without data.
    #[arg(long, value_name = "V", default_value_t = -9999.0, allow_hyphen_values = true)]
    pub nodata: f64,

    /// Leave triangles with an edge longer than L (x/y units) empty (nodata).
    #[arg(long, value_name = "L")]
    pub max_edge: Option<f64>,

    /// CRS of the raster, e.g. EPSG:28992 (default: the input's).
    #[arg(long, value_name = "EPSG:N")]
    pub crs: Option<String>,

    #[command(flatten)]
    pub points: PointOptions,

    /// (`--threads` also sets the threads of the interpolation.)
    #[command(flatten)]
    pub tin: TinOptions,
}

/// Loads the points of the raster (one input for now; several inputs plug in here).
fn load_points(ctx: &Context, args: &Args) -> Result<(PointCloud, f64), CliError> {
    load(ctx, &args.input, &args.points)
}

fn parse_crs(s: &str) -> Result<Crs, CliError> {
    let code = s
        .strip_prefix("EPSG:")
        .or_else(|| s.strip_prefix("epsg:"))
        .and_then(|c| c.parse::<u32>().ok())
        .filter(|&c| c > 0);
    code.map(Crs::from_epsg).ok_or_else(|| {
        CliError::new(format!(
            "--crs: '{}' is not an EPSG code like EPSG:28992",
            s.chars().take(64).collect::<String>()
        ))
    })
}

fn check_output(output: &Path) -> Result<(), CliError> {
    let ext = output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("tif" | "tiff")) {
        return Err(CliError::new(format!(
            "{}: a DEM is written as GeoTIFF: give a .tif or .tiff file name",
            output.display()
        )));
    }
    tingrow_io::check_output_path(output)?;
    Ok(())
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    check_output(&args.output)?;
    let method = args.method;
    let bounds = match args.bounds.len() {
        0 => None,
        4 => Some([
            args.bounds[0],
            args.bounds[1],
            args.bounds[2],
            args.bounds[3],
        ]),
        n => {
            return Err(CliError::new(format!(
                "--bounds: give xmin,ymin,xmax,ymax (4 numbers), got {n}"
            )))
        }
    };
    check_max_edge(args.max_edge)?;
    if !(args.resolution.is_finite() && args.resolution > 0.0) {
        return Err(CliError::new(format!(
            "--resolution: {} is not a positive cell size",
            args.resolution
        )));
    }
    if args.nodata.is_nan() {
        return Err(CliError::new(
            "--nodata: give a number (NaN cannot mark cells in every reader)",
        ));
    }
    let crs_option = args.crs.as_deref().map(parse_crs).transpose()?;

    let (cloud, t_read) = load_points(ctx, args)?;
    if !cloud.has_z {
        return Err(CliError::new(format!(
            "{}: the points have no z to make a DEM of",
            args.input.display()
        )));
    }
    let build = Build::growth(&args.tin);
    if cloud.len() < 3 {
        // No box to speak of: the triangulation's own error says why.
        triangulate(ctx, &args.input, &cloud, &build)?;
    }
    // The extent (and the cell limit) is known from the points alone: refuse before building.
    let data_box = bbox(&cloud.xy);
    let grid = RasterGrid::new(data_box, bounds, args.resolution).map_err(|e| {
        let flag = match e {
            tingrow::GridError::InvalidBounds { .. }
            | tingrow::GridError::BoundsOutsideData { .. } => "--bounds: ",
            _ => "",
        };
        CliError::new(format!("{}: {flag}{e}", args.input.display()))
    })?;
    let (tri, t_tri) = triangulate(ctx, &args.input, &cloud, &build)?;
    let t = Instant::now();
    let keep = args
        .max_edge
        .map(|l| max_edge_mask(&cloud.xy, &tri.triangles, l));
    let locator = Locator::new(&cloud.xy, &tri);
    let mut interp =
        Interpolator::new(locator, &cloud.z).map_err(|e| CliError::core(&args.input, e))?;
    if let Some(keep) = &keep {
        interp = interp.with_keep(keep);
    }
    let crs = crs_option.as_ref().or(cloud.crs.as_ref());
    let empty = write_dem(
        ctx,
        &args.output,
        &grid,
        &interp,
        method,
        args.nodata,
        crs,
        args.tin.threads,
    )?;
    let t_raster = t.elapsed().as_secs_f64();

    let mut line = format!(
        "{} -> {}: {} points, {} triangles",
        args.input.display(),
        args.output.display(),
        thousands(cloud.len() as u64),
        thousands(tri.num_triangles() as u64),
    );
    if let Some(keep) = &keep {
        let dropped = keep.iter().filter(|k| !**k).count();
        line.push_str(&format!(
            " ({} dropped by --max-edge)",
            thousands(dropped as u64)
        ));
    }
    line.push_str(&format!(
        ", {} × {} cells of {} ({}), {} nodata",
        thousands(grid.width as u64),
        thousands(grid.height as u64),
        grid.cell_size,
        method.name(),
        thousands(empty)
    ));
    match crs {
        Some(crs) => line.push_str(&format!(", CRS {crs}")),
        None => line.push_str(", no CRS"),
    }
    line.push_str(&format!(
        "; read {}, triangulate {}, raster {}",
        seconds(t_read),
        seconds(t_tri),
        seconds(t_raster)
    ));
    ctx.summary(&line);
    Ok(0)
}

/// Writes the GeoTIFF of `grid`, interpolated by `interp`, strip by strip; returns the number
/// of nodata cells. (Shared by `dem` and `demo`.)
#[allow(clippy::too_many_arguments)]
pub fn write_dem(
    ctx: &Context,
    output: &Path,
    grid: &RasterGrid,
    interp: &Interpolator<'_>,
    method: Method,
    nodata: f64,
    crs: Option<&Crs>,
    threads: usize,
) -> Result<u64, CliError> {
    let spec = RasterSpec {
        width: grid.width,
        height: grid.height,
        x_min: grid.x_min,
        y_max: grid.y_max,
        cell_size: [grid.cell_size, grid.cell_size],
        nodata: Some(nodata),
        crs,
    };
    let nodata = nodata as f32;
    let mut values: Vec<f64> = Vec::new();
    let mut empty = 0u64;
    let progress = ctx.progress("rasterising");
    let cancelled = std::cell::Cell::new(false);
    tingrow_io::write_geotiff(output, &spec, |row, out| {
        values.clear();
        values.resize(out.len(), f64::NAN);
        grid.fill_rows(interp, method, row, threads, &mut values);
        for (o, &v) in out.iter_mut().zip(&values) {
            if v.is_nan() {
                empty += 1;
                *o = nodata;
            } else {
                *o = v as f32;
            }
        }
        let done = row as u64 + (out.len() / grid.width as usize) as u64;
        if !tingrow::Control::keep_going(&progress, done, grid.height as u64) {
            cancelled.set(true);
            return Err(tingrow_io::IoError::new(
                tingrow_io::IoErrorKind::Cancelled,
                output,
                "interrupted",
            ));
        }
        Ok(())
    })
    .map_err(|e| {
        if cancelled.get() {
            CliError::new("interrupted")
        } else {
            CliError::from(e)
        }
    })?;
    progress.finish();
    Ok(empty)
}

pub fn bbox(xy: &[[f64; 2]]) -> [f64; 4] {
    xy.iter().fold(
        [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ],
        |b, p| {
            [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ]
        },
    )
}
