//! The chunk grid: `nx × ny` chunks with edges computed once, grouped into tiles of
//! `m × m` chunks. Chunk `(i, j)` holds the points with `xs[i] ≤ x < xs[i + 1]` and
//! `ys[j] ≤ y < ys[j + 1]`, the first and last chunks of a row or column extending to infinity
//! (points outside the estimated extent land there), so the chunks partition the plane and
//! every point has exactly one chunk, decided by comparisons with the stored edges only.

use tingrow::region::Rect;

/// The largest `f64` below `v` (for finite `v`; `f64::next_down` is newer than the crate's
/// minimum Rust).
pub(crate) fn below(v: f64) -> f64 {
    if v.is_nan() || v == f64::NEG_INFINITY {
        return v;
    }
    if v == 0.0 {
        return -f64::from_bits(1);
    }
    let bits = v.to_bits();
    f64::from_bits(if v > 0.0 { bits - 1 } else { bits + 1 })
}

/// A chunk holding less than `1 / OUTLINE_SPARSE` of its tile's mean chunk count is at the
/// data's outline ([`Grid::outline_chunks`]): a density 16 times lower, point spacing 4 times
/// wider.
pub(crate) const OUTLINE_SPARSE: u64 = 16;

#[derive(Clone, Debug)]
pub(crate) struct Grid {
    pub xs: Vec<f64>,
    pub ys: Vec<f64>,
    /// Chunks per tile side.
    pub m: usize,
    /// The tile grid's origin (the lower-left corner of tile (0, 0)) and tile side, when the
    /// caller chose the tile size (`--tile-size`).
    pub tile_size: Option<f64>,
    pub origin: [f64; 2],
}

/// `k + 1` edges from `lo`, `k` steps of `step` (the last edge exactly `lo + k·step` as
/// computed), grouped in steps of `m` that start at `lo + (k / m)·(m·step)`.
fn edges(lo: f64, k: usize, step: f64, m: usize, tile: Option<f64>) -> Vec<f64> {
    (0..=k)
        .map(|i| match tile {
            Some(s) => lo + (i / m) as f64 * s + (i % m) as f64 * step,
            None => lo + i as f64 * step,
        })
        .collect()
}

impl Grid {
    /// A grid over the estimated extent `[xmin, ymin, xmax, ymax]` of about `n` points with
    /// about `per_chunk` points a chunk, in tiles of `m × m` chunks. With `tile_size`, tiles are
    /// squares of that side aligned to its multiples, each split into `m × m` chunks.
    pub fn new(
        extent: [f64; 4],
        n: u64,
        per_chunk: usize,
        m: usize,
        tile_size: Option<f64>,
    ) -> Grid {
        let (w, h) = (extent[2] - extent[0], extent[3] - extent[1]);
        let m = m.max(1);
        if let Some(s) = tile_size {
            let ox = (extent[0] / s).floor() * s;
            let oy = (extent[1] / s).floor() * s;
            let cols = (((extent[2] - ox) / s).floor() as usize + 1).max(1);
            let rows = (((extent[3] - oy) / s).floor() as usize + 1).max(1);
            let step = s / m as f64;
            return Grid {
                xs: edges(ox, cols * m, step, m, Some(s)),
                ys: edges(oy, rows * m, step, m, Some(s)),
                m,
                tile_size: Some(s),
                origin: [ox, oy],
            };
        }
        // Chunk side: `per_chunk` points of the mean density; at most 2^20 chunks.
        let chunks = (n as f64 / per_chunk.max(1) as f64).clamp(1.0, (1u64 << 20) as f64);
        let area = w.max(0.0) * h.max(0.0);
        let side = if area > 0.0 {
            (area / chunks).sqrt()
        } else {
            // A degenerate extent (a line or a point): chunks along the longer side.
            w.max(h).max(f64::MIN_POSITIVE) / chunks
        };
        let count = |len: f64| ((len / side).ceil() as usize).clamp(1, 1 << 16);
        let (nx, ny) = (count(w), count(h));
        // Whole tiles: round the chunk counts up to multiples of m.
        let (nx, ny) = (nx.div_ceil(m) * m, ny.div_ceil(m) * m);
        Grid {
            xs: edges(extent[0], nx, w.max(0.0) / nx as f64, m, None),
            ys: edges(extent[1], ny, h.max(0.0) / ny as f64, m, None),
            m,
            tile_size: None,
            origin: [extent[0], extent[1]],
        }
    }

    pub fn nx(&self) -> usize {
        self.xs.len() - 1
    }

    pub fn ny(&self) -> usize {
        self.ys.len() - 1
    }

    pub fn chunks(&self) -> usize {
        self.nx() * self.ny()
    }

    /// Tile columns and rows.
    pub fn tiles(&self) -> (usize, usize) {
        (self.nx() / self.m, self.ny() / self.m)
    }

