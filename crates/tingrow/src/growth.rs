//! The production engine, `growth`: priority-point triangulation growth over the grid index.
//!
//! The mesh grows from one hull edge. A *pending* edge is a half-edge of an existing triangle
//! whose twin does not exist yet and that is not a hull edge; the triangle on its far side is
//! made next by finding the third point (see [`Engine::find_third`]). For each new triangle
//! the paper's §2.1 rule applies to its two new edges: a hull edge is never expanded; an edge
//! whose reverse is pending is matched with it (both now have their two triangles); any other
//! edge becomes pending. Triangles are never revisited.
//!
//! **Closed points (exact).** A point is closed when it has had a triangle and has no pending
//! edge left. This equals the paper's "angle sum reaches 360°": the pending edges are exactly
//! the non-hull directed edges with a triangle on one side only, and any gap in a point's fan
//! is bordered by such an edge, so a point with a triangle and no pending edge has a complete
//! fan. At a hull point the fan is bounded by its two hull edges, which are never pending, so
//! the same rule closes it once its fan fills the interior angle (the paper never closes hull
//! points; closing them is equally safe because no later triangle can use them). Closed points
//! are removed from the index, so later searches never look at them.
//!
//! **Order (the priority point, §2.3).** New edges that contain the current priority point go
//! to the front of the queue, others to the back. When there is no live priority point, the
//! endpoint of the new edge that belongs to the base edge (the older vertex, which is closest to
//! closing) becomes the priority point, and its other pending edge (found by walking its fan)
//! moves to the front as well. Correctness does not depend on the order; it decides how soon
//! points close and how long the pending list gets (reported as `pending_peak`).

use rustc_hash::FxHashMap;
use std::collections::VecDeque;

use crate::error::Error;
use crate::index::{CellVisitor, GridIndex, NONE};
use crate::predicates::{box_may_reach_left, surely_obtuse_at, CircumDisk, Point, PredicateCounts, Predicates};
use crate::Control;

pub(crate) const HAS_TRIANGLE: u8 = 0x80;
pub(crate) const CLOSED: u8 = 0x40;
pub(crate) const HULL: u8 = 0x20;
const COUNT_MASK: u8 = 0x1f;
const COUNT_OVERFLOW: u8 = 0x1f;

/// Pencil-circle parameter of the first search round: the first query box covers the circle
/// through the base edge whose centre lies `S0·|ab|` left of the edge's midpoint, i.e. every
/// third point whose angle exceeds `arccot(2·S0)` ≈ 40°.
const S0: f64 = 0.6;

/// How often (in triangles) the engine calls its [`Control`].
pub(crate) const CONTROL_EVERY: usize = 1 << 16;

#[inline(always)]
pub(crate) fn next_halfedge(e: u32) -> u32 {
    if e % 3 == 2 {
        e - 2
    } else {
        e + 1
    }
}

#[inline(always)]
pub(crate) fn prev_halfedge(e: u32) -> u32 {
    if e % 3 == 0 {
        e + 2
    } else {
        e - 1
    }
}

#[inline(always)]
fn key(from: u32, to: u32) -> u64 {
    ((from as u64) << 32) | to as u64
}

/// Queue discipline (the priority-point rule is the default; FIFO is the paper's B order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Discipline {
    Priority,
    #[allow(dead_code)]
    Fifo,
}

/// Counters of one growth run.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct GrowthCounters {
    pub pending_peak: u64,
    pub points_evaluated: u64,
    pub cells_visited: u64,
    pub search_rounds: u64,
    pub searches: u64,
    pub closed_points: u64,
    pub stale_pops: u64,
    pub predicates: PredicateCounts,
}

/// The growth engine over working points `pts` (ids are positions).
pub(crate) struct Engine<'a> {
    pts: &'a [Point],
    index: GridIndex,
    root_box: [f64; 4],
    state: Vec<u8>,
    overflow: FxHashMap<u32, u32>,
    hull_next: FxHashMap<u32, u32>,
    pub triangles: Vec<u32>,
    pub halfedges: Vec<u32>,
    pending: FxHashMap<u64, u32>,
    queue: VecDeque<u32>,
    priority: u32,
    discipline: Discipline,
    limit: usize,
    preds: Predicates,
    pub counters: GrowthCounters,
}

