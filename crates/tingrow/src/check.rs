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
    /// A point lies inside a triangle's circumcircle (after the symbolic perturbation), so the
    /// triangle is not one of the Delaunay triangulation ([`check_subset`]).
    NotEmpty { triangle: usize, point: u32 },
    /// Two triangles have the same three vertex locations ([`check_subset`]).
    RepeatedTriangle { first: usize, second: usize },
    /// A constraint segment refers to a point that does not exist ([`check_constrained`]).
    ConstraintOutOfRange { constraint: usize, index: u32 },
    /// A constraint segment's two ends are at one location ([`check_constrained`]).
    ZeroLengthConstraint { constraint: usize },
    /// A constraint segment is not a union of mesh edges: from vertex `at` (the segment's
    /// start, or the last vertex reached along it) no edge continues along the segment
    /// ([`check_constrained`]).
    ConstraintNotCovered { constraint: usize, at: u32 },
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
            Problem::NotEmpty { triangle, point } => write!(
                f,
                "point {point} is inside the circumcircle of triangle {triangle}"
            ),
            Problem::RepeatedTriangle { first, second } => {
                write!(f, "triangles {first} and {second} are the same triangle")
            }
            Problem::ConstraintOutOfRange { constraint, index } => write!(
                f,
                "constraint {constraint} refers to point {index}, which does not exist"
            ),
            Problem::ZeroLengthConstraint { constraint } => {
                write!(f, "constraint {constraint} has zero length")
            }
            Problem::ConstraintNotCovered { constraint, at } => write!(
                f,
                "constraint {constraint} is not a union of edges: no edge continues along it from vertex {at}"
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

/// A report of the mesh's size and of the inputs no check can use: non-finite points and
/// triangle indices out of range (shared by [`check`] and [`check_subset`]).
fn input_problems(points: &[[f64; 2]], triangles: &[[u32; 3]]) -> CheckReport {
    let mut report = CheckReport {
        triangles: triangles.len(),
        ..CheckReport::default()
    };
    for (i, p) in points.iter().enumerate() {
        if !(p[0].is_finite() && p[1].is_finite()) {
            report.add(Problem::NonFinitePoint { index: i });
        }
    }
    for (t, tri) in triangles.iter().enumerate() {
        for &v in tri {
            if v as usize >= points.len() {
                report.add(Problem::IndexOutOfRange {
                    triangle: t,
                    index: v,
                });
            }
        }
    }
    report
}

/// Validates a mesh against its points. See the module docs for what is checked.
pub fn check(points: &[[f64; 2]], triangles: &[[u32; 3]]) -> CheckReport {
    check_with(points, triangles, None)
}

/// Validates a constrained Delaunay triangulation (CDT) of `points` with the constraint
/// segments `constraints` (pairs of point indices), exactly and independently of the engines.
///
/// A mesh passes if and only if
///
/// 1. it passes checks 1–6 of [`check`] (a triangulation of the distinct points covering their
///    convex hull exactly once, `2V − H − 2` triangles);
/// 2. every constraint is in range, of nonzero length, and a union of mesh edges: from its
///    first end, edges collinear with it (exact `orient2d = 0`) lead, each strictly closer,
///    to its other end (ends that are duplicates resolve to the vertex at their location);
/// 3. every interior edge that is not part of a constraint is locally Delaunay under the
///    perturbation of [`check_subset`]: the opposite vertex is strictly outside (after the
///    perturbation) the circle of the triangle on the other side.
///
/// No mesh edge can cross a constraint properly: by 1 the edges of the mesh cross nowhere,
/// and by 2 each constraint is made of them. With the perturbation no four points are
/// cocircular, so the CDT is unique, and 3 characterises it (the constrained Delaunay lemma:
/// a triangulation whose unconstrained edges are all locally Delaunay is the CDT; Chew 1989,
/// Shewchuk 2008 "General-dimensional constrained Delaunay and constrained regular
/// triangulations, I", Lemma 5). Constraints on the hull are hull edges and are not tested.
///
/// ```
/// let pts = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [0.9, 0.9]];
/// let plain = tingrow::triangulate(&pts)?;
/// // The diagonal 1–3 is no Delaunay edge: the plain mesh is no CDT with it as a constraint.
/// assert!(!tingrow::check_constrained_flat(&pts, &plain.triangles, &[[1, 3]]).is_valid());
/// let cdt = tingrow::Triangulation::builder().constraints(&[[1, 3]]).build(&pts)?;
/// assert!(tingrow::check_constrained_flat(&pts, &cdt.triangles, &[[1, 3]]).is_valid());
/// # Ok::<(), tingrow::Error>(())
/// ```
pub fn check_constrained(
    points: &[[f64; 2]],
    triangles: &[[u32; 3]],
    constraints: &[[u32; 2]],
) -> CheckReport {
    check_with(points, triangles, Some(constraints))
}

/// [`check_constrained`] on a flat index list (3 per triangle).
pub fn check_constrained_flat(
    points: &[[f64; 2]],
    triangles: &[u32],
    constraints: &[[u32; 2]],
) -> CheckReport {
    let tris: Vec<[u32; 3]> = triangles
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    check_constrained(points, &tris, constraints)
}

fn check_with(
    points: &[[f64; 2]],
    triangles: &[[u32; 3]],
    constraints: Option<&[[u32; 2]]>,
) -> CheckReport {
    let mut report = input_problems(points, triangles);
    for (k, seg) in constraints.unwrap_or(&[]).iter().enumerate() {
        for &index in seg {
            if index as usize >= points.len() {
                report.add(Problem::ConstraintOutOfRange {
                    constraint: k,
                    index,
                });
            }
        }
    }
    if !report.is_valid() {
        return report;
    }
    let pts = rescaled(points);
    let (location, reps) = locations(&pts);
    let distinct = reps.len();
    report.distinct_points = distinct;
    check_orientation(&pts, triangles, &mut report);
    let used_by = check_locations_used(triangles, &location, &reps, &mut report);
    let constrained = constraints.map(|segments| {
        let ends = |v: u32| used_by[location[v as usize] as usize];
        constraint_edges(&pts, triangles, segments, ends, &mut report)
    });
    let boundary = check_edges(
        &pts,
        triangles,
        &location,
        constrained.as_deref(),
        &mut report,
    );

    // Boundary against the hull (as location pairs).
    let hull = hull_locations(&pts, &reps);
    report.hull_points = hull.len();
    let collinear = hull.is_empty();
    let loc_rep = |l: u32| {
        if used_by[l as usize] != u32::MAX {
            used_by[l as usize]
        } else {
            reps[l as usize]
        }
    };
    check_boundary(boundary, &hull, loc_rep, &mut report);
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

/// The mesh edges that make up the constraints, as sorted undirected keys (`lo << 32 | hi`,
/// mesh vertex indices); a constraint that is not a union of edges is reported. `ends` names
/// the mesh vertex at a point's location (`u32::MAX`: none, reported elsewhere).
fn constraint_edges(
    pts: &[[f64; 2]],
    triangles: &[[u32; 3]],
    segments: &[[u32; 2]],
    ends: impl Fn(u32) -> u32,
    report: &mut CheckReport,
) -> Vec<u64> {
    // Neighbours of every vertex (both directions of every half-edge), compressed rows.
    let n = pts.len();
    let mut start = vec![0u32; n + 1];
    for tri in triangles {
        for &v in tri {
            start[v as usize + 1] += 2;
        }
    }
    for i in 1..=n {
        start[i] += start[i - 1];
    }
    let mut fill = start.clone();
    let mut adj = vec![0u32; start[n] as usize];
    for tri in triangles {
        for k in 0..3 {
            let (u, v) = (tri[k], tri[(k + 1) % 3]);
            adj[fill[u as usize] as usize] = v;
            fill[u as usize] += 1;
            adj[fill[v as usize] as usize] = u;
            fill[v as usize] += 1;
        }
    }
    let lex = |p: [f64; 2], q: [f64; 2]| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1]));
    let mut keys: Vec<u64> = Vec::new();
    for (k, &[i, j]) in segments.iter().enumerate() {
        let (a, b) = (ends(i), ends(j));
        if a == u32::MAX || b == u32::MAX {
            continue;
        }
        if pts[a as usize] == pts[b as usize] {
            report.add(Problem::ZeroLengthConstraint { constraint: k });
            continue;
        }
        let (pa, pb) = (pts[a as usize], pts[b as usize]);
        // Along the segment, lexicographic order is monotone: a vertex is closer to `b` than
        // `cur` iff it is strictly between them in that order (or is `b`).
        let towards = lex(pa, pb);
        let mut cur = a;
        while cur != b {
            let pc = pts[cur as usize];
            let next = adj[start[cur as usize] as usize..start[cur as usize + 1] as usize]
                .iter()
                .copied()
                .find(|&w| {
                    let pw = pts[w as usize];
                    orient(pa, pb, pw) == 0.0
                        && lex(pc, pw) == towards
                        && lex(pw, pb) != towards.reverse()
                });
            match next {
                Some(w) => {
                    keys.push(((cur.min(w) as u64) << 32) | cur.max(w) as u64);
                    cur = w;
                }
                None => {
                    report.add(Problem::ConstraintNotCovered {
                        constraint: k,
                        at: cur,
                    });
                    break;
                }
            }
        }
    }
    keys.sort_unstable();
    keys.dedup();
    keys
}

