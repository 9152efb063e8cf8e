//! Shared helpers of the integration tests: generators and the spade oracle.
#![allow(dead_code)]

use rand::prelude::*;
use spade::{DelaunayTriangulation, Point2, Triangulation as _};
use std::collections::BTreeSet;
use tingrow::{check_flat, Algorithm, Triangulation};

pub type Tri = [[u64; 2]; 3];

/// A triangle as a rotation-normalised triple of coordinate bit patterns (order independent).
pub fn coord_triangles(points: &[[f64; 2]], triangles: &[u32]) -> BTreeSet<Tri> {
    triangles
        .chunks_exact(3)
        .map(|t| {
            let mut v: Vec<[u64; 2]> = t.iter().map(|&i| [points[i as usize][0].to_bits(), points[i as usize][1].to_bits()]).collect();
            // Rotate so the smallest comes first; keeps orientation.
            let m = (0..3).min_by_key(|&k| v[k]).unwrap();
            v.rotate_left(m);
            [v[0], v[1], v[2]]
        })
        .collect()
}

/// Spade's Delaunay triangle set of `points` (general position only: spade breaks ties its own way).
pub fn spade_triangles(points: &[[f64; 2]]) -> BTreeSet<Tri> {
    let pts: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    let dt: DelaunayTriangulation<Point2<f64>> = DelaunayTriangulation::bulk_load(pts).unwrap();
    let mut out = BTreeSet::new();
    for face in dt.inner_faces() {
        let vs = face.vertices();
        let mut v: Vec<[u64; 2]> = vs.iter().map(|h| {
            let p = h.position();
            [p.x.to_bits(), p.y.to_bits()]
        }).collect();
        let m = (0..3).min_by_key(|&k| v[k]).unwrap();
        v.rotate_left(m);
        out.insert([v[0], v[1], v[2]]);
    }
    out
}

/// Triangulates and asserts the exact validator passes; returns the result.
pub fn valid(points: &[[f64; 2]], algorithm: Algorithm) -> Triangulation {
    let tri = Triangulation::builder().algorithm(algorithm).build(points).unwrap_or_else(|e| panic!("{algorithm}: {e}"));
    let report = check_flat(points, &tri.triangles);
    assert!(report.is_valid(), "{algorithm} on {} points: {report}", points.len());
    assert_halfedges_consistent(&tri);
    tri
}

/// The half-edge array is the twin relation of the triangle array.
pub fn assert_halfedges_consistent(tri: &Triangulation) {
    assert_eq!(tri.halfedges.len(), tri.triangles.len());
    let mut hull_edges = 0;
    for e in 0..tri.halfedges.len() as u32 {
        let f = tri.halfedges[e as usize];
        if f == tingrow::NONE {
            hull_edges += 1;
            continue;
        }
        assert_eq!(tri.halfedges[f as usize], e, "twin of twin");
        let (a, b) = (tri.triangles[e as usize], tri.triangles[Triangulation::next_halfedge(e) as usize]);
        let (c, d) = (tri.triangles[f as usize], tri.triangles[Triangulation::next_halfedge(f) as usize]);
        assert_eq!((a, b), (d, c), "twins run opposite ways");
    }
    assert_eq!(hull_edges, tri.hull.len(), "one hull half-edge per hull vertex");
}

pub fn uniform(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n).map(|_| [rng.gen::<f64>(), rng.gen::<f64>()]).collect()
}