impl<'a> Engine<'a> {
    /// `hull`: CCW hull (working ids); `triangle_limit`: the exact triangle count expected.
    pub fn new(pts: &'a [Point], index: GridIndex, hull: &[u32], triangle_limit: usize, discipline: Discipline) -> Self {
        let mut state = vec![0u8; pts.len()];
        let mut hull_next = FxHashMap::default();
        hull_next.reserve(hull.len());
        for k in 0..hull.len() {
            let v = hull[k];
            state[v as usize] |= HULL;
            hull_next.insert(v, hull[(k + 1) % hull.len()]);
        }
        let root_box = index.root_box();
        Engine {
            pts,
            index,
            root_box,
            state,
            overflow: FxHashMap::default(),
            hull_next,
            triangles: Vec::with_capacity(3 * triangle_limit),
            halfedges: Vec::with_capacity(3 * triangle_limit),
            pending: FxHashMap::default(),
            queue: VecDeque::new(),
            priority: NONE,
            discipline,
            limit: triangle_limit,
            preds: Predicates::default(),
            counters: GrowthCounters::default(),
        }
    }

    /// Grows the whole triangulation from the hull edge `hull[0] → hull[1]`.
    pub fn run(&mut self, hull: &[u32], control: &dyn Control) -> Result<(), Error> {
        let (a, b) = (hull[0], hull[1]);
        let k = self.find_third(a, b);
        if k == NONE {
            // The hull has three or more non-collinear points, so its first edge has a point on
            // its left: this cannot happen with exact predicates.
            return Err(Error::TriangleLimit { limit: self.limit });
        }
        self.make_triangle(a, b, k, NONE)?;
        self.grow(control)
    }

    /// Expands pending edges until none is left.
    pub fn grow(&mut self, control: &dyn Control) -> Result<(), Error> {
        let mut next_check = CONTROL_EVERY;
        while let Some(h) = self.queue.pop_front() {
            if self.halfedges[h as usize] != NONE {
                self.counters.stale_pops += 1;
                continue;
            }
            // Existing half-edge x → y; the new triangle lies left of y → x.
            let x = self.triangles[h as usize];
            let y = self.triangles[next_halfedge(h) as usize];
            let k = self.find_third(y, x);
            if k == NONE {
                return Err(Error::TriangleLimit { limit: self.limit });
            }
            self.make_triangle(y, x, k, h)?;
            let made = self.triangles.len() / 3;
            if made >= next_check {
                next_check += CONTROL_EVERY;
                if !control.keep_going(made as u64, self.limit as u64) {
                    return Err(Error::Cancelled);
                }
            }
        }
        self.counters.predicates = self.preds.counts;
        Ok(())
    }

    /// Makes triangle `(a, b, k)` (CCW); `base` is the existing twin of `a → b` or [`NONE`].
    fn make_triangle(&mut self, a: u32, b: u32, k: u32, base: u32) -> Result<(), Error> {
        let t = self.triangles.len() as u32;
        if (t / 3) as usize >= self.limit {
            return Err(Error::TriangleLimit { limit: self.limit });
        }
        self.triangles.extend_from_slice(&[a, b, k]);
        self.halfedges.extend_from_slice(&[NONE, NONE, NONE]);
        let k_is_new = self.state[k as usize] & HAS_TRIANGLE == 0;
        for v in [a, b, k] {
            self.state[v as usize] |= HAS_TRIANGLE;
        }
        if base != NONE {
            self.link(t, base);
            self.pending.remove(&key(b, a));
            self.dec(a);
            self.dec(b);
        }
        // New edges b → k and k → a.
        let e1 = self.attach(t + 1, b, k, k_is_new);
        let e2 = self.attach(t + 2, k, a, k_is_new);
        if self.pending.len() as u64 > self.counters.pending_peak {
            self.counters.pending_peak = self.pending.len() as u64;
        }
        if e1 {
            self.enqueue(t + 1, b, k, b, t);
        }
        if e2 {
            self.enqueue(t + 2, k, a, a, t);
        }
        for v in [a, b, k] {
            self.close_if_done(v);
        }
        if self.priority != NONE && self.state[self.priority as usize] & CLOSED != 0 {
            self.priority = NONE;
        }
        Ok(())
    }

    /// Matches the new half-edge `e = u → v` with a pending `v → u`, or makes it pending.
    /// Returns true if it became pending.
    #[inline]
    fn attach(&mut self, e: u32, u: u32, v: u32, fresh: bool) -> bool {
        if !fresh {
            if let Some(twin) = self.pending.remove(&key(v, u)) {
                self.link(e, twin);
                self.dec(u);
                self.dec(v);
                return false;
            }
        }
        if self.state[u as usize] & self.state[v as usize] & HULL != 0 && self.hull_next.get(&u) == Some(&v) {
            return false;
        }
        self.pending.insert(key(u, v), e);
        self.inc(u);
        self.inc(v);
        true
    }

    #[inline(always)]
    fn link(&mut self, e: u32, f: u32) {
        self.halfedges[e as usize] = f;
        self.halfedges[f as usize] = e;
    }

