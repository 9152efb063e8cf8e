//! Breaklines in the streaming engine: every segment kept in memory, with the chunks its path
//! meets, so that each window loads the segments that may cross its triangles.
//!
//! **Vertices** follow the in-memory rule: a breakline vertex at the same (x, y) as a point
//! replaces it — every point at that location takes the line's z when the line has one
//! ([`Lines::meet`], while bucketing); the other vertices are added after every input point
//! as records of their chunks ([`Lines::add_vertices`]): `source_file` one past the last
//! input, `source_point` the vertex's number among the breakline vertices, class 0,
//! intensity 0. A vertex without z that meets no point gets z linearly from the points'
//! Delaunay TIN, found in a final triangle of a window around it ([`z_from_points`]), by the
//! one formula the in-memory join uses ([`crate::linear_z`]): the same bits. One outside the
//! points' hull is refused (the in-memory join takes the nearest point's z).
//!
//! **Crossings** are found once, before bucketing, on the segments alone
//! ([`tingrow::split_crossings`]): any proper crossing is refused as `constraints-cross`
//! naming the two segments by their coordinates. Then no window can meet a crossing, whatever
//! it loaded (an edge of one segment crossed by another away from a vertex is a proper
//! crossing of the two). The in-memory engine also accepts two segments crossing exactly at
//! an input point (both are split there); the streaming engine refuses that too.
//!
//! **Memory**: 24 B a vertex (x, y, z), 8 B a segment, 1 B a vertex's met flag and a hash
//! entry per vertex while bucketing, and 4 B per (segment, chunk) registration plus 4 B a
//! chunk for the index: about 40 B a segment for a street grid (a segment meets one or two
//! chunks), beside the cloud's 35 B a point on disk.

use rustc_hash::FxHashMap;
use tingrow::predicates::orient2d;

use std::path::Path;

use tingrow::region::{triangulate_region, Seed};
use tingrow::Duplicates;

use crate::bucket::{append, read_chunk, Bucketed, Rec};
use crate::grid::Grid;
use crate::tiles::distinct;
use crate::StreamError;

type Key = (u64, u64);

fn key(p: [f64; 2]) -> Key {
    ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
}

/// The breaklines of a streamed run.
#[derive(Clone, Debug, Default)]
pub(crate) struct Lines {
    /// Distinct vertices (x, y, z), z NaN when the line has none.
    pub xyz: Vec<[f64; 3]>,
    /// Segments as vertex index pairs, never zero-length.
    pub segments: Vec<[u32; 2]>,
    /// Whether a vertex met an input point (set while bucketing).
    pub met: Vec<bool>,
    /// Vertex of a location (while bucketing).
    at: FxHashMap<Key, u32>,
    /// Segments by chunk: those registered in chunk `c` are `ids[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
    ids: Vec<u32>,
}

/// A proper crossing of segments `a — b` and `c — d`: every endpoint strictly on a side of the
/// other segment (exact orient2d).
fn cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let s = |v: f64| (v > 0.0) as i8 - (v < 0.0) as i8;
    let (o1, o2) = (s(orient2d(c, d, a)), s(orient2d(c, d, b)));
    let (o3, o4) = (s(orient2d(a, b, c)), s(orient2d(a, b, d)));
    o1 * o2 < 0 && o3 * o4 < 0
}

