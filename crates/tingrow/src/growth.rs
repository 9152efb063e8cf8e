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
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Invariant};
use crate::geometry::{Disk, Rect};
use crate::index::{BestFirstVisitor, CellVisitor, Frontier, GridIndex};
use crate::mesh::{next_halfedge, prev_halfedge, NONE};
use crate::predicates::{surely_obtuse_at, Point, PredicateCounts, Predicates, U};
use crate::{Algorithm, Control};

pub(crate) const HAS_TRIANGLE: u8 = 0x80;
pub(crate) const CLOSED: u8 = 0x40;
pub(crate) const HULL: u8 = 0x20;
/// The point has (or had) more than one outgoing pending edge: look in `Engine::extra` too.
const MULTI: u8 = 0x10;
const COUNT_MASK: u8 = 0x0f;
const COUNT_OVERFLOW: u8 = 0x0f;

/// Pencil-circle parameter of the first search round: the first query box covers the circle
/// through the base edge whose centre lies `S0·|ab|` left of the edge's midpoint, i.e. every
/// third point whose angle exceeds `arccot(2·S0)` ≈ 40°.
const S0: f64 = 0.6;

/// The second round of the third-point search scans its box directly when its pencil
/// parameter is at most this; otherwise it and all later rounds go best first (see
/// [`Engine::find_third`]).
const DIRECT_SECOND_S: f64 = 8.0 * S0;

/// Triangles [`Engine::front_neighbours`] walks round a vertex for the front edge entering it.
/// A cap, so the walk is constant work whatever a vertex's degree (a point at the centre of a
/// fan of thousands of slivers is walked from many edges). On contours and scan lines the
/// front edge is often 5–16 triangles away: a cap of 4 saved 23% and 18% of growth's
/// instructions there, 16 saves 34% and 31%, 64 no more (BENCHMARKS.md, "Warm start from
/// the front").
const FAN_STEPS: usize = 16;

/// How often (in triangles) the engine calls its [`Control`].
pub(crate) const CONTROL_EVERY: usize = 1 << 16;

/// The broken invariant of an expanded edge `a → b` with no point on its left (working ids;
/// the pipeline maps them to input indices).
fn no_third_point(a: u32, b: u32) -> Error {
    Error::Internal {
        algorithm: Algorithm::Growth,
        invariant: Invariant::NoThirdPoint { a, b },
    }
}

/// Counters of one growth run.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct GrowthCounters {
    pub pending_peak: u64,
    pub points_evaluated: u64,
    pub cells_visited: u64,
    pub cells_bounded: u64,
    pub search_rounds: u64,
    pub searches: u64,
    pub closed_points: u64,
    pub predicates: PredicateCounts,
}

impl GrowthCounters {
    /// Adds the search work of another run (of a tile, or of the final pass): sums, and the
    /// larger `pending_peak`. `closed_points` is left alone: the points a tile closes are not
    /// closed for the whole set.
    pub fn add_work(&mut self, other: &GrowthCounters) {
        self.points_evaluated += other.points_evaluated;
        self.cells_visited += other.cells_visited;
        self.cells_bounded += other.cells_bounded;
        self.searches += other.searches;
        self.search_rounds += other.search_rounds;
        self.predicates.add(&other.predicates);
        self.pending_peak = self.pending_peak.max(other.pending_peak);
    }
}

/// What an engine is built from.
pub(crate) struct Setup<'a> {
    /// The working points (ids are positions).
    pub pts: &'a [Point],
    /// Their index (closed points are removed from it as the growth goes).
    pub index: GridIndex,
    /// The CCW convex hull (working ids); the growth starts from `hull[0] → hull[1]`.
    pub hull: &'a [u32],
    /// The exact triangle count `2V − H − 2`: one more triangle is [`Error::TriangleLimit`].
    pub limit: usize,
    /// Becomes the output triangle array (lending one with enough capacity avoids a second
    /// allocation of the largest array); the starting mesh for [`Engine::with_mesh`].
    pub triangles: Vec<u32>,
    /// Becomes the output half-edges; the starting mesh's twins for [`Engine::with_mesh`].
    pub halfedges: Vec<u32>,
}