    fn enqueue(&mut self, e: u32, u: u32, v: u32, older: u32, t: u32) {
        match self.discipline {
            Discipline::Fifo => self.queue.push_back(e),
            Discipline::Priority => {
                if self.priority != NONE {
                    if u == self.priority || v == self.priority {
                        self.queue.push_front(e);
                    } else {
                        self.queue.push_back(e);
                    }
                } else {
                    self.priority = older;
                    if let Some(other) = self.other_boundary_edge(older, t, e) {
                        self.queue.push_front(other);
                    }
                    self.queue.push_front(e);
                }
            }
        }
    }

    /// Walks the fan of `p` from triangle `t` and returns a pending half-edge at `p` other than
    /// `e`, if the fan component has one.
    fn other_boundary_edge(&self, p: u32, t: u32, e: u32) -> Option<u32> {
        let start = (0..3).map(|i| t + i).find(|&h| self.triangles[h as usize] == p)?;
        // Clockwise: outgoing edges; stop at one without twin.
        let mut h = start;
        let mut steps = 0;
        while self.halfedges[h as usize] != NONE {
            h = next_halfedge(self.halfedges[h as usize]);
            steps += 1;
            if h == start || steps > 1 << 20 {
                return None;
            }
        }
        if h != e && self.is_pending(h) {
            return Some(h);
        }
        // Counter-clockwise: incoming edges.
        let mut g = prev_halfedge(start);
        steps = 0;
        while self.halfedges[g as usize] != NONE {
            g = prev_halfedge(self.halfedges[g as usize]);
            steps += 1;
            if steps > 1 << 20 {
                return None;
            }
        }
        if g != e && self.is_pending(g) {
            return Some(g);
        }
        None
    }

    fn is_pending(&self, h: u32) -> bool {
        let u = self.triangles[h as usize];
        let v = self.triangles[next_halfedge(h) as usize];
        self.pending.get(&key(u, v)) == Some(&h)
    }

    #[inline(always)]
    fn inc(&mut self, v: u32) {
        let s = &mut self.state[v as usize];
        let c = *s & COUNT_MASK;
        if c < COUNT_OVERFLOW - 1 {
            *s += 1;
        } else if c == COUNT_OVERFLOW - 1 {
            *s += 1;
            self.overflow.insert(v, COUNT_OVERFLOW as u32);
        } else {
            *self.overflow.get_mut(&v).expect("overflow count") += 1;
        }
    }

    #[inline(always)]
    fn dec(&mut self, v: u32) {
        let s = &mut self.state[v as usize];
        let c = *s & COUNT_MASK;
        if c == COUNT_OVERFLOW {
            let o = self.overflow.get_mut(&v).expect("overflow count");
            *o -= 1;
            if *o < COUNT_OVERFLOW as u32 {
                self.overflow.remove(&v);
                *s -= 1;
            }
        } else {
            *s -= 1;
        }
    }

    #[inline]
    fn close_if_done(&mut self, v: u32) {
        let s = self.state[v as usize];
        if s & (COUNT_MASK | CLOSED) == 0 && s & HAS_TRIANGLE != 0 {
            self.state[v as usize] |= CLOSED;
            self.index.remove(self.pts[v as usize]);
            self.counters.closed_points += 1;
        }
    }

    /// Finds the third point of the triangle left of `a → b`: the live point strictly left of
    /// the edge whose circle through `a`, `b` contains no other such point (the perturbed
    /// incircle decides), i.e. the point maximising the angle `a-k-b` (the paper's eq. 3).
    /// Returns [`NONE`] if no point lies left of the edge.
    ///
    /// The search scans index cells in rounds. A round enumerates the cells meeting a query box;
    /// each cell is pruned unless it may meet the left half-plane and the current best disk. The
    /// first query covers the pencil circle of [`S0`]; while no candidate is found the pencil
    /// parameter grows fourfold. Once there is a candidate, the search ends as soon as the box
    /// of its disk's left part lies inside an already scanned query box (then every point that
    /// could beat it was examined); otherwise one more round scans that box. Boxes only shrink
    /// as the candidate improves, so that round is the last.
    pub fn find_third(&mut self, a: u32, b: u32) -> u32 {
        let pa = self.pts[a as usize];
        let pb = self.pts[b as usize];
        let ex = pb[0] - pa[0];
        let ey = pb[1] - pa[1];
        let len = (ex * ex + ey * ey).sqrt();
        let mx = 0.5 * (pa[0] + pb[0]);
        let my = 0.5 * (pa[1] + pb[1]);
        let mut search = ThirdPoint {
            pts: self.pts,
            state: &self.state,
            a,
            b,
            pa,
            pb,
            best: NONE,
            disk: None,
            lens: None,
            preds: &mut self.preds,
            evaluated: 0,
        };
        let mut skips = [[0.0f64; 4]; 8];
        let mut nskip = 0usize;
        let mut s = S0;
        let mut rounds = 0u64;
        let mut region = [0.0f64; 4];
        loop {
            rounds += 1;
            let query = if search.best == NONE {
                let cx = mx - s * ey;
                let cy = my + s * ex;
                let r = len * (0.25 + s * s).sqrt() * 1.000001;
                [cx - r, cy - r, cx + r, cy + r]
            } else {
                region
            };
            self.counters.cells_visited += self.index.visit(&query, &skips[..nskip], &mut search);
            let scanned_all = contains(&query, &self.root_box);
            if nskip < skips.len() {
                skips[nskip] = query;
                nskip += 1;
            }
            if search.best != NONE {
                region = search.region_box();
                if contains(&query, &region) || skips[..nskip].iter().any(|q| contains(q, &region)) {
                    break;
                }
            } else if scanned_all {
                break;
            } else {
                s *= 4.0;
            }
        }
        self.counters.points_evaluated += search.evaluated;
        self.counters.search_rounds += rounds;
        self.counters.searches += 1;
        search.best
    }