/// The distinct locations: `location[i]` numbers point `i`'s location (in lexicographic
/// order), `reps[l]` is the first point (in that order) at location `l`.
fn locations(pts: &[[f64; 2]]) -> (Vec<u32>, Vec<u32>) {
    let n = pts.len();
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
    (location, reps)
}

/// Every triangle counter-clockwise, none degenerate.
fn check_orientation(pts: &[[f64; 2]], triangles: &[[u32; 3]], report: &mut CheckReport) {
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
}

/// Every location used by exactly one index, and by some triangle. Returns the index that
/// uses each location (`u32::MAX` for none).
fn check_locations_used(
    triangles: &[[u32; 3]],
    location: &[u32],
    reps: &[u32],
    report: &mut CheckReport,
) -> Vec<u32> {
    let mut used_by = vec![u32::MAX; reps.len()];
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
    used_by
}

/// Every half-edge under its undirected key (smaller vertex first), with its direction and
/// triangle, as `[lo, hi, triangle << 1 | backward]` (12 bytes); one sort, then each
/// undirected edge is a run of equal keys: one entry is a boundary edge, two of opposite
/// directions are an interior edge (tested for local Delaunay on the spot), anything else
/// repeats. Returns the boundary edges as location pairs.
///
/// With `constrained` (sorted keys of the constraint edges, [`constraint_edges`]) those edges
/// are not tested and the others are tested under the perturbation (the CDT is unique only
/// with it); without, the unperturbed test accepts every Delaunay triangulation.
fn check_edges(
    pts: &[[f64; 2]],
    triangles: &[[u32; 3]],
    location: &[u32],
    constrained: Option<&[u64]>,
    report: &mut CheckReport,
) -> Vec<(u32, u32)> {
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
            let (pu, pv, pw, pw2) = (
                pts[u as usize],
                pts[v as usize],
                pts[w as usize],
                pts[w2 as usize],
            );
            let bad = match constrained {
                None => robust::incircle(c(pu), c(pv), c(pw), c(pw2)) > 0.0,
                Some(keys) if keys.binary_search(&key(&edges[i])).is_ok() => false,
                Some(_) => perturbed_in_circle(pu, pv, pw, pw2),
            };
            let tested = match constrained {
                Some(keys) => keys.binary_search(&key(&edges[i])).is_err(),
                None => true,
            };
            report.interior_edges += tested as usize;
            if bad {
                report.add(Problem::NotDelaunay {
                    triangle: t as usize,
                    neighbour: t2 as usize,
                });
            }
        }
        i = j;
    }
    boundary
}