/// The growth engine over working points `pts` (ids are positions).
pub(crate) struct Engine<'a> {
    pts: &'a [Point],
    index: GridIndex,
    root_box: Rect,
    /// The hull edge [`Engine::run`] starts from.
    start: [u32; 2],
    state: Vec<u8>,
    overflow: FxHashMap<u32, u32>,
    hull_next: FxHashMap<u32, u32>,
    pub triangles: Vec<u32>,
    pub halfedges: Vec<u32>,
    /// A pending half-edge leaving each point, or [`NONE`]. A point on the growth front
    /// usually has exactly one; further ones (where the front touches itself) go to `extra`.
    out: Vec<u32>,
    /// Pending half-edges beyond the first of their start point, by start point.
    extra: FxHashMap<u32, Vec<u32>>,
    pending_count: u64,
    queue: VecDeque<u32>,
    priority: u32,
    limit: usize,
    preds: Predicates,
    /// The best-first search's queue, reused from search to search.
    frontier: Frontier,
    /// Work allowed to [`Engine::grow`] (points evaluated plus weighted exact incircle
    /// tests; see [`crate::fallback::budget`]); `u64::MAX`: unlimited.
    budget: u64,
    /// Work allowed per triangle made, beyond [`crate::fallback::RATE_FLOOR`] (see
    /// [`crate::fallback::RATE`]); 0: no rate limit.
    rate: u64,
    rate_floor: u64,
    /// The run stopped because it exceeded its budget (the mesh is incomplete).
    over_budget: bool,
    /// Set by another run sharing the work (a tile of [`crate::parallel`] past its budget):
    /// [`Engine::grow`] stops as if over its own budget.
    stop: Option<&'a AtomicBool>,
    pub counters: GrowthCounters,
}

impl<'a> Engine<'a> {
    /// An engine with no triangles yet (`setup.triangles` and `setup.halfedges` are lent
    /// arrays: their contents are discarded). Call [`Engine::run`] or [`Engine::seed_edge`].
    pub fn new(mut setup: Setup<'a>) -> Self {
        setup.triangles.clear();
        setup.halfedges.clear();
        Self::from_setup(setup)
    }

