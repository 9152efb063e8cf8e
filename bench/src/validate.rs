//! Validity of each engine's output, judged by tingrow's exact validator (`tingrow::check`).
//!
//! A mesh that indexes the input is checked against the input. A mesh with its own vertex
//! table (spade, CGAL) is checked against that table, and the table must be exactly the set of
//! distinct input points. This module only judges; it never repairs a mesh.

use std::collections::BTreeMap;

use crate::points::Mesh;

/// The distinct input locations, sorted by the bits of (x, y).
pub fn distinct_sorted(points: &[[f64; 2]]) -> Vec<[u64; 2]> {
    let mut keys: Vec<[u64; 2]> = points.iter().map(|p| key(*p)).collect();
    keys.sort_unstable();
    keys.dedup();
    keys
}

fn key(p: [f64; 2]) -> [u64; 2] {
    // +0.0 and -0.0 are the same location.
    let norm = |v: f64| if v == 0.0 { 0u64 } else { v.to_bits() };
    [norm(p[0]), norm(p[1])]
}

/// The verdict on one mesh.
#[derive(Clone, Debug)]
pub struct Verdict {
    /// True for a valid Delaunay triangulation of the distinct input points.
    pub valid: bool,
    /// One-line summary for the table.
    pub summary: String,
}

/// The same mesh with its vertices renumbered in Morton (Z) order of their locations and its
/// triangles sorted by first vertex: validity does not depend on numbering, and the
/// validator's edge look-ups stay in cache this way (on a randomly numbered 4M-point mesh they
/// take minutes; see the report).
fn spatially_numbered(
    points: &[[f64; 2]],
    triangles: &[[u32; 3]],
) -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let spread = |k: usize| if hi[k] > lo[k] { hi[k] - lo[k] } else { 1.0 };
    let spread = spread(0).max(spread(1));
    let spread_bits = |v: f64, k: usize| -> u64 {
        let q = ((v - lo[k]) / spread * (u32::MAX as f64)).clamp(0.0, u32::MAX as f64) as u64;
        // Spread the 32 bits of q over the even bit positions of a u64.
        let mut x = q & 0xffff_ffff;
        x = (x | (x << 16)) & 0x0000_ffff_0000_ffff;
        x = (x | (x << 8)) & 0x00ff_00ff_00ff_00ff;
        x = (x | (x << 4)) & 0x0f0f_0f0f_0f0f_0f0f;
        x = (x | (x << 2)) & 0x3333_3333_3333_3333;
        (x | (x << 1)) & 0x5555_5555_5555_5555
    };
    let mut order: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| (spread_bits(p[0], 0) | (spread_bits(p[1], 1) << 1), i as u32))
        .collect();
    order.sort_unstable();
    let mut new_of = vec![0u32; points.len()];
    for (new, &(_, old)) in order.iter().enumerate() {
        new_of[old as usize] = new as u32;
    }
    let pts = order.iter().map(|&(_, old)| points[old as usize]).collect();
    let mut tris: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| {
            t.map(|v| {
                if (v as usize) < new_of.len() {
                    new_of[v as usize]
                } else {
                    v
                }
            })
        })
        .collect();
    tris.sort_unstable_by_key(|t| t[0]);
    (pts, tris)
}

