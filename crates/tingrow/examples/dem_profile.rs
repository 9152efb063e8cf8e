//! Profiling harness of the DEM raster fill (not a benchmark of record):
//! `cargo run --release -p tingrow --example dem_profile -- N RESOLUTION METHOD`, for example
//! `valgrind --tool=callgrind --toggle-collect='*fill_rows*' target/release/examples/dem_profile
//! 100000 1.58 natural` (the cells of the 1M tile at 0.5 m, a tenth of the points). Prints the
//! cell count, the time and a checksum of the cells' bits, so that two builds can be compared
//! cell for cell.
use std::time::Instant;

use tingrow::interpolate::{Interpolator, Method};
use tingrow::raster::RasterGrid;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).map_or(100_000, |s| s.parse().unwrap());
    let res: f64 = args.get(2).map_or(1.58, |s| s.parse().unwrap());
    let method: Method = args.get(3).map_or(Method::Natural, |s| s.parse().unwrap());
    let points = tingrow_gen::lidar_tile(n, 7);
    let z: Vec<f64> = points
        .iter()
        .map(|p| (p[0] * 0.013).sin() * 7.0 + p[1] * 1e-3 + (p[0] * p[1]).fract())
        .collect();
    let tri = tingrow::triangulate(&points).unwrap();
    let interp = Interpolator::new(tingrow::Locator::new(&points, &tri), &z).unwrap();
    let fold =
        |f: fn(f64, f64) -> f64, k: usize, init: f64| points.iter().map(|p| p[k]).fold(init, f);
    let data = [
        fold(f64::min, 0, f64::INFINITY),
        fold(f64::min, 1, f64::INFINITY),
        fold(f64::max, 0, f64::NEG_INFINITY),
        fold(f64::max, 1, f64::NEG_INFINITY),
    ];
    let grid = RasterGrid::new(data, None, res).unwrap();
    let rows_per_block = (1 << 17) / grid.width as usize + 1;
    let mut out = Vec::new();
    let (mut hash, mut finite) = (0xcbf2_9ce4_8422_2325u64, 0usize);
    let t = Instant::now();
    let mut row = 0;
    while row < grid.height {
        let rows = (rows_per_block as u32).min(grid.height - row);
        out.clear();
        out.resize(rows as usize * grid.width as usize, f64::NAN);
        grid.fill_rows(&interp, method, row, 1, &mut out);
        for v in &out {
            finite += usize::from(v.is_finite());
            hash = (hash ^ v.to_bits()).wrapping_mul(0x100_0000_01b3);
        }
        row += rows;
    }
    println!(
        "{} cells ({finite} finite), {method}: {:.3} s, checksum {hash:016x}",
        grid.cells(),
        t.elapsed().as_secs_f64()
    );
}
