//! `tingrow demo --out DIR`: the first thing a new user runs. It triangulates the bundled real
//! LiDAR sample (Delft, 39,233 points, from startinpy's repository) twice — the surface with
//! every point and the bare ground (class 2) — validates both exactly, checks that the
//! paper's algorithm C makes the very same triangles, writes meshes, ground contours (a
//! GeoPackage, also drawn on the ground picture), the ground DEM (a GeoTIFF, drawn with the
//! contours in `dem.png`) and pictures, and prints what it did.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use tingrow::{Algorithm, Duplicates, Triangulation};
use tingrow_io::{MeshRef, PointCloud, ReadOptions};

use crate::commands::render::{render_pair_png, render_to_file, render_with_lines};
use crate::commands::triangulate::{triangulate, Build};
use crate::context::{thousands, Context};
use crate::error::{CliError, CliResult};
use crate::render::{MeshView, Style};

const EXAMPLES: &str = "\
Examples:
  tingrow demo                       writes demo-out/
  tingrow demo --out /tmp/tin-demo
  tingrow demo --data my-tile.laz    the same tour on your own LAS/LAZ file";

/// Options of `demo`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Folder for the meshes and pictures (created if missing).
    #[arg(long, value_name = "DIR", default_value = "demo-out")]
    pub out: PathBuf,

    /// LAS/LAZ file to use instead of the bundled sample data/lidar_delft_small/small.laz.
    #[arg(long, value_name = "FILE")]
    pub data: Option<PathBuf>,
}

const SAMPLE: &str = "data/lidar_delft_small/small.laz";

/// Cell size and longest kept edge of the demo's DEM, in metres.
const DEM_RESOLUTION: f64 = 0.5;
const DEM_MAX_EDGE: f64 = 3.0;

/// Points given to the paper's quadratic algorithm C in the demo (a second or so).
const PAPER_POINTS: usize = 5000;
/// Contour interval of the demo's ground contours, metres.
const CONTOUR_INTERVAL: f64 = 0.25;

/// Where the bundled sample is: the current folder (or one above it), beside the binary, or
/// the source tree the binary was built from.
fn find_sample() -> Result<PathBuf, CliError> {
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Ok(cwd) = std::env::current_dir() {
        candidates.extend(cwd.ancestors().take(4).map(|d| d.join(SAMPLE)));
    }
    if let Ok(exe) = std::env::current_exe() {
        candidates.extend(exe.ancestors().skip(1).take(5).map(|d| d.join(SAMPLE)));
    }
    candidates.push(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(SAMPLE),
    );
    let cwd = std::env::current_dir().unwrap_or_default();
    for c in &candidates {
        if c.is_file() {
            // Shown relative to the current folder when it is inside it.
            let shown = c
                .strip_prefix(&cwd)
                .map(Path::to_path_buf)
                .unwrap_or_else(|_| c.clone());
            return Ok(shown);
        }
    }
    Err(CliError::new(format!(
        "cannot find the bundled LiDAR sample {SAMPLE} (looked in the current folder, beside the binary and in {}); run from the repository root or give --data FILE",
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").display()
    )))
}

/// The breakline fixtures beside the bundled sample: building footprints and road lines made
/// from the sample's own classes (data/README.md; python/scripts/make_delft_breaklines.py).
const BREAKLINES: [&str; 2] = ["footprints.geojson", "roads.geojson"];

/// The breakline fixtures of the bundled sample, when both are there (not for `--data`).
fn breakline_files(sample: &Path, custom: bool) -> Option<Vec<PathBuf>> {
    if custom {
        return None;
    }
    let dir = sample.parent()?;
    let paths: Vec<PathBuf> = BREAKLINES.iter().map(|n| dir.join(n)).collect();
    paths.iter().all(|p| p.is_file()).then_some(paths)
}

/// The ground TIN with breaklines: the cloud with the line vertices joined, the constrained
/// triangulation, what joining did, seconds of the build.
struct Constrained {
    cloud: PointCloud,
    tri: Triangulation,
    joined: crate::breaklines::Joined,
    seconds: f64,
}

