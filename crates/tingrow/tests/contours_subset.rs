//! Properties of the contour lines and of `check_subset`, on random and degenerate TINs.
//!
//! Contours: every line point is the crossing point of a crossed edge (on the segment, at the
//! right z); every crossed edge of a level gives exactly one point of exactly one line (no
//! branching, nothing missing); open lines end on boundary edges and only there; lines are
//! maximal; the higher ground is on the right. Levels through vertices (integer z) included.
//!
//! check_subset: every subset of a triangulation the engine made passes; a triangle from a
//! different triangulation or a repeated triangle fails, on random and cocircular inputs.

use std::collections::HashMap;

use proptest::prelude::*;
use tingrow::{check_subset, contours, triangulate};

/// Undirected edge -> number of triangles.
fn edge_count(tris: &[u32]) -> HashMap<(u32, u32), u32> {
    let mut m = HashMap::new();
    for t in tris.chunks_exact(3) {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *m.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    m
}

fn check_lines(xy: &[[f64; 2]], z: &[f64], tris: &[u32], levels: &[f64]) {
    let lines = contours(xy, z, tris, levels).expect("contours");
    let edges = edge_count(tris);
    let span = xy
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()))
        .max(1.0);
    for &level in levels {
        // The crossed edges, by the rule: one end below (z < L), the other at or above.
        let crossed: Vec<(u32, u32)> = edges
            .keys()
            .copied()
            .filter(|&(a, b)| (z[a as usize] < level) != (z[b as usize] < level))
            .collect();
        let mine: Vec<&tingrow::ContourLine> = lines.iter().filter(|l| l.level == level).collect();
        // Each point on some crossed edge, at the level.
        let on_edge = |p: [f64; 2]| -> Option<(u32, u32)> {
            crossed.iter().copied().find(|&(a, b)| {
                let (pa, pb) = (xy[a as usize], xy[b as usize]);
                let (za, zb) = (z[a as usize], z[b as usize]);
                let d = [pb[0] - pa[0], pb[1] - pa[1]];
                let len2 = d[0] * d[0] + d[1] * d[1];
                let t = ((p[0] - pa[0]) * d[0] + (p[1] - pa[1]) * d[1]) / len2;
                let q = [pa[0] + t * d[0], pa[1] + t * d[1]];
                let off = (q[0] - p[0]).hypot(q[1] - p[1]);
                (-1e-12..=1.0 + 1e-12).contains(&t)
                    && off <= 1e-12 * span
                    && (za + t * (zb - za) - level).abs() <= 1e-9 * (za.abs() + zb.abs() + 1.0)
            })
        };
        for l in &mine {
            assert!(l.points.len() >= 2);
            for &p in &l.points {
                assert!(
                    on_edge(p).is_some(),
                    "level {level}: point {p:?} is on no crossed edge"
                );
            }
            // Higher ground on the right: the upper end of the edge a segment starts from
            // lies right of it.
            let n = l.points.len();
            for i in 0..if l.closed { n } else { n - 1 } {
                let (p, q) = (l.points[i], l.points[(i + 1) % n]);
                let (a, b) = on_edge(p).expect("on an edge");
                let up = if z[a as usize] >= level { a } else { b };
                let u = xy[up as usize];
                if u != p && u != q {
                    let o = (q[0] - p[0]) * (u[1] - p[1]) - (q[1] - p[1]) * (u[0] - p[0]);
                    assert!(
                        o <= 1e-9 * span * span,
                        "level {level}: higher ground on the left"
                    );
                }
            }
            // Open lines end on boundary edges (one triangle).
            if !l.closed {
                for end in [l.points[0], *l.points.last().expect("points")] {
                    let e = on_edge(end).expect("on an edge");
                    let boundary_here = crossed.iter().any(|&(a, b)| {
                        edges[&(a, b)] == 1 && {
                            let (pa, pb) = (xy[a as usize], xy[b as usize]);
                            let cross = (pb[0] - pa[0]) * (end[1] - pa[1])
                                - (pb[1] - pa[1]) * (end[0] - pa[0]);
                            cross.abs() <= 1e-12 * span * span
                        }
                    });
                    assert!(
                        boundary_here || edges[&e] == 1,
                        "level {level}: an open line ends inside the mesh"
                    );
                }
            }
        }
        // Without vertices on the level every crossed edge is one point of one line.
        if !z.contains(&level) {
            let points: usize = mine.iter().map(|l| l.points.len()).sum();
            assert_eq!(
                points,
                crossed.len(),
                "level {level}: points vs crossed edges"
            );
        }
    }
}

