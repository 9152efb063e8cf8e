//! Deterministic point-set generators shared by tingrow's tests and benchmarks.
//!
//! Every generator takes a point count (or size) and a seed and returns `Vec<[f64; 2]>`; the
//! same arguments always give the same points. They cover the shapes the engine must handle:
//! uniform, clustered, multi-scale clusters, exact grids (also rotated), exactly cocircular
//! points, collinear runs, duplicates, and LiDAR-like millimetre-quantised tiles.

use rand::prelude::*;
use rand::rngs::StdRng;

fn rng(seed: u64) -> StdRng {
    StdRng::seed_from_u64(seed)
}

/// Standard normal sample (Box–Muller).
fn normal(r: &mut StdRng) -> f64 {
    let u: f64 = r.gen_range(f64::EPSILON..1.0);
    let v: f64 = r.gen();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

/// `n` points uniform in the unit square.
pub fn uniform(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut r = rng(seed);
    (0..n).map(|_| [r.gen(), r.gen()]).collect()
}

/// `n` points in Gaussian clusters of equal size (σ = 0.01) at uniform centres in the unit square.
pub fn clustered(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut r = rng(seed);
    let clusters = (n / 1000).clamp(1, 1000);
    let centres: Vec<[f64; 2]> = (0..clusters).map(|_| [r.gen(), r.gen()]).collect();
    (0..n)
        .map(|i| {
            let c = centres[i % clusters];
            [c[0] + 0.01 * normal(&mut r), c[1] + 0.01 * normal(&mut r)]
        })
        .collect()
}

/// `n` points in clusters whose sizes span six orders of magnitude (σ from 1e-1 to 1e-6 of the
/// unit square), plus 5% uniform background: a uniform grid of any one cell size is wrong for
/// most of them.
pub fn multiscale(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut r = rng(seed);
    let clusters = 60usize;
    let centres: Vec<([f64; 2], f64)> = (0..clusters)
        .map(|k| ([r.gen(), r.gen()], 10f64.powi(-1 - (k % 6) as i32)))
        .collect();
    (0..n)
        .map(|_| {
            if r.gen::<f64>() < 0.05 {
                [r.gen(), r.gen()]
            } else {
                let (c, s) = centres[r.gen_range(0..clusters)];
                [c[0] + s * normal(&mut r), c[1] + s * normal(&mut r)]
            }
        })
        .collect()
}

/// An exact `nx × ny` integer grid (fully cocircular: every grid square is a cocircular quad).
pub fn grid(nx: usize, ny: usize) -> Vec<[f64; 2]> {
    (0..nx * ny)
        .map(|i| [(i % nx) as f64, (i / nx) as f64])
        .collect()
}

/// An `nx × ny` grid rotated by `angle` radians and shifted (rounded coordinates: nearly, not
/// exactly, cocircular quads).
pub fn rotated_grid(nx: usize, ny: usize, angle: f64) -> Vec<[f64; 2]> {
    let (s, c) = angle.sin_cos();
    grid(nx, ny)
        .into_iter()
        .map(|[x, y]| [1000.0 + c * x - s * y, -500.0 + s * x + c * y])
        .collect()
}

/// Integer points exactly on the circle `x² + y² = r²` for the largest `r ≤ 5^k` with many
/// representations, plus its centre if `with_centre`. All boundary points are exactly
/// cocircular.
pub fn integer_circle(k: u32, with_centre: bool) -> Vec<[f64; 2]> {
    let r = 5i64.pow(k); // 5^k has many representations as a sum of two squares
    let mut pts = Vec::new();
    for x in -r..=r {
        let y2 = r * r - x * x;
        let y = (y2 as f64).sqrt().round() as i64;
        if y * y == y2 {
            pts.push([x as f64, y as f64]);
            if y != 0 {
                pts.push([x as f64, -y as f64]);
            }
        }
    }
    if with_centre {
        pts.push([0.0, 0.0]);
    }
    pts
}

/// `n` points on the unit circle at uniformly random angles (rounded: nearly cocircular).
pub fn circle(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut r = rng(seed);
    (0..n)
        .map(|_| {
            let t: f64 = r.gen::<f64>() * std::f64::consts::TAU;
            [t.cos(), t.sin()]
        })
        .collect()
}

/// Runs of exactly collinear points on a few random lines (integer coordinates) plus a few
/// points off them, so that the set is not all collinear.
pub fn collinear_runs(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut r = rng(seed);
    let mut pts = Vec::with_capacity(n);
    while pts.len() + 3 < n {
        let (x0, y0) = (r.gen_range(-100i64..100), r.gen_range(-100i64..100));
        let (dx, dy) = (r.gen_range(-3i64..=3), r.gen_range(-3i64..=3));
        if dx == 0 && dy == 0 {
            continue;
        }
        let len = r.gen_range(3..40).min(n - 3 - pts.len());
        for t in 0..len as i64 {
            pts.push([(x0 + t * dx) as f64, (y0 + t * dy) as f64]);
        }
    }
    for _ in pts.len()..n {
        pts.push([r.gen_range(-150.0..150.0), r.gen_range(-150.0..150.0)]);
    }
    pts
}

/// `base` points with about `share` of them repeated (exact copies, shuffled in).
pub fn with_duplicates(mut base: Vec<[f64; 2]>, share: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut r = rng(seed);
    let extra = (base.len() as f64 * share) as usize;
    for _ in 0..extra {
        let p = base[r.gen_range(0..base.len())];
        base.push(p);
    }
    base.shuffle(&mut r);
    base
}

/// A LiDAR-like tile: `n` points in a 1000 m × 1000 m tile at RD-New-like offsets
/// (x ≈ 85 000, y ≈ 447 000), denser along scan lines, quantised to millimetres as LAS stores
/// them (integer millimetres times 0.001 plus the offset), which makes duplicates and exactly
/// collinear and cocircular subsets common.
pub fn lidar_tile(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut r = rng(seed);
    let (ox, oy) = (85_000.0, 447_000.0);
    let lines = ((n as f64).sqrt() as usize).max(1);
    (0..n)
        .map(|i| {
            let line = i % lines;
            let along: f64 = r.gen::<f64>() * 1000.0;
            let across = (line as f64 + 0.5) * 1000.0 / lines as f64 + 0.3 * normal(&mut r);
            let (x, y) = (along, across.clamp(0.0, 1000.0));
            let q = |v: f64| (v * 1000.0).round() * 0.001;
            [ox + q(x), oy + q(y)]
        })
        .collect()
}

/// Multiplies every coordinate by `factor` (for huge/tiny coordinate tests; a power of ten is
/// not exact, which is the point: the set is new, not a rescaled copy).
pub fn scaled(points: &[[f64; 2]], factor: f64) -> Vec<[f64; 2]> {
    points
        .iter()
        .map(|p| [p[0] * factor, p[1] * factor])
        .collect()
}

/// An `nx × ny` grid with spacing `step` starting at `origin` (exact when `origin` and `step`
/// are representable and `step` is a power of two times a small integer).
pub fn grid_at(nx: usize, ny: usize, origin: [f64; 2], step: f64) -> Vec<[f64; 2]> {
    (0..nx * ny)
        .map(|i| {
            [
                origin[0] + (i % nx) as f64 * step,
                origin[1] + (i / nx) as f64 * step,
            ]
        })
        .collect()
}

/// An exactly rotated square lattice: `(3i − 4j, 4i + 3j)` for `i < nx`, `j < ny` (rotation by
/// the Pythagorean angle atan(4/3), side 5). Integer coordinates, so every lattice square is
/// exactly cocircular, but no edge is axis-parallel.
pub fn lattice_rotated(nx: usize, ny: usize) -> Vec<[f64; 2]> {
    (0..nx * ny)
        .map(|k| {
            let (i, j) = ((k % nx) as i64, (k / nx) as i64);
            [(3 * i - 4 * j) as f64, (4 * i + 3 * j) as f64]
        })
        .collect()
}

/// All integer points exactly on the circle `x² + y² = r²` around `centre` (`r` up to about
/// 10⁷), in order of increasing x.
pub fn integer_circle_radius(r: i64, centre: [i64; 2]) -> Vec<[f64; 2]> {
    let mut pts = Vec::new();
    for x in -r..=r {
        let y2 = r * r - x * x;
        let y = (y2 as f64).sqrt().round() as i64;
        for y in [y - 1, y, y + 1] {
            if y >= 0 && y * y == y2 {
                pts.push([(centre[0] + x) as f64, (centre[1] + y) as f64]);
                if y != 0 {
                    pts.push([(centre[0] + x) as f64, (centre[1] - y) as f64]);
                }
            }
        }
    }
    pts
}

/// Integer points on several concentric circles (radii with many representations as sums of
/// two squares, such as 5, 25, 65, 85, 125, 325) around one centre, plus the centre: many
/// exactly cocircular subsets, nested.
pub fn cocircular_rings(radii: &[i64], centre: [i64; 2]) -> Vec<[f64; 2]> {
    let mut pts: Vec<[f64; 2]> = radii
        .iter()
        .flat_map(|&r| integer_circle_radius(r, centre))
        .collect();
    pts.push([centre[0] as f64, centre[1] as f64]);
    pts
}

/// `n` points chosen at random (without repetition) from the exactly cocircular integer points
/// of radius `r` around `centre`, plus `inner` random integer points strictly inside the circle.
pub fn cocircular_subset(
    r: i64,
    centre: [i64; 2],
    n: usize,
    inner: usize,
    seed: u64,
) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let mut on = integer_circle_radius(r, centre);
    on.shuffle(&mut g);
    on.truncate(n);
    let mut k = 0;
    while k < inner {
        let (x, y) = (g.gen_range(-r..=r), g.gen_range(-r..=r));
        if x * x + y * y < r * r {
            on.push([(centre[0] + x) as f64, (centre[1] + y) as f64]);
            k += 1;
        }
    }
    on
}