/// The boundary edges (location pairs) against the hull's edges (`hull`: its locations, CCW;
/// empty when collinear); `loc_rep` names a location by a point index for the report.
fn check_boundary(
    mut boundary: Vec<(u32, u32)>,
    hull: &[u32],
    loc_rep: impl Fn(u32) -> u32,
    report: &mut CheckReport,
) {
    let mut expected_boundary: Vec<(u32, u32)> = (0..hull.len())
        .map(|k| (hull[k], hull[(k + 1) % hull.len()]))
        .collect();
    expected_boundary.sort_unstable();
    boundary.sort_unstable();
    boundary.dedup();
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

/// Highest set bit a rescaled coordinate may have: `2^100`, so the degree-4 terms of the
/// incircle determinant stay below about `2^400`, far from overflow (`2^1024`).
///
/// The same range as the engines' working copy ([`crate::input`]); written here again on
/// purpose: the validator shares no code with what it validates.
const TOP_BIT_MAX: i32 = 100;
/// Lowest set bit a rescaled coordinate may have: `2^−200`, so the degree-4 terms stay above
/// about `2^−800`, far from underflow (`2^−1074`).
const BOTTOM_BIT_MIN: i32 = -200;
/// Largest power-of-two step of one multiplication: `2^1000` is finite, so every partial
/// product of a rescaling is exact.
const STEP_MAX: i32 = 1000;

/// Multiplies all coordinates by one power of two (exact) so that their highest set bit is at
/// most [`TOP_BIT_MAX`] and their lowest at least [`BOTTOM_BIT_MIN`] when the spread allows,
/// keeping the degree-4 predicate terms clear of overflow and underflow.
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
    if top == i32::MIN || (top <= TOP_BIT_MAX && bottom >= BOTTOM_BIT_MIN) {
        return points.iter().map(|p| [p[0] + 0.0, p[1] + 0.0]).collect();
    }
    let e = if top > TOP_BIT_MAX {
        TOP_BIT_MAX - top
    } else {
        BOTTOM_BIT_MIN - bottom
    };
    let mul = |v: f64| {
        let (mut v, mut k) = (v, e);
        while k != 0 {
            let s = k.clamp(-STEP_MAX, STEP_MAX);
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

/// Checks that every triangle given is a triangle of *the* Delaunay triangulation of
/// `points` — the one the engines make, with cocircular ties broken by the symbolic
/// perturbation of [`crate::predicates`] — without asking that all of it be given: a TIN
/// trimmed by `--max-edge`, a tile, a region. Written independently of the engines: it uses
/// only `robust`'s `orient2d` and `incircle` and restates the perturbation rule.
///
/// A mesh passes if and only if
///
/// 1. every index is in range and every point finite;
/// 2. every triangle is strictly counter-clockwise (exact `orient2d > 0`);
/// 3. no two triangles have the same three vertex locations;
/// 4. no point at another location lies in a triangle's circumcircle, exactly, with a point
///    exactly on it decided by the perturbation: the lifted coordinate `x² + y²` of each point
///    is raised by `ε^rank`, the lexicographically largest `(x, y)` point the most, so the
///    sign of an exact zero is that of the largest point's coefficient in the determinant.
///
/// Under the perturbation no four points are cocircular, so the Delaunay triangulation is
/// unique and its triangles are exactly the triangles whose perturbed circumdisk holds no
/// other point (each is a lower facet of the lifted points); 2 and 4 make every triangle one
/// of them, 3 makes them distinct, and distinct triangles of one triangulation never
/// overlap.
///
/// The points are indexed by a uniform grid (about two a cell); each triangle's disk is
/// searched by a flood from its first vertex's cell over the cells whose rectangle may meet
/// the disk, by a float bound on the incircle polynomial that is proven conservative below,
/// so the work is about the number of cells the disks cover. A nearly degenerate triangle
/// whose bound cannot be trusted searches every cell.
///
/// ```
/// let pts = [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [4.0, 3.0], [2.0, 1.0]];
/// let tri = tingrow::triangulate(&pts)?;
/// // Any subset of the triangles passes; a triangle of another triangulation does not.
/// let first = [[tri.triangles[0], tri.triangles[1], tri.triangles[2]]];
/// assert!(tingrow::check_subset(&pts, &first).is_valid());
/// assert!(!tingrow::check_subset(&pts, &[[0, 1, 3]]).is_valid());
/// # Ok::<(), tingrow::Error>(())
/// ```
pub fn check_subset(points: &[[f64; 2]], triangles: &[[u32; 3]]) -> CheckReport {
    let mut report = input_problems(points, triangles);
    if !report.is_valid() {
        return report;
    }
    let n = points.len();
    let pts = rescaled(points);
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_unstable_by(|&a, &b| {
        let (p, q) = (pts[a as usize], pts[b as usize]);
        p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1]))
    });
    let mut location = vec![0u32; n];
    let mut distinct = 0u32;
    for (k, &i) in order.iter().enumerate() {
        if k > 0 && pts[i as usize] != pts[order[k - 1] as usize] {
            distinct += 1;
        }
        location[i as usize] = distinct;
    }
    drop(order);
    report.distinct_points = if n == 0 { 0 } else { distinct as usize + 1 };

    let mut good = vec![true; triangles.len()];
    for (t, tri) in triangles.iter().enumerate() {
        let o = orient(
            pts[tri[0] as usize],
            pts[tri[1] as usize],
            pts[tri[2] as usize],
        );
        if o < 0.0 {
            report.add(Problem::Clockwise { triangle: t });
            good[t] = false;
        } else if o == 0.0 {
            report.add(Problem::Degenerate { triangle: t });
            good[t] = false;
        }
    }
    let mut keys: Vec<([u32; 3], u32)> = triangles
        .iter()
        .enumerate()
        .map(|(t, tri)| {
            let mut k = tri.map(|v| location[v as usize]);
            k.sort_unstable();
            (k, t as u32)
        })
        .collect();
    keys.sort_unstable();
    for w in keys.windows(2) {
        if w[0].0 == w[1].0 {
            report.add(Problem::RepeatedTriangle {
                first: w[0].1 as usize,
                second: w[1].1 as usize,
            });
        }
    }
    drop(keys);

    let grid = Grid::new(&pts);
    let mut stamp = vec![u32::MAX; grid.cells()];
    let mut stack: Vec<u32> = Vec::new();
    for (t, tri) in triangles.iter().enumerate() {
        if !good[t] {
            continue;
        }
        let [a, b, c3] = tri.map(|v| pts[v as usize]);
        let disk = DiskBound::new(a, b, c3);
        let locs = tri.map(|v| location[v as usize]);
        let start = grid.cell_of(a);
        stack.clear();
        stack.push(start);
        stamp[start as usize] = t as u32;
        let mut bad: Option<u32> = None;
        while let Some(cell) = stack.pop() {
            for &p in grid.points(cell) {
                let l = location[p as usize];
                if locs.contains(&l) {
                    continue;
                }
                if perturbed_in_circle(a, b, c3, pts[p as usize]) {
                    bad = Some(bad.map_or(p, |q| q.min(p)));
                }
            }
            let (cx, cy) = (cell % grid.nx, cell / grid.nx);
            let mut visit = |x: u32, y: u32| {
                let next = y * grid.nx + x;
                if stamp[next as usize] != t as u32 && disk.may_meet(grid.rect(x, y)) {
                    stamp[next as usize] = t as u32;
                    stack.push(next);
                }
            };
            if cx > 0 {
                visit(cx - 1, cy);
            }
            if cx + 1 < grid.nx {
                visit(cx + 1, cy);
            }
            if cy > 0 {
                visit(cx, cy - 1);
            }
            if cy + 1 < grid.ny {
                visit(cx, cy + 1);
            }
        }
        if let Some(point) = bad {
            report.add(Problem::NotEmpty { triangle: t, point });
        }
    }
    report
}