    /// The engine over `setup`, its arrays reserved to the limit and kept as they are.
    fn from_setup(setup: Setup<'a>) -> Self {
        let Setup {
            pts,
            index,
            hull,
            limit,
            mut triangles,
            mut halfedges,
        } = setup;
        triangles.reserve((3 * limit).saturating_sub(triangles.len()));
        halfedges.reserve((3 * limit).saturating_sub(halfedges.len()));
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
            start: [hull[0], hull[1]],
            state,
            overflow: FxHashMap::default(),
            hull_next,
            triangles,
            halfedges,
            out: vec![NONE; pts.len()],
            extra: FxHashMap::default(),
            pending_count: 0,
            queue: VecDeque::new(),
            priority: NONE,
            limit,
            preds: Predicates::default(),
            frontier: Frontier::default(),
            budget: u64::MAX,
            rate: 0,
            rate_floor: 0,
            over_budget: false,
            stop: None,
            counters: GrowthCounters::default(),
        }
    }

    /// Grows the whole triangulation from the hull edge `hull[0] → hull[1]`.
    pub fn run(&mut self, control: &dyn Control) -> Result<(), Error> {
        let [a, b] = self.start;
        let k = self.find_third(a, b, [NONE; 2]);
        if k == NONE {
            // The hull has three or more non-collinear points, so its first edge has a point on
            // its left: this cannot happen with exact predicates.
            return Err(no_third_point(a, b));
        }
        self.make_triangle(a, b, k, NONE)?;
        self.grow(control)
    }

    /// True if `a — b` is an edge of the (perturbed) Delaunay triangulation: the circle through
    /// it and its best point on the left does not contain its best point on the right.
    pub fn is_delaunay_edge(&mut self, a: u32, b: u32) -> bool {
        let left = self.find_third(a, b, [NONE; 2]);
        let right = self.find_third(b, a, [NONE; 2]);
        if left == NONE || right == NONE {
            // One side is empty: an edge only if it joins consecutive hull points.
            return self.hull_next.get(&a) == Some(&b) || self.hull_next.get(&b) == Some(&a);
        }
        let p = |v: u32| self.pts[v as usize];
        !self.preds.in_circle(p(a), p(b), p(left), p(right))
    }

    /// Starts the growth from a known Delaunay edge `a — b` (not necessarily on the hull):
    /// makes the triangle left of `a → b` (or of `b → a` if that side is empty) and leaves the
    /// edge pending for its other side. Call [`Engine::grow`] next.
    pub fn seed_edge(&mut self, a: u32, b: u32) -> Result<(), Error> {
        let (a, b, k) = match self.find_third(a, b, [NONE; 2]) {
            NONE => (b, a, self.find_third(b, a, [NONE; 2])),
            k => (a, b, k),
        };
        if k == NONE {
            return Err(no_third_point(a, b));
        }
        let t = self.triangles.len() as u32;
        self.make_triangle(a, b, k, NONE)?;
        let is_hull = self.state[a as usize] & self.state[b as usize] & HULL != 0
            && self.hull_next.get(&a) == Some(&b);
        if !is_hull {
            self.pending_insert(a, t);
            self.inc(a);
            self.inc(b);
            self.queue.push_back(t);
            // a and b may have been closed by make_triangle before their edge was pending.
            for v in [a, b] {
                if self.state[v as usize] & CLOSED != 0 {
                    self.state[v as usize] &= !CLOSED;
                    self.counters.closed_points -= 1;
                    self.index.restore(self.pts[v as usize]);
                }
            }
        }
        Ok(())
    }

    /// Starts from an existing partial mesh: `setup.triangles` (working ids, 3 per triangle,
    /// CCW, all of them triangles of the final triangulation) with their twin relation
    /// `setup.halfedges` (`NONE` where the neighbour is not in the mesh). Every twin-less
    /// non-hull half-edge becomes pending, and points whose fan is complete are closed (in
    /// bulk: the index's live counts are rebuilt once). Call [`Engine::grow`] next (or
    /// [`Engine::run`] when the mesh is empty).
    pub fn with_mesh(setup: Setup<'a>) -> Result<Self, Error> {
        if setup.triangles.len() / 3 > setup.limit {
            return Err(Error::TriangleLimit { limit: setup.limit });
        }
        let mut engine = Engine::from_setup(setup);
        for &v in &engine.triangles {
            engine.state[v as usize] |= HAS_TRIANGLE;
        }
        for e in 0..engine.triangles.len() as u32 {
            if engine.halfedges[e as usize] != NONE {
                continue;
            }
            let u = engine.triangles[e as usize];
            let v = engine.triangles[next_halfedge(e) as usize];
            if engine.state[u as usize] & engine.state[v as usize] & HULL != 0
                && engine.hull_next.get(&u) == Some(&v)
            {
                continue;
            }
            engine.pending_insert(u, e);
            engine.inc(u);
            engine.inc(v);
            engine.queue.push_back(e);
        }
        engine.counters.pending_peak = engine.pending_count;
        let mut closed = 0;
        for s in engine.state.iter_mut() {
            if *s & (COUNT_MASK | CLOSED) == 0 && *s & HAS_TRIANGLE != 0 {
                *s |= CLOSED;
                closed += 1;
            }
        }
        engine.counters.closed_points = closed;
        let state = &engine.state;
        engine
            .index
            .recount_live(|i| state[i as usize] & CLOSED == 0);
        Ok(engine)
    }

    /// Limits the work of [`Engine::grow`]: past `budget` it stops early and
    /// [`Engine::over_budget`] says so (the caller then uses another engine).
    pub fn set_budget(&mut self, budget: u64) {
        self.budget = budget;
    }

    /// Also limits the work per triangle made: past `floor + rate · triangles` [`Engine::grow`]
    /// stops as if over budget (see [`crate::fallback::RATE`]).
    pub fn set_rate(&mut self, rate: u64, floor: u64) {
        self.rate = rate;
        self.rate_floor = floor;
    }

    /// Makes [`Engine::grow`] also stop (as if over budget) once `stop` is set.
    pub fn set_stop(&mut self, stop: &'a AtomicBool) {
        self.stop = Some(stop);
    }

    /// True if the last run stopped at its work budget, leaving the mesh incomplete.
    pub fn over_budget(&self) -> bool {
        self.over_budget
    }

    /// Expands pending edges until none is left (or the work budget is spent).
    pub fn grow(&mut self, control: &dyn Control) -> Result<(), Error> {
        let mut next_check = CONTROL_EVERY;
        while let Some(h) = self.queue.pop_front() {
            if self.halfedges[h as usize] != NONE {
                // Matched after it was queued (the queue deletes lazily).
                continue;
            }
            // Existing half-edge x → y; the new triangle lies left of y → x.
            let x = self.triangles[h as usize];
            let y = self.triangles[next_halfedge(h) as usize];
            let k = self.find_third(y, x, self.front_neighbours(h));
            if k == NONE {
                return Err(no_third_point(y, x));
            }
            self.make_triangle(y, x, k, h)?;
            let work = self.counters.points_evaluated
                + crate::fallback::EXACT_WEIGHT * self.preds.counts.incircle_exact;
            let made = (self.triangles.len() / 3) as u64;
            if work > self.budget
                || self.rate != 0 && work > self.rate_floor + self.rate * made
                || self.stop.is_some_and(|s| s.load(Ordering::Relaxed))
            {
                self.over_budget = true;
                self.counters.predicates = self.preds.counts;
                return Ok(());
            }
            if made as usize >= next_check {
                next_check += CONTROL_EVERY;
                if !control.keep_going(made, self.limit as u64) {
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
            self.pending_remove(b, base);
            self.dec(a);
            self.dec(b);
        }
        // New edges b → k and k → a.
        let e1 = self.attach(t + 1, b, k, k_is_new);
        let e2 = self.attach(t + 2, k, a, k_is_new);
        if self.pending_count > self.counters.pending_peak {
            self.counters.pending_peak = self.pending_count;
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
            let twin = self.pending_find(v, u);
            if twin != NONE {
                self.pending_remove(v, twin);
                self.link(e, twin);
                self.dec(u);
                self.dec(v);
                return false;
            }
        }
        if self.state[u as usize] & self.state[v as usize] & HULL != 0
            && self.hull_next.get(&u) == Some(&v)
        {
            return false;
        }
        self.pending_insert(u, e);
        self.inc(u);
        self.inc(v);
        true
    }

    /// The pending half-edge `from → to`, or [`NONE`].
    #[inline(always)]
    fn pending_find(&self, from: u32, to: u32) -> u32 {
        let e = self.out[from as usize];
        if e != NONE && self.triangles[next_halfedge(e) as usize] == to {
            return e;
        }
        if self.state[from as usize] & MULTI != 0 {
            if let Some(list) = self.extra.get(&from) {
                if let Some(&e) = list
                    .iter()
                    .find(|&&e| self.triangles[next_halfedge(e) as usize] == to)
                {
                    return e;
                }
            }
        }
        NONE
    }

    #[inline(always)]
    fn pending_insert(&mut self, from: u32, e: u32) {
        self.pending_count += 1;
        let slot = &mut self.out[from as usize];
        if *slot == NONE {
            *slot = e;
        } else {
            self.extra.entry(from).or_default().push(e);
            self.state[from as usize] |= MULTI;
        }
    }

    #[inline(always)]
    fn pending_remove(&mut self, from: u32, e: u32) {
        self.pending_count -= 1;
        let slot = &mut self.out[from as usize];
        if *slot == e {
            *slot = NONE;
        }
        if self.state[from as usize] & MULTI != 0 {
            if let Some(list) = self.extra.get_mut(&from) {
                if let Some(pos) = list.iter().position(|&x| x == e) {
                    list.swap_remove(pos);
                }
                // Promote another pending edge of `from`, so `out` stays the fast path.
                if *slot == NONE {
                    if let Some(next) = list.pop() {
                        *slot = next;
                    }
                }
                if list.is_empty() {
                    self.extra.remove(&from);
                    self.state[from as usize] &= !MULTI;
                }
            }
        }
    }

    #[inline(always)]
    fn link(&mut self, e: u32, f: u32) {
        self.halfedges[e as usize] = f;
        self.halfedges[f as usize] = e;
    }

    /// Queues the new pending edge `e = u → v` of triangle `t` by the priority-point rule
    /// (module docs); `older` is its endpoint on the base edge.
    fn enqueue(&mut self, e: u32, u: u32, v: u32, older: u32, t: u32) {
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

    /// Walks the fan of `p` from triangle `t` and returns a pending half-edge at `p` other than
    /// `e`, if the fan component has one.
    fn other_boundary_edge(&self, p: u32, t: u32, e: u32) -> Option<u32> {
        let start = (0..3)
            .map(|i| t + i)
            .find(|&h| self.triangles[h as usize] == p)?;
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
        self.pending_find(u, v) == h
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

    /// The growth front's two vertices next to the pending half-edge `h = x → y`: the head of
    /// a pending edge leaving `y` and the tail of the front edge entering `x` (found by
    /// walking clockwise round `x` from `h`, at most [`FAN_STEPS`] triangles), each [`NONE`]
    /// when not found. The triangle left of `y → x` is often an ear of the front, so one of
    /// them is often its third point: [`Engine::find_third`] starts from them.
    #[inline]
    fn front_neighbours(&self, h: u32) -> [u32; 2] {
        let y = self.triangles[next_halfedge(h) as usize];
        let e = self.out[y as usize];
        let after = if e == NONE {
            NONE
        } else {
            self.triangles[next_halfedge(e) as usize]
        };
        let mut before = NONE;
        let mut g = prev_halfedge(h);
        for _ in 0..FAN_STEPS {
            let twin = self.halfedges[g as usize];
            if twin == NONE {
                before = self.triangles[g as usize];
                break;
            }
            g = prev_halfedge(twin);
        }
        [after, before]
    }

    /// Finds the third point of the triangle left of `a → b`: the live point strictly left of
    /// the edge whose circle through `a`, `b` contains no other such point (the perturbed
    /// incircle decides), i.e. the point maximising the angle `a-k-b` (the paper's eq. 3).
    /// Returns [`NONE`] if no point lies left of the edge.
    ///
    /// Circles through `a` and `b` form a pencil: centre `m + s·n` with `m` the midpoint and
    /// `n` the left normal `(−(by−ay), bx−ax)`. A point `p` left of the edge lies on the pencil
    /// circle with `s(p) = (|p−m|² − |ab|²/4) / (2 (p−m)·n)`, and it beats the candidate `q`
    /// exactly when `s(p) < s(q)`; left of the edge, the circles of smaller `s` are nested
    /// inside those of larger `s`. The search compares candidates by `s` in floating point
    /// with a proven error bound and falls back to the exact perturbed incircle whenever the
    /// bound cannot separate them (see [`ThirdPoint::consider`]).
    ///
    /// **Best first.** Index cells are examined in increasing order of a proven lower bound of
    /// `s` over their boxes ([`ThirdPoint::lower_bound`]; the incremental nearest-neighbour
    /// pattern of Hjaltason & Samet, 1999, with `s` as the distance), and the search stops
    /// when the smallest bound left exceeds the best candidate's proven upper bound: every
    /// point that could beat it lies in a cell that was examined. So the points examined are
    /// those of the cells that meet the answer's circle, whatever the shape of the data.
    /// Cells are taken from the query box of the left part of the pencil circle `s_k`
    /// (`s_0 = `[`S0`]); when the best candidate is not surely inside that circle (or there is
    /// none yet), the box grows to the candidate's upper bound (or to `4·s_k`) and only the
    /// cells it adds are queued: nothing is scanned twice.
    ///
    /// **Warm start.** The live points of `warm` (the front's neighbours of the edge, see
    /// [`Engine::front_neighbours`]) are examined first, like any other point. When the best
    /// of them is surely inside the first round's circle, that round's box shrinks to its
    /// circle (`s = best_hi`, at least 0: the left parts of the pencil circles are nested, so
    /// the box still holds every point that could beat it); either way the pruning disk
    /// exists from the first cell on. This changes which cells are examined, never the
    /// answer: the search's invariant only needs the best candidate to be a live point left
    /// of the edge. On contour lines and scan lines, whose searches go past the first round
    /// most often, it saves about a third of growth's instructions (BENCHMARKS.md, "Warm
    /// start from the front").
    pub fn find_third(&mut self, a: u32, b: u32, warm: [u32; 2]) -> u32 {
        let pa = self.pts[a as usize];
        let pb = self.pts[b as usize];
        let mut search = ThirdPoint::new(self.pts, &self.state, a, b, pa, pb, &mut self.preds);
        for k in warm {
            if k != NONE
                && k != a
                && k != b
                && k != search.best
                && self.state[k as usize] & CLOSED == 0
            {
                search.evaluated += 1;
                search.consider_warm(k, self.pts[k as usize]);
            }
        }
        let (index, frontier) = (&self.index, &mut self.frontier);
        let mut s = if search.best != NONE && search.best_hi < S0 {
            search.best_hi.max(0.0)
        } else {
            S0
        };
        let mut rounds = 1u64;
        // Round 1 scans its small box directly: on even data it holds the answer three times
        // in four, and a direct scan of a few cells costs less than ordering them. So does a
        // near second round ([`DIRECT_SECOND_S`]; it rescans the round-1 cells, whose points
        // the best candidate's disk rejects at once). Every other round goes best first and
        // skips what the direct rounds scanned.
        let mut query = search.pencil_box(s);
        let mut cells = index.visit(&query, &mut search);
        let mut visited = query;
        let mut begun = false;
        loop {
            let last = if search.best != NONE {
                if search.best_hi <= s {
                    break;
                }
                !search.best_hi.is_finite()
            } else if query.contains_rect(&self.root_box) {
                break;
            } else {
                false
            };
            if last {
                // The best candidate's s is not bounded in floating point (it is almost on the
                // edge's line): finish with its rigorous circumdisk instead. A better point lies
                // inside its circle, so that circle's box covers the search of any later best
                // as well.
                let region = search.region_box();
                if query.contains_rect(&region) {
                    break;
                }
                query = if begun { query.union(region) } else { region };
            } else {
                s = if search.best != NONE {
                    search.best_hi
                } else {
                    4.0 * s
                };
                query = query.union(search.pencil_box(s));
            }
            rounds += 1;
            // A second round whose circle is not much larger than the first is scanned
            // directly too; a far or missing candidate means a search that ordering pays for.
            if rounds == 2 && !last && s <= DIRECT_SECOND_S {
                cells += index.visit(&query, &mut search);
                visited = query;
            } else {
                if begun {
                    index.best_first_widen(frontier, &query, &search);
                } else {
                    index.best_first_begin(frontier, &query, Some(&visited), &search);
                    begun = true;
                }
                cells += index.best_first_run(frontier, &query, &mut search);
            }
            if last {
                break;
            }
        }
        self.counters.cells_visited += cells;
        self.counters.cells_bounded += std::mem::take(&mut frontier.bounded);
        self.counters.points_evaluated += search.evaluated;
        self.counters.search_rounds += rounds;
        self.counters.searches += 1;
        search.best
    }

    /// Bytes held by the engine's structures (excluding the points and the output).
    pub fn heap_bytes(&self) -> usize {
        self.index.heap_bytes()
            + self.frontier.heap_bytes()
            + self.state.capacity()
            + self.out.capacity() * 4
            + self.extra.capacity() * 32
            + self.queue.capacity() * 4
            + self.hull_next.capacity() * 12
    }

    pub fn into_output(self) -> (Vec<u32>, Vec<u32>, GrowthCounters) {
        let mut counters = self.counters;
        counters.predicates = self.preds.counts;
        (self.triangles, self.halfedges, counters)
    }
}

/// The third-point search of one base edge, as an index visitor.
///
/// Float quantities are computed from the rounded midpoint `m̃` and normal `ñ`; every bound
/// below covers those roundings (`u` = 2⁻⁵³, `M = max(|m̃x|, |m̃y|)`):
/// * `d = p − m̃` is within `u(M + |d|)` of `p − m` per axis;
/// * `dn = d·ñ` is within `e_dn = 4u·|ñ|₁·(M + 2|d|₁)` of the exact `(p − m)·n`;
/// * `num = |d|² − L/4` is within `e_num = u·(2|d|₁M + 6|d|² + 8·L/4)` of its exact value;
/// * when `dn > 2·e_dn` (the point is surely left), `s̃ = num/(2dn)` is within
///   `e_s = (e_num + 2|s̃|e_dn)/dn·(1 + 16u) + 4u|s̃|` of the exact `s`.
struct ThirdPoint<'s> {
    pts: &'s [Point],
    state: &'s [u8],
    a: u32,
    b: u32,
    pa: Point,
    pb: Point,
    /// Rounded midpoint and left normal, `|ñ|₁`, `L̃/4`, `M`.
    mx: f64,
    my: f64,
    nx: f64,
    ny: f64,
    n1: f64,
    l4: f64,
    big_m: f64,
    best: u32,
    best_pt: Point,
    /// Proven bounds of the best candidate's exact `s` (`±∞` when the float bound failed and
    /// only exact comparisons are valid).
    best_hi: f64,
    best_lo: f64,
    /// Pruning disk: the pencil circle `best_hi` (or the best candidate's circumdisk when the
    /// float bound on `s` failed).
    disk: Option<Disk>,
    preds: &'s mut Predicates,
    evaluated: u64,
}

impl<'s> ThirdPoint<'s> {
    fn new(
        pts: &'s [Point],
        state: &'s [u8],
        a: u32,
        b: u32,
        pa: Point,
        pb: Point,
        preds: &'s mut Predicates,
    ) -> Self {
        let mx = 0.5 * (pa[0] + pb[0]);
        let my = 0.5 * (pa[1] + pb[1]);
        let nx = -(pb[1] - pa[1]);
        let ny = pb[0] - pa[0];
        ThirdPoint {
            pts,
            state,
            a,
            b,
            pa,
            pb,
            mx,
            my,
            nx,
            ny,
            n1: nx.abs() + ny.abs(),
            l4: 0.25 * (nx * nx + ny * ny),
            big_m: mx.abs().max(my.abs()),
            best: NONE,
            best_pt: [0.0, 0.0],
            best_hi: f64::INFINITY,
            best_lo: f64::NEG_INFINITY,
            disk: None,
            preds,
            evaluated: 0,
        }
    }

    /// A box containing the part left of `a → b` of the exact pencil circle with parameter
    /// `s ≥ 0`: the bounding box of `a`, `b` and those of the circle's four axis-extreme points
    /// that are not clearly right of the edge, widened well past the rounding of `m̃`, `ñ`.
    fn pencil_box(&self, s: f64) -> Rect {
        let cx = self.mx + s * self.nx;
        let cy = self.my + s * self.ny;
        let r = (4.0 * self.l4 * (0.25 + s * s)).sqrt();
        let len = (4.0 * self.l4).sqrt();
        let slack = 1e-6 * r * len;
        let left = |qx: f64, qy: f64| (qx - self.mx) * self.nx + (qy - self.my) * self.ny > -slack;
        let (pa, pb) = (self.pa, self.pb);
        let mut bx = Rect::new(
            [pa[0].min(pb[0]), pa[1].min(pb[1])],
            [pa[0].max(pb[0]), pa[1].max(pb[1])],
        );
        if left(cx - r, cy) {
            bx.min[0] = bx.min[0].min(cx - r);
        }
        if left(cx + r, cy) {
            bx.max[0] = bx.max[0].max(cx + r);
        }
        if left(cx, cy - r) {
            bx.min[1] = bx.min[1].min(cy - r);
        }
        if left(cx, cy + r) {
            bx.max[1] = bx.max[1].max(cy + r);
        }
        let margin = 1e-9 * (r + len) + 8.0 * U * (self.big_m + s.abs() * self.n1 + r);
        bx.grown(margin, margin)
    }

    /// Examines a candidate point.
    #[inline(always)]
    fn consider(&mut self, i: u32, p: Point) {
        self.examine::<false>(i, p)
    }

    /// Examines a warm-start candidate ([`Engine::find_third`]): as [`ThirdPoint::consider`],
    /// but a point the float filter cannot show to lie left of the edge is skipped (the
    /// search examines it again if it matters; on a lattice the front's neighbours often lie
    /// on the edge's line, where the exact orientation would be paid for nothing).
    #[inline(always)]
    fn consider_warm(&mut self, i: u32, p: Point) {
        self.examine::<true>(i, p)
    }

    #[inline(always)]
    fn examine<const WARM: bool>(&mut self, i: u32, p: Point) {
        if let Some(disk) = &self.disk {
            if disk.surely_excludes(p) {
                return; // surely outside the best candidate's pencil circle
            }
        }
        let dx = p[0] - self.mx;
        let dy = p[1] - self.my;
        let dn = dx * self.nx + dy * self.ny;
        let d1 = dx.abs() + dy.abs();
        let e_dn = 4.0 * U * self.n1 * (self.big_m + 2.0 * d1);
        if dn <= 2.0 * e_dn {
            if WARM || dn < -e_dn {
                return; // surely right of the edge (or a warm start that cannot tell)
            }
            // Too close to the edge's line for the float filter.
            if self.preds.left_of(self.pa, self.pb, p)
                && (self.best == NONE || self.preds.in_circle(self.pa, self.pb, self.best_pt, p))
            {
                self.set_best(i, p, f64::NAN, f64::INFINITY);
            }
            return;
        }
        let dd = dx * dx + dy * dy;
        let num = dd - self.l4;
        let e_num = U * (2.0 * d1 * self.big_m + 6.0 * dd + 8.0 * self.l4);
        let inv = 1.0 / dn;
        let sp = 0.5 * num * inv;
        let e = (e_num + 2.0 * sp.abs() * e_dn) * inv * (1.0 + 16.0 * U) + 4.0 * U * sp.abs();
        if self.best == NONE {
            self.set_best(i, p, sp, e);
            return;
        }
        if sp - e > self.best_hi {
            return; // surely worse
        }
        if sp + e < self.best_lo || self.preds.in_circle(self.pa, self.pb, self.best_pt, p) {
            self.set_best(i, p, sp, e);
        }
    }

    #[inline(always)]
    fn set_best(&mut self, i: u32, p: Point, sp: f64, e: f64) {
        self.best = i;
        self.best_pt = p;
        if e.is_finite() {
            self.best_hi = sp + e;
            self.best_lo = sp - e;
            // The pencil circle `best_hi`: centre `m + s·n`, radius `|ab|·√(1/4 + s²)`,
            // computed from the rounded `m̃`, `ñ`; the margin covers their rounding and that of
            // the centre (as in `pencil_box`), the factor `1 + 1e-9` that of the radius.
            let cx = self.mx + self.best_hi * self.nx;
            let cy = self.my + self.best_hi * self.ny;
            let r2 = 4.0 * self.l4 * (0.25 + self.best_hi * self.best_hi);
            let margin = 1e-9 * r2.sqrt() + 8.0 * U * (self.big_m + self.best_hi.abs() * self.n1);
            let r = r2.sqrt() * (1.0 + 1e-9) + margin;
            self.disk = Some(Disk::with_radius(cx, cy, r, r - r2.sqrt()));
        } else {
            self.best_hi = f64::INFINITY;
            self.best_lo = f64::NEG_INFINITY;
            // The circumdisk's own enclosure, its threshold widened once more by `1 + 32u` (as
            // the pruning has always done; the widening only keeps more points).
            self.disk = Disk::enclosing(self.pa, self.pb, p).map(|d| Disk {
                reject: d.reject * (1.0 + 32.0 * U),
                ..d
            });
        }
    }

    /// A box holding every point that could still beat the best candidate (from its rigorous
    /// circumdisk; used only when the float bound on `s` failed).
    fn region_box(&self) -> Rect {
        let mut bb = Rect::PLANE;
        if let Some(d) = Disk::enclosing(self.pa, self.pb, self.best_pt) {
            bb = bb.intersection(d.left_part_box(self.pa, self.pb));
        }
        if surely_obtuse_at(self.pa, self.pb, self.best_pt) {
            bb = bb.intersection(Disk::diametral(self.pa, self.pb).left_part_box(self.pa, self.pb));
        }
        bb
    }
}

impl CellVisitor for ThirdPoint<'_> {
    #[inline(always)]
    fn may_meet(&self, bx: &Rect) -> bool {
        BestFirstVisitor::may_meet(self, bx)
    }

    #[inline(always)]
    fn scan(&mut self, start: u32, end: u32) {
        BestFirstVisitor::scan(self, start, end)
    }
}

impl BestFirstVisitor for ThirdPoint<'_> {
    /// A proven lower bound of the exact `s(p)` over the points `p` of the box strictly left
    /// of the edge (`+∞` if the box is surely right of it, `−∞` if it may meet the diametral
    /// disk of the edge, where `s` can be negative).
    ///
    /// With `d = p − m̃`, `s(p) = A/(2D)` where `A = |p−m|² − L/4` and `D = (p−m)·n`. Over the
    /// box, `D̃ = d·ñ` is linear, so its maximum is at a corner; `|d|² − L̃/4` is smallest at
    /// the point of the box nearest `m̃`. The point bounds of [`ThirdPoint`] hold for every
    /// point of the box with `|d|₁ ≤ d1` (its farthest corner): `D ≤ D̃ + e_dn` and
    /// `A ≥ Ã − e_num`; doubling both covers the rounding of the corner and distance sums. So
    /// with `A_lo = min Ã − 2e_num > 0` and `D_hi = max D̃ + 2e_dn`, every point left of the
    /// edge (`D > 0`) has `s = A/(2D) ≥ A_lo/(2 D_hi)`, and the quotient is rounded down.
    #[inline(always)]
    fn lower_bound(&self, bx: &Rect) -> f64 {
        let (x0, x1) = (bx.min[0] - self.mx, bx.max[0] - self.mx);
        let (y0, y1) = (bx.min[1] - self.my, bx.max[1] - self.my);
        let d1 = x0.abs().max(x1.abs()) + y0.abs().max(y1.abs());
        let e_dn = 4.0 * U * self.n1 * (self.big_m + 2.0 * d1);
        let d_hi = (x0 * self.nx).max(x1 * self.nx) + (y0 * self.ny).max(y1 * self.ny) + 2.0 * e_dn;
        if d_hi <= 0.0 {
            return f64::INFINITY;
        }
        let ex = x0.max(-x1).max(0.0);
        let ey = y0.max(-y1).max(0.0);
        let e_num = U * (2.0 * d1 * self.big_m + 6.0 * d1 * d1 + 8.0 * self.l4);
        let a_lo = ex * ex + ey * ey - self.l4 - 2.0 * e_num;
        if a_lo <= 0.0 {
            return f64::NEG_INFINITY;
        }
        0.5 * a_lo / d_hi * (1.0 - 4.0 * U)
    }

    #[inline(always)]
    fn limit(&self) -> f64 {
        self.best_hi
    }

    /// The box may hold a point left of the edge inside the best candidate's pruning disk.
    #[inline(always)]
    fn may_meet(&self, bx: &Rect) -> bool {
        if !bx.may_reach_left_of(self.pa, self.pb) {
            return false;
        }
        match &self.disk {
            None => true,
            Some(disk) => disk.may_meet(bx),
        }
    }

    #[inline(always)]
    fn scan(&mut self, start: u32, end: u32) {
        let (s, e) = (start as usize, end as usize);
        let (state, pts) = (&self.state[s..e], &self.pts[s..e]);
        for (k, (&st, &p)) in state.iter().zip(pts).enumerate() {
            let i = start + k as u32;
            if st & CLOSED != 0 || i == self.a || i == self.b || i == self.best {
                continue;
            }
            self.evaluated += 1;
            self.consider(i, p);
        }
    }
}
