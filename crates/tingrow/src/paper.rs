//! The paper's three algorithms, faithfully, for its experiment (You, Tang & Song 2016, §5).
//!
//! All three expand directed edges first-in-first-out, orient triangles counter-clockwise
//! (§2.4), and pick the third point by the maximum-angle rule (§2.5), evaluated here with the
//! crate's exact perturbed incircle so that they terminate on grids and cocircular sets too.
//! The third-point search is brute force, as in the paper. They differ only where the paper
//! says:
//!
//! * **A** — start edge: point 0 and its nearest neighbour (exact distance comparison, see
//!   [`start_edge_a`]); every new triangle is looked up in the triangle list (a linear search)
//!   and dropped if already there; both new edges are always queued, so each edge is searched
//!   from both sides; an edge with no point on its left is a hull edge and yields nothing.
//! * **B** — start edge: the hull edge `H0 → H1`; the §2.1 rule: a hull edge is not queued,
//!   an edge whose reverse is queued removes the reverse, any other edge is queued.
//! * **C** — B plus closed-point removal and the priority point (§2.3). A point is closed when
//!   it has had a triangle and has no queued edge (the exact form of "angle sum = 360°", see
//!   [`crate::growth`]); it leaves the candidate set. The priority point rule: a new edge that
//!   contains the priority point goes to the front of the queue, others to the back; when
//!   there is no live priority point, the endpoint of the new edge that belongs to the base
//!   edge becomes the priority point and its queued edges move to the front.
//!
//! **Self-checks.** A run stops with [`Error::TriangleLimit`] if it would make more than the
//! `2V − H − 2` triangles every triangulation of the points has. A finished run is checked
//! before its triangles are returned: exactly `2V − H − 2` triangles, no directed edge in two
//! triangles, every point a vertex; A's start edge is checked to be a Delaunay edge, and B and
//! C fail if a queued edge has no third point. A broken invariant is [`Error::Internal`]
//! (working ids; the pipeline maps them to input indices), never a returned mesh.
//!
//! **Why A needs an exact nearest neighbour.** The nearest neighbour `q` of `p` is always a
//! Delaunay edge: a point `r` in the closed disk with diameter `pq` would see `pq` at an angle
//! of at least 90°, so `|pr|² + |qr|² ≤ |pq|²` and `|pr| < |pq|`. That disk is empty of other
//! points, so `pq` is an edge of every Delaunay triangulation, the perturbed one included. A
//! nearest neighbour by *float* distance is not: with points at very different scales along
//! nearly one line (`(12, −12)`, `(2.8e−40, −2.8e−40)`, `(0, 0)`), the rounded squared distances
//! tie, the first candidate wins, and the "nearest" neighbour can have another point on the
//! open segment between them. Growth from that non-edge makes overlapping triangles (edges
//! used twice, points missing, or [`Error::TriangleLimit`]); the incircle check of the start
//! edge that followed could not see a point on the segment itself (it is neither left nor
//! right of it).

use rustc_hash::{FxHashMap, FxHashSet};
use std::collections::VecDeque;

use crate::error::{Error, Invariant};
use crate::growth::GrowthCounters;
use crate::growth::CONTROL_EVERY;
use crate::mesh::{checked_twins, edge_key, NONE};
use crate::predicates::{cmp_dist2, on_open_segment, Point, Predicates};
use crate::{Algorithm, Control};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Variant {
    A,
    B,
    C,
}

impl Variant {
    fn algorithm(self) -> Algorithm {
        match self {
            Variant::A => Algorithm::PaperA,
            Variant::B => Algorithm::PaperB,
            Variant::C => Algorithm::PaperC,
        }
    }
}

pub(crate) struct PaperOutput {
    pub triangles: Vec<u32>,
    /// Twin of each half-edge (`NONE` on the hull), built by the final self-check.
    pub halfedges: Vec<u32>,
    /// The paper's counters (`pending_peak` is its k); no cells or rounds (no index).
    pub counters: GrowthCounters,
}

struct Run<'a> {
    pts: &'a [Point],
    preds: Predicates,
    evaluated: u64,
    searches: u64,
    /// The brute-force searches are long: the control is asked every so many evaluations.
    control: &'a dyn Control,
    next_check: u64,
    cancelled: bool,
}

/// Point evaluations between two calls of the control (a few milliseconds of work).
const EVALUATIONS_PER_CHECK: u64 = 1 << 20;