/// Lexicographic `(x, y)` order.
fn lex_greater(p: [f64; 2], q: [f64; 2]) -> bool {
    p[0] > q[0] || (p[0] == q[0] && p[1] > q[1])
}

/// Is `d` inside the circle through the CCW triangle `(a, b, c)`, with an exact zero decided
/// by the perturbation (see [`check_subset`])? With lifted coordinates `w`, the incircle
/// determinant's coefficients are `∂/∂w_a = orient(b,c,d)`, `∂/∂w_b = −orient(a,c,d)`,
/// `∂/∂w_c = orient(a,b,d)` and `∂/∂w_d = −orient(a,b,c)`; the lexicographically largest
/// point's nonzero coefficient decides.
fn perturbed_in_circle(a: [f64; 2], b: [f64; 2], c3: [f64; 2], d: [f64; 2]) -> bool {
    let s = robust::incircle(c(a), c(b), c(c3), c(d));
    if s != 0.0 {
        return s > 0.0;
    }
    let mut four = [(a, 0u8), (b, 1), (c3, 2), (d, 3)];
    // Descending lexicographic order (insertion sort of four).
    for i in 1..4 {
        let mut j = i;
        while j > 0 && lex_greater(four[j].0, four[j - 1].0) {
            four.swap(j, j - 1);
            j -= 1;
        }
    }
    for (_, which) in four {
        let k = match which {
            0 => orient(b, c3, d),
            1 => -orient(a, c3, d),
            2 => orient(a, b, d),
            _ => -orient(a, b, c3),
        };
        if k != 0.0 {
            return k > 0.0;
        }
    }
    false
}

