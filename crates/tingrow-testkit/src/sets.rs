//! The point-set families the property tests draw from, built on `tingrow-gen` (deterministic:
//! a family, a size and a seed name a set, so a failing case is reproducible from its
//! printed parameters), and their proptest strategies.

use proptest::prelude::*;
use tingrow_gen as gen;

/// A family of point sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    // General position (with overwhelming probability).
    Uniform,
    Clustered,
    Multiscale,
    NearCircle,
    OffsetCircle,
    // Grids.
    Grid,
    GridOffset,
    RotatedGrid,
    LatticeRotated,
    // Exactly cocircular.
    IntegerCircle,
    CocircularRings,
    // Collinear.
    CollinearRuns,
    NearCollinear,
    /// Runs along one lattice direction at scales 1e−60 … 1e3 (issue 13).
    CollinearAcrossScales,
    // Duplicates.
    Duplicates,
    DuplicateGrid,
    // Millimetre-quantised tiles.
    LidarTile,
    DenseMmTile,
    // Extreme coordinates.
    Tiny,
    TinyGrid,
    Huge,
    HugeLattice,
    Subnormal,
    WideSpread,
}

pub const GENERAL: &[Kind] = &[
    Kind::Uniform,
    Kind::Clustered,
    Kind::Multiscale,
    Kind::NearCircle,
    Kind::OffsetCircle,
];
pub const GRIDS: &[Kind] = &[
    Kind::Grid,
    Kind::GridOffset,
    Kind::RotatedGrid,
    Kind::LatticeRotated,
];
pub const COCIRCULAR: &[Kind] = &[
    Kind::IntegerCircle,
    Kind::CocircularRings,
    Kind::NearCircle,
    Kind::OffsetCircle,
];
pub const COLLINEAR: &[Kind] = &[
    Kind::CollinearRuns,
    Kind::NearCollinear,
    Kind::CollinearAcrossScales,
];
pub const DUPLICATES: &[Kind] = &[Kind::Duplicates, Kind::DuplicateGrid, Kind::DenseMmTile];
pub const TILES: &[Kind] = &[Kind::LidarTile, Kind::DenseMmTile];
pub const EXTREME: &[Kind] = &[
    Kind::Tiny,
    Kind::TinyGrid,
    Kind::Huge,
    Kind::HugeLattice,
    Kind::Subnormal,
    Kind::WideSpread,
];
pub const ALL: &[Kind] = &[
    Kind::Uniform,
    Kind::Clustered,
    Kind::Multiscale,
    Kind::NearCircle,
    Kind::OffsetCircle,
    Kind::Grid,
    Kind::GridOffset,
    Kind::RotatedGrid,
    Kind::LatticeRotated,
    Kind::IntegerCircle,
    Kind::CocircularRings,
    Kind::CollinearRuns,
    Kind::NearCollinear,
    Kind::CollinearAcrossScales,
    Kind::Duplicates,
    Kind::DuplicateGrid,
    Kind::LidarTile,
    Kind::DenseMmTile,
    Kind::Tiny,
    Kind::TinyGrid,
    Kind::Huge,
    Kind::HugeLattice,
    Kind::Subnormal,
    Kind::WideSpread,
];

/// Grid dimensions of about `n` points, aspect chosen by `seed` (both at least 2). Skinny
/// grids are kept short (at most 40 rows per column): long thin strips of nearly collinear
/// points are quadratic for the engine today (reported to the lead), and this keeps the
/// suite's time bounded while still covering the shape.
fn dims(n: usize, seed: u64) -> (usize, usize) {
    let nx = 2 + (seed % 45) as usize;
    (nx, (n / nx).clamp(2, 40 * nx))
}

/// Radii with many integer points on their circle (4·27 = 108, 4·81 = 324, 4·135 = 540).
const RICH_RADII: [i64; 4] = [1105, 32045, 160_225, 65];

