//! Breaklines in the streaming engine: every segment kept in memory, with the chunks its path
//! meets, so that each window loads the segments that may cross its triangles.
//!
//! **Vertices** follow the in-memory rule: a breakline vertex at the same (x, y) as a point
//! replaces it — every point at that location takes the line's z when the line has one
//! ([`Lines::meet`], while bucketing); the other vertices are added after every input point
//! as records of their chunks ([`Lines::added`]): `source_file` one past the last input,
//! `source_point` the vertex's number among the breakline vertices, class 0, intensity 0.
//! A vertex without z that meets no point needs z from the points' TIN; the streaming engine
//! refuses it (the in-memory engine interpolates it), so the result never depends on a
//! window.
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

use crate::bucket::Rec;
use crate::grid::Grid;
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

    /// The records of the vertices that met no point (after bucketing), as input file `file`.
    /// A vertex without z is refused when the points have z.
    pub fn added(&mut self, file: u32, has_z: bool) -> Result<Vec<Rec>, StreamError> {
        self.at = FxHashMap::default();
        let mut out = Vec::new();
        for (v, &[x, y, z]) in self.xyz.iter().enumerate() {
            if self.met[v] {
                continue;
            }
            if z.is_nan() && has_z {
                return Err(StreamError::Options(format!(
                    "--breaklines: the vertex ({x}, {y}) has no z and meets no point; the streaming engine needs z on such vertices (give the lines z, or triangulate in memory, which interpolates it on the points' TIN)"
                )));
            }
            out.push(Rec {
                xy: [x, y],
                z: if z.is_nan() { 0.0 } else { z },
                file,
                point: v as u32,
                class: 0,
                intensity: 0,
            });
        }
        Ok(out)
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