/// A uniform grid over the points: cells of about two points, each cell's points listed.
struct Grid {
    nx: u32,
    ny: u32,
    x0: f64,
    y0: f64,
    x1: f64,
    y1: f64,
    w: f64,
    h: f64,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl Grid {
    fn new(pts: &[[f64; 2]]) -> Grid {
        let mut b = [
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in pts {
            b = [
                b[0].min(p[0]),
                b[1].min(p[1]),
                b[2].max(p[0]),
                b[3].max(p[1]),
            ];
        }
        let cells = (pts.len() / 2).clamp(1, 1 << 26) as f64;
        let (wx, wy) = ((b[2] - b[0]).max(0.0), (b[3] - b[1]).max(0.0));
        let (nx, ny) = if wx > 0.0 && wy > 0.0 {
            let nx = (cells * wx / wy).sqrt().clamp(1.0, cells);
            (nx, (cells / nx).clamp(1.0, cells))
        } else if wx > 0.0 {
            (cells, 1.0)
        } else {
            (1.0, cells.max(1.0))
        };
        let (nx, ny) = (nx.ceil() as u32, ny.ceil() as u32);
        let (w, h) = (
            if wx > 0.0 { wx / nx as f64 } else { 1.0 },
            if wy > 0.0 { wy / ny as f64 } else { 1.0 },
        );
        let mut g = Grid {
            nx,
            ny,
            x0: if b[0].is_finite() { b[0] } else { 0.0 },
            y0: if b[1].is_finite() { b[1] } else { 0.0 },
            x1: if b[2].is_finite() { b[2] } else { 0.0 },
            y1: if b[3].is_finite() { b[3] } else { 0.0 },
            w,
            h,
            start: vec![0; nx as usize * ny as usize + 1],
            items: vec![0; pts.len()],
        };
        let cell: Vec<u32> = pts.iter().map(|&p| g.cell_of(p)).collect();
        for &k in &cell {
            g.start[k as usize + 1] += 1;
        }
        for i in 1..g.start.len() {
            g.start[i] += g.start[i - 1];
        }
        let mut fill = g.start.clone();
        for (i, &k) in cell.iter().enumerate() {
            g.items[fill[k as usize] as usize] = i as u32;
            fill[k as usize] += 1;
        }
        g
    }

    fn cells(&self) -> usize {
        self.nx as usize * self.ny as usize
    }

    /// The cell of a point: a monotone function of each coordinate, so every column (row) of
    /// cells is an interval of x (y), and the cells partition the plane into rectangles.
    fn cell_of(&self, p: [f64; 2]) -> u32 {
        let ix = (((p[0] - self.x0) / self.w) as i64).clamp(0, self.nx as i64 - 1) as u32;
        let iy = (((p[1] - self.y0) / self.h) as i64).clamp(0, self.ny as i64 - 1) as u32;
        iy * self.nx + ix
    }

    fn points(&self, cell: u32) -> &[u32] {
        &self.items[self.start[cell as usize] as usize..self.start[cell as usize + 1] as usize]
    }

    /// A rectangle that contains every point that cell `(x, y)` can hold: the nominal cell
    /// widened by far more than the rounding of `cell_of` can move a boundary (a few units in
    /// the last place), clipped to the points' bounding box (exact: no point lies outside it).
    /// The clipped cells still partition the box, so the cells that meet the convex set
    /// disk ∩ box are 4-connected and the flood from a vertex's cell finds them all.
    fn rect(&self, x: u32, y: u32) -> [f64; 4] {
        let side = |o: f64, end: f64, s: f64, k: u32| {
            let lo = o + k as f64 * s;
            let hi = o + (k + 1) as f64 * s;
            let m = 1e-12 * (o.abs() + hi.abs() + s);
            ((lo - m).max(o), (hi + m).min(end))
        };
        let (x0, x1) = side(self.x0, self.x1, self.w, x);
        let (y0, y1) = side(self.y0, self.y1, self.h, y);
        [x0, y0, x1.max(x0), y1.max(y0)]
    }
}

/// A conservative test of whether a rectangle may meet the closed circumdisk of a CCW
/// triangle `(a, b, c)`.
///
/// With `a` at the origin, a point `p` is inside, on or outside the circle as
/// `λ(p) = A·|p|² + u_x·p_x + u_y·p_y` is negative, zero or positive, where
/// `A = b_x c_y − b_y c_x > 0` and `u = (b_y|c|² − c_y|b|², c_x|b|² − b_x|c|²)` (multiply
/// `|p − m|² − |m|²` by `A`, `m` the centre). `λ` separates into `f(p_x) + g(p_y)` with
/// `f(x) = A x² + u_x x`, whose minimum over an interval is `−u_x²/4A` when the vertex
/// `−u_x/2A` is inside it and the smaller end value otherwise. Computed in floating point
/// from rounded `b − a`, `c − a`: every input, product and sum carries a relative error of at
/// most ε = 2⁻⁵³, so `|Ã − A| ≤ δA = 8ε(|b_x c_y| + |b_y c_x|)` and
/// `|ũ − u| ≤ δu = 16ε(|b_y||c|² + |c_y||b|²)` (and alike for `u_y`) with room to spare; over
/// a rectangle with `|p| ≤ M`, the true `λ` is at least the float minimum less
/// `δA·M² + (δu_x + δu_y)·M + 16ε(|Ã|M² + (|ũ_x| + |ũ_y|)M + |f_min| + |g_min|)`. A
/// rectangle whose lower bound is positive lies strictly outside: it is skipped. When
/// `Ã ≤ 4δA` the bound is not trusted and no rectangle is skipped.
struct DiskBound {
    a: [f64; 2],
    big_a: f64,
    ux: f64,
    uy: f64,
    err_a: f64,
    err_u: f64,
    trusted: bool,
}

impl DiskBound {
    fn new(a: [f64; 2], b: [f64; 2], c3: [f64; 2]) -> DiskBound {
        const EPS: f64 = f64::EPSILON / 2.0;
        let (bx, by) = (b[0] - a[0], b[1] - a[1]);
        let (cx, cy) = (c3[0] - a[0], c3[1] - a[1]);
        let big_a = bx * cy - by * cx;
        let err_a = 8.0 * EPS * ((bx * cy).abs() + (by * cx).abs());
        let (b2, c2) = (bx * bx + by * by, cx * cx + cy * cy);
        let ux = by * c2 - cy * b2;
        let uy = cx * b2 - bx * c2;
        let err_u = 16.0 * EPS * (by.abs() * c2 + cy.abs() * b2 + cx.abs() * b2 + bx.abs() * c2);
        DiskBound {
            a,
            big_a,
            ux,
            uy,
            err_a,
            err_u,
            trusted: big_a.is_finite() && big_a > 4.0 * err_a && err_u.is_finite(),
        }
    }

    fn may_meet(&self, r: [f64; 4]) -> bool {
        if !self.trusted {
            return true;
        }
        const EPS: f64 = f64::EPSILON / 2.0;
        // The rectangle relative to `a`, widened by the rounding of the subtraction.
        let shift = |lo: f64, hi: f64, o: f64| {
            let (l, h) = (lo - o, hi - o);
            (l - 2.0 * EPS * l.abs(), h + 2.0 * EPS * h.abs())
        };
        let (x0, x1) = shift(r[0], r[2], self.a[0]);
        let (y0, y1) = shift(r[1], r[3], self.a[1]);
        let min_of = |u: f64, lo: f64, hi: f64| {
            let v = -u / (2.0 * self.big_a);
            if lo <= v && v <= hi {
                -u * u / (4.0 * self.big_a)
            } else {
                let f = |x: f64| self.big_a * x * x + u * x;
                f(lo).min(f(hi))
            }
        };
        let fmin = min_of(self.ux, x0, x1);
        let gmin = min_of(self.uy, y0, y1);
        let m = x0.abs().max(x1.abs()).hypot(y0.abs().max(y1.abs())) * (1.0 + 4.0 * EPS);
        let m2 = m * m;
        let slack = self.err_a * m2
            + self.err_u * m
            + 16.0
                * EPS
                * (self.big_a * m2 + (self.ux.abs() + self.uy.abs()) * m + fmin.abs() + gmin.abs())
            + f64::MIN_POSITIVE;
        let lower = fmin + gmin - slack;
        // NaN (an overflow) means "cannot tell": search it.
        lower.is_nan() || lower <= 0.0
    }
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