    /// The points tile `(tx, ty)` holds, from the chunk counts `counts`.
    pub fn tile_points(&self, counts: &[u64], tx: usize, ty: usize) -> u64 {
        let m = self.m;
        (ty * m..(ty + 1) * m)
            .flat_map(|y| (tx * m..(tx + 1) * m).map(move |x| (x, y)))
            .map(|(x, y)| counts[self.chunk_id(x, y)])
            .sum()
    }

    /// The chunk columns and rows of tile `(tx, ty)` and one ring of chunks around it, within
    /// the grid: the rectangle of the tile's first window.
    pub fn tile_and_ring(&self, tx: usize, ty: usize) -> ((usize, usize), (usize, usize)) {
        let m = self.m;
        let x = (
            (tx * m).saturating_sub(1),
            ((tx + 1) * m + 1).min(self.nx()),
        );
        let y = (
            (ty * m).saturating_sub(1),
            ((ty + 1) * m + 1).min(self.ny()),
        );
        (x, y)
    }

    /// The chunks of tile `(tx, ty)`'s first window at the data's outline, from the chunk
    /// counts `counts`: of the `(m + 2)²` chunks of the tile and its ring, those beyond the grid
    /// (outside the points' bounding box) and those holding less than
    /// `1 / OUTLINE_SPARSE` of the tile's mean chunk count (empty ones included). A
    /// concave outline or a hole there leaves triangles far larger than a chunk, whose disks
    /// leave the window: such tiles are the ones whose windows widen. Zero for a tile without
    /// points.
    pub fn outline_chunks(&self, counts: &[u64], tx: usize, ty: usize) -> u64 {
        let own = self.tile_points(counts, tx, ty);
        if own == 0 {
            return 0;
        }
        let (x, y) = self.tile_and_ring(tx, ty);
        let inside = (x.1 - x.0) * (y.1 - y.0);
        let chunks = (self.m * self.m) as u64;
        let sparse = (y.0..y.1)
            .flat_map(|cy| (x.0..x.1).map(move |cx| (cx, cy)))
            .filter(|&(cx, cy)| counts[self.chunk_id(cx, cy)] * OUTLINE_SPARSE * chunks < own)
            .count();
        ((self.m + 2) * (self.m + 2) - inside + sparse) as u64
    }

    /// The chunk column and row of `p`.
    pub fn chunk_of(&self, p: [f64; 2]) -> (usize, usize) {
        let find = |e: &[f64], v: f64| e[1..e.len() - 1].partition_point(|&b| b <= v);
        (find(&self.xs, p[0]), find(&self.ys, p[1]))
    }

    /// Whether `p` lies in a chunk of columns `cx.0..cx.1` and rows `cy.0..cy.1`: the same
    /// answer as [`Grid::chunk_of`] (a chunk's column is the number of interior edges at or
    /// below the coordinate, and the edges do not decrease, so "column ≥ c" is "edge `c` ≤
    /// x"), by at most four comparisons instead of two binary searches.
    pub fn in_chunks(&self, p: [f64; 2], cx: (usize, usize), cy: (usize, usize)) -> bool {
        let within = |e: &[f64], (lo, hi): (usize, usize), v: f64| {
            lo < hi && (lo == 0 || e[lo] <= v) && (hi >= e.len() - 1 || v < e[hi])
        };
        within(&self.xs, cx, p[0]) && within(&self.ys, cy, p[1])
    }

    pub fn chunk_id(&self, cx: usize, cy: usize) -> usize {
        cy * self.nx() + cx
    }