    /// Bytes held by the engine's structures (excluding the points and the output).
    pub fn heap_bytes(&self) -> usize {
        self.index.heap_bytes()
            + self.state.capacity()
            + self.pending.capacity() * 16
            + self.queue.capacity() * 4
            + self.hull_next.capacity() * 12
    }

    pub fn into_output(self) -> (Vec<u32>, Vec<u32>, GrowthCounters) {
        let mut counters = self.counters;
        counters.predicates = self.preds.counts;
        (self.triangles, self.halfedges, counters)
    }
}

#[inline(always)]
fn contains(outer: &[f64; 4], inner: &[f64; 4]) -> bool {
    outer[0] <= inner[0] && outer[1] <= inner[1] && outer[2] >= inner[2] && outer[3] >= inner[3]
}

#[inline(always)]
fn intersect(p: [f64; 4], q: [f64; 4]) -> [f64; 4] {
    [p[0].max(q[0]), p[1].max(q[1]), p[2].min(q[2]), p[3].min(q[3])]
}

/// The third-point search of one base edge, as an index visitor.
struct ThirdPoint<'s> {
    pts: &'s [Point],
    state: &'s [u8],
    a: u32,
    b: u32,
    pa: Point,
    pb: Point,
    best: u32,
    disk: Option<CircumDisk>,
    lens: Option<CircumDisk>,
    preds: &'s mut Predicates,
    evaluated: u64,
}

impl ThirdPoint<'_> {
    fn set_best(&mut self, k: u32) {
        self.best = k;
        let pk = self.pts[k as usize];
        self.disk = CircumDisk::enclosing(self.pa, self.pb, pk);
        self.lens = if surely_obtuse_at(self.pa, self.pb, pk) { Some(CircumDisk::diametral(self.pa, self.pb)) } else { None };
    }

    /// A box holding every point that could still beat the best candidate.
    fn region_box(&self) -> [f64; 4] {
        let mut bb = [f64::NEG_INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::INFINITY];
        if let Some(d) = &self.disk {
            bb = intersect(bb, d.left_part_box(self.pa, self.pb));
        }
        if let Some(l) = &self.lens {
            bb = intersect(bb, l.left_part_box(self.pa, self.pb));
        }
        bb
    }
}

impl CellVisitor for ThirdPoint<'_> {
    #[inline(always)]
    fn may_meet(&self, bx: &[f64; 4]) -> bool {
        box_may_reach_left(self.pa, self.pb, bx)
            && self.disk.as_ref().is_none_or(|d| d.may_meet_box(bx))
            && self.lens.as_ref().is_none_or(|d| d.may_meet_box(bx))
    }

    #[inline]
    fn scan(&mut self, start: u32, end: u32) {
        for i in start..end {
            if self.state[i as usize] & CLOSED != 0 || i == self.a || i == self.b || i == self.best {
                continue;
            }
            self.evaluated += 1;
            let p = self.pts[i as usize];
            if let Some(d) = &self.disk {
                if !d.may_contain(p) {
                    continue;
                }
            }
            if let Some(l) = &self.lens {
                if !l.may_contain(p) {
                    continue;
                }
            }
            if !self.preds.left_of(self.pa, self.pb, p) {
                continue;
            }
            if self.best == NONE || self.preds.in_circle(self.pa, self.pb, self.pts[self.best as usize], p) {
                self.set_best(i);
            }
        }
    }
}