impl Lines {
    /// The lines of `b`, refused when two segments cross properly.
    pub fn new(b: &tingrow_io::Breaklines) -> Result<Lines, StreamError> {
        let xy: Vec<[f64; 2]> = b.xyz.iter().map(|v| [v[0], v[1]]).collect();
        let split = tingrow::split_crossings(&xy, &b.segments)?;
        if split.crossings > 0 {
            // Name one crossing pair: the first added vertex lies in the bounding boxes of
            // the segments whose crossing made it (rounding is monotone), so the pair is among
            // the segments whose box holds it.
            let c = split.added_points[0];
            let holds = |s: &[u32; 2]| {
                let (p, q) = (xy[s[0] as usize], xy[s[1] as usize]);
                (p[0].min(q[0])..=p[0].max(q[0])).contains(&c[0])
                    && (p[1].min(q[1])..=p[1].max(q[1])).contains(&c[1])
            };
            let near: Vec<[u32; 2]> = b.segments.iter().filter(|s| holds(s)).copied().collect();
            let at = |v: u32| format!("({}, {})", xy[v as usize][0], xy[v as usize][1]);
            for (i, s) in near.iter().enumerate() {
                for t in &near[i + 1..] {
                    let p = |v: u32| xy[v as usize];
                    if cross(p(s[0]), p(s[1]), p(t[0]), p(t[1])) {
                        return Err(StreamError::Options(format!(
                            "breaklines cross: the segment {} - {} crosses {} - {} away from a vertex (constraints-cross; the streaming engine takes breaklines that meet only at their vertices)",
                            at(s[0]), at(s[1]), at(t[0]), at(t[1])
                        )));
                    }
                }
            }
            return Err(StreamError::Options(format!(
                "breaklines cross near ({}, {}) (constraints-cross; the streaming engine takes breaklines that meet only at their vertices)",
                c[0], c[1]
            )));
        }
        let at = xy
            .iter()
            .enumerate()
            .map(|(i, &p)| (key(p), i as u32))
            .collect();
        Ok(Lines {
            xyz: b.xyz.clone(),
            segments: b.segments.clone(),
            met: vec![false; b.xyz.len()],
            at,
            starts: Vec::new(),
            ids: Vec::new(),
        })
    }

    /// An input point at `p` with z `z`: if a vertex is there, the vertex is met and the point
    /// takes the line's z (when the line has one).
    #[inline]
    pub fn meet(&mut self, p: [f64; 2], z: &mut f64) {
        if let Some(&v) = self.at.get(&key(p)) {
            self.met[v as usize] = true;
            let lz = self.xyz[v as usize][2];
            if !lz.is_nan() {
                *z = lz;
            }
        }
    }

    /// Adds the vertices that met no point to the chunks (after bucketing), as records of
    /// input file `file` (one past the last input). A vertex without z, when the points have
    /// z, gets it linearly from the points' Delaunay TIN ([`Lines::z_from_points`]).
    pub fn add_vertices(
        &mut self,
        b: &mut Bucketed,
        g: &Grid,
        dir: &Path,
        file: u32,
    ) -> Result<(), StreamError> {
        self.at = FxHashMap::default();
        let mut recs = Vec::new();
        let mut pending = Vec::new();
        for (v, &[x, y, z]) in self.xyz.iter().enumerate() {
            if self.met[v] {
                continue;
            }
            if z.is_nan() && b.has_z {
                pending.push(recs.len());
            }
            recs.push(Rec {
                xy: [x, y],
                z: if z.is_nan() { 0.0 } else { z },
                file,
                point: v as u32,
                class: 0,
                intensity: 0,
            });
        }
        if !pending.is_empty() {
            z_from_points(b, g, dir, &mut recs, &pending)?;
        }
        append(dir, g, b, &recs)
    }

    /// Registers every segment in every chunk its path may meet (a superset, never less).
    ///
    /// Per chunk row the segment spans, the part of the segment in the row's band
    /// `[y0, y1]` (clipped to the segment's own y range) has its x range between `x(y0)` and
    /// `x(y1)`, with `x(y) = px + (y − py)·(qx − px)/(qy − py)` (exact at an endpoint's y).
    /// Computed in floats, each of the five operations has relative error at most `u = 2⁻⁵³`
    /// and `|(y − py)/(qy − py)| ≤ 1`, so the term added to `px` is within `≈ 5u·|qx − px|` of
    /// the exact one and the sum within `u` of its own size: the computed `x(y)` is within
    /// `≈ 8u·(|px| + |qx|)` (plus an underflow of a few subnormal units) of the exact value.
    /// Widening the range by `1e-14·(|px| + |qx|)` (≈ 45u) plus 16 subnormal units covers it;
    /// the chunk columns of the widened ends (and the segment's own column range, which bounds
    /// it exactly) are registered.
    pub fn index(&mut self, g: &Grid) {
        let n = g.chunks();
        let mut pairs: Vec<(u32, u32)> = Vec::new();
        let mut cells = Vec::new();
        for (k, &[a, b]) in self.segments.iter().enumerate() {
            cells.clear();
            let (p, q) = (self.xy(a), self.xy(b));
            chunks_met(g, p, q, &mut cells);
            pairs.extend(cells.iter().map(|&c| (c as u32, k as u32)));
        }
        pairs.sort_unstable();
        pairs.dedup();
        let mut starts = vec![0u32; n + 1];
        for &(c, _) in &pairs {
            starts[c as usize + 1] += 1;
        }
        for c in 0..n {
            starts[c + 1] += starts[c];
        }
        self.ids = pairs.iter().map(|&(_, k)| k).collect();
        self.starts = starts;
    }

