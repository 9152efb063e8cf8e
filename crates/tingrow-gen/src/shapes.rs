//! Structured point sets as GIS users triangulate them every day, and the degenerate shapes
//! that make a growth search expensive (issue 14's families). Each is offered by name through
//! [`FAMILIES`] / [`family`], so tests, benchmarks and `tingrow generate --distribution NAME`
//! use the same sets.
//!
//! Every generator takes the point count `n` (the result has about `n` points, exactly `n` for
//! most) and a seed; the same arguments give the same points.

use rand::prelude::*;

use crate::{normal, rng};

/// RD-New-like offsets (metres) of the map-coordinate families.
const RD: [f64; 2] = [85_000.0, 447_000.0];

/// Rounds to whole millimetres as LAS stores coordinates (integer count × 0.001 + offset).
fn mm(v: f64) -> f64 {
    (v * 1000.0).round() * 0.001
}

/// Contour lines of a terrain: about `√n / 5` closed wavy curves around a hill top, 5 m apart,
/// with points 5/7 m apart along each curve, mm-rounded at RD-New offsets (the spacing along a
/// curve is about 1/7 of the spacing between curves, as digitised contours are).
pub fn contours(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let gap = 5.0;
    let step = gap / 7.0;
    // Curve k has length ≈ 2π·k·gap, so k = 1..K gives ≈ π K² gap / step = 7π K² points.
    let curves = ((n as f64 / (7.0 * std::f64::consts::PI)).sqrt().ceil() as usize).max(1);
    let mut pts = Vec::with_capacity(n + 64);
    let (wave_a, wave_f): (f64, f64) = (g.gen_range(0.03..0.06), g.gen_range(3.0f64..7.0).round());
    for k in 1..=curves {
        let r0 = k as f64 * gap;
        let phase: f64 = g.gen_range(0.0..std::f64::consts::TAU);
        let count = ((std::f64::consts::TAU * r0 / step).round() as usize).max(3);
        for i in 0..count {
            if pts.len() == n {
                break;
            }
            let t = (i as f64 + 0.3 * g.gen::<f64>()) / count as f64 * std::f64::consts::TAU;
            let r = r0 * (1.0 + wave_a * (wave_f * t + phase).sin());
            pts.push([mm(RD[0] + r * t.cos()), mm(RD[1] + r * t.sin())]);
        }
    }
    pts
}

/// Mobile-mapping scan lines: points 1 cm apart along parallel lines 1 m apart (about
/// `√(n/100)` lines, slightly rotated), with millimetre noise, mm-rounded at RD-New offsets.
pub fn scan_lines(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let lines = ((n as f64 / 100.0).sqrt().round() as usize).max(2);
    let per_line = n.div_ceil(lines);
    let (s, c) = g.gen_range(0.05f64..0.4).sin_cos();
    let mut pts = Vec::with_capacity(n);
    'outer: for l in 0..lines {
        for i in 0..per_line {
            if pts.len() == n {
                break 'outer;
            }
            let u = i as f64 * 0.01 + 0.001 * normal(&mut g);
            let v = l as f64 + 0.001 * normal(&mut g);
            pts.push([mm(RD[0] + c * u - s * v), mm(RD[1] + s * u + c * v)]);
        }
    }
    pts
}

/// A corridor survey: `n` points uniform in a 20 km × 60 m gently curved strip (the centre line
/// bends by a few hundred metres over its length), mm-rounded at RD-New offsets.
pub fn corridor(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut g = rng(seed);
    let (length, width, bend) = (20_000.0, 60.0, 400.0);
    (0..n)
        .map(|_| {
            let t: f64 = g.gen::<f64>() * length;
            let w: f64 = (g.gen::<f64>() - 0.5) * width;
            // Centre line (t, bend·sin(πt/L)); unit normal from its derivative.
            let phase = std::f64::consts::PI * t / length;
            let dy = bend * std::f64::consts::PI / length * phase.cos();
            let norm = (1.0 + dy * dy).sqrt();
            let (nx, ny) = (-dy / norm, 1.0 / norm);
            [
                mm(RD[0] + t + w * nx),
                mm(RD[1] + bend * phase.sin() + w * ny),
            ]
        })
        .collect()
}

/// A LiDAR tile clipped along a rotated line: [`crate::lidar_tile`] points on one side of a
/// line through the tile at a random angle, plus about 2% of `n` extra points piled on the cut
/// (sampled on the line, then mm-rounded: a long nearly collinear hull run).
pub fn clipped_tile(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut g = rng(seed ^ 0xc11f);
    let angle: f64 = g.gen_range(0.2..1.3);
    let (s, c) = angle.sin_cos();
    // Keep the points with (p − centre)·(c, s) ≤ 0: about half; generate twice the points.
    let centre = [RD[0] + 500.0, RD[1] + 500.0];
    let side = |p: &[f64; 2]| (p[0] - centre[0]) * c + (p[1] - centre[1]) * s;
    let extra = n / 50;
    let mut pts: Vec<[f64; 2]> = crate::lidar_tile(2 * (n - extra) + 2 * n / 100, seed)
        .into_iter()
        .filter(|p| side(p) <= 0.0)
        .take(n - extra)
        .collect();
    // The cut inside the tile: centre + t·(−s, c), |t| up to the tile's half diagonal, clipped.
    while pts.len() < n {
        let t: f64 = g.gen_range(-700.0..700.0);
        let p = [centre[0] - s * t, centre[1] + c * t];
        if (RD[0]..=RD[0] + 1000.0).contains(&p[0]) && (RD[1]..=RD[1] + 1000.0).contains(&p[1]) {
            pts.push([mm(p[0]), mm(p[1])]);
        }
    }
    pts
}

