//! Constraint segments (breaklines): turns the perturbed Delaunay triangulation that an engine
//! grew into the constrained Delaunay triangulation (CDT) of the points and the segments.
//!
//! Each segment `a — b` is inserted by the standard segment insertion (Anglada 1997, "An
//! improved incremental algorithm for constructing restricted Delaunay triangulations",
//! Computers & Graphics 21(2):215–223; Shewchuk & Brown 2015, "Fast segment insertion and
//! incremental construction of constrained Delaunay triangulations", CGTA 48(8), §2):
//!
//! 1. **Walk** from `a` towards `b` with exact orientations: the edges the open segment
//!    crosses, in order, and the vertices left (upper chain) and right (lower chain) of it. A
//!    vertex exactly on the open segment (orient2d zero, so strictly between: a neighbour
//!    beyond `b` would put `b` on an open edge, a vertex beyond `b` inside a triangle) splits
//!    the segment there; the rest is inserted from that vertex on. Crossing an edge of an
//!    earlier segment is [`Error::ConstraintsCross`].
//! 2. **Remove** the crossed triangles (`k` crossed edges: `k + 1` triangles) and
//!    **re-triangulate** the two pseudo-polygons on either side of `a — b` as constrained
//!    Delaunay (Anglada's method): the triangle on the base `u → v` takes the chain vertex `c`
//!    whose circle through `u, v, c` holds no other chain vertex — decided by the engines' own
//!    perturbed incircle ([`Predicates::in_circle`]), under which the vertices of the pencil
//!    are totally ordered, so `c` is found by one scan — and the two sub-chains are done the
//!    same way. The `k + 1` new triangles reuse the removed triangles' slots; their twins
//!    are the old boundary twins and each other.
//!
//! With the perturbation no four points are cocircular, so the CDT of the points and the
//! (split) segments is unique and every unconstrained edge of it is locally Delaunay; the
//! result is the same whatever the input order, the thread count, or the order of the
//! segments (only *which* crossing pair an error names depends on the segment order).
//!
//! **Cost.** The walk costs the degree of `a` plus the crossed edges. The re-triangulation of
//! a pseudo-polygon of `m` chain vertices costs `O(m · depth)` incircle tests, where `depth`
//! is the depth of the recursion: `O(m log m)` on balanced chains, `O(m²)` in the worst case
//! (Anglada's method; e.g. a chain whose every vertex is the best for the sub-chain before
//! it). On LiDAR-like data a segment crosses a few edges per point spacing it spans, so the
//! polygons are small. The chosen vertex of each sub-chain is independent of how the search
//! runs, so a faster method (Shewchuk & Brown's randomised cavity insertion, expected linear)
//! would give the same triangles. Memory: one out-edge per vertex (4 B/pt) and a hash entry
//! per constrained edge, only when segments are given.
//!
//! Crossing segments are an error here; with [`crate::Crossings::Split`] they were split before
//! growth at their rounded crossings, added as vertices ([`crate::crossings`]).

use rustc_hash::FxHashMap;

use crate::error::{Error, Invariant};
use crate::mesh::{edge_key, next_halfedge, prev_halfedge, NONE};
use crate::options::Algorithm;
use crate::predicates::{on_open_segment, Point, Predicates};

/// The undirected key of the edge `u — v`.
#[inline]
fn undirected(u: u32, v: u32) -> u64 {
    edge_key(u.min(v), u.max(v))
}

/// `ConstraintOutOfRange` unless both ends of segment `k` are among the `n` input points.
pub(crate) fn in_range(k: usize, ends: [u32; 2], n: usize) -> Result<(), Error> {
    match ends.into_iter().find(|&index| index as usize >= n) {
        Some(index) => Err(Error::ConstraintOutOfRange {
            constraint: k,
            index,
            points: n,
        }),
        None => Ok(()),
    }
}