/// `n` points on the circle of `radius` around `centre` at random angles, rounded to doubles:
/// nearly, not exactly, cocircular (an offset centre makes the incircle tests hard).
pub fn circle_at(n: usize, seed: u64, centre: [f64; 2], radius: f64) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    (0..n)
        .map(|_| {
            let t: f64 = g.gen::<f64>() * std::f64::consts::TAU;
            [centre[0] + radius * t.cos(), centre[1] + radius * t.sin()]
        })
        .collect()
}

/// `n` points on a few lines of irrational slope, rounded to doubles (nearly, not exactly,
/// collinear runs, as in Delaunator's issue 43), plus a few points off the lines.
pub fn near_collinear(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let mut pts = Vec::with_capacity(n);
    while pts.len() + 3 < n {
        let (x0, y0): (f64, f64) = (g.gen_range(-100.0..100.0), g.gen_range(-100.0..100.0));
        let angle: f64 = g.gen_range(0.0..std::f64::consts::PI);
        let (s, c) = angle.sin_cos();
        let len = g.gen_range(3..60).min(n - 3 - pts.len());
        let step: f64 = g.gen_range(0.01..3.0);
        for t in 0..len {
            let d = t as f64 * step;
            pts.push([x0 + d * c, y0 + d * s]);
        }
    }
    for _ in pts.len()..n {
        pts.push([g.gen_range(-150.0..150.0), g.gen_range(-150.0..150.0)]);
    }
    pts
}

