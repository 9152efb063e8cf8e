//! The half-edge layout every engine writes, and the one place twins are matched by directed
//! edge.
//!
//! Half-edge `e` belongs to triangle `e / 3` and runs from `triangles[e]` to
//! `triangles[next_halfedge(e)]`; its twin runs the other way in the neighbouring triangle, or
//! is [`NONE`] on the hull (Delaunator's layout, counter-clockwise in y-up coordinates).
//! Twins that are not known from the construction are found by meeting directed edges on a
//! `u64` key ([`TwinMap`]).

use rustc_hash::{FxHashMap, FxHashSet};

use crate::error::Invariant;

/// Sentinel in [`crate::Triangulation::halfedges`] for a hull half-edge (no twin): `u32::MAX`.
/// Also "no point / no triangle / no cell" inside the engines.
pub const NONE: u32 = u32::MAX;

/// The next half-edge in the same triangle (counter-clockwise).
#[inline(always)]
pub(crate) fn next_halfedge(e: u32) -> u32 {
    if e % 3 == 2 {
        e - 2
    } else {
        e + 1
    }
}

/// The previous half-edge in the same triangle.
#[inline(always)]
pub(crate) fn prev_halfedge(e: u32) -> u32 {
    if e % 3 == 0 {
        e + 2
    } else {
        e - 1
    }
}

/// The quad around half-edge `e` (a → b in triangle (a, b, c)): `[a, b, c, d]` with `d` the
/// third vertex of the twin's triangle (b, a, d); `None` on the hull.
#[inline]
pub(crate) fn quad(triangles: &[u32], halfedges: &[u32], e: u32) -> Option<[u32; 4]> {
    let f = halfedges[e as usize];
    if f == NONE {
        return None;
    }
    Some([
        triangles[e as usize],
        triangles[next_halfedge(e) as usize],
        triangles[prev_halfedge(e) as usize],
        triangles[prev_halfedge(f) as usize],
    ])
}

/// Flips the interior edge `e` (a → b in triangle (a, b, c); its twin b → a in (b, a, d)) to
/// the diagonal c–d: triangle (a, d, c) in `e`'s slots, (d, b, c) in its twin's, every twin
/// kept consistent. The caller has decided the flip (the quad a, d, b, c must be convex).
/// Afterwards the four outer edges are a → d at `t`, c → a at `t + 2`, d → b at `u` and
/// b → c at `u + 1`, where `t`, `u` are the first slots of the two triangles (returned); the
/// diagonal is d → c at `t + 1` and c → d at `u + 2`.
pub(crate) fn flip(triangles: &mut [u32], halfedges: &mut [u32], e: u32) -> (u32, u32) {
    let f = halfedges[e as usize];
    debug_assert!(f != NONE);
    let (e1, e2) = (next_halfedge(e), prev_halfedge(e));
    let (f1, f2) = (next_halfedge(f), prev_halfedge(f));
    let (a, b, c) = (
        triangles[e as usize],
        triangles[e1 as usize],
        triangles[e2 as usize],
    );
    let d = triangles[f2 as usize];
    let (t, u) = (e - e % 3, f - f % 3);
    let (out_ad, out_db, out_bc, out_ca) = (
        halfedges[f1 as usize],
        halfedges[f2 as usize],
        halfedges[e1 as usize],
        halfedges[e2 as usize],
    );
    triangles[t as usize..t as usize + 3].copy_from_slice(&[a, d, c]);
    triangles[u as usize..u as usize + 3].copy_from_slice(&[d, b, c]);
    let mut set = |h: u32, twin: u32| {
        halfedges[h as usize] = twin;
        if twin != NONE {
            halfedges[twin as usize] = h;
        }
    };
    set(t, out_ad);
    set(t + 1, u + 2);
    set(t + 2, out_ca);
    set(u, out_db);
    set(u + 1, out_bc);
    (t, u)
}