fn constrained(
    ctx: &Context,
    path: &Path,
    ground: &PointCloud,
    lines: &[PathBuf],
) -> Result<Constrained, CliError> {
    let mut cloud = ground.clone();
    let joined = crate::breaklines::join(lines, &mut cloud)?;
    let (tri, seconds) = triangulate(
        ctx,
        path,
        &cloud,
        &Build {
            algorithm: Algorithm::Growth,
            duplicates: Duplicates::Lowest,
            threads: 1,
            constraints: joined.segments.clone(),
            crossings: tingrow::Crossings::Error,
        },
    )?;
    let check = tingrow::check_constrained_flat(&cloud.xy, &tri.triangles, &joined.segments);
    if !check.is_valid() {
        return Err(CliError::new(format!(
            "the exact check with breaklines failed (this is a bug; please report it): {check}"
        )));
    }
    Ok(Constrained {
        cloud,
        tri,
        joined,
        seconds,
    })
}

fn class_name(c: u8) -> &'static str {
    match c {
        0 => "never classified",
        1 => "unclassified",
        2 => "ground",
        3..=5 => "vegetation",
        6 => "building",
        7 => "low noise",
        9 => "water",
        17 => "bridge deck",
        26 => "ground (AHN: civil structures)",
        _ => "other",
    }
}

