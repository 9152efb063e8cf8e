//! `tingrow generate -o FILE`: a synthetic, reproducible point cloud with terrain-like z,
//! classes (ground and box-shaped "buildings") and intensity, quantised to millimetres as
//! LiDAR is. For trying the tool without data, for tests, and for the 10M-point benchmark.

use std::path::PathBuf;
use std::time::Instant;

use clap::builder::PossibleValuesParser;
use rand::{Rng, SeedableRng};
use tingrow_io::{Crs, PointCloud, WritePointsOptions};

use crate::context::{seconds, thousands, Context};
use crate::error::{CliError, CliResult};

const EXAMPLES: &str = "\
Examples:
  tingrow generate -o tile.laz --n 1000000
  tingrow generate -o points.csv --n 5000 --distribution uniform
  tingrow generate -o tile.las --n 200000 --seed 7
  for c in 0 1; do for r in 0 1; do tingrow generate -o tiles/${c}_${r}.laz --tile $c,$r; done; done

Distributions: lidar (a 1 km tile at RD New coordinates, denser along scan lines, EPSG:28992),
uniform (a 1 km square at the same place); coordinates and z are whole millimetres. The shape
families of the benchmarks too: contours, scan-lines, corridor, clipped-tile, two-rows-mm (mm at
RD New coordinates, EPSG:28992), and clustered, multiscale, grid, circle, cocircular-rings,
collinear-runs, two-rows-float (local coordinates, no CRS; their floats need .csv or .ply, as
.las/.laz store millimetres).";

/// The `--distribution` names: the two map tiles, then the shape families of
/// `tingrow_gen::shapes` (their `uniform` and `lidar-like` are the two tiles here).
fn distributions() -> impl Iterator<Item = &'static str> {
    ["lidar", "uniform"].into_iter().chain(
        tingrow_gen::shapes::FAMILIES
            .iter()
            .map(|f| f.0)
            .filter(|name| !matches!(*name, "uniform" | "lidar-like")),
    )
}

/// Families generated at RD New coordinates (the others are in local coordinates).
const RD_FAMILIES: &[&str] = &[
    "lidar",
    "uniform",
    "contours",
    "scan-lines",
    "corridor",
    "clipped-tile",
    "two-rows-mm",
];

/// Options of `generate`.
#[derive(clap::Args)]
#[command(after_help = EXAMPLES)]
pub struct Args {
    /// Point file to write: .las, .laz, .csv, .ply.
    #[arg(short, long, value_name = "FILE")]
    pub output: PathBuf,

    /// Number of points.
    #[arg(long, value_name = "N", default_value_t = 100_000)]
    pub n: usize,

    /// Point distribution (see below).
    #[arg(long, value_name = "KIND", default_value = "lidar", value_parser = PossibleValuesParser::new(distributions()))]
    pub distribution: String,

    /// Random seed (the same seed gives the same points).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Place the 1 km tile (lidar, uniform) at column COL and row ROW of a grid of 1 km tiles: shifted by COL km east and ROW km north of the first, with its own points (the seed is mixed with the tile's place) over the one continuous terrain, so that the tiles of a grid make one large set.
    #[arg(long, value_name = "COL,ROW", value_parser = parse_tile)]
    pub tile: Option<(i32, i32)>,
}

/// The side of a `--tile` (metres): the 1 km tiles of `lidar` and `uniform`.
pub const TILE_SIDE: f64 = 1000.0;

/// A `--tile COL,ROW` value.
fn parse_tile(s: &str) -> Result<(i32, i32), String> {
    let bad = || {
        format!(
            "'{}': give the tile as COL,ROW (integers)",
            tingrow_io::shorten(s)
        )
    };
    let (c, r) = s.split_once(',').ok_or_else(bad)?;
    let c: i32 = c.trim().parse().map_err(|_| bad())?;
    let r: i32 = r.trim().parse().map_err(|_| bad())?;
    if c.unsigned_abs() > 100_000 || r.unsigned_abs() > 100_000 {
        return Err(format!("'{s}': COL and ROW must be within ±100000"));
    }
    Ok((c, r))
}