/// Maps constraint segments given in input indices to working ids: through the duplicate
/// merge (`pos_of_input[i]` is the working id of input point `i`'s representative).
/// Out-of-range indices and segments whose endpoints are one point (the same index, or exact
/// duplicates merged into one vertex) are refused.
pub(crate) fn to_working(
    constraints: &[[u32; 2]],
    pos_of_input: &[u32],
) -> Result<Vec<[u32; 2]>, Error> {
    let n = pos_of_input.len();
    let mut out = Vec::with_capacity(constraints.len());
    for (k, &[a, b]) in constraints.iter().enumerate() {
        in_range(k, [a, b], n)?;
        let (wa, wb) = (pos_of_input[a as usize], pos_of_input[b as usize]);
        if wa == wb {
            return Err(Error::ZeroLengthConstraint {
                constraint: k,
                a,
                b,
            });
        }
        out.push([wa, wb]);
    }
    Ok(out)
}

/// Where a segment leaves its start vertex.
enum Start {
    /// The edge to the end exists: this half-edge is one of its sides.
    Edge,
    /// A neighbour lies on the open segment: the segment passes through it.
    Through(u32),
    /// The segment crosses this half-edge (running from a vertex right of the segment to one
    /// left of it) first.
    Cross(u32),
}

/// The mesh being constrained, in working ids.
struct Mesh<'a> {
    pts: &'a [Point],
    tri: &'a mut [u32],
    half: &'a mut [u32],
    /// An outgoing half-edge of every vertex.
    out: Vec<u32>,
    /// The constrained edges, by undirected key, and the segment (index in the list) that made
    /// each.
    owner: FxHashMap<u64, u32>,
    preds: &'a mut Predicates,
    /// Scratch of one cavity.
    cavity: Cavity,
    /// Edges crossed and triangles re-made, over all segments.
    crossed: u64,
    remade: u64,
}

/// What [`insert`] did.
pub(crate) struct Inserted {
    /// The constrained flag of every half-edge.
    pub flags: Vec<bool>,
    /// Constrained edges.
    pub edges: usize,
    /// Edges the segments crossed.
    pub crossed: u64,
    /// Triangles re-made.
    pub remade: u64,
}

/// The scratch arrays of one cavity, reused from segment to segment.
#[derive(Default)]
struct Cavity {
    left: Vec<u32>,
    right: Vec<u32>,
    slots: Vec<u32>,
    crossed: Vec<u32>,
    /// `slots`, sorted (membership by binary search).
    sorted: Vec<u32>,
    boundary: FxHashMap<u64, u32>,
    made: FxHashMap<u64, u32>,
    chain: Vec<u32>,
    stack: Vec<(u32, u32, usize, usize)>,
    new_tris: Vec<[u32; 3]>,
}

/// Inserts every segment (working ids, endpoints distinct) into the triangulation
/// `triangles`/`halfedges` of `pts`; `names` are the segments as the caller gave them (input
/// indices), for errors. Returns the constrained flag of every half-edge and the counters.
pub(crate) fn insert(
    pts: &[Point],
    triangles: &mut [u32],
    halfedges: &mut [u32],
    segments: &[[u32; 2]],
    names: &[[u32; 2]],
    preds: &mut Predicates,
) -> Result<Inserted, Error> {
    let mut out = vec![NONE; pts.len()];
    for (e, &v) in triangles.iter().enumerate() {
        out[v as usize] = e as u32;
    }
    let mut mesh = Mesh {
        pts,
        tri: triangles,
        half: halfedges,
        out,
        owner: FxHashMap::default(),
        preds,
        cavity: Cavity::default(),
        crossed: 0,
        remade: 0,
    };
    for (k, &[a, b]) in segments.iter().enumerate() {
        mesh.insert_segment(a, b, k as u32, names)?;
    }
    let Mesh {
        tri,
        half,
        owner,
        crossed,
        remade,
        ..
    } = mesh;
    let flags = (0..tri.len() as u32)
        .map(|e| {
            let (u, v) = (tri[e as usize], tri[next_halfedge(e) as usize]);
            owner.contains_key(&undirected(u, v))
        })
        .collect();
    debug_assert_eq!(half.len(), tri.len());
    Ok(Inserted {
        flags,
        edges: owner.len(),
        crossed,
        remade,
    })
}

/// A broken invariant of the insertion (a bug, never the input).
fn broken(a: u32, b: u32) -> Error {
    Error::Internal {
        algorithm: Algorithm::Growth,
        invariant: Invariant::ConstraintWalk { a, b },
    }
}

