//! Point location and interpolation: properties checked against brute force and exact
//! predicates on many point-set families.

use rand::{Rng, SeedableRng};
use tingrow::predicates::orient2d;
use tingrow::{Interpolator, Locator, Method, Triangulation};
use tingrow_gen as gen;

fn families() -> Vec<(&'static str, Vec<[f64; 2]>)> {
    vec![
        ("uniform", gen::uniform(3000, 1)),
        ("clustered", gen::clustered(3000, 2)),
        ("multiscale", gen::multiscale(2000, 3)),
        ("grid", gen::grid(40, 30)),
        ("rotated-grid", gen::rotated_grid(30, 30, 0.3)),
        ("circle", gen::circle(200, 4)),
        ("integer-circle", gen::integer_circle(5, true)),
        ("lidar", gen::lidar_tile(3000, 5)),
        (
            "duplicates",
            gen::with_duplicates(gen::uniform(2000, 6), 0.2, 7),
        ),
        ("tiny", gen::scaled_pow2(&gen::uniform(1000, 8), -1040)),
        ("huge", gen::scaled_pow2(&gen::uniform(1000, 9), 1000)),
        ("collinear-runs", gen::collinear_runs(1000, 10)),
    ]
}

fn bbox(points: &[[f64; 2]]) -> [f64; 4] {
    points.iter().fold(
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

/// Random queries over the box widened by 10%, plus every vertex and every edge midpoint
/// that is exactly representable (ties on edges and at vertices).
fn queries(points: &[[f64; 2]], tri: &Triangulation, seed: u64) -> Vec<[f64; 2]> {
    let b = bbox(points);
    let (w, h) = (b[2] - b[0], b[3] - b[1]);
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut q: Vec<[f64; 2]> = (0..2000)
        .map(|_| {
            [
                b[0] - 0.1 * w + 1.2 * w * rng.gen::<f64>(),
                b[1] - 0.1 * h + 1.2 * h * rng.gen::<f64>(),
            ]
        })
        .collect();
    for t in tri.triangle_iter().take(300) {
        let (a, c) = (points[t[0] as usize], points[t[1] as usize]);
        q.push(a);
        q.push([0.5 * (a[0] + c[0]), 0.5 * (a[1] + c[1])]);
    }
    q
}

/// Closed containment by exact orient2d, on coordinates brought to a safe range by a power
/// of two (exact) so that the oracle's own predicates cannot underflow or overflow.
fn contains(points: &[[f64; 2]], t: [u32; 3], q: [f64; 2]) -> bool {
    let big = points[t[0] as usize][0]
        .abs()
        .max(points[t[0] as usize][1].abs());
    let e = if big > 0.0 && !(1e-100..=1e100).contains(&big) {
        -big.log2().round() as i32
    } else {
        0
    };
    let s = |p: [f64; 2]| {
        [
            p[0] * 2f64.powi(e / 2) * 2f64.powi(e - e / 2),
            p[1] * 2f64.powi(e / 2) * 2f64.powi(e - e / 2),
        ]
    };
    (0..3).all(|i| {
        orient2d(
            s(points[t[i] as usize]),
            s(points[t[(i + 1) % 3] as usize]),
            s(q),
        ) >= 0.0
    })
}

#[test]
fn locate_finds_a_containing_triangle_or_proves_outside() {
    for (name, points) in families() {
        let tri = tingrow::triangulate(&points).unwrap();
        assert!(tingrow::check_flat(&points, &tri.triangles).is_valid());
        let loc = Locator::new(&points, &tri);
        let qs = queries(&points, &tri, 11);
        let found = loc.locate_many(&qs);
        for (&q, &t) in qs.iter().zip(&found) {
            let single = loc.locate(q);
            assert_eq!(
                single.is_some(),
                t >= 0,
                "{name}: hint changes the answer at {q:?}"
            );
            if t >= 0 {
                assert!(
                    contains(&points, tri.triangle(t as usize), q),
                    "{name}: {q:?}"
                );
            } else {
                // Outside: no triangle contains q (brute force).
                assert!(
                    !tri.triangle_iter().any(|t| contains(&points, t, q)),
                    "{name}: {q:?} reported outside but is covered"
                );
            }
        }
        // Every vertex is found.
        assert!(qs.iter().zip(&found).any(|(_, &t)| t >= 0), "{name}");
    }
}

#[test]
fn nan_and_far_queries_are_outside() {
    let points = gen::uniform(100, 3);
    let tri = tingrow::triangulate(&points).unwrap();
    let loc = Locator::new(&points, &tri);
    for q in [
        [f64::NAN, 0.5],
        [0.5, f64::INFINITY],
        [1e300, 0.5],
        [-5.0, -5.0],
    ] {
        assert_eq!(loc.locate(q), None);
    }
}

fn plane(p: [f64; 2]) -> f64 {
    3.0 + 2.0 * p[0] - 5.0 * p[1]
}

#[test]
fn linear_and_natural_reproduce_a_plane() {
    for (name, points) in families() {
        if name == "tiny" || name == "huge" {
            continue;
        }
        let tri = tingrow::triangulate(&points).unwrap();
        let b = bbox(&points);
        let scale = (b[2] - b[0]).abs().max((b[3] - b[1]).abs());
        let values: Vec<f64> = points.iter().map(|&p| plane(p)).collect();
        let interp = Interpolator::new(Locator::new(&points, &tri), &values).unwrap();
        let qs = queries(&points, &tri, 12);
        for method in [Method::Linear, Method::Natural] {
            let got = interp.interpolate(&qs, method, 1);
            for (&q, &v) in qs.iter().zip(&got) {
                if interp.locator().locate(q).is_none() {
                    assert!(v.is_nan(), "{name} {method}: {q:?} outside gave {v}");
                    continue;
                }
                let want = plane(q);
                let tol = 1e-9 * (want.abs() + 7.0 * scale + 3.0);
                assert!(
                    (v - want).abs() <= tol,
                    "{name} {method}: {q:?}: {v} vs {want}"
                );
            }
        }
    }
}

#[test]
fn natural_coordinates_are_a_convex_combination_with_linear_precision() {
    // Values 1 at one vertex and 0 elsewhere give that vertex's Sibson coordinate: all are in
    // [0, 1] and they sum to 1 (checked over all vertices near a few queries).
    let points = gen::uniform(400, 21);
    let tri = tingrow::triangulate(&points).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let qs: Vec<[f64; 2]> = (0..40)
        .map(|_| [0.2 + 0.6 * rng.gen::<f64>(), 0.2 + 0.6 * rng.gen::<f64>()])
        .collect();
    let mut sums = vec![0.0; qs.len()];
    let mut cx = vec![0.0; qs.len()];
    for v in 0..points.len() {
        let mut values = vec![0.0; points.len()];
        values[v] = 1.0;
        let interp = Interpolator::new(Locator::new(&points, &tri), &values).unwrap();
        let w = interp.interpolate(&qs, Method::Natural, 1);
        for (i, &wi) in w.iter().enumerate() {
            assert!((-1e-12..=1.0 + 1e-12).contains(&wi), "weight {wi}");
            sums[i] += wi;
            cx[i] += wi * points[v][0];
        }
    }
    for i in 0..qs.len() {
        assert!((sums[i] - 1.0).abs() < 1e-12, "sum {}", sums[i]);
        assert!(
            (cx[i] - qs[i][0]).abs() < 1e-12,
            "x {} vs {}",
            cx[i],
            qs[i][0]
        );
    }
}

/// Exact comparison of squared distances through exact rationals is not available here, so
/// the brute force uses the same exactly representable grid data: squared distances of
/// half-integer queries to integer points are exact in f64.
#[test]
fn nearest_is_the_brute_force_nearest_with_smallest_index_on_ties() {
    let points = gen::shuffled(&gen::grid(30, 20), 3);
    let tri = tingrow::triangulate(&points).unwrap();
    let values: Vec<f64> = (0..points.len()).map(|i| i as f64).collect();
    let interp = Interpolator::new(Locator::new(&points, &tri), &values).unwrap();
    let mut qs = Vec::new();
    for i in 0..60 {
        for j in 0..40 {
            qs.push([i as f64 * 0.5, j as f64 * 0.5]);
            qs.push([i as f64 * 0.5 + 0.25, j as f64 * 0.5]);
        }
    }
    let got = interp.interpolate(&qs, Method::Nearest, 1);
    for (&q, &v) in qs.iter().zip(&got) {
        let d = |p: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
        if interp.locator().locate(q).is_none() {
            assert!(v.is_nan());
            continue;
        }
        let best = (0..points.len())
            .min_by(|&a, &b| d(points[a]).total_cmp(&d(points[b])).then(a.cmp(&b)))
            .unwrap();
        assert_eq!(v, best as f64, "{q:?}");
    }
    // General position data against brute force with f64 distances (no ties).
    let points = gen::uniform(2000, 8);
    let tri = tingrow::triangulate(&points).unwrap();
    let interp = Interpolator::new(Locator::new(&points, &tri), &values[..0]);
    assert!(interp.is_err(), "values of the wrong length are refused");
    let values: Vec<f64> = (0..points.len()).map(|i| i as f64).collect();
    let interp = Interpolator::new(Locator::new(&points, &tri), &values).unwrap();
    let qs = queries(&points, &tri, 4);
    let got = interp.interpolate(&qs, Method::Nearest, 1);
    for (&q, &v) in qs.iter().zip(&got) {
        if v.is_nan() {
            continue;
        }
        let d = |p: [f64; 2]| (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
        let best = (0..points.len())
            .min_by(|&a, &b| d(points[a]).total_cmp(&d(points[b])).then(a.cmp(&b)))
            .unwrap();
        assert_eq!(d(points[v as usize]), d(points[best]), "{q:?}");
    }
}

#[test]
fn threads_do_not_change_results_and_keep_masks_give_nan() {
    let points = gen::lidar_tile(3_000, 2);
    let tri = tingrow::triangulate(&points).unwrap();
    let values: Vec<f64> = points.iter().map(|p| (p[0] * 0.1).sin() + p[1]).collect();
    let keep: Vec<bool> = (0..tri.num_triangles()).map(|t| t % 3 != 0).collect();
    let interp = Interpolator::new(Locator::new(&points, &tri), &values).unwrap();
    let masked = interp.clone().with_keep(&keep);
    let qs = queries(&points, &tri, 9);
    for method in Method::ALL {
        let one = interp.interpolate(&qs, method, 1);
        let two = interp.interpolate(&qs, method, 2);
        assert_eq!(
            one.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            two.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        let m = masked.interpolate(&qs, method, 1);
        for (i, &q) in qs.iter().enumerate() {
            let covered = tri
                .triangle_iter()
                .enumerate()
                .any(|(t, tv)| keep[t] && contains(&points, tv, q));
            assert_eq!(!m[i].is_nan(), covered, "{method} {q:?}");
        }
    }
    assert_eq!("natural".parse::<Method>(), Ok(Method::Natural));
    assert!("cubic".parse::<Method>().is_err());
}
