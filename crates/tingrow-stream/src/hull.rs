//! The convex hull of the whole set, kept while the points stream past: after each batch,
//! the hull of (the hull so far ∪ the batch), by Andrew's monotone chain with the exact
//! `orient2d`, collinear boundary points kept (the convention of the core's `hull`). Memory:
//! the hull's vertices only (for points all on one circle that is every point).
//!
//! The streaming engine needs it to know when a window's hull vertex is a hull vertex of the
//! whole set with the same two neighbours (then its fan in the window is its whole fan).

use rustc_hash::FxHashMap;
use tingrow::predicates::orient2d;

/// Exact coordinates as a key (`-0.0` and `0.0` are one location).
pub(crate) fn key(p: [f64; 2]) -> (u64, u64) {
    ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
}

/// A location's exact key.
pub(crate) type Key = (u64, u64);

/// Exact coordinates as a key whose order is the lexicographic order of the points (x, then
/// y; `-0.0` and `0.0` are one location): each coordinate's bits with the sign bit flipped
/// for a non-negative value and every bit flipped for a negative one, the usual map of the
/// IEEE order onto unsigned integers (for non-NaN values).
pub(crate) fn lex_key(p: [f64; 2]) -> Key {
    let ordered = |x: f64| {
        let b = (x + 0.0).to_bits();
        if b >> 63 == 0 {
            b | 1 << 63
        } else {
            !b
        }
    };
    (ordered(p[0]), ordered(p[1]))
}

/// Each hull vertex's CCW predecessor and successor.
pub(crate) type HullNeighbours = FxHashMap<Key, (Key, Key)>;

#[derive(Default)]
pub(crate) struct StreamingHull {
    /// Hull vertices so far (CCW once `finish`ed; any order while collecting).
    points: Vec<[f64; 2]>,
}

/// The CCW hull of `pts` (distinct after sorting), collinear boundary points included. For
/// collinear input, the points in order (both "chains" coincide).
fn monotone_chain(mut pts: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup_by(|a, b| a[0] == b[0] && a[1] == b[1]);
    if pts.len() < 3 {
        return pts;
    }
    let chain = |it: &mut dyn Iterator<Item = [f64; 2]>| {
        let mut h: Vec<[f64; 2]> = Vec::new();
        for p in it {
            while h.len() >= 2 && orient2d(h[h.len() - 2], h[h.len() - 1], p) < 0.0 {
                h.pop();
            }
            h.push(p);
        }
        h
    };
    let lower = chain(&mut pts.iter().copied());
    if lower.len() == pts.len() && pts.windows(3).all(|w| orient2d(w[0], w[1], w[2]) == 0.0) {
        return lower; // all collinear
    }
    let upper = chain(&mut pts.iter().rev().copied());
    let mut hull = lower;
    hull.pop();
    hull.extend_from_slice(&upper[..upper.len() - 1]);
    hull
}

/// The CCW hull of the batch's points extreme in x, y, x + y and x − y (each the first in
/// the batch's order attaining its extreme; the sums are only a choice of points, never a
/// decision), or fewer than three points when those are collinear (no filter then).
fn extremes_polygon(batch: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let Some(&first) = batch.first() else {
        return Vec::new();
    };
    let scores: [fn([f64; 2]) -> f64; 4] = [|p| p[0], |p| p[1], |p| p[0] + p[1], |p| p[0] - p[1]];
    let mut best = [first; 8];
    for &p in &batch[1..] {
        for (k, score) in scores.iter().enumerate() {
            if score(p) < score(best[2 * k]) {
                best[2 * k] = p;
            }
            if score(p) > score(best[2 * k + 1]) {
                best[2 * k + 1] = p;
            }
        }
    }
    // `monotone_chain` gives collinear input back in order, anything else as a CCW hull.
    let hull = monotone_chain(best.to_vec());
    let n = hull.len();
    if (0..n).any(|i| orient2d(hull[i], hull[(i + 1) % n], hull[(i + 2) % n]) > 0.0) {
        hull
    } else {
        Vec::new()
    }
}

impl StreamingHull {
    /// Adds a batch of points.
    ///
    /// The batch's points strictly inside the polygon of its extreme points (Akl and
    /// Toussaint's filter, "A fast convex hull algorithm", Information Processing Letters 7,
    /// 1978) are left out first: that polygon's vertices are points of the set, so a point
    /// strictly inside it (exact `orient2d > 0` against each of its CCW edges) is in the
    /// interior of the whole set's hull, neither a vertex nor a collinear boundary point of
    /// it. The hull is the same; on a LiDAR tile all but a few hundred of its points go
    /// without being sorted.
    pub fn add(&mut self, batch: &[[f64; 2]]) {
        let mut all = std::mem::take(&mut self.points);
        let polygon = extremes_polygon(batch);
        if polygon.len() >= 3 {
            let n = polygon.len();
            let inside =
                |p: [f64; 2]| (0..n).all(|i| orient2d(polygon[i], polygon[(i + 1) % n], p) > 0.0);
            all.extend(batch.iter().copied().filter(|&p| !inside(p)));
        } else {
            all.extend_from_slice(batch);
        }
        self.points = monotone_chain(all);
    }