impl Run<'_> {
    /// Brute-force third point left of `a → b` among `candidates` (eq. 3 via exact incircle).
    fn third_point(&mut self, a: u32, b: u32, candidates: &[u32]) -> u32 {
        self.searches += 1;
        if self.evaluated >= self.next_check {
            self.next_check = self.evaluated + EVALUATIONS_PER_CHECK;
            if !self.control.keep_going(self.evaluated, 0) {
                self.cancelled = true;
            }
        }
        if self.cancelled {
            return NONE;
        }
        let (pa, pb) = (self.pts[a as usize], self.pts[b as usize]);
        let mut best = NONE;
        for &p in candidates {
            self.evaluated += 1;
            if p == a || p == b {
                continue;
            }
            let pp = self.pts[p as usize];
            if !self.preds.left_of(pa, pb, pp) {
                continue;
            }
            if best == NONE || self.preds.in_circle(pa, pb, self.pts[best as usize], pp) {
                best = p;
            }
        }
        best
    }
}

/// The pending list N: a deque with lazy deletion and a set of the edges really in it.
#[derive(Default)]
struct Pending {
    queue: VecDeque<u64>,
    live: FxHashSet<u64>,
    peak: u64,
}

impl Pending {
    fn push_back(&mut self, k: u64) {
        self.live.insert(k);
        self.queue.push_back(k);
        self.peak = self.peak.max(self.live.len() as u64);
    }
    fn push_front(&mut self, k: u64) {
        self.live.insert(k);
        self.queue.push_front(k);
        self.peak = self.peak.max(self.live.len() as u64);
    }
    fn remove(&mut self, k: u64) -> bool {
        self.live.remove(&k)
    }
    fn contains(&self, k: u64) -> bool {
        self.live.contains(&k)
    }
    fn pop(&mut self) -> Option<u64> {
        while let Some(k) = self.queue.pop_front() {
            if self.live.remove(&k) {
                return Some(k);
            }
        }
        None
    }
}

/// The count limit and the caller's control, checked after every triangle.
struct Progress<'a> {
    limit: usize,
    next_check: usize,
    control: &'a dyn Control,
}

impl Progress<'_> {
    /// `made` triangles so far: more than the limit is [`Error::TriangleLimit`]; every
    /// [`CONTROL_EVERY`] triangles the control may cancel.
    fn made(&mut self, made: usize) -> Result<(), Error> {
        if made > self.limit {
            return Err(Error::TriangleLimit { limit: self.limit });
        }
        if made >= self.next_check {
            self.next_check += CONTROL_EVERY;
            if !self.control.keep_going(made as u64, self.limit as u64) {
                return Err(Error::Cancelled);
            }
        }
        Ok(())
    }
}

/// What a run made: triangles, the pending list's peak (the paper's k), closed points.
struct Made {
    triangles: Vec<u32>,
    peak: u64,
    closed_points: u64,
}

impl Variant {
    fn internal(self, invariant: Invariant) -> Error {
        Error::Internal {
            algorithm: self.algorithm(),
            invariant,
        }
    }
}

/// Runs one of the algorithms on the distinct working points `pts` with CCW hull `hull`;
/// `expected` is `2V − H − 2`.
pub(crate) fn run(
    variant: Variant,
    pts: &[Point],
    hull: &[u32],
    expected: usize,
    control: &dyn Control,
) -> Result<PaperOutput, Error> {
    let n = pts.len();
    let mut run = Run {
        pts,
        preds: Predicates::default(),
        evaluated: 0,
        searches: 0,
        control,
        next_check: EVALUATIONS_PER_CHECK,
        cancelled: false,
    };
    let mut progress = Progress {
        limit: expected,
        next_check: CONTROL_EVERY,
        control,
    };
    let all: Vec<u32> = (0..n as u32).collect();
    let made = match variant {
        Variant::A => grow_a(&mut run, &all, hull, &mut progress)?,
        Variant::B | Variant::C => grow_bc(variant, &mut run, &all, hull, &mut progress)?,
    };
    let halfedges = checked_twins(&made.triangles, n, expected).map_err(|i| variant.internal(i))?;
    Ok(PaperOutput {
        triangles: made.triangles,
        halfedges,
        counters: GrowthCounters {
            pending_peak: made.peak,
            points_evaluated: run.evaluated,
            closed_points: made.closed_points,
            searches: run.searches,
            predicates: run.preds.counts,
            ..GrowthCounters::default()
        },
    })
}