/// `n` points in `clusters` Gaussian clusters of standard deviation `sigma` at uniform centres
/// in the unit square.
pub fn clustered_with(n: usize, clusters: usize, sigma: f64, seed: u64) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let clusters = clusters.max(1);
    let centres: Vec<[f64; 2]> = (0..clusters).map(|_| [g.gen(), g.gen()]).collect();
    (0..n)
        .map(|i| {
            let c = centres[i % clusters];
            [c[0] + sigma * normal(&mut g), c[1] + sigma * normal(&mut g)]
        })
        .collect()
}

/// A square tile of side `side` at `origin`, `n` points uniform in it, every coordinate
/// quantised to a multiple of `quantum` as LAS stores them (integer count times the quantum
/// plus the offset). Small tiles with coarse quanta give many duplicates, collinear and
/// cocircular subsets.
pub fn quantised_tile(
    n: usize,
    seed: u64,
    origin: [f64; 2],
    side: f64,
    quantum: f64,
) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let steps = (side / quantum).round() as i64;
    (0..n)
        .map(|_| {
            let (i, j) = (g.gen_range(0..=steps), g.gen_range(0..=steps));
            [
                origin[0] + i as f64 * quantum,
                origin[1] + j as f64 * quantum,
            ]
        })
        .collect()
}

/// Multiplies every coordinate by `2^exponent`, exactly (no rounding, as long as the results
/// stay within the normal and subnormal range without losing bits): the same geometry at
/// another scale, e.g. `exponent = −1000` (≈ 1e−301) or `+990` (≈ 1e+298).
pub fn scaled_pow2(points: &[[f64; 2]], exponent: i32) -> Vec<[f64; 2]> {
    let mul = |v: f64| {
        let (mut v, mut e) = (v, exponent);
        while e != 0 {
            let step = e.clamp(-500, 500);
            v *= 2f64.powi(step);
            e -= step;
        }
        v
    };
    points.iter().map(|p| [mul(p[0]), mul(p[1])]).collect()
}

/// The same points in a random order (a permutation chosen by `seed`).
pub fn shuffled(points: &[[f64; 2]], seed: u64) -> Vec<[f64; 2]> {
    let mut v = points.to_vec();
    v.shuffle(&mut rng(seed));
    v
}

/// One z value per point, drawn from `levels` distinct integer heights (few levels give ties).
pub fn z_levels(n: usize, levels: u32, seed: u64) -> Vec<f64> {
    let mut g = rng(seed);
    (0..n)
        .map(|_| g.gen_range(0..levels.max(1)) as f64)
        .collect()
}