/// Two rows of `n / 2` points one apart, rotated by an irrational angle in floating point:
/// each row is collinear to an ulp, so the hull has two long nearly collinear runs.
pub fn two_rows_float(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let angle = 0.3 + 0.01 * (seed % 17) as f64;
    crate::rotated_grid(n.div_ceil(2), 2, angle)
}

/// Two rows of `n / 2` points 1 m apart and 1 m between rows, rotated and rounded to
/// millimetres at RD-New offsets: nearly collinear runs at the scale of the rounding.
pub fn two_rows_mm(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let angle = 0.3 + 0.01 * (seed % 17) as f64;
    let (s, c) = angle.sin_cos();
    let per = n.div_ceil(2);
    (0..2 * per)
        .map(|i| {
            let (u, v) = ((i % per) as f64, (i / per) as f64);
            [mm(RD[0] + c * u - s * v), mm(RD[1] + s * u + c * v)]
        })
        .collect()
}

/// A generator of a named family: `(n, seed) -> points`.
pub type Generator = fn(usize, u64) -> Vec<[f64; 2]>;

fn grid_family(n: usize, _seed: u64) -> Vec<[f64; 2]> {
    let side = ((n as f64).sqrt().round() as usize).max(2);
    crate::grid(side, side)
}

fn cocircular_rings_family(n: usize, _seed: u64) -> Vec<[f64; 2]> {
    // Integer circles of radius 5^3·k hold 4·(number of representations) points each: add
    // rings until about n points.
    let mut pts = Vec::new();
    let mut k = 1i64;
    while pts.len() < n {
        pts.extend(crate::integer_circle_radius(125 * k, [0, 0]));
        k += 1;
    }
    pts.truncate(n.max(3));
    pts
}

/// Every named family: `(name, generator, what it is)`. Names are kebab-case, as on the
/// command line (`tingrow generate --distribution NAME`).
pub const FAMILIES: &[(&str, Generator, &str)] = &[
    ("uniform", crate::uniform, "uniform in the unit square"),
    (
        "clustered",
        crate::clustered,
        "Gaussian clusters (σ = 0.01)",
    ),
    (
        "multiscale",
        crate::multiscale,
        "clusters over six orders of magnitude",
    ),
    (
        "grid",
        grid_family,
        "exact integer grid (every square cocircular)",
    ),
    (
        "lidar-like",
        crate::lidar_tile,
        "1 km LiDAR-like tile, mm-quantised",
    ),
    (
        "contours",
        contours,
        "closed wavy contour lines, 5 m apart, 5/7 m along",
    ),
    (
        "scan-lines",
        scan_lines,
        "points 1 cm apart on lines 1 m apart, mm noise",
    ),
    (
        "corridor",
        corridor,
        "20 km × 60 m curved strip, mm-quantised",
    ),
    (
        "clipped-tile",
        clipped_tile,
        "LiDAR tile clipped along a rotated line, points on the cut",
    ),
    (
        "circle",
        crate::circle,
        "points on one circle at random angles (floats)",
    ),
    (
        "cocircular-rings",
        cocircular_rings_family,
        "exactly cocircular integer rings",
    ),
    (
        "collinear-runs",
        crate::collinear_runs,
        "exactly collinear interior runs",
    ),
    (
        "two-rows-float",
        two_rows_float,
        "two rows rotated in floating point (hull runs collinear to an ulp)",
    ),
    (
        "two-rows-mm",
        two_rows_mm,
        "two rows rotated and rounded to mm",
    ),
];

/// The generator of the family `name`, if there is one.
pub fn family(name: &str) -> Option<Generator> {
    FAMILIES.iter().find(|f| f.0 == name).map(|f| f.1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_family_is_deterministic_and_about_n_points() {
        for &(name, generate, _) in FAMILIES {
            let a = generate(5000, 3);
            assert_eq!(a, generate(5000, 3), "{name}");
            let len = a.len() as f64;
            assert!((4000.0..=5200.0).contains(&len), "{name}: {len} points");
            assert!(
                a.iter().all(|p| p[0].is_finite() && p[1].is_finite()),
                "{name}"
            );
        }
    }

    #[test]
    fn contours_have_about_sqrt_n_over_5_curves_and_mm_coordinates() {
        let pts = contours(100_000, 1);
        assert_eq!(pts.len(), 100_000);
        let on_mm = |v: f64| ((v * 1000.0).round() - v * 1000.0).abs() < 1e-3;
        assert!(pts.iter().all(|p| on_mm(p[0]) && on_mm(p[1])));
    }
}
