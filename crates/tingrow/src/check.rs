//! The exact validator, written independently of the engines (it shares only the `robust`
//! predicates, called directly).
//!
//! A mesh passes if and only if it is a Delaunay triangulation of the distinct points:
//!
//! 1. every index is in range and every point finite;
//! 2. every triangle is strictly counter-clockwise (exact orient2d > 0);
//! 3. every directed edge occurs at most once;
//! 4. no two vertices used by the mesh share a location, and every distinct location is used;
//! 5. the edges without a twin are exactly the convex hull's edges, collinear hull points
//!    included;
//! 6. the triangle count is `2V − H − 2`;
//! 7. every interior edge is locally Delaunay: exact incircle of the opposite vertex ≤ 0.
//!
//! 2, 3 and 5 make the triangles a 2-chain whose boundary is the hull cycle, so with all
//! orientations positive they cover the hull exactly once (no overlap, no gap); 4 makes every
//! point a vertex; 7 everywhere on such a triangulation implies the empty-circle property
//! (Delaunay's lemma).

use std::fmt;

use robust::Coord;

/// One thing wrong with a mesh.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Problem {
    /// A triangle refers to a point that does not exist.
    IndexOutOfRange { triangle: usize, index: u32 },
    /// A point has a NaN or infinite coordinate.
    NonFinitePoint { index: usize },
    /// A triangle is clockwise.
    Clockwise { triangle: usize },
    /// A triangle has zero area.
    Degenerate { triangle: usize },
    /// A directed edge belongs to two triangles (overlap or a repeated triangle).
    RepeatedEdge { from: u32, to: u32 },
    /// Two vertices of the mesh are at the same location.
    SharedLocation { first: u32, second: u32 },
    /// A distinct point is not a vertex of any triangle.
    MissingPoint { index: u32 },
    /// An edge has a triangle on one side only but is not a hull edge (a hole or a boundary
    /// inside the hull).
    NotHullEdge { from: u32, to: u32 },
    /// A hull edge (between consecutive hull points) has no triangle.
    MissingHullEdge { from: u32, to: u32 },
    /// The triangle count is not `2V − H − 2`.
    TriangleCount { expected: usize, found: usize },
    /// An interior edge is not locally Delaunay: the opposite vertex of one triangle lies
    /// strictly inside the other's circumcircle.
    NotDelaunay { triangle: usize, neighbour: usize },
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::IndexOutOfRange { triangle, index } => write!(
                f,
                "triangle {triangle} refers to point {index}, which does not exist"
            ),
            Problem::NonFinitePoint { index } => write!(f, "point {index} is not finite"),
            Problem::Clockwise { triangle } => write!(f, "triangle {triangle} is clockwise"),
            Problem::Degenerate { triangle } => write!(f, "triangle {triangle} has zero area"),
            Problem::RepeatedEdge { from, to } => {
                write!(f, "edge {from} -> {to} belongs to two triangles")
            }
            Problem::SharedLocation { first, second } => {
                write!(f, "vertices {first} and {second} are at the same location")
            }
            Problem::MissingPoint { index } => {
                write!(f, "point {index} is not a vertex of any triangle")
            }
            Problem::NotHullEdge { from, to } => write!(
                f,
                "edge {from} -> {to} has a triangle on one side only but is not on the convex hull"
            ),
            Problem::MissingHullEdge { from, to } => {
                write!(f, "hull edge {from} -> {to} has no triangle")
            }
            Problem::TriangleCount { expected, found } => write!(
                f,
                "{found} triangles, but a triangulation of these points has {expected}"
            ),
            Problem::NotDelaunay {
                triangle,
                neighbour,
            } => write!(
                f,
                "the edge between triangles {triangle} and {neighbour} is not locally Delaunay"
            ),
        }
    }
}

/// The validator's verdict.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct CheckReport {
    /// Triangles in the mesh.
    pub triangles: usize,
    /// Distinct point locations.
    pub distinct_points: usize,
    /// Hull points (collinear boundary points included).
    pub hull_points: usize,
    /// Interior edges tested for the empty-circle property.
    pub interior_edges: usize,
    /// The first problems found (at most [`CheckReport::MAX_LISTED`]).
    pub problems: Vec<Problem>,
    /// How many problems there are in all.
    pub problem_count: usize,
}

impl CheckReport {
    /// Problems listed in full; the rest are only counted.
    pub const MAX_LISTED: usize = 100;

    /// True if the mesh is a Delaunay triangulation of the points.
    pub fn is_valid(&self) -> bool {
        self.problem_count == 0
    }