/// Algorithm A: from the nearest-neighbour start edge, both new edges always queued, new
/// triangles looked up in the triangle list.
fn grow_a(
    run: &mut Run<'_>,
    all: &[u32],
    hull: &[u32],
    progress: &mut Progress<'_>,
) -> Result<Made, Error> {
    let (p, q) = start_edge_a(run, all);
    if !start_edge_is_delaunay(run, all, hull, p, q) {
        return Err(Variant::A.internal(Invariant::StartEdge { a: p, b: q }));
    }
    if run.cancelled {
        return Err(Error::Cancelled);
    }
    let mut triangles: Vec<u32> = Vec::new();
    let mut queue: VecDeque<(u32, u32)> = VecDeque::from([(p, q), (q, p)]);
    let mut peak = 2u64;
    while let Some((i, j)) = queue.pop_front() {
        let k = run.third_point(i, j, all);
        if run.cancelled {
            return Err(Error::Cancelled);
        }
        if k == NONE {
            continue;
        }
        // Linear search of the triangle list, as in the paper's experiment.
        let duplicate = triangles.chunks_exact(3).any(|t| {
            (t[0] == i && t[1] == j && t[2] == k)
                || (t[0] == j && t[1] == k && t[2] == i)
                || (t[0] == k && t[1] == i && t[2] == j)
        });
        if duplicate {
            continue;
        }
        triangles.extend_from_slice(&[i, j, k]);
        progress.made(triangles.len() / 3)?;
        queue.push_back((k, j));
        queue.push_back((i, k));
        peak = peak.max(queue.len() as u64);
    }
    Ok(Made {
        triangles,
        peak,
        closed_points: 0,
    })
}

/// Algorithm C's state beyond B: the candidate set with removal, queued-edge counts, and the
/// priority point.
struct Closing {
    alive: Vec<u32>,
    /// Position of each point in `alive`, or `NONE` once closed.
    slot: Vec<u32>,
    count: Vec<u32>,
    has_triangle: Vec<bool>,
    closed_points: u64,
    priority: u32,
}

impl Closing {
    fn new(n: usize) -> Closing {
        Closing {
            alive: (0..n as u32).collect(),
            slot: (0..n as u32).collect(),
            count: vec![0; n],
            has_triangle: vec![false; n],
            closed_points: 0,
            priority: NONE,
        }
    }

    /// Queues the new edge `e = u → v` by the priority-point rule (`older`: its endpoint on
    /// the base edge).
    fn queue(&mut self, pending: &mut Pending, u: u32, v: u32, older: u32) {
        let e = edge_key(u, v);
        self.count[u as usize] += 1;
        self.count[v as usize] += 1;
        if self.priority != NONE {
            if u == self.priority || v == self.priority {
                pending.push_front(e);
            } else {
                pending.push_back(e);
            }
        } else {
            self.priority = older;
            let mine: Vec<u64> = pending
                .queue
                .iter()
                .copied()
                .filter(|&q| {
                    pending.contains(q) && ((q >> 32) as u32 == older || q as u32 == older)
                })
                .collect();
            for q in mine.into_iter().rev() {
                pending.push_front(q);
            }
            pending.push_front(e);
        }
    }

    /// Removes the points of the new triangle that are closed from the candidate set.
    fn close(&mut self, tri: [u32; 3]) {
        for v in tri {
            if self.has_triangle[v as usize]
                && self.count[v as usize] == 0
                && self.slot[v as usize] != NONE
            {
                let s = self.slot[v as usize] as usize;
                let last = *self.alive.last().expect("alive point");
                self.alive.swap_remove(s);
                if last != v {
                    self.slot[last as usize] = s as u32;
                }
                self.slot[v as usize] = NONE;
                self.closed_points += 1;
            }
        }
        if self.priority != NONE && self.slot[self.priority as usize] == NONE {
            self.priority = NONE;
        }
    }
}