fn same_triangles(a: &[u32], b: &[u32]) -> bool {
    let canon = |t: &[u32]| {
        let mut v: Vec<[u32; 3]> = t
            .chunks_exact(3)
            .map(|t| {
                let m = (0..3).min_by_key(|&k| t[k]).expect("3");
                [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
            })
            .collect();
        v.sort_unstable();
        v
    };
    canon(a) == canon(b)
}

struct Made {
    tri: Triangulation,
    seconds: f64,
    check: tingrow::CheckReport,
    check_seconds: f64,
}

fn make(
    ctx: &Context,
    path: &Path,
    cloud: &PointCloud,
    duplicates: Duplicates,
) -> Result<Made, CliError> {
    let (tri, seconds) = triangulate(
        ctx,
        path,
        cloud,
        &Build {
            algorithm: Algorithm::Growth,
            duplicates,
            threads: 1,
            constraints: Vec::new(),
            crossings: tingrow::Crossings::Error,
        },
    )?;
    let t = Instant::now();
    let check = tingrow::check_flat(&cloud.xy, &tri.triangles);
    let check_seconds = t.elapsed().as_secs_f64();
    if !check.is_valid() {
        return Err(CliError::new(format!(
            "the exact check failed (this is a bug; please report it): {check}"
        )));
    }
    Ok(Made {
        tri,
        seconds,
        check,
        check_seconds,
    })
}

/// Cells a side of the DEM picture's sample grid, at most (the picture is 1600 pixels wide).
const DEM_PICTURE_CELLS: u32 = 1200;

/// A mesh for drawing a DEM: a vertex at every `k`-th cell centre (`k` keeps the sample grid
/// within [`DEM_PICTURE_CELLS`] a side; 1 for the bundled sample) with the DEM's value there,
/// and two triangles for each square of four samples with a value (one for three), so nodata
/// cells stay blank. Triangles are counter-clockwise.
struct DemMesh {
    xy: Vec<[f64; 2]>,
    z: Vec<f64>,
    triangles: Vec<u32>,
}

fn dem_mesh(grid: &tingrow::RasterGrid, interp: &tingrow::Interpolator<'_>) -> DemMesh {
    let k = grid
        .width
        .max(grid.height)
        .div_ceil(DEM_PICTURE_CELLS)
        .max(1);
    let cols: Vec<u32> = (0..grid.width).step_by(k as usize).collect();
    let rows: Vec<u32> = (0..grid.height).step_by(k as usize).collect();
    let xy: Vec<[f64; 2]> = rows
        .iter()
        .flat_map(|&r| cols.iter().map(move |&c| grid.cell_centre(c, r)))
        .collect();
    let z = interp.interpolate(&xy, tingrow::Method::Linear, 1);
    let w = cols.len();
    let at = |c: usize, r: usize| (r * w + c) as u32;
    let mut triangles = Vec::new();
    for r in 0..rows.len().saturating_sub(1) {
        for c in 0..w.saturating_sub(1) {
            // Counter-clockwise in y-up coordinates; row r + 1 is south of row r.
            let quad = [at(c, r + 1), at(c + 1, r + 1), at(c + 1, r), at(c, r)];
            let valid: Vec<u32> = quad
                .into_iter()
                .filter(|&v| !z[v as usize].is_nan())
                .collect();
            match valid.len() {
                4 => triangles.extend([quad[0], quad[1], quad[2], quad[0], quad[2], quad[3]]),
                3 => triangles.extend(valid),
                _ => {}
            }
        }
    }
    DemMesh { xy, z, triangles }
}

fn ms(s: f64) -> String {
    format!("{:.1} ms", s * 1e3)
}

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    let started = Instant::now();
    let sample = match &args.data {
        Some(p) => p.clone(),
        None => find_sample()?,
    };
    if args.out.exists() && !args.out.is_dir() {
        return Err(CliError::new(format!(
            "{}: exists and is not a folder",
            args.out.display()
        )));
    }
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::new(format!(
            "{}: cannot create the folder: {e}",
            args.out.display()
        ))
    })?;
    let out = |name: &str| args.out.join(name);

    let t = Instant::now();
    let progress = ctx.progress("reading");
    let cloud = tingrow_io::read_points_with(&sample, &ReadOptions::default(), &progress)?;
    progress.finish();
    let t_read = t.elapsed().as_secs_f64();
    let Some(classes) = cloud.classification.clone() else {
        return Err(CliError::new(format!(
            "{}: the demo needs a LAS/LAZ file with classifications",
            sample.display()
        )));
    };
    let bb = cloud.bbox();
    let zr = cloud.z_range();
    let mut histogram: BTreeMap<u8, usize> = BTreeMap::new();
    for &c in &classes {
        *histogram.entry(c).or_default() += 1;
    }

    println!("tingrow demo: exact Delaunay TINs of real airborne LiDAR");
    println!();
    println!(
        "input     {} (LAS {}, point format {}, read in {})",
        sample.display(),
        cloud.source.las_version.as_deref().unwrap_or("?"),
        cloud
            .source
            .las_point_format
            .map(|f| f.to_string())
            .unwrap_or_default(),
        ms(t_read)
    );
    println!(
        "          {} points over {:.1} m x {:.1} m, z {:.2} to {:.2} m",
        thousands(cloud.len() as u64),
        bb[2] - bb[0],
        bb[3] - bb[1],
        zr[0],
        zr[1]
    );
    println!(
        "          CRS {}",
        cloud
            .crs
            .as_ref()
            .map(|c| c.to_string())
            .unwrap_or_else(|| "not given".into())
    );
    let hist: Vec<String> = histogram
        .iter()
        .map(|(c, n)| format!("{} {} ({c})", thousands(*n as u64), class_name(*c)))
        .collect();
    println!("          classes: {}", hist.join(", "));
    println!();

    // 1. The surface: every point; a repeated xy keeps its highest z, as a surface model does.
    let surface = make(ctx, &sample, &cloud, Duplicates::Highest)?;
    let s = &surface.tri.stats;
    println!(
        "surface   all points, duplicates keep the highest z: {} vertices ({} duplicate xy merged), {} triangles, {} on the hull",
        thousands(s.vertices as u64),
        s.duplicates,
        thousands(s.triangles as u64),
        s.hull_vertices
    );
    println!(
        "          growth engine {} ({:.0} ns a point); exact check: valid Delaunay, {} interior edges tested ({})",
        ms(surface.seconds),
        surface.seconds * 1e9 / cloud.len() as f64,
        thousands(surface.check.interior_edges as u64),
        ms(surface.check_seconds)
    );
    println!(
        "          predicates: {} orientation and {} incircle tests, {:.3}% needed the exact stage",
        thousands(s.predicates.orient),
        thousands(s.predicates.incircle),
        100.0 * s.exact_share()
    );

    // 2. The bare ground: class 2 only; a repeated xy keeps its lowest z.
    let ground = cloud.subset(&classes.iter().map(|&c| c == 2).collect::<Vec<_>>());
    let ground_tin = if ground.len() >= 3 {
        Some(make(ctx, &sample, &ground, Duplicates::Lowest)?)
    } else {
        None
    };
    if let Some(g) = &ground_tin {
        println!(
            "ground    class 2 only, duplicates keep the lowest z: {} points, {} triangles, growth {}, exact check: valid Delaunay",
            thousands(ground.len() as u64),
            thousands(g.tri.stats.triangles as u64),
            ms(g.seconds)
        );
    }

    // 3. The paper's algorithm C (brute force, quadratic) on a 5000-point subset makes the
    //    same triangles as the production engine.
    let source = if ground.len() >= 3 {
        &ground.xy
    } else {
        &cloud.xy
    };
    let step = source.len().div_ceil(PAPER_POINTS).max(1);
    let subset: Vec<[f64; 2]> = source.iter().step_by(step).copied().collect();
    let t = Instant::now();
    let paper = Triangulation::builder()
        .algorithm(Algorithm::PaperC)
        .control(&*ctx.interrupted)
        .build(&subset);
    let t_paper = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let growth = Triangulation::builder()
        .build(&subset)
        .map_err(|e| CliError::core(&sample, e))?;
    let t_growth = t.elapsed().as_secs_f64();
    match paper {
        Ok(p) => println!(
            "paper     the paper's algorithm C on {} of these points: {}, growth engine {}; identical triangles: {}",
            thousands(subset.len() as u64),
            ms(t_paper),
            ms(t_growth),
            if same_triangles(&p.triangles, &growth.triangles) { "yes" } else { "NO" }
        ),
        Err(e) => println!("paper     the paper's algorithm C stopped: {e}"),
    }
    println!();

    // 3b. Breaklines: the ground with the building footprints and road lines made from the
    // sample's own classes, as a constrained Delaunay TIN, validated exactly.
    let breaklines = match (&ground_tin, breakline_files(&sample, args.data.is_some())) {
        (Some(_), Some(paths)) => {
            let b = constrained(ctx, &sample, &ground, &paths)?;
            println!(
                "breaklines ground + {}: {}, {} triangles, growth {}, exact check: valid constrained Delaunay",
                BREAKLINES.join(" + "),
                b.joined.describe(),
                thousands(b.tri.num_triangles() as u64),
                ms(b.seconds)
            );
            println!();
            Some(b)
        }
        _ => None,
    };

    // 4. Files.
    let mut files: Vec<PathBuf> = Vec::new();
    let mut write_tin = |name: &str, c: &PointCloud, tri: &Triangulation| -> Result<(), CliError> {
        let mesh = MeshRef {
            xy: &c.xy,
            z: Some(&c.z),
            triangles: &tri.triangles,
            classification: c.classification.as_deref(),
            intensity: c.intensity.as_deref(),
            crs: c.crs.as_ref(),
        };
        files.extend(tingrow_io::write_mesh(&out(name), None, &mesh)?.paths);
        Ok(())
    };
    write_tin("surface.ply", &cloud, &surface.tri)?;
    if let Some(g) = &ground_tin {
        write_tin("ground.ply", &ground, &g.tri)?;
        write_tin("ground.geojson", &ground, &g.tri)?;
        write_tin("ground.gpkg", &ground, &g.tri)?;
    }
    if let Some(b) = &breaklines {
        write_tin("ground_breaklines.ply", &b.cloud, &b.tri)?;
    }
    // Contours of the ground TIN every CONTOUR_INTERVAL metres, as a GeoPackage layer.
    let contour_lines = match &ground_tin {
        Some(g) => {
            let [zmin, zmax] = ground.z_range();
            let levels = tingrow::contour_levels(zmin, zmax, CONTOUR_INTERVAL, 0.0, 10_000)
                .map_err(|e| CliError::core(&sample, e))?;
            let lines = tingrow::contours(&ground.xy, &ground.z, &g.tri.triangles, &levels)
                .map_err(|e| CliError::core(&sample, e))?;
            let path = out("contours.gpkg");
            tingrow_io::write_contours(&path, None, &lines, ground.crs.as_ref())?;
            println!(
                "contours  every {CONTOUR_INTERVAL} m on the ground TIN: {} lines ({} closed) at {} levels",
                thousands(lines.len() as u64),
                thousands(lines.iter().filter(|l| l.closed).count() as u64),
                levels.len()
            );
            files.push(path);
            lines
        }
        None => Vec::new(),
    };
    // The DEM of the ground TIN: 0.5 m cells, linear, long-edged triangles left empty; and
    // the picture's samples of it (the same cell centres, the same interpolation).
    let dem_view = match &ground_tin {
        Some(g) => {
            let t = Instant::now();
            let grid = tingrow::RasterGrid::new(ground.bbox(), None, DEM_RESOLUTION)
                .map_err(|e| CliError::new(e.to_string()))?;
            let keep = tingrow::raster::max_edge_mask(&ground.xy, &g.tri.triangles, DEM_MAX_EDGE);
            let interp =
                tingrow::Interpolator::new(tingrow::Locator::new(&ground.xy, &g.tri), &ground.z)
                    .map_err(|e| CliError::core(&sample, e))?
                    .with_keep(&keep);
            let path = out("ground_dem.tif");
            let empty = crate::commands::dem::write_dem(
                ctx,
                &path,
                &grid,
                &interp,
                tingrow::Method::Linear,
                -9999.0,
                ground.crs.as_ref(),
                1,
            )?;
            println!(
                "dem       ground TIN -> GeoTIFF: {} x {} cells of {} m, linear, triangles with edges over {} m left empty ({} nodata cells), {}",
                grid.width,
                grid.height,
                DEM_RESOLUTION,
                DEM_MAX_EDGE,
                thousands(empty),
                ms(t.elapsed().as_secs_f64())
            );
            println!();
            files.push(path);
            Some((grid, dem_mesh(&grid, &interp)))
        }
        None => None,
    };
    let epsg = cloud
        .crs
        .as_ref()
        .and_then(|c| c.epsg_label())
        .map(|l| format!(", {l}"))
        .unwrap_or_default();
    let style = |title: String| Style {
        width: 1600,
        min_edge_px: 12.0,
        z_factor: 1.0,
        title,
        unit: if cloud.crs.is_some() {
            "m".into()
        } else {
            String::new()
        },
    };
    let (t_render, _) = render_to_file(
        &cloud.xy,
        &cloud.z,
        &surface.tri.triangles,
        &style(format!(
            "Delft LiDAR surface: {} triangles{epsg}",
            thousands(s.triangles as u64)
        )),
        &out("surface.png"),
    )?;
    files.push(out("surface.png"));
    if let Some(g) = &ground_tin {
        let polylines: Vec<Vec<[f64; 2]>> =
            contour_lines.iter().map(|l| l.points_closed()).collect();
        render_with_lines(
            &ground.xy,
            &ground.z,
            &g.tri.triangles,
            &style(format!(
                "Delft LiDAR ground (class 2): {} triangles, contours every {CONTOUR_INTERVAL} m{epsg}",
                thousands(g.tri.stats.triangles as u64)
            )),
            &polylines,
            &out("ground.png"),
        )?;
        files.push(out("ground.png"));
    }
    if let Some((grid, mesh)) = &dem_view {
        let polylines: Vec<Vec<[f64; 2]>> =
            contour_lines.iter().map(|l| l.points_closed()).collect();
        let mut dem_style = style(format!(
            "Delft LiDAR ground DEM (ground_dem.tif): {} x {} cells of {} m, contours every {CONTOUR_INTERVAL} m{epsg}",
            grid.width, grid.height, grid.cell_size
        ));
        dem_style.min_edge_px = f64::INFINITY;
        render_with_lines(
            &mesh.xy,
            &mesh.z,
            &mesh.triangles,
            &dem_style,
            &polylines,
            &out("dem.png"),
        )?;
        files.push(out("dem.png"));
    }
    if let (Some(g), Some(b)) = (&ground_tin, &breaklines) {
        // The plain ground TIN and the constrained one side by side, the breaklines drawn
        // over both: the plain TIN's long triangles cut across the footprints.
        let lines: Vec<Vec<[f64; 2]>> = b
            .joined
            .segments
            .iter()
            .map(|s| vec![b.cloud.xy[s[0] as usize], b.cloud.xy[s[1] as usize]])
            .collect();
        let mut left = style(format!(
            "Ground TIN, plain: {} triangles",
            thousands(g.tri.stats.triangles as u64)
        ));
        left.width = 960;
        let mut right = style(format!(
            "With footprints + roads as breaklines: {} triangles",
            thousands(b.tri.num_triangles() as u64)
        ));
        right.width = 960;
        let path = out("breaklines.png");
        render_pair_png(
            (
                MeshView {
                    xy: &ground.xy,
                    z: &ground.z,
                    triangles: &g.tri.triangles,
                },
                &left,
            ),
            (
                MeshView {
                    xy: &b.cloud.xy,
                    z: &b.cloud.z,
                    triangles: &b.tri.triangles,
                },
                &right,
            ),
            &lines,
            [220, 30, 30],
            &path,
        )?;
        files.push(path);
    }
    println!("written   (pictures rendered in {})", ms(t_render));
    for f in &files {
        let size = std::fs::metadata(f).map(|m| m.len()).unwrap_or(0);
        println!("          {}  ({:.1} MB)", f.display(), size as f64 / 1e6);
    }
    println!();
    println!(
        "next      tingrow triangulate {} --class 2 --max-edge 3 -o dtm.geojson",
        sample.display()
    );
    println!(
        "          tingrow check {} {}",
        sample.display(),
        out("surface.ply").display()
    );
    println!(
        "          tingrow render {} -o ground.svg",
        out("ground.ply").display()
    );
    println!(
        "          tingrow contours {} --class ground --duplicates lowest --interval 0.25 -o contours.gpkg",
        sample.display()
    );
    println!(
        "          tingrow dem {} --class 2 --duplicates lowest --resolution 0.5 --method natural -o dtm.tif",
        sample.display()
    );
    if breaklines.is_some() {
        println!(
            "          tingrow triangulate {} --class ground --duplicates lowest --breaklines {} -o dtm.ply",
            sample.display(),
            BREAKLINES
                .iter()
                .map(|n| sample.with_file_name(n).display().to_string())
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    println!("          tingrow experiment --format markdown");
    ctx.summary(&format!(
        "demo: {} points, {} TINs validated, a DEM, {} files in {} ({:.1} s)",
        thousands(cloud.len() as u64),
        2 + usize::from(breaklines.is_some()),
        files.len(),
        args.out.display(),
        started.elapsed().as_secs_f64()
    ));
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The DEM picture's mesh: counter-clockwise triangles on sample points that all have a
    /// value, two for every square of four samples with values, one for three.
    #[test]
    fn dem_mesh_covers_the_valid_squares_only() {
        // A 7 × 5 m block with a notch cut off one corner (its hull leaves cells empty).
        let mut xy: Vec<[f64; 2]> = Vec::new();
        for i in 0..=7 {
            for j in 0..=5 {
                if !(i >= 5 && j >= 3) {
                    xy.push([i as f64, j as f64]);
                }
            }
        }
        xy.push([6.0, 2.5]);
        let z: Vec<f64> = xy.iter().map(|p| p[0] + 2.0 * p[1]).collect();
        let tri = tingrow::triangulate(&xy).unwrap();
        assert!(tingrow::check_flat(&xy, &tri.triangles).is_valid());
        let interp = tingrow::Interpolator::new(tingrow::Locator::new(&xy, &tri), &z).unwrap();
        let grid = tingrow::RasterGrid::new([0.0, 0.0, 7.0, 5.0], None, 0.5).unwrap();
        let mesh = dem_mesh(&grid, &interp);
        assert_eq!(mesh.xy.len(), (grid.width * grid.height) as usize);
        let valid = |v: u32| !mesh.z[v as usize].is_nan();
        let (w, h) = (grid.width as usize, grid.height as usize);
        let mut expected = 0;
        for r in 0..h - 1 {
            for c in 0..w - 1 {
                let n = [(c, r), (c + 1, r), (c, r + 1), (c + 1, r + 1)]
                    .iter()
                    .filter(|&&(c, r)| valid((r * w + c) as u32))
                    .count();
                expected += match n {
                    4 => 2,
                    3 => 1,
                    _ => 0,
                };
            }
        }
        assert!(mesh.z.iter().any(|v| v.is_nan()) && expected > 0);
        assert_eq!(mesh.triangles.len(), 3 * expected);
        for t in mesh.triangles.chunks_exact(3) {
            assert!(t.iter().all(|&v| valid(v)));
            let [a, b, c] = [0, 1, 2].map(|k| mesh.xy[t[k] as usize]);
            assert!(tingrow::predicates::orient2d(a, b, c) > 0.0, "{t:?}");
        }
        // The values are the TIN's (z is linear here, so exactly the plane at cell centres).
        for (p, v) in mesh.xy.iter().zip(&mesh.z) {
            if !v.is_nan() {
                assert!((v - (p[0] + 2.0 * p[1])).abs() < 1e-12);
            }
        }
    }
}