/// Checks `mesh` for `points` (whose distinct sorted locations are `distinct`).
pub fn judge(points: &[[f64; 2]], distinct: &[[u64; 2]], mesh: &Mesh) -> Verdict {
    let mut notes = Vec::new();
    let check = |pts: &[[f64; 2]], tris: &[[u32; 3]]| {
        let (pts, tris) = spatially_numbered(pts, tris);
        tingrow::check(&pts, &tris)
    };
    let report = match &mesh.vertices {
        None => check(points, &mesh.triangles),
        Some(verts) => {
            let mut own: Vec<[u64; 2]> = verts.iter().map(|p| key(*p)).collect();
            own.sort_unstable();
            let had = own.len();
            own.dedup();
            if had != own.len() || own != distinct {
                notes.push(format!(
                    "vertex table ({had} vertices) is not the {} distinct input points",
                    distinct.len()
                ));
            }
            check(verts, &mesh.triangles)
        }
    };
    if report.problem_count > 0 {
        let mut kinds: BTreeMap<String, usize> = BTreeMap::new();
        for p in &report.problems {
            let name: String = format!("{p:?}")
                .chars()
                .take_while(|c| c.is_alphanumeric())
                .collect();
            *kinds.entry(name).or_default() += 1;
        }
        let listed: Vec<String> = kinds.keys().map(|k| kind_label(k).to_string()).collect();
        notes.push(format!(
            "{} problems ({})",
            report.problem_count,
            listed.join(", ")
        ));
    }
    if notes.is_empty() {
        Verdict {
            valid: true,
            summary: "valid".into(),
        }
    } else {
        Verdict {
            valid: false,
            summary: format!("**invalid**: {}", notes.join("; ")),
        }
    }
}

/// Readable names of the validator's problem kinds.
fn kind_label(variant: &str) -> &str {
    match variant {
        "IndexOutOfRange" => "index out of range",
        "NonFinitePoint" => "non-finite point",
        "Clockwise" => "clockwise triangle",
        "Degenerate" => "zero-area triangle",
        "RepeatedEdge" => "repeated edge",
        "SharedLocation" => "two vertices at one location",
        "MissingPoint" => "point missing",
        "NotHullEdge" => "boundary edge inside the hull",
        "MissingHullEdge" => "hull edge missing",
        "TriangleCount" => "wrong triangle count",
        "NotDelaunay" => "not Delaunay",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn judges_a_good_and_a_flipped_square() {
        let pts = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.1]];
        let distinct = distinct_sorted(&pts);
        // The Delaunay diagonal of this quad is 0-2 (2 lies inside the circle of 0, 1, 3).
        let good = Mesh {
            vertices: None,
            triangles: vec![[0, 1, 2], [0, 2, 3]],
        };
        let flipped = Mesh {
            vertices: None,
            triangles: vec![[0, 1, 3], [1, 2, 3]],
        };
        assert!(judge(&pts, &distinct, &good).valid);
        let v = judge(&pts, &distinct, &flipped);
        assert!(
            !v.valid && v.summary.contains("not Delaunay"),
            "{}",
            v.summary
        );
    }

    #[test]
    fn renumbering_keeps_the_verdict() {
        let pts = tingrow_gen::uniform(3000, 9);
        let distinct = distinct_sorted(&pts);
        let tri = tingrow::triangulate(&pts).unwrap();
        let mut mesh = Mesh {
            vertices: None,
            triangles: tri.triangle_iter().collect(),
        };
        assert!(judge(&pts, &distinct, &mesh).valid);
        // Reversing one triangle makes it clockwise (and its edges unpaired).
        mesh.triangles[1234].swap(1, 2);
        let v = judge(&pts, &distinct, &mesh);
        assert!(!v.valid && v.summary.contains("clockwise"), "{}", v.summary);
        // Dropping a triangle leaves a hole.
        mesh.triangles[1234].swap(1, 2);
        mesh.triangles.remove(77);
        assert!(!judge(&pts, &distinct, &mesh).valid);
    }

    #[test]
    fn own_vertex_table_must_be_the_distinct_input() {
        let pts = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [0.0, 1.1], [0.0, 0.0]];
        let distinct = distinct_sorted(&pts);
        assert_eq!(distinct.len(), 4);
        let table = vec![[2.0, 1.0], [0.0, 0.0], [2.0, 0.0], [0.0, 1.1]];
        let ok = Mesh {
            vertices: Some(table.clone()),
            triangles: vec![[1, 2, 0], [1, 0, 3]],
        };
        assert!(judge(&pts, &distinct, &ok).valid);
        let short = Mesh {
            vertices: Some(table[..3].to_vec()),
            triangles: vec![[1, 2, 0]],
        };
        let v = judge(&pts, &distinct, &short);
        assert!(
            !v.valid && v.summary.contains("distinct input points"),
            "{}",
            v.summary
        );
    }
}