/// The directed edge `from → to` as one key.
#[inline(always)]
pub(crate) fn edge_key(from: u32, to: u32) -> u64 {
    ((from as u64) << 32) | to as u64
}

/// Half-edges still waiting for their twin, by directed edge.
#[derive(Default)]
pub(crate) struct TwinMap {
    open: FxHashMap<u64, u32>,
}

impl TwinMap {
    /// A map with room for `n` open half-edges.
    pub fn with_capacity(n: usize) -> TwinMap {
        let mut open = FxHashMap::default();
        open.reserve(n);
        TwinMap { open }
    }

    /// Offers half-edge `e` running `u → v`: returns the open half-edge `v → u` (which is then
    /// no longer open), or records `e` as open and returns `None`.
    #[inline]
    pub fn meet(&mut self, e: u32, u: u32, v: u32) -> Option<u32> {
        match self.open.remove(&edge_key(v, u)) {
            Some(f) => Some(f),
            None => {
                self.open.insert(edge_key(u, v), e);
                None
            }
        }
    }
}

/// The structural self-check of a finished mesh over `n` points: exactly `expected` triangles,
/// no directed edge in two triangles, every point a vertex. Returns the twin of each half-edge
/// ([`NONE`] on the hull).
pub(crate) fn checked_twins(
    triangles: &[u32],
    n: usize,
    expected: usize,
) -> Result<Vec<u32>, Invariant> {
    let made = triangles.len() / 3;
    if made != expected {
        return Err(Invariant::TooFewTriangles { made, expected });
    }
    let mut twins = TwinMap::with_capacity(triangles.len());
    let mut seen: FxHashSet<u64> = FxHashSet::default();
    seen.reserve(triangles.len());
    let mut halfedges = vec![NONE; triangles.len()];
    let mut used = vec![false; n];
    for e in 0..triangles.len() as u32 {
        let u = triangles[e as usize];
        let v = triangles[next_halfedge(e) as usize];
        used[u as usize] = true;
        if !seen.insert(edge_key(u, v)) {
            return Err(Invariant::EdgeUsedTwice { a: u, b: v });
        }
        if let Some(f) = twins.meet(e, u, v) {
            halfedges[e as usize] = f;
            halfedges[f as usize] = e;
        }
    }
    if let Some(point) = used.iter().position(|&u| !u) {
        return Err(Invariant::PointMissing {
            point: point as u32,
        });
    }
    Ok(halfedges)
}

/// The triangles as sorted vertex triples, each rotated to start at its smallest vertex (for
/// tests comparing triangle sets).
#[cfg(test)]
pub(crate) fn triangle_set(t: &[u32]) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = t
        .chunks_exact(3)
        .map(|c| {
            let k = (0..3).min_by_key(|&i| c[i]).unwrap();
            [c[k], c[(k + 1) % 3], c[(k + 2) % 3]]
        })
        .collect();
    v.sort_unstable();
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twins_of_two_triangles_and_the_broken_cases() {
        // The unit square split along 0–2: triangles (0, 1, 2) and (0, 2, 3).
        let tris = [0, 1, 2, 0, 2, 3];
        let h = checked_twins(&tris, 4, 2).expect("a valid mesh");
        assert_eq!(h, vec![NONE, NONE, 3, 2, NONE, NONE]);
        for e in 0..6u32 {
            assert_eq!(prev_halfedge(next_halfedge(e)), e);
            assert_eq!(next_halfedge(e) / 3, e / 3);
        }
        assert_eq!(
            checked_twins(&tris, 4, 3),
            Err(Invariant::TooFewTriangles {
                made: 2,
                expected: 3
            })
        );
        assert_eq!(
            checked_twins(&[0, 1, 2, 0, 1, 3], 4, 2),
            Err(Invariant::EdgeUsedTwice { a: 0, b: 1 })
        );
        assert_eq!(
            checked_twins(&tris, 5, 2),
            Err(Invariant::PointMissing { point: 4 })
        );
    }
}