    /// The hull's vertices, counter-clockwise.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// The hull whose vertices (counter-clockwise, as [`StreamingHull::vertices`] gave them)
    /// are `points`.
    pub fn from_vertices(points: Vec<[f64; 2]>) -> StreamingHull {
        StreamingHull { points }
    }

    /// The hull vertices as window records marked [`crate::tiles::EXTRA`] (no attributes).
    pub fn records(&self) -> Vec<crate::bucket::Rec> {
        self.points
            .iter()
            .map(|&xy| crate::bucket::Rec {
                xy,
                z: 0.0,
                file: crate::tiles::EXTRA,
                point: 0,
                class: 0,
                intensity: 0,
            })
            .collect()
    }

    /// Each hull vertex's CCW predecessor and successor, by exact coordinates.
    pub fn neighbours(&self) -> HullNeighbours {
        let h = &self.points;
        let n = h.len();
        let mut map = FxHashMap::default();
        if n < 3 {
            return map;
        }
        for k in 0..n {
            map.insert(key(h[k]), (key(h[(k + n - 1) % n]), key(h[(k + 1) % n])));
        }
        map
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streamed_hull_is_the_hull_of_the_whole_set_with_collinear_points() {
        // A 5 × 4 grid: 14 boundary points, all on the hull.
        let grid: Vec<[f64; 2]> = (0..20).map(|i| [(i % 5) as f64, (i / 5) as f64]).collect();
        let mut h = StreamingHull::default();
        for part in grid.chunks(3) {
            h.add(part);
        }
        assert_eq!(h.vertices().len(), 14);
        let first = h.vertices()[0];
        assert_eq!(first, [0.0, 0.0]);
        // CCW: the second vertex is along the bottom.
        assert_eq!(h.vertices()[1], [1.0, 0.0]);
        let n = h.neighbours();
        assert_eq!(n[&key([0.0, 0.0])], (key([0.0, 1.0]), key([1.0, 0.0])));
        // The same as the core's hull of the whole set.
        let tri = tingrow::triangulate(&grid).unwrap();
        let core: Vec<[f64; 2]> = tri.hull.iter().map(|&i| grid[i as usize]).collect();
        let start = core.iter().position(|&p| p == first).unwrap();
        let rotated: Vec<[f64; 2]> = core[start..]
            .iter()
            .chain(&core[..start])
            .copied()
            .collect();
        assert_eq!(rotated, h.vertices());
    }

    proptest::proptest! {
        /// `lex_key` orders points as `lex_less` does, negative coordinates, signed zeros,
        /// subnormals and infinities included, and is equal exactly for one location.
        #[test]
        fn lex_key_order_is_the_lexicographic_order(
            a in proptest::array::uniform2(coordinate()),
            b in proptest::array::uniform2(coordinate()),
        ) {
            use std::cmp::Ordering;
            use tingrow::predicates::lex_less;
            let expected = if lex_less(a, b) {
                Ordering::Less
            } else if lex_less(b, a) {
                Ordering::Greater
            } else {
                Ordering::Equal
            };
            proptest::prop_assert_eq!(lex_key(a).cmp(&lex_key(b)), expected);
            proptest::prop_assert_eq!(lex_key(a) == lex_key(b), key(a) == key(b));
        }
    }

    use proptest::strategy::Strategy as _;

    proptest::proptest! {
        /// The filtered streaming hull is the hull of all the points at once, on lattices
        /// (collinear boundary points, ties for every extreme) and scattered points alike.
        #[test]
        fn the_filter_keeps_the_hull(
            pts in proptest::collection::vec(
                proptest::prop_oneof![
                    proptest::array::uniform2(-4i32..5).prop_map(|p| [p[0] as f64, p[1] as f64]),
                    proptest::array::uniform2(-4.0f64..4.0),
                ],
                1..200,
            ),
            batch in 1usize..80,
        ) {
            let mut h = StreamingHull::default();
            for part in pts.chunks(batch) {
                h.add(part);
            }
            proptest::prop_assert_eq!(h.vertices(), &monotone_chain(pts.clone())[..]);
        }
    }

    /// Finite coordinates of every kind, and a few values picked to collide.
    fn coordinate() -> impl proptest::strategy::Strategy<Value = f64> {
        use proptest::prelude::*;
        prop_oneof![
            proptest::num::f64::NORMAL
                | proptest::num::f64::SUBNORMAL
                | proptest::num::f64::ZERO
                | proptest::num::f64::INFINITE
                | proptest::num::f64::NEGATIVE
                | proptest::num::f64::POSITIVE,
            prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, 1.5e-300, -1.5e-300, 1e300]),
        ]
    }
}