fn terrain(xy: &[[f64; 2]], integer: bool) -> Vec<f64> {
    xy.iter()
        .map(|p| {
            let v = 3.0 * (p[0] * 7.0).sin() + 2.0 * (p[1] * 5.0).cos() + p[0] * p[1];
            if integer {
                v.round()
            } else {
                v
            }
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn contour_lines_follow_the_crossed_edges(n in 20usize..400, seed in 0u64..1000, integer in any::<bool>(), trim in 0u32..3) {
        let xy = tingrow_gen::uniform(n, seed);
        let z = terrain(&xy, integer);
        let tri = triangulate(&xy).expect("triangulation");
        // Optionally drop some triangles (a trimmed TIN with holes).
        let tris: Vec<u32> = tri
            .triangles
            .chunks_exact(3)
            .enumerate()
            .filter(|(i, _)| trim == 0 || (i % 7) as u32 != trim)
            .flat_map(|(_, t)| t.iter().copied())
            .collect();
        let levels: Vec<f64> = (-6..=6).map(|k| k as f64 * 0.75).collect();
        check_lines(&xy, &z, &tris, &levels);
        // Lines are maximal: no open line ends where another starts (except at a vertex on
        // the level, where two lines may touch across a hole of a trimmed TIN).
        let lines = contours(&xy, &z, &tris, &levels).expect("contours");
        for a in lines.iter().filter(|l| !l.closed) {
            for b in lines.iter().filter(|l| !l.closed && l.level == a.level) {
                let at_vertex = a.points.last().is_some_and(|p| xy.contains(p));
                if !std::ptr::eq(a, b) && !at_vertex {
                    prop_assert!(a.points.last() != b.points.first(), "two open lines could be joined");
                }
            }
        }
    }

    #[test]
    fn every_subset_of_the_triangulation_passes(n in 3usize..300, seed in 0u64..1000, keep in 1u32..5, grid in any::<bool>()) {
        let xy = if grid {
            tingrow_gen::grid(3 + n % 12, 3 + (n / 12) % 9)
        } else {
            tingrow_gen::uniform(n, seed)
        };
        let tri = triangulate(&xy).expect("triangulation");
        let all: Vec<[u32; 3]> = tri.triangle_iter().collect();
        let subset: Vec<[u32; 3]> = all.iter().copied().enumerate().filter(|(i, _)| (*i as u32 + seed as u32) % keep == 0).map(|(_, t)| t).collect();
        let report = check_subset(&xy, &subset);
        prop_assert!(report.is_valid(), "{report}");
        prop_assert!(check_subset(&xy, &all).is_valid());
        // Flip one interior edge: the two new triangles are not both Delaunay (on a grid
        // exactly one diagonal is perturbed-Delaunay, elsewhere neither is, generically).
        if let Some((t, k)) = (0..all.len()).flat_map(|t| (0..3).map(move |k| (t, k))).find(|&(t, k)| tri.halfedges[3 * t + k] != tingrow::NONE) {
            let e = 3 * t + k;
            let twin = tri.halfedges[e] as usize;
            let (a, b) = (tri.triangles[e], tri.triangles[3 * t + (k + 1) % 3]);
            let c = tri.triangles[3 * t + (k + 2) % 3];
            let d = tri.triangles[3 * (twin / 3) + (twin % 3 + 2) % 3];
            let xyf = |i: u32| xy[i as usize];
            let o = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
            // The flip is a triangulation only if the quad is convex.
            if o(xyf(c), xyf(d), xyf(b)) > 0.0 && o(xyf(d), xyf(c), xyf(a)) > 0.0 {
                let flipped = [[c, d, b], [d, c, a]];
                prop_assert!(!check_subset(&xy, &flipped).is_valid(), "a flipped edge passed");
            }
        }
        // A repeated triangle fails.
        let twice = [all[0], [all[0][1], all[0][2], all[0][0]]];
        prop_assert!(!check_subset(&xy, &twice).is_valid());
    }
}

#[test]
fn cocircular_points_pass_only_with_the_engines_diagonals() {
    for k in [1u32, 2, 3] {
        let xy = tingrow_gen::integer_circle(k, true);
        let tri = triangulate(&xy).expect("triangulation");
        let all: Vec<[u32; 3]> = tri.triangle_iter().collect();
        assert!(check_subset(&xy, &all).is_valid());
        // Any triangle of three circle points not in the triangulation fails.
        let have: std::collections::HashSet<[u32; 3]> = all
            .iter()
            .map(|t| {
                let mut s = *t;
                s.sort();
                s
            })
            .collect();
        let n = xy.len() as u32;
        let mut tried = 0;
        for a in 0..n.min(12) {
            for b in a + 1..n.min(12) {
                for c in b + 1..n.min(12) {
                    if have.contains(&[a, b, c]) {
                        continue;
                    }
                    let (pa, pb, pc) = (xy[a as usize], xy[b as usize], xy[c as usize]);
                    let o = (pb[0] - pa[0]) * (pc[1] - pa[1]) - (pb[1] - pa[1]) * (pc[0] - pa[0]);
                    if o == 0.0 {
                        continue;
                    }
                    let t = if o > 0.0 { [a, b, c] } else { [a, c, b] };
                    assert!(
                        !check_subset(&xy, &[t]).is_valid(),
                        "{t:?} is not the engine's"
                    );
                    tried += 1;
                }
            }
        }
        assert!(tried > 0);
    }
}