    fn add(&mut self, p: Problem) {
        self.problem_count += 1;
        if self.problems.len() < Self::MAX_LISTED {
            self.problems.push(p);
        }
    }
}

impl fmt::Display for CheckReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_valid() {
            write!(
                f,
                "valid Delaunay triangulation: {} triangles, {} points, {} on the hull, {} interior edges tested",
                self.triangles, self.distinct_points, self.hull_points, self.interior_edges
            )
        } else {
            write!(
                f,
                "not a Delaunay triangulation: {} problem(s)",
                self.problem_count
            )?;
            for p in &self.problems {
                write!(f, "\n  - {p}")?;
            }
            if self.problem_count > self.problems.len() {
                write!(
                    f,
                    "\n  - ... and {} more",
                    self.problem_count - self.problems.len()
                )?;
            }
            Ok(())
        }
    }
}

/// Validates a mesh given as a flat index list (3 per triangle).
pub fn check_flat(points: &[[f64; 2]], triangles: &[u32]) -> CheckReport {
    let tris: Vec<[u32; 3]> = triangles
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    check(points, &tris)
}

fn c(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

fn orient(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    robust::orient2d(c(a), c(b), c(p))
}

/// Validates a mesh against its points. See the module docs for what is checked.
pub fn check(points: &[[f64; 2]], triangles: &[[u32; 3]]) -> CheckReport {
    let mut report = CheckReport {
        triangles: triangles.len(),
        ..CheckReport::default()
    };
    let n = points.len();
    for (i, p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            report.add(Problem::NonFinitePoint { index: i });
        }
    }
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            if v as usize >= n {
                report.add(Problem::IndexOutOfRange {
                    triangle: t,
                    index: v,
                });
            }
        }
    }
    if !report.is_valid() {
        return report;
    }
    let pts = rescaled(points);

    // Distinct locations.
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by(|&a, &b| {
        let (p, q) = (pts[a as usize], pts[b as usize]);
        p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1]))
    });
    let mut location = vec![0u32; n];
    let mut reps: Vec<u32> = Vec::new();
    for (k, &i) in order.iter().enumerate() {
        if k == 0 || pts[i as usize] != pts[order[k - 1] as usize] {
            reps.push(i);
        }
        location[i as usize] = (reps.len() - 1) as u32;
    }
    drop(order);
    let distinct = reps.len();
    report.distinct_points = distinct;

    // Orientation.
    for (t, tri) in triangles.iter().enumerate() {
        let o = orient(
            pts[tri[0] as usize],
            pts[tri[1] as usize],
            pts[tri[2] as usize],
        );
        if o < 0.0 {
            report.add(Problem::Clockwise { triangle: t });
        } else if o == 0.0 {
            report.add(Problem::Degenerate { triangle: t });
        }
    }

    // Every location used by exactly one index.
    let mut used_by = vec![u32::MAX; distinct];
    for tri in triangles {
        for &v in tri {
            let l = location[v as usize] as usize;
            if used_by[l] == u32::MAX {
                used_by[l] = v;
            } else if used_by[l] != v {
                let (a, b) = (used_by[l].min(v), used_by[l].max(v));
                report.add(Problem::SharedLocation {
                    first: a,
                    second: b,
                });
                used_by[l] = a;
            }
        }
    }
    for (l, &u) in used_by.iter().enumerate() {
        if u == u32::MAX {
            report.add(Problem::MissingPoint { index: reps[l] });
        }
    }

    // Every half-edge under its undirected key (smaller vertex first), with its direction and
    // triangle, as `[lo, hi, triangle << 1 | backward]` (12 bytes); one sort, then each
    // undirected edge is a run of equal keys: one entry is a boundary edge, two of opposite
    // directions are an interior edge (tested for local Delaunay on the spot), anything else
    // repeats.
    let key = |e: &[u32; 3]| ((e[0] as u64) << 32) | e[1] as u64;
    let mut edges: Vec<[u32; 3]> = Vec::with_capacity(3 * triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        for k in 0..3 {
            let (u, v) = (tri[k], tri[(k + 1) % 3]);
            let (lo, hi, backward) = if u < v { (u, v, 0) } else { (v, u, 1) };
            edges.push([lo, hi, ((t as u32) << 1) | backward]);
        }
    }
    edges.sort_unstable_by_key(key);
    // Local Delaunay on an interior edge: the apex of the other triangle is not strictly
    // inside the circle of the triangle holding u → v.
    let third =
        |tri: &[u32; 3], a: u32, b: u32| *tri.iter().find(|&&x| x != a && x != b).unwrap_or(&a);
    let mut boundary: Vec<(u32, u32)> = Vec::new();
    let mut i = 0;
    while i < edges.len() {
        let mut j = i + 1;
        while j < edges.len() && key(&edges[j]) == key(&edges[i]) {
            j += 1;
        }
        let (lo, hi) = (edges[i][0], edges[i][1]);
        let directed = |e: [u32; 3]| if e[2] & 1 == 0 { (lo, hi) } else { (hi, lo) };
        let run = &edges[i..j];
        let forward = run.iter().filter(|e| e[2] & 1 == 0).count();
        let backward = run.len() - forward;
        for _ in 1..forward.max(1) {
            report.add(Problem::RepeatedEdge { from: lo, to: hi });
        }
        for _ in 1..backward.max(1) {
            report.add(Problem::RepeatedEdge { from: hi, to: lo });
        }
        if forward == 0 || backward == 0 {
            let (u, v) = directed(run[0]);
            boundary.push((location[u as usize], location[v as usize]));
        } else {
            let t = run.iter().find(|e| e[2] & 1 == 0).map_or(0, |e| e[2] >> 1);
            let t2 = run.iter().find(|e| e[2] & 1 == 1).map_or(0, |e| e[2] >> 1);
            let (u, v) = (lo, hi);
            let w = third(&triangles[t as usize], u, v);
            let w2 = third(&triangles[t2 as usize], u, v);
            report.interior_edges += 1;
            let (pu, pv, pw, pw2) = (
                pts[u as usize],
                pts[v as usize],
                pts[w as usize],
                pts[w2 as usize],
            );
            if robust::incircle(c(pu), c(pv), c(pw), c(pw2)) > 0.0 {
                report.add(Problem::NotDelaunay {
                    triangle: t as usize,
                    neighbour: t2 as usize,
                });
            }
        }
        i = j;
    }
    drop(edges);

    // Boundary against the hull (as location pairs).
    let hull = hull_locations(&pts, &reps);
    report.hull_points = hull.len();
    let collinear = hull.is_empty();
    let mut expected_boundary: Vec<(u32, u32)> = Vec::new();
    if !collinear {
        for k in 0..hull.len() {
            expected_boundary.push((hull[k], hull[(k + 1) % hull.len()]));
        }
    }
    expected_boundary.sort_unstable();
    boundary.sort_unstable();
    boundary.dedup();
    let loc_rep = |l: u32| {
        if used_by[l as usize] != u32::MAX {
            used_by[l as usize]
        } else {
            reps[l as usize]
        }
    };
    {
        let (mut i, mut j) = (0, 0);
        while i < boundary.len() || j < expected_boundary.len() {
            if j == expected_boundary.len()
                || (i < boundary.len() && boundary[i] < expected_boundary[j])
            {
                report.add(Problem::NotHullEdge {
                    from: loc_rep(boundary[i].0),
                    to: loc_rep(boundary[i].1),
                });
                i += 1;
            } else if i == boundary.len() || expected_boundary[j] < boundary[i] {
                report.add(Problem::MissingHullEdge {
                    from: loc_rep(expected_boundary[j].0),
                    to: loc_rep(expected_boundary[j].1),
                });
                j += 1;
            } else {
                i += 1;
                j += 1;
            }
        }
    }

    let expected = if collinear || distinct < 3 {
        0
    } else {
        2 * distinct - hull.len() - 2
    };
    if triangles.len() != expected {
        report.add(Problem::TriangleCount {
            expected,
            found: triangles.len(),
        });
    }
    report
}

