//! `tingrow dem INPUT... -o dem.tif --resolution R`: triangulate the points and write a
//! float32 GeoTIFF of the surface interpolated at every cell centre (linear, natural neighbour
//! or nearest), row block by row block. A mesh INPUT (a TIN, possibly trimmed) is rasterised
//! as it is: its triangles must be triangles of the Delaunay triangulation of its vertices,
//! and cells outside them get nodata.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use tingrow::raster::max_edge_mask;
use tingrow::{Interpolator, Locator, Method, RasterGrid, Triangulation};
use tingrow_io::{Crs, RasterSpec};

use crate::commands::triangulate::{parse_crs, triangulate, Build};
use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};
use crate::input::{load_inputs, Input, PointOptions};
use crate::options::{check_max_edge, named, TinOptions};

const EXAMPLES: &str = "\
Examples:
  tingrow dem tile.laz --class 2 --duplicates lowest --resolution 0.5 -o dtm.tif
  tingrow dem tile.laz --resolution 1 --method natural --max-edge 5 -o dtm.tif
  tingrow dem points.csv --resolution 2 --bounds 1000,2000,1500,2600 --crs EPSG:28992 -o dem.tif
  tingrow dem a.laz b.laz --class ground --resolution 1 -o dtm.tif     (the points of both)
  tingrow dem dtm.ply --resolution 0.5 -o dtm.tif     (a TIN as it is, e.g. one trimmed by --max-edge)

The raster covers the data's box (or --bounds) snapped outward to multiples of the
resolution (GDAL's -tap); rows are north-up; each cell holds the value at its centre.
Cells outside the convex hull, or in triangles dropped by --max-edge, get the nodata value.
A mesh INPUT must be (part of) the Delaunay triangulation of its vertices, as tingrow writes
it; cells outside its triangles get the nodata value.
Output: single-band float32 GeoTIFF, DEFLATE-compressed strips, CRS as GeoKeys, nodata in
GDAL_NODATA; BigTIFF when the file could pass 4 GiB. At most 2^32 cells.";

/// Options of `dem`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Point files (.las, .laz, .csv, .txt, .xyz, .ply; z is the value interpolated), folders (their .las/.laz files by name) or quoted patterns ('tiles/*.laz'), read in this order; or mesh files (a Delaunay TIN, possibly trimmed), used as they are.
    #[arg(required = true, num_args = 1.., value_name = "INPUT")]
    pub inputs: Vec<PathBuf>,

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

    /// CRS of the raster, as EPSG:n (instead of the one the files name, or when they name none).
    #[arg(long, value_name = "EPSG:N", value_parser = parse_crs)]
    pub crs: Option<u32>,

    #[command(flatten)]
    pub points: PointOptions,

    /// (`--threads` also sets the threads of the interpolation.)
    #[command(flatten)]
    pub tin: TinOptions,
}

