//! The counter-clockwise convex hull, collinear boundary points included.
//!
//! Growth must know the hull: its edges are never expanded, and the triangle count
//! `2V − H − 2` sizes the output exactly. Points exactly on a hull edge are hull vertices
//! (a strict hull would leave the edges between them unrecognised, and growth would try to
//! expand them forever).
//!
//! Method: Andrew's monotone chain with exact orientation, popping only on strict right turns so
//! that collinear boundary points stay. Before it, an Akl–Toussaint filter drops points strictly
//! inside the octagon of extreme points (exact orientation tests); whole index cells strictly
//! inside it are dropped without looking at their points.

use crate::error::Error;
use crate::geometry::Rect;
use crate::index::GridIndex;
use crate::predicates::{lex_less, Point, Predicates};

/// Computes the CCW hull (working ids), starting at the lexicographically smallest point.
pub(crate) fn convex_hull(
    pts: &[Point],
    index: &GridIndex,
    preds: &mut Predicates,
) -> Result<Vec<u32>, Error> {
    let n = pts.len();
    if n < 3 {
        return Err(Error::TooFewPoints { distinct: n });
    }
    let mut lo = 0usize;
    let mut hi = 0usize;
    for i in 1..n {
        if lex_less(pts[i], pts[lo]) {
            lo = i;
        }
        if lex_less(pts[hi], pts[i]) {
            hi = i;
        }
    }
    if !pts.iter().any(|&p| preds.orient(pts[lo], pts[hi], p) != 0) {
        return Err(Error::AllCollinear { distinct: n });
    }
    let polygon = extreme_polygon(pts, preds);
    let mut survivors: Vec<u32> = Vec::new();
    if polygon.len() >= 3 {
        let poly: Vec<Point> = polygon.iter().map(|&i| pts[i as usize]).collect();
        let strictly_inside = |p: Point, preds: &mut Predicates| {
            (0..poly.len()).all(|k| preds.orient(poly[k], poly[(k + 1) % poly.len()], p) > 0)
        };
        // Two separate predicate counters keep the borrow checker out of the closures; both are
        // added to the caller's counts.
        let mut box_preds = Predicates::default();
        let mut point_preds = Predicates::default();
        index.for_each_leaf(
            &mut |b: &Rect| {
                let corners = [b.min, [b.max[0], b.min[1]], b.max, [b.min[0], b.max[1]]];
                corners.iter().all(|&c| strictly_inside(c, &mut box_preds))
            },
            &mut |s: u32, e: u32| {
                for i in s..e {
                    let p = pts[i as usize];
                    let inside = (0..poly.len())
                        .all(|k| point_preds.orient(poly[k], poly[(k + 1) % poly.len()], p) > 0);
                    if !inside {
                        survivors.push(i);
                    }
                }
            },
        );
        preds.counts.add(&box_preds.counts);
        preds.counts.add(&point_preds.counts);
    } else {
        survivors.extend(0..n as u32);
    }
    survivors.sort_unstable_by(|&a, &b| {
        let (p, q) = (pts[a as usize], pts[b as usize]);
        p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1]))
    });
    Ok(monotone_chain(pts, &survivors, preds))
}

/// Andrew's monotone chain over lexicographically sorted distinct points; keeps collinear
/// boundary points. The input is not all collinear.
fn monotone_chain(pts: &[Point], sorted: &[u32], preds: &mut Predicates) -> Vec<u32> {
    let mut hull = half_chain(pts, sorted.iter().copied(), preds);
    hull.extend(half_chain(pts, sorted.iter().rev().copied(), preds));
    hull
}

/// One half of the monotone chain (lower for increasing order, upper for decreasing), without
/// its last point (the first point of the other half).
fn half_chain(pts: &[Point], order: impl Iterator<Item = u32>, preds: &mut Predicates) -> Vec<u32> {
    let mut chain: Vec<u32> = Vec::new();
    for i in order {
        while chain.len() >= 2 && {
            let (a, b) = (chain[chain.len() - 2], chain[chain.len() - 1]);
            preds.orient(pts[a as usize], pts[b as usize], pts[i as usize]) < 0
        } {
            chain.pop();
        }
        chain.push(i);
    }
    chain.pop();
    chain
}