/// Multiplies all coordinates by one power of two (exact) so that their highest set bit is at
/// most 2^100 and their lowest at least 2^−200 when the spread allows, keeping the degree-4
/// predicate terms clear of overflow and underflow.
fn rescaled(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let (mut top, mut bottom) = (i32::MIN, i32::MAX);
    for &v in points.iter().flatten() {
        if v != 0.0 {
            let bits = v.to_bits();
            let biased = ((bits >> 52) & 0x7ff) as i32;
            let fraction = bits & ((1u64 << 52) - 1);
            let (significand, unit) = if biased == 0 {
                (fraction, -1074)
            } else {
                (fraction | 1 << 52, biased - 1075)
            };
            top = top.max(unit + 63 - significand.leading_zeros() as i32);
            bottom = bottom.min(unit + significand.trailing_zeros() as i32);
        }
    }
    // One zero (`-0.0 + 0.0 == +0.0`), so sorting by `total_cmp` groups equal locations.
    if top == i32::MIN || (top <= 100 && bottom >= -200) {
        return points.iter().map(|p| [p[0] + 0.0, p[1] + 0.0]).collect();
    }
    let e = if top > 100 { 100 - top } else { -200 - bottom };
    let mul = |v: f64| {
        let (mut v, mut k) = (v, e);
        while k != 0 {
            let s = k.clamp(-1000, 1000);
            v *= 2f64.powi(s);
            k -= s;
        }
        v
    };
    points
        .iter()
        .map(|p| [mul(p[0]) + 0.0, mul(p[1]) + 0.0])
        .collect()
}