    /// The closed box that holds exactly the points of chunks `cx0..cx1` × `cy0..cy1`
    /// (within `domain`, the bounding box of all points): a point is in it iff it is in one of
    /// those chunks and in the domain.
    pub fn loaded_box(&self, cx: (usize, usize), cy: (usize, usize), domain: &Rect) -> Rect {
        let side = |e: &[f64], (lo, hi): (usize, usize), dmin: f64, dmax: f64| {
            let a = if lo == 0 { dmin } else { e[lo].max(dmin) };
            let b = if hi == e.len() - 1 {
                dmax
            } else {
                below(e[hi]).min(dmax)
            };
            (a, b)
        };
        let (x0, x1) = side(&self.xs, cx, domain.min[0], domain.max[0]);
        let (y0, y1) = side(&self.ys, cy, domain.min[1], domain.max[1]);
        Rect::new([x0, y0], [x1, y1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn below_is_the_previous_float() {
        for v in [1.0, -1.0, 1e300, -1e-300, 86_000.0] {
            let b = below(v);
            assert!(b < v);
            assert_eq!(f64::from_bits(b.to_bits()), b);
            assert!((b..v).contains(&b));
            // Nothing between.
            let mid = b + (v - b) / 2.0;
            assert!(mid == b || mid == v);
        }
        assert!(below(0.0) < 0.0);
    }

    #[test]
    fn chunks_partition_the_plane_and_boxes_hold_exactly_their_chunks() {
        let g = Grid::new([0.0, 0.0, 10.0, 7.0], 1000, 10, 2, None);
        let domain = Rect::new([-1.0, -1.0], [11.0, 8.0]);
        let mut state = 7u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let p = [-1.0 + 12.0 * next(), -1.0 + 9.0 * next()];
            // Snap some points onto edges.
            let p = if next() < 0.3 { [g.xs[3], p[1]] } else { p };
            let (cx, cy) = g.chunk_of(p);
            for x0 in 0..g.nx() {
                let x1 = (x0 + 2).min(g.nx());
                let b = g.loaded_box((x0, x1), (0, g.ny()), &domain);
                assert_eq!(
                    b.contains(p),
                    (x0..x1).contains(&cx),
                    "{p:?} {cx} {x0}..{x1}"
                );
            }
            assert!(cy < g.ny());
            // `in_chunks` agrees with `chunk_of` on every span (empty ones included).
            for (x0, x1) in [
                (0, 0),
                (0, 1),
                (1, 3),
                (2, g.nx()),
                (0, g.nx()),
                (g.nx(), g.nx()),
            ] {
                for (y0, y1) in [(0, 1), (1, 2), (0, g.ny()), (3, 3)] {
                    assert_eq!(
                        g.in_chunks(p, (x0, x1), (y0, y1)),
                        (x0..x1).contains(&cx) && (y0..y1).contains(&cy),
                        "{p:?} {x0}..{x1} {y0}..{y1}"
                    );
                }
            }
        }
        // A degenerate extent: every edge at one value.
        let flat = Grid::new([2.0, 0.0, 2.0, 7.0], 100, 10, 2, None);
        for p in [[1.0, 3.0], [2.0, 3.0], [3.0, 3.0], [2.0, -1.0], [2.0, 9.0]] {
            let (cx, cy) = flat.chunk_of(p);
            for (x0, x1) in [(0, 1), (0, flat.nx()), (flat.nx() - 1, flat.nx())] {
                for (y0, y1) in [(0, 1), (0, flat.ny()), (1, flat.ny())] {
                    assert_eq!(
                        flat.in_chunks(p, (x0, x1), (y0, y1)),
                        (x0..x1).contains(&cx) && (y0..y1).contains(&cy),
                        "{p:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn outline_chunks_count_the_rim_the_empty_and_the_sparse_chunks_of_a_first_window() {
        // 3 × 3 tiles of 2 × 2 chunks (6 × 6 chunks), 100 points a chunk, except: the chunks
        // of tile (2, 2) are empty (a notch in the top right corner) and chunk (2, 3) holds 3.
        let g = Grid::new([0.0, 0.0, 5.9, 5.9], 3600, 100, 2, Some(2.0));
        assert_eq!((g.nx(), g.ny(), g.tiles()), (6, 6, (3, 3)));
        let mut counts = vec![100u64; 36];
        for (cx, cy) in [(4, 4), (5, 4), (4, 5), (5, 5)] {
            counts[g.chunk_id(cx, cy)] = 0;
        }
        counts[g.chunk_id(2, 3)] = 3;
        assert_eq!(g.tile_and_ring(1, 1), ((1, 5), (1, 5)));
        assert_eq!(g.tile_and_ring(0, 0), ((0, 3), (0, 3)));
        // The middle tile: its ring meets the notch at chunk (4, 4); its own chunk (2, 3) holds
        // 3 points, under 1/16 of its mean 75.75.
        assert_eq!(g.outline_chunks(&counts, 1, 1), 2);
        // A corner tile: 16 chunks of which 7 beyond the grid; nothing sparse.
        assert_eq!(g.outline_chunks(&counts, 0, 0), 7);
        // Beside the notch, at the grid's right edge: 4 beyond the grid, the notch's (4, 4) and
        // (5, 4) in its ring.
        assert_eq!(g.outline_chunks(&counts, 2, 1), 6);
        // Tile (1, 2): 4 beyond the top edge; the ring's (4, 4) and (4, 5) empty, and its
        // (2, 3) with 3 points, under 1/16 of the tile's mean 100.
        assert_eq!(g.outline_chunks(&counts, 1, 2), 7);
        // No points, no estimate.
        assert_eq!(g.outline_chunks(&counts, 2, 2), 0);
    }

    #[test]
    fn chosen_tiles_are_aligned_to_their_size() {
        let g = Grid::new(
            [85_000.3, 447_000.2, 86_999.0, 447_999.9],
            10,
            4,
            4,
            Some(1000.0),
        );
        assert_eq!(g.origin, [85_000.0, 447_000.0]);
        assert_eq!(g.tiles(), (2, 1));
        assert_eq!(g.xs[4], 86_000.0);
        assert_eq!(g.chunk_of([86_000.0, 447_500.0]).0 / g.m, 1);
        assert_eq!(g.chunk_of([85_999.999, 447_500.0]).0 / g.m, 0);
    }
}
