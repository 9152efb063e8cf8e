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

/// Checks `mesh` for `points` (whose distinct sorted locations are `distinct`).
pub fn judge(points: &[[f64; 2]], distinct: &[[u64; 2]], mesh: &Mesh) -> Verdict {
    let mut notes = Vec::new();
    let report = match &mesh.vertices {
        None => tingrow::check(points, &mesh.triangles),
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
            tingrow::check(verts, &mesh.triangles)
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