/// CCW hull of the distinct locations (collinear boundary points kept), as location ids;
/// empty if all points are collinear or there are fewer than three.
fn hull_locations(pts: &[[f64; 2]], reps: &[u32]) -> Vec<u32> {
    // `reps` is sorted lexicographically already.
    if reps.len() < 3 {
        return Vec::new();
    }
    let p = |l: u32| pts[reps[l as usize] as usize];
    let first = p(0);
    let last = p(reps.len() as u32 - 1);
    if (0..reps.len() as u32).all(|l| orient(first, last, p(l)) == 0.0) {
        return Vec::new();
    }
    let mut chain: Vec<u32> = Vec::new();
    let mut build = |range: &mut dyn Iterator<Item = u32>| {
        let mut part: Vec<u32> = Vec::new();
        for l in range {
            while part.len() >= 2
                && orient(p(part[part.len() - 2]), p(part[part.len() - 1]), p(l)) < 0.0
            {
                part.pop();
            }
            part.push(l);
        }
        part.pop();
        chain.extend(part);
    };
    build(&mut (0..reps.len() as u32));
    build(&mut (0..reps.len() as u32).rev());
    chain
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> (Vec<[f64; 2]>, Vec<[u32; 3]>) {
        (
            vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.1]],
            vec![[0, 1, 2], [0, 2, 3]],
        )
    }

    #[test]
    fn accepts_a_delaunay_mesh() {
        let (p, t) = square();
        let r = check(&p, &t);
        assert!(r.is_valid(), "{r}");
        assert_eq!(r.interior_edges, 1);
    }

    #[test]
    fn rejects_clockwise() {
        let (p, mut t) = square();
        t[0] = [0, 2, 1];
        let r = check(&p, &t);
        assert!(
            r.problems
                .iter()
                .any(|x| matches!(x, Problem::Clockwise { .. })),
            "{r}"
        );
    }

    #[test]
    fn rejects_missing_triangle() {
        let (p, mut t) = square();
        t.pop();
        let r = check(&p, &t);
        assert!(!r.is_valid());
        assert!(
            r.problems.iter().any(|x| matches!(
                x,
                Problem::TriangleCount { .. } | Problem::MissingHullEdge { .. }
            )),
            "{r}"
        );
    }

    #[test]
    fn rejects_duplicated_triangle() {
        let (p, mut t) = square();
        t.push(t[0]);
        let r = check(&p, &t);
        assert!(
            r.problems
                .iter()
                .any(|x| matches!(x, Problem::RepeatedEdge { .. })),
            "{r}"
        );
    }

    #[test]
    fn rejects_flipped_edge() {
        // (0, 2.1) lies outside the circle through the other three, so only diagonal 0-2 is
        // Delaunay; the flipped diagonal 1-3 must be rejected.
        let (p, _) = square();
        let r = check(&p, &[[0, 1, 3], [1, 2, 3]]);
        assert!(
            r.problems
                .iter()
                .any(|x| matches!(x, Problem::NotDelaunay { .. })),
            "{r}"
        );
        assert_eq!(r.problem_count, 1);
    }

    #[test]
    fn rejects_missing_point_and_shared_locations() {
        let p = vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.2, 0.2], [1.0, 0.0]];
        let r = check(&p, &[[0, 1, 2]]);
        assert!(
            r.problems
                .iter()
                .any(|x| matches!(x, Problem::MissingPoint { index: 3 })),
            "{r}"
        );
        let r = check(
            &[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0], [1.0, 0.0]],
            &[[0, 1, 2], [4, 3, 2]],
        );
        assert!(
            r.problems
                .iter()
                .any(|x| matches!(x, Problem::SharedLocation { .. })),
            "{r}"
        );
    }

    #[test]
    fn collinear_hull_points_must_be_vertices() {
        // (1, 0) is on the hull edge from (0,0) to (2,0): skipping it leaves a gap.
        let p = vec![[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [1.0, 1.0]];
        let r = check(&p, &[[0, 2, 3]]);
        assert!(!r.is_valid());
        let r = check(&p, &[[0, 1, 3], [1, 2, 3]]);
        assert!(r.is_valid(), "{r}");
        assert_eq!(r.hull_points, 4);
    }
}