    /// Bytes held while the tiles grow (the memory model's share of the lines).
    pub fn bytes(&self) -> u64 {
        (self.xyz.len() * 25 + self.segments.len() * 8 + (self.ids.len() + self.starts.len()) * 4)
            as u64
    }

    pub fn xy(&self, v: u32) -> [f64; 2] {
        let p = self.xyz[v as usize];
        [p[0], p[1]]
    }

    /// The segments registered in the chunks `x.0..x.1 × y.0..y.1`, sorted, once each.
    pub fn in_chunks(&self, g: &Grid, x: (usize, usize), y: (usize, usize), out: &mut Vec<u32>) {
        out.clear();
        if self.starts.is_empty() {
            return;
        }
        for cy in y.0..y.1 {
            for cx in x.0..x.1 {
                let c = g.chunk_id(cx, cy);
                let (s, e) = (self.starts[c] as usize, self.starts[c + 1] as usize);
                out.extend_from_slice(&self.ids[s..e]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }
}

/// The z of the vertices `recs[pending]` (2-D, meeting no point): linear on the Delaunay TIN
/// of the points (duplicates keep the first, as the in-memory join's TIN does), by
/// [`crate::linear_z`] — the in-memory path's formula, so the same bits.
///
/// The vertices are taken chunk by chunk: the points of the chunk and its ring are
/// triangulated with `region`, the vertex located in that triangulation, and its z taken when
/// the triangle found is final (a triangle of the whole set's TIN that contains the vertex);
/// otherwise the ring doubles (at the whole set everything is final). A vertex outside the
/// points' hull is refused (the in-memory path gives it the nearest point's z, which a
/// streamed run cannot find without a search over all chunks).
fn z_from_points(
    b: &Bucketed,
    g: &Grid,
    dir: &Path,
    recs: &mut [Rec],
    pending: &[usize],
) -> Result<(), StreamError> {
    let hull = b.hull.vertices();
    let inside = |q: [f64; 2]| {
        hull.len() >= 3
            && (0..hull.len()).all(|k| orient2d(hull[k], hull[(k + 1) % hull.len()], q) >= 0.0)
    };
    let Some(domain) = b.domain else {
        return Err(tingrow::Error::TooFewPoints { distinct: 0 }.into());
    };
    let mut by_chunk: Vec<(usize, usize)> = Vec::with_capacity(pending.len());
    for &i in pending {
        let q = recs[i].xy;
        if !inside(q) {
            return Err(StreamError::Options(format!(
                "--breaklines: the vertex ({}, {}) has no z and lies outside the points' hull; the streaming engine cannot give it the nearest point's z (give the lines z, or triangulate in memory)",
                q[0], q[1]
            )));
        }
        let (cx, cy) = g.chunk_of(q);
        by_chunk.push((g.chunk_id(cx, cy), i));
    }
    by_chunk.sort_unstable();
    let mut records = Vec::new();
    let mut s = 0;
    while s < by_chunk.len() {
        let id = by_chunk[s].0;
        let mut e = s;
        while e < by_chunk.len() && by_chunk[e].0 == id {
            e += 1;
        }
        let mut todo: Vec<usize> = by_chunk[s..e].iter().map(|&(_, i)| i).collect();
        let (cx, cy) = (id % g.nx(), id / g.nx());
        let mut k = 1usize;
        while !todo.is_empty() {
            let x = (cx.saturating_sub(k), (cx + k + 1).min(g.nx()));
            let y = (cy.saturating_sub(k), (cy + k + 1).min(g.ny()));
            let whole = x == (0, g.nx()) && y == (0, g.ny());
            records.clear();
            for yy in y.0..y.1 {
                for xx in x.0..x.1 {
                    let c = g.chunk_id(xx, yy);
                    if b.counts[c] > 0 {
                        read_chunk(dir, c, &mut records)?;
                    }
                }
            }
            let (reps, _) = distinct(&records, Duplicates::First, None);
            let xy: Vec<[f64; 2]> = reps.iter().map(|r| r.xy).collect();
            let region = g.loaded_box(x, y, &domain);
            let part =
                match triangulate_region(&xy, &region, &domain, Seed::Hull) {
                    Ok(p) => Some(p),
                    Err(
                        tingrow::Error::TooFewPoints { .. } | tingrow::Error::AllCollinear { .. },
                    ) if !whole => None,
                    Err(e) => return Err(e.into()),
                };
            if let Some(part) = part {
                let tri = &part.triangulation;
                let locator = tingrow::Locator::from_parts(&xy, &tri.triangles, &tri.halfedges);
                todo.retain(|&i| {
                    let q = recs[i].xy;
                    let Some(t) = locator.locate(q) else {
                        return true;
                    };
                    if !part.is_final[t as usize] {
                        return true;
                    }
                    let v = [0, 1, 2].map(|j| tri.triangles[3 * t as usize + j] as usize);
                    recs[i].z = crate::linear_z(v.map(|w| xy[w]), v.map(|w| reps[w].z), q);
                    false
                });
            }
            if !todo.is_empty() && whole {
                // Inside the hull of the whole set, every triangle final: cannot happen.
                let q = recs[todo[0]].xy;
                return Err(StreamError::Options(format!(
                    "--breaklines: no triangle of the points' TIN holds the vertex ({}, {})",
                    q[0], q[1]
                )));
            }
            k *= 2;
        }
        s = e;
    }
    Ok(())
}

/// The chunks the segment `p — q` may meet (see [`Lines::index`]).
fn chunks_met(g: &Grid, p: [f64; 2], q: [f64; 2], out: &mut Vec<usize>) {
    let (px0, py0) = g.chunk_of(p);
    let (qx0, qy0) = g.chunk_of(q);
    let (col_lo, col_hi) = (px0.min(qx0), px0.max(qx0));
    let (row_lo, row_hi) = (py0.min(qy0), py0.max(qy0));
    let (ymin, ymax) = (p[1].min(q[1]), p[1].max(q[1]));
    let pad = 1e-14 * (p[0].abs() + q[0].abs()) + 16.0 * f64::from_bits(1);
    let x_at = |y: f64| {
        if y == p[1] {
            p[0]
        } else if y == q[1] {
            q[0]
        } else {
            p[0] + (y - p[1]) * (q[0] - p[0]) / (q[1] - p[1])
        }
    };
    for row in row_lo..=row_hi {
        let (c0, c1) = if p[1] == q[1] {
            (col_lo, col_hi)
        } else {
            let y0 = if row == 0 { ymin } else { g.ys[row].max(ymin) };
            let y1 = if row + 1 == g.ys.len() - 1 {
                ymax
            } else {
                g.ys[row + 1].min(ymax)
            };
            let (xa, xb) = (x_at(y0), x_at(y1));
            let lo = g.chunk_of([xa.min(xb) - pad, p[1]]).0;
            let hi = g.chunk_of([xa.max(xb) + pad, p[1]]).0;
            (lo.clamp(col_lo, col_hi), hi.clamp(col_lo, col_hi))
        };
        for col in c0..=c1 {
            out.push(g.chunk_id(col, row));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every chunk that a segment's exact path meets is registered: sample points along the
    /// segment exactly (points the segment passes through by construction) and on near-edge
    /// rows.
    #[test]
    fn every_chunk_a_segment_meets_is_registered() {
        let g = Grid::new([0.0, 0.0, 100.0, 70.0], 100_000, 100, 4, None);
        let mut state = 11u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..500 {
            // Integer endpoints, and points on the segment at integer steps (exact).
            let p = [(next() * 100.0).floor(), (next() * 70.0).floor()];
            let d = [
                (next() * 20.0).floor() - 10.0,
                (next() * 20.0).floor() - 10.0,
            ];
            if d == [0.0, 0.0] {
                continue;
            }
            let steps = 1 + (next() * 8.0) as usize;
            let q = [p[0] + d[0] * steps as f64, p[1] + d[1] * steps as f64];
            let mut cells = Vec::new();
            chunks_met(&g, p, q, &mut cells);
            // Points on the segment at sixteenths of each step (exact: small dyadic).
            for i in 0..=16 * steps {
                let t = i as f64 / 16.0;
                let s = [p[0] + d[0] * t, p[1] + d[1] * t];
                let (cx, cy) = g.chunk_of(s);
                assert!(
                    cells.contains(&g.chunk_id(cx, cy)),
                    "{p:?} {q:?}: {s:?} in chunk ({cx}, {cy}) not registered"
                );
            }
        }
    }
}
