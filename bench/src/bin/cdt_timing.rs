//! Times constrained Delaunay triangulations: a LiDAR-like tile plus a street grid of
//! breaklines (50 + 50 lines with a vertex every metre: 100k segments, shared vertices at the
//! crossings), tingrow against spade's `ConstrainedDelaunayTriangulation::bulk_load_cdt`, and
//! both against their unconstrained runs; medians of interleaved rounds. Validates tingrow's
//! result exactly and compares the triangle counts.
//! `cargo run --release -p tingrow-bench --bin cdt_timing -- 1000000 5` (not in the examples of
//! `tingrow`: those are built with the self-check feature, which validates every result).
use std::collections::HashMap;
use std::time::Instant;

use spade::{ConstrainedDelaunayTriangulation, DelaunayTriangulation, Point2, Triangulation as _};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args
        .next()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let rounds: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(5);
    let mut pts = tingrow_gen::lidar_tile(n, 1);
    let (ox, oy) = (85_000.0, 447_000.0);
    let mut at: HashMap<(u64, u64), u32> = HashMap::new();
    for (i, p) in pts.iter().enumerate() {
        at.entry((p[0].to_bits(), p[1].to_bits()))
            .or_insert(i as u32);
    }
    let mut vertex = |p: [f64; 2], pts: &mut Vec<[f64; 2]>| {
        *at.entry((p[0].to_bits(), p[1].to_bits()))
            .or_insert_with(|| {
                pts.push(p);
                (pts.len() - 1) as u32
            })
    };
    let mut segs: Vec<[u32; 2]> = Vec::new();
    for j in 0..50 {
        let c = 10.0 + 20.0 * j as f64;
        for horizontal in [true, false] {
            let mut prev = None;
            for i in 0..=1000 {
                let p = if horizontal {
                    [ox + i as f64, oy + c]
                } else {
                    [ox + c, oy + i as f64]
                };
                let v = vertex(p, &mut pts);
                if let Some(u) = prev {
                    segs.push([u, v]);
                }
                prev = Some(v);
            }
        }
    }
    println!("{} points, {} segments", pts.len(), segs.len());
    let cdt = tingrow::Triangulation::builder()
        .constraints(&segs)
        .build(&pts)
        .unwrap();
    let report = tingrow::check_constrained_flat(&pts, &cdt.triangles, &segs);
    assert!(report.is_valid(), "{report}");
    let mut times: [Vec<f64>; 4] = Default::default();
    let mut spade_triangles = 0;
    for _ in 0..rounds {
        let t = Instant::now();
        let plain = tingrow::triangulate(&pts).unwrap();
        times[0].push(t.elapsed().as_secs_f64());
        drop(plain);
        let t = Instant::now();
        let tri = tingrow::Triangulation::builder()
            .constraints(&segs)
            .build(&pts)
            .unwrap();
        times[1].push(t.elapsed().as_secs_f64());
        drop(tri);
        let v: Vec<Point2<f64>> = pts.iter().map(|p| Point2::new(p[0], p[1])).collect();
        let t = Instant::now();
        let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load(v.clone()).unwrap();
        times[2].push(t.elapsed().as_secs_f64());
        drop(dt);
        let e: Vec<[usize; 2]> = segs
            .iter()
            .map(|s| [s[0] as usize, s[1] as usize])
            .collect();
        let t = Instant::now();
        let c = ConstrainedDelaunayTriangulation::<Point2<f64>>::bulk_load_cdt(v, e).unwrap();
        times[3].push(t.elapsed().as_secs_f64());
        spade_triangles = c.num_inner_faces();
    }
    let med = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let [a, b, c, d] = times.map(|mut v| med(&mut v));
    println!(
        "tingrow plain {a:.3} s, constrained {b:.3} s (+{:.3} s for the segments)",
        b - a
    );
    println!(
        "spade   plain {c:.3} s, constrained {d:.3} s (+{:.3} s)",
        d - c
    );
    println!("tingrow/spade constrained: {:.2}", b / d);
    println!(
        "triangles: tingrow {}, spade {}",
        cdt.num_triangles(),
        spade_triangles
    );
}