/// About `n` points of the family that broke the paper's algorithm A (issue 13): collinear
/// and nearly collinear runs at scales from `1e−60` to `1e3` along one random lattice
/// direction `(dx, dy)` (small coprime integers), the same direction again at a scale many
/// orders of magnitude larger (nearly the same line through the origin, so float distances
/// tie), a few points off the line, and a few exact duplicates, shuffled.
///
/// Each run is `origin + k·s·(dx, dy)`, `k = 1 … m`, with `s` either an exact power of two (the
/// run is exactly collinear with the origin) or a power of ten (rounded: nearly collinear),
/// and its origin either `(0, 0)` or a point of the line at another scale. The off-line points
/// (1 to 3, plus one per 16 points) are small integer vectors times one of the runs' scales;
/// the first is at the largest scale and surely off the line, so the set is never collinear.
/// Every coordinate is zero or within about `[1e−60, 1e7]` in magnitude, a spread the engine
/// supports.
pub fn collinear_across_scales(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let n = n.max(4);
    let (dx, dy) = loop {
        let (a, b): (i64, i64) = (g.gen_range(-9..=9), g.gen_range(-9..=9));
        if (a, b) != (0, 0) && gcd(a.abs(), b.abs()) == 1 {
            break (a as f64, b as f64);
        }
    };
    // A scale 10^e or (close to it) 2^k, e in [−60, 3].
    let scale = |g: &mut StdRng, e: i32| {
        if g.gen_bool(0.5) {
            10f64.powi(e)
        } else {
            2f64.powi((e as f64 * std::f64::consts::LOG2_10).round() as i32)
        }
    };
    let mut scales: Vec<f64> = Vec::new();
    let mut pts: Vec<[f64; 2]> = Vec::with_capacity(n);
    let runs = g.gen_range(1..=3);
    let run_len = ((n * 3 / 4) / (runs + 1)).max(2);
    for r in 0..=runs {
        // The last run is the same direction again, 10 to 40 orders of magnitude larger than
        // the first (clamped to 1e3).
        let e = if r == runs {
            let first = (scales[0].log10().round() as i32).max(-60);
            (first + g.gen_range(10..=40)).min(3)
        } else {
            g.gen_range(-60..=3)
        };
        let s = scale(&mut g, e);
        scales.push(s);
        let origin = if g.gen_bool(0.6) || r == 0 {
            [0.0, 0.0]
        } else {
            let t = scales[g.gen_range(0..scales.len())] * g.gen_range(-3..=3) as f64;
            [t * dx, t * dy]
        };
        let m = g.gen_range(2..=run_len);
        let k0 = g.gen_range(-2..=1);
        for k in 0..m as i64 {
            let k = (k0 + k) as f64;
            pts.push([origin[0] + k * s * dx, origin[1] + k * s * dy]);
        }
    }
    // The first point off the line is at the largest scale and surely off it (the runs stay
    // within rounding of the line through the origin), so the set is never all collinear.
    let largest = scales.iter().copied().fold(0.0, f64::max);
    loop {
        let (a, b): (i64, i64) = (g.gen_range(-12..=12), g.gen_range(-12..=12));
        if a as f64 * dy != b as f64 * dx {
            pts.push([a as f64 * largest, b as f64 * largest]);
            break;
        }
    }
    let off = g.gen_range(0..=2) + n / 16;
    for _ in 0..off {
        let s = scales[g.gen_range(0..scales.len())];
        let (a, b): (i64, i64) = (g.gen_range(-12..=12), g.gen_range(-12..=12));
        pts.push([a as f64 * s, b as f64 * s]);
    }
    let copies = g.gen_range(0..=3);
    for _ in 0..copies {
        let p = pts[g.gen_range(0..pts.len())];
        pts.push(p);
    }
    pts.shuffle(&mut g);
    pts
}

fn gcd(a: i64, b: i64) -> i64 {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}

/// Structured and degenerate families by name (contours, scan lines, corridors, clipped tiles,
/// circles, nearly collinear rows, ...).
pub mod shapes;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generators_are_deterministic_and_sized() {
        assert_eq!(uniform(100, 1), uniform(100, 1));
        assert_ne!(uniform(100, 1), uniform(100, 2));
        assert_eq!(clustered(5000, 3).len(), 5000);
        assert_eq!(multiscale(5000, 3).len(), 5000);
        assert_eq!(grid(7, 5).len(), 35);
        assert_eq!(collinear_runs(300, 4).len(), 300);
        assert_eq!(lidar_tile(1000, 5).len(), 1000);
        assert_eq!(with_duplicates(uniform(100, 1), 0.2, 1).len(), 120);
    }

    #[test]
    fn integer_circle_points_are_exactly_on_the_circle() {
        let pts = integer_circle(3, false);
        assert!(pts.len() >= 16);
        let r2 = 125.0f64 * 125.0;
        assert!(pts.iter().all(|p| p[0] * p[0] + p[1] * p[1] == r2));
    }
}