/// The seed of tile `(col, row)`: `seed` mixed with the tile's place (SplitMix64's finaliser),
/// so that every tile of a grid has its own points.
fn tile_seed(seed: u64, (col, row): (i32, i32)) -> u64 {
    let mut z =
        seed ^ ((col as u32 as u64) << 32 | row as u32 as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Ground height of the synthetic terrain at (x, y), metres.
fn terrain(x: f64, y: f64) -> f64 {
    4.0 * (x / 97.0).sin() * (y / 131.0).cos()
        + 1.5 * (x / 23.0 + y / 37.0).sin()
        + 0.002 * (x - 85_000.0)
}

/// Height of a "building" roof over (x, y), if there is one: a grid of boxes.
fn building(x: f64, y: f64) -> Option<f64> {
    let (cx, cy) = (
        (x - 85_000.0).rem_euclid(120.0),
        (y - 447_000.0).rem_euclid(150.0),
    );
    (cx > 30.0 && cx < 75.0 && cy > 40.0 && cy < 100.0)
        .then(|| 6.0 + 3.0 * ((x / 120.0).floor() % 3.0).abs())
}

/// The points of `distribution`, placed at a tile of a grid of 1 km tiles when `tile` is given
/// (`--tile`; `lidar` and `uniform` only; coordinates stay whole millimetres).
pub fn synthetic(n: usize, distribution: &str, seed: u64, tile: Option<(i32, i32)>) -> PointCloud {
    let seed = tile.map_or(seed, |t| tile_seed(seed, t));
    let mut xy: Vec<[f64; 2]> = match distribution {
        "uniform" => tingrow_gen::uniform(n, seed)
            .into_iter()
            .map(|p| {
                let q = |v: f64| (v * 1_000_000.0).round() * 0.001;
                [85_000.0 + q(p[0]), 447_000.0 + q(p[1])]
            })
            .collect(),
        "lidar" => tingrow_gen::lidar_tile(n, seed),
        family => match tingrow_gen::shapes::family(family) {
            Some(generate) => generate(n, seed),
            None => tingrow_gen::lidar_tile(n, seed),
        },
    };
    if let Some((col, row)) = tile {
        // Whole millimetres stay whole millimetres: shift in integer millimetres.
        let shift =
            |v: f64, k: i32| ((v * 1000.0).round() + f64::from(k) * TILE_SIDE * 1000.0) / 1000.0;
        for p in &mut xy {
            *p = [shift(p[0], col), shift(p[1], row)];
        }
    }
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed.wrapping_add(0x9e37_79b9));
    let mut z = Vec::with_capacity(n);
    let mut class = Vec::with_capacity(n);
    let mut intensity = Vec::with_capacity(n);
    for p in &xy {
        let ground = terrain(p[0], p[1]) + 0.03 * (rng.gen::<f64>() - 0.5);
        let (h, c) = match building(p[0], p[1]) {
            Some(roof) => (ground + roof, 6u8),
            None => (ground, 2u8),
        };
        z.push((h * 1000.0).round() * 0.001);
        class.push(c);
        intensity.push(rng.gen_range(200..1800));
    }
    let mut cloud = PointCloud::from_xyz(xy, Some(z));
    cloud.classification = Some(class);
    cloud.intensity = Some(intensity);
    if RD_FAMILIES.contains(&distribution) {
        cloud.crs = Some(Crs::from_wkt(RD_NEW_WKT));
    }
    cloud
}

/// EPSG:28992 (Amersfoort / RD New), WKT 1 as the EPSG registry gives it.
const RD_NEW_WKT: &str = r#"PROJCS["Amersfoort / RD New",GEOGCS["Amersfoort",DATUM["Amersfoort",SPHEROID["Bessel 1841",6377397.155,299.1528128,AUTHORITY["EPSG","7004"]],AUTHORITY["EPSG","6289"]],PRIMEM["Greenwich",0,AUTHORITY["EPSG","8901"]],UNIT["degree",0.0174532925199433,AUTHORITY["EPSG","9122"]],AUTHORITY["EPSG","4289"]],PROJECTION["Oblique_Stereographic"],PARAMETER["latitude_of_origin",52.1561605555556],PARAMETER["central_meridian",5.38763888888889],PARAMETER["scale_factor",0.9999079],PARAMETER["false_easting",155000],PARAMETER["false_northing",463000],UNIT["metre",1,AUTHORITY["EPSG","9001"]],AXIS["Easting",EAST],AXIS["Northing",NORTH],AUTHORITY["EPSG","28992"]]"#;

pub fn run(ctx: &Context, args: &Args) -> CliResult {
    tingrow_io::check_output_path(&args.output)?;
    let format = tingrow_io::PointFormat::from_path(&args.output).ok_or_else(|| {
        CliError::new(format!(
            "{}: unknown point file extension (known: .las .laz .csv .ply)",
            args.output.display()
        ))
    })?;
    if args.n < 1 {
        return Err(CliError::new("--n: at least 1 point"));
    }
    if args.tile.is_some() && !matches!(args.distribution.as_str(), "lidar" | "uniform") {
        return Err(CliError::new(format!(
            "--tile: only the 1 km tiles lidar and uniform can be placed in a grid, not {}",
            args.distribution
        )));
    }
    let t = Instant::now();
    let cloud = synthetic(args.n, &args.distribution, args.seed, args.tile);
    tingrow_io::write_points(
        &args.output,
        &cloud,
        &WritePointsOptions::default().format(format),
    )?;
    ctx.summary(&format!(
        "{}: {} {} points written ({})",
        args.output.display(),
        thousands(cloud.len() as u64),
        args.distribution,
        seconds(t.elapsed().as_secs_f64())
    ));
    Ok(0)
}