/// The extreme points in the eight compass directions, as a strictly convex CCW polygon (empty
/// if it degenerates).
fn extreme_polygon(pts: &[Point], preds: &mut Predicates) -> Vec<u32> {
    // Keys in CCW order of their directions: W, SW, S, SE, E, NE, N, NW (minimised).
    let keys: [fn(Point) -> f64; 8] = [
        |p| p[0],
        |p| p[0] + p[1],
        |p| p[1],
        |p| p[1] - p[0],
        |p| -p[0],
        |p| -p[0] - p[1],
        |p| -p[1],
        |p| p[0] - p[1],
    ];
    let mut best = [0u32; 8];
    let mut val = [f64::INFINITY; 8];
    for (i, &p) in pts.iter().enumerate() {
        for k in 0..8 {
            let v = keys[k](p);
            if v < val[k] {
                val[k] = v;
                best[k] = i as u32;
            }
        }
    }
    let mut poly: Vec<u32> = Vec::new();
    for &b in &best {
        if poly.last() != Some(&b) && poly.first() != Some(&b) {
            poly.push(b);
        }
    }
    // Drop vertices that do not make a strict left turn until the polygon is strictly convex.
    let mut changed = true;
    while changed && poly.len() >= 3 {
        changed = false;
        for k in 0..poly.len() {
            let m = poly.len();
            let (a, b, c) = (poly[(k + m - 1) % m], poly[k], poly[(k + 1) % m]);
            if preds.orient(pts[a as usize], pts[b as usize], pts[c as usize]) <= 0 {
                poly.remove(k);
                changed = true;
                break;
            }
        }
    }
    if poly.len() < 3 {
        poly.clear();
    }
    poly
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::index::GridIndex;

    fn hull_of(mut pts: Vec<Point>) -> (Vec<Point>, Vec<Point>) {
        let mut ids: Vec<u32> = (0..pts.len() as u32).collect();
        let bbox = crate::geometry::Rect::of_points(&pts);
        let built = GridIndex::build(&mut pts, &mut ids, bbox, &mut Vec::new());
        let mut preds = Predicates::default();
        let h = convex_hull(&pts, &built.index, &mut preds).unwrap();
        (h.iter().map(|&i| pts[i as usize]).collect(), pts)
    }

    /// Brute force: p is on the hull boundary iff a line through p and another point has all
    /// points on one closed side.
    fn brute_boundary(pts: &[Point]) -> usize {
        let mut preds = Predicates::default();
        let mut count = 0;
        for &p in pts {
            let mut on = false;
            for &q in pts {
                if q == p {
                    continue;
                }
                let s: Vec<i32> = pts.iter().map(|&r| preds.orient(p, q, r)).collect();
                if s.iter().all(|&v| v >= 0) || s.iter().all(|&v| v <= 0) {
                    on = true;
                    break;
                }
            }
            if on {
                count += 1;
            }
        }
        count
    }

    #[test]
    fn grid_hull_keeps_collinear_points() {
        let pts: Vec<Point> = (0..100)
            .map(|i| [(i % 10) as f64, (i / 10) as f64])
            .collect();
        let (h, all) = hull_of(pts);
        assert_eq!(h.len(), 36);
        assert_eq!(h.len(), brute_boundary(&all));
        let mut preds = Predicates::default();
        for k in 0..h.len() {
            let (a, b) = (h[k], h[(k + 1) % h.len()]);
            for &p in &all {
                assert!(
                    preds.orient(a, b, p) >= 0,
                    "hull must be CCW with all points left or on"
                );
            }
        }
        assert_eq!(h[0], [0.0, 0.0]);
    }

    #[test]
    fn random_and_circle_hulls_match_brute_force() {
        let mut s = 12345u64;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 33) % 41) as f64
        };
        for _ in 0..20 {
            let mut pts: Vec<Point> = (0..60).map(|_| [next(), next()]).collect();
            pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
            pts.dedup();
            let expect = brute_boundary(&pts);
            let (h, _) = hull_of(pts);
            assert_eq!(h.len(), expect);
        }
        let circle: Vec<Point> = [
            [5.0, 0.0],
            [4.0, 3.0],
            [3.0, 4.0],
            [0.0, 5.0],
            [-3.0, 4.0],
            [-4.0, 3.0],
            [-5.0, 0.0],
            [0.0, 0.0],
        ]
        .to_vec();
        // (0, 0) lies on the hull edge from (-5, 0) to (5, 0).
        let (h, _) = hull_of(circle);
        assert_eq!(h.len(), 8);
    }

    #[test]
    fn degenerate_inputs_are_typed_errors() {
        let mut preds = Predicates::default();
        let mut pts: Vec<Point> = vec![[0.0, 0.0], [1.0, 1.0], [3.0, 3.0], [2.0, 2.0]];
        let mut ids: Vec<u32> = (0..4).collect();
        let bbox = crate::geometry::Rect::of_points(&pts);
        let built = GridIndex::build(&mut pts, &mut ids, bbox, &mut Vec::new());
        assert_eq!(
            convex_hull(&pts, &built.index, &mut preds),
            Err(Error::AllCollinear { distinct: 4 })
        );
        let two: Vec<Point> = vec![[0.0, 0.0], [1.0, 1.0]];
        assert_eq!(
            convex_hull(&two, &built.index, &mut preds),
            Err(Error::TooFewPoints { distinct: 2 })
        );
    }
}