/// Algorithms B and C: from the hull edge `H0 → H1` by the §2.1 rule; C also closes points and
/// orders by the priority point.
fn grow_bc(
    variant: Variant,
    run: &mut Run<'_>,
    all: &[u32],
    hull: &[u32],
    progress: &mut Progress<'_>,
) -> Result<Made, Error> {
    let mut hull_next: FxHashMap<u32, u32> = FxHashMap::default();
    for k in 0..hull.len() {
        hull_next.insert(hull[k], hull[(k + 1) % hull.len()]);
    }
    let is_hull_edge = |u: u32, v: u32| hull_next.get(&u) == Some(&v);
    let mut pending = Pending::default();
    let mut closing = (variant == Variant::C).then(|| Closing::new(all.len()));
    let mut triangles: Vec<u32> = Vec::new();
    // The base edge i → j is expanded on its left.
    let (mut i, mut j) = (hull[0], hull[1]);
    loop {
        let candidates: &[u32] = closing.as_ref().map_or(all, |c| &c.alive);
        let k = run.third_point(i, j, candidates);
        if run.cancelled {
            return Err(Error::Cancelled);
        }
        if k == NONE {
            // Only a hull edge has no point on its left, and hull edges are never queued.
            return Err(variant.internal(Invariant::NoThirdPoint { a: i, b: j }));
        }
        triangles.extend_from_slice(&[i, j, k]);
        progress.made(triangles.len() / 3)?;
        if let Some(c) = &mut closing {
            // The base edge left the queue when it was popped.
            for v in [i, j, k] {
                c.has_triangle[v as usize] = true;
            }
        }
        let mut queued: [Option<(u32, u32, u32)>; 2] = [None, None];
        for (slot_no, (u, v, older)) in [(k, j, j), (i, k, i)].into_iter().enumerate() {
            if is_hull_edge(v, u) {
                continue;
            }
            if pending.remove(edge_key(v, u)) {
                if let Some(c) = &mut closing {
                    c.count[u as usize] -= 1;
                    c.count[v as usize] -= 1;
                }
                continue;
            }
            queued[slot_no] = Some((u, v, older));
        }
        for (u, v, older) in queued.into_iter().flatten() {
            match &mut closing {
                Some(c) => c.queue(&mut pending, u, v, older),
                None => pending.push_back(edge_key(u, v)),
            }
        }
        if let Some(c) = &mut closing {
            c.close([i, j, k]);
        }
        let Some(e) = pending.pop() else { break };
        (i, j) = ((e >> 32) as u32, e as u32);
        if let Some(c) = &mut closing {
            c.count[i as usize] -= 1;
            c.count[j as usize] -= 1;
        }
    }
    Ok(Made {
        triangles,
        peak: pending.peak,
        closed_points: closing.map_or(0, |c| c.closed_points),
    })
}

/// Algorithm A's start edge: point 0 and its nearest neighbour, by exact comparison of squared
/// distances ([`cmp_dist2`]; of equally near points the first). It is a Delaunay edge (module
/// docs), so no fallback is needed; [`start_edge_is_delaunay`] checks it all the same.
fn start_edge_a(run: &Run<'_>, all: &[u32]) -> (u32, u32) {
    let p = 0u32;
    let pp = run.pts[0];
    let mut q = 1u32;
    for &c in all.iter().skip(2) {
        if cmp_dist2(pp, run.pts[c as usize], run.pts[q as usize]) == std::cmp::Ordering::Less {
            q = c;
        }
    }
    (p, q)
}

/// Self-check of A's start edge `p — q` (exact): no point on the open segment, and either both
/// sides have a point and the circle through `p`, `q` and the best point on the left does not
/// contain the best point on the right (perturbed), or one side is empty and `p`, `q` are
/// consecutive hull points.
fn start_edge_is_delaunay(run: &mut Run<'_>, all: &[u32], hull: &[u32], p: u32, q: u32) -> bool {
    let pts = run.pts;
    let (pp, pq) = (pts[p as usize], pts[q as usize]);
    if all
        .iter()
        .any(|&r| on_open_segment(&mut run.preds, pp, pq, pts[r as usize]))
    {
        return false;
    }
    let left = run.third_point(p, q, all);
    let right = run.third_point(q, p, all);
    if left == NONE || right == NONE {
        return (0..hull.len()).any(|k| {
            let e = (hull[k], hull[(k + 1) % hull.len()]);
            e == (p, q) || e == (q, p)
        });
    }
    !run.preds.in_circle(
        pts[p as usize],
        pts[q as usize],
        pts[left as usize],
        pts[right as usize],
    )
}