fn check_output(output: &Path) -> Result<(), CliError> {
    if tingrow_io::is_stdout(output) {
        return Err(CliError::new(
            "-o -: a GeoTIFF cannot be written to standard output (writing it seeks back in the file); give a .tif file name",
        ));
    }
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
    let crs_option = args.crs.map(Crs::from_epsg);

    let Input {
        mut cloud,
        triangles: given,
        label,
        first,
        seconds: t_read,
    } = load_inputs(ctx, &args.inputs, &args.points, args.tin.threads)?;
    if !cloud.has_z {
        return Err(CliError::new(format!(
            "{label}: the points have no z to make a DEM of"
        )));
    }
    let mut build = Build::growth(&args.tin);
    if !args.tin.breaklines.is_empty() && method == tingrow::Method::Natural {
        return Err(CliError::new(
            "--breaklines: natural-neighbour interpolation needs the unconstrained Delaunay TIN; use --method linear or nearest",
        ));
    }
    crate::breaklines::apply(
        &args.tin.breaklines,
        &mut cloud,
        given.is_some(),
        &label,
        &mut build,
    )?;
    if cloud.len() < 3 {
        // No box to speak of: the triangulation's own error says why.
        triangulate(ctx, &first, &cloud, &build)?;
    }
    // The extent (and the cell limit) is known from the points alone: refuse before building.
    let data_box = bbox(&cloud.xy);
    let grid = RasterGrid::new(data_box, bounds, args.resolution).map_err(|e| {
        let flag = match e {
            tingrow::GridError::InvalidBounds { .. }
            | tingrow::GridError::BoundsOutsideData { .. } => "--bounds: ",
            _ => "",
        };
        CliError::new(format!("{label}: {flag}{e}"))
    })?;
    let (tri, t_tri) = triangulate(ctx, &first, &cloud, &build)?;
    crate::breaklines::add_crossing_vertices(&mut cloud, &tri);
    let t = Instant::now();
    // A mesh INPUT: only its own triangles carry values.
    let mut keep = given
        .as_deref()
        .map(|g| mesh_mask(&label, &cloud.xy, g, &tri))
        .transpose()?;
    if let Some(l) = args.max_edge {
        let short = max_edge_mask(&cloud.xy, &tri.triangles, l);
        keep = Some(match keep {
            Some(k) => k.iter().zip(&short).map(|(a, b)| *a && *b).collect(),
            None => short,
        });
    }
    let locator = Locator::new(&cloud.xy, &tri);
    let mut interp = Interpolator::new(locator, &cloud.z).map_err(|e| CliError::core(&first, e))?;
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
        "{label} -> {}: {} {}, {} triangles",
        args.output.display(),
        thousands(cloud.len() as u64),
        if given.is_some() {
            "mesh vertices"
        } else {
            "points"
        },
        thousands(tri.num_triangles() as u64),
    );
    if let Some(keep) = &keep {
        let dropped = keep.iter().filter(|k| !**k).count();
        let why = match (given.is_some(), args.max_edge.is_some()) {
            (true, false) => "not in the mesh",
            (false, _) => "dropped by --max-edge",
            (true, true) => "not in the mesh or dropped by --max-edge",
        };
        line.push_str(&format!(" ({} {why})", thousands(dropped as u64)));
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

/// For a mesh INPUT: which triangles of `tri`, the Delaunay triangulation of the mesh's
/// vertices `xy`, are triangles of the mesh (`given`, 3 indices each). The locator needs the
/// whole convex triangulation; the mesh's own triangles are then a mask over it, as exact as
/// the triangulation. A mesh triangle that is not a Delaunay triangle of the vertices (a mesh
/// made some other way) is refused: the raster would not be that mesh's surface.
fn mesh_mask(
    label: &str,
    xy: &[[f64; 2]],
    given: &[u32],
    tri: &Triangulation,
) -> Result<Vec<bool>, CliError> {
    // Vertices at one location are one vertex (the triangulation keeps one of them).
    let mut first_at: HashMap<(u64, u64), u32> = HashMap::with_capacity(xy.len());
    let canonical: Vec<u32> = xy
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let key = ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits());
            *first_at.entry(key).or_insert(i as u32)
        })
        .collect();
    let key = |t: &[u32]| {
        let mut k = [
            canonical[t[0] as usize],
            canonical[t[1] as usize],
            canonical[t[2] as usize],
        ];
        k.sort_unstable();
        k
    };
    let index: HashMap<[u32; 3], usize> = tri
        .triangles
        .chunks_exact(3)
        .enumerate()
        .map(|(i, t)| (key(t), i))
        .collect();
    let mut keep = vec![false; tri.triangles.len() / 3];
    let mut foreign = given
        .chunks_exact(3)
        .enumerate()
        .filter(|(_, t)| match index.get(&key(t)) {
            Some(&i) => {
                keep[i] = true;
                false
            }
            None => true,
        })
        .map(|(f, _)| f);
    if let Some(f) = foreign.next() {
        let more = foreign.count();
        return Err(CliError::new(format!(
            "{label}: mesh triangle {f}{} is not a triangle of the Delaunay triangulation of \
             the mesh's vertices; dem rasterises Delaunay TINs (possibly trimmed), such as \
             tingrow writes (`tingrow check --subset` tells)",
            if more > 0 {
                format!(" (and {more} more)")
            } else {
                String::new()
            }
        )));
    }
    Ok(keep)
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