/// About `n` points of family `kind` (some families round `n` to their structure).
pub fn make(kind: Kind, n: usize, seed: u64) -> Vec<[f64; 2]> {
    let n = n.max(3);
    match kind {
        Kind::Uniform => gen::uniform(n, seed),
        Kind::Clustered => gen::clustered_with(
            n,
            1 + (seed % 7) as usize,
            10f64.powi(-1 - (seed % 5) as i32),
            seed,
        ),
        Kind::Multiscale => gen::multiscale(n, seed),
        Kind::NearCircle => gen::circle(n, seed),
        Kind::OffsetCircle => {
            gen::circle_at(n, seed, [1.0e6, -2.5e5], 10f64.powi((seed % 5) as i32))
        }
        Kind::Grid => {
            let (nx, ny) = dims(n, seed);
            gen::grid(nx, ny)
        }
        Kind::GridOffset => {
            let (nx, ny) = dims(n, seed);
            gen::grid_at(nx, ny, [1.0e6 + (seed % 1000) as f64, -3.0e5], 0.25)
        }
        Kind::RotatedGrid => {
            let (nx, ny) = dims(n, seed);
            gen::rotated_grid(nx, ny, (seed % 628) as f64 / 100.0)
        }
        Kind::LatticeRotated => {
            let (nx, ny) = dims(n, seed);
            gen::lattice_rotated(nx, ny)
        }
        Kind::IntegerCircle => {
            let r = RICH_RADII[(seed % 4) as usize];
            let inner = (seed / 4 % 3) as usize * n / 4;
            gen::cocircular_subset(
                r,
                [(seed % 17) as i64 - 8, 3],
                n.saturating_sub(inner).max(3),
                inner,
                seed,
            )
        }
        Kind::CocircularRings => {
            let mut pts = gen::cocircular_rings(
                &[5, 25, 65, 85, 125, 325, 1105, 5525],
                [(seed % 9) as i64, -7],
            );
            pts = gen::shuffled(&pts, seed);
            pts.truncate(n);
            pts
        }
        Kind::CollinearRuns => gen::collinear_runs(n, seed),
        Kind::NearCollinear => gen::near_collinear(n, seed),
        Kind::CollinearAcrossScales => gen::collinear_across_scales(n, seed),
        Kind::Duplicates => gen::with_duplicates(gen::uniform(n * 2 / 3 + 1, seed), 0.5, seed),
        Kind::DuplicateGrid => {
            let (nx, ny) = dims(n / 3, seed);
            gen::with_duplicates(gen::grid(nx, ny), 2.0, seed)
        }
        Kind::LidarTile => gen::lidar_tile(n, seed),
        Kind::DenseMmTile => {
            // A 5 cm × 5 cm patch of a tile at RD-New offsets, in millimetres: 51² positions.
            gen::quantised_tile(n, seed, [85_000.0, 447_000.0], 0.05, 0.001)
        }
        Kind::Tiny => gen::scaled(&gen::uniform(n, seed), 1e-300),
        Kind::TinyGrid => {
            let (nx, ny) = dims(n, seed);
            gen::scaled_pow2(&gen::grid(nx, ny), -1000)
        }
        Kind::Huge => gen::scaled(&gen::clustered_with(n, 3, 0.01, seed), 1e300),
        Kind::HugeLattice => {
            let (nx, ny) = dims(n, seed);
            gen::scaled_pow2(&gen::lattice_rotated(nx, ny), 980)
        }
        Kind::Subnormal => {
            let (nx, ny) = dims(n, seed);
            gen::scaled_pow2(&gen::grid(nx, ny), -1066)
        }
        Kind::WideSpread => {
            // A fine grid at 2^−240 spacing next to far points at ±2^50: a spread of about
            // 290 bits, just inside the supported 300. (At most 400 points: the engine is
            // quadratic on this shape today, reported to the lead.)
            let (nx, ny) = dims(n.min(400), seed);
            let mut pts = gen::scaled_pow2(&gen::grid(nx, ny), -240);
            let far = 2f64.powi(50);
            pts.extend([[far, far], [-far, far], [0.0, -far], [far, 0.5]]);
            gen::shuffled(&pts, seed)
        }
    }
}

/// Strategy over (family, size, seed) with size in `3..=max_n`.
pub fn any_set(kinds: &'static [Kind], max_n: usize) -> impl Strategy<Value = (Kind, usize, u64)> {
    (proptest::sample::select(kinds), 3..=max_n, any::<u64>())
}

/// Proptest configuration with at least `cases` cases (more with `TINGROW_PROPTEST_CASES`).
pub fn config(cases: u32) -> ProptestConfig {
    let env = std::env::var("TINGROW_PROPTEST_CASES")
        .ok()
        .and_then(|v| v.parse::<u32>().ok())
        .unwrap_or(0);
    ProptestConfig {
        cases: cases.max(env),
        max_shrink_iters: 2000,
        ..ProptestConfig::default()
    }
}