impl Mesh<'_> {
    fn p(&self, v: u32) -> Point {
        self.pts[v as usize]
    }

    fn orient(&mut self, a: u32, b: u32, c: u32) -> i32 {
        let (pa, pb, pc) = (self.p(a), self.p(b), self.p(c));
        self.preds.orient(pa, pb, pc)
    }

    fn on_segment(&mut self, a: u32, b: u32, c: u32) -> bool {
        let (pa, pb, pc) = (self.p(a), self.p(b), self.p(c));
        on_open_segment(self.preds, pa, pb, pc)
    }

    /// Marks `u — v` as made by segment `k` (an edge shared by overlapping segments keeps the
    /// first).
    fn mark(&mut self, u: u32, v: u32, k: u32) {
        self.owner.entry(undirected(u, v)).or_insert(k);
    }

    /// Inserts segment `k`, `a — b`, splitting it at vertices on it.
    fn insert_segment(&mut self, a: u32, b: u32, k: u32, names: &[[u32; 2]]) -> Result<(), Error> {
        let mut from = a;
        // Each step either ends at `b` or moves `from` to a vertex strictly closer to `b` on
        // the segment, so this ends after at most one step per vertex.
        while from != b {
            match self.start(from, b)? {
                Start::Edge => {
                    self.mark(from, b, k);
                    from = b;
                }
                Start::Through(p) => {
                    self.mark(from, p, k);
                    from = p;
                }
                Start::Cross(e) => {
                    let end = self.cross(from, b, e, k, names)?;
                    self.mark(from, end, k);
                    from = end;
                }
            }
        }
        Ok(())
    }

    /// Examines the triangles around `a` for the direction of `b`.
    fn start(&mut self, a: u32, b: u32) -> Result<Start, Error> {
        let e0 = self.out[a as usize];
        if e0 == NONE {
            return Err(broken(a, b));
        }
        // Counter-clockwise around `a` from e0, then (if a hull edge stopped us) clockwise.
        let mut e = e0;
        loop {
            if let Some(s) = self.examine(e, a, b) {
                return Ok(s);
            }
            let n = self.half[prev_halfedge(e) as usize];
            if n == NONE {
                break;
            }
            if n == e0 {
                return Err(broken(a, b));
            }
            e = n;
        }
        let mut e = e0;
        loop {
            let t = self.half[e as usize];
            if t == NONE {
                return Err(broken(a, b));
            }
            e = next_halfedge(t);
            if e == e0 {
                return Err(broken(a, b));
            }
            if let Some(s) = self.examine(e, a, b) {
                return Ok(s);
            }
        }
    }

    /// The triangle of half-edge `e = a → p` (third vertex `q`) and the direction of `b`.
    fn examine(&mut self, e: u32, a: u32, b: u32) -> Option<Start> {
        let p = self.tri[next_halfedge(e) as usize];
        let q = self.tri[prev_halfedge(e) as usize];
        if p == b || q == b {
            return Some(Start::Edge);
        }
        if self.on_segment(a, b, p) {
            return Some(Start::Through(p));
        }
        if self.on_segment(a, b, q) {
            return Some(Start::Through(q));
        }
        if self.orient(a, b, p) < 0 && self.orient(a, b, q) > 0 {
            return Some(Start::Cross(next_halfedge(e)));
        }
        None
    }

    /// Walks from `a` towards `b` across the edges starting with `first` (right → left),
    /// removes the crossed triangles and re-triangulates both sides. Returns the vertex where
    /// the walk ended: `b`, or a vertex on the open segment.
    fn cross(
        &mut self,
        a: u32,
        b: u32,
        first: u32,
        k: u32,
        names: &[[u32; 2]],
    ) -> Result<u32, Error> {
        let mut cav = std::mem::take(&mut self.cavity);
        cav.left.clear();
        cav.right.clear();
        cav.slots.clear();
        cav.crossed.clear();
        let mut e = first;
        cav.slots.push(e / 3);
        cav.right.push(self.tri[e as usize]);
        cav.left.push(self.tri[next_halfedge(e) as usize]);
        let end = loop {
            let (u, v) = (self.tri[e as usize], self.tri[next_halfedge(e) as usize]);
            if let Some(&j) = self.owner.get(&undirected(u, v)) {
                self.cavity = cav;
                let (x, y) = (j.min(k), j.max(k));
                return Err(Error::ConstraintsCross {
                    first: names[x as usize],
                    second: names[y as usize],
                });
            }
            cav.crossed.push(e);
            let f = self.half[e as usize];
            if f == NONE {
                self.cavity = cav;
                return Err(broken(a, b));
            }
            cav.slots.push(f / 3);
            let r = self.tri[prev_halfedge(f) as usize];
            if r == b {
                break b;
            }
            match self.orient(a, b, r) {
                0 => break r,
                o if o > 0 => {
                    cav.left.push(r);
                    e = next_halfedge(f);
                }
                _ => {
                    cav.right.push(r);
                    e = prev_halfedge(f);
                }
            }
        };
        let result = self.retriangulate(&mut cav, a, end);
        self.cavity = cav;
        result.map(|()| end)
    }

    /// Replaces the cavity's triangles by the constrained Delaunay triangulations of its two
    /// pseudo-polygons (upper: `a, end, left reversed`; lower: `end, a, right`).
    fn retriangulate(&mut self, cav: &mut Cavity, a: u32, end: u32) -> Result<(), Error> {
        // The cavity's boundary: every side of a removed triangle that is not crossed, with
        // its outside twin.
        cav.boundary.clear();
        cav.sorted.clear();
        cav.sorted.extend_from_slice(&cav.slots);
        cav.sorted.sort_unstable();
        for &t in &cav.slots {
            for e in 3 * t..3 * t + 3 {
                let twin = self.half[e as usize];
                if twin != NONE && cav.sorted.binary_search(&(twin / 3)).is_ok() {
                    continue;
                }
                let (u, v) = (self.tri[e as usize], self.tri[next_halfedge(e) as usize]);
                cav.boundary.insert(edge_key(u, v), twin);
            }
        }
        cav.new_tris.clear();
        cav.chain.clear();
        cav.chain.extend(cav.left.iter().rev());
        self.polygon(cav, a, end);
        cav.chain.clear();
        cav.chain.extend(cav.right.iter());
        self.polygon(cav, end, a);
        if cav.new_tris.len() != cav.slots.len() {
            return Err(broken(a, end));
        }
        self.crossed += cav.crossed.len() as u64;
        self.remade += cav.new_tris.len() as u64;
        // Write the new triangles into the old slots and match their twins.
        cav.made.clear();
        for (i, t) in cav.new_tris.iter().enumerate() {
            let slot = cav.slots[i];
            let at = 3 * slot as usize;
            self.tri[at..at + 3].copy_from_slice(t);
        }
        for i in 0..cav.new_tris.len() {
            let slot = cav.slots[i];
            for e in 3 * slot..3 * slot + 3 {
                let (u, v) = (self.tri[e as usize], self.tri[next_halfedge(e) as usize]);
                self.out[u as usize] = e;
                if let Some(f) = cav.made.remove(&edge_key(v, u)) {
                    self.half[e as usize] = f;
                    self.half[f as usize] = e;
                } else if let Some(&outside) = cav.boundary.get(&edge_key(u, v)) {
                    self.half[e as usize] = outside;
                    if outside != NONE {
                        self.half[outside as usize] = e;
                    }
                } else {
                    cav.made.insert(edge_key(u, v), e);
                }
            }
        }
        if !cav.made.is_empty() {
            return Err(broken(a, end));
        }
        Ok(())
    }

    /// Triangulates the pseudo-polygon with base `u → v` and the chain `cav.chain` (from `v`
    /// back to `u`, every vertex left of `u → v`) as constrained Delaunay: Anglada's method,
    /// with an explicit stack.
    fn polygon(&mut self, cav: &mut Cavity, u: u32, v: u32) {
        cav.stack.clear();
        cav.stack.push((u, v, 0, cav.chain.len()));
        while let Some((u, v, lo, hi)) = cav.stack.pop() {
            if lo == hi {
                continue;
            }
            let (pu, pv) = (self.p(u), self.p(v));
            let mut best = lo;
            for i in lo + 1..hi {
                let (pc, pw) = (self.p(cav.chain[best]), self.p(cav.chain[i]));
                if self.preds.in_circle(pu, pv, pc, pw) {
                    best = i;
                }
            }
            let c = cav.chain[best];
            cav.new_tris.push([u, v, c]);
            cav.stack.push((c, v, lo, best));
            cav.stack.push((u, c, best + 1, hi));
        }
    }
}
