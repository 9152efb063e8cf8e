//! Interpolation of values given at the vertices of a triangulation.
//!
//! Three methods, one name each in Rust, the CLI and Python ([`Method`]):
//!
//! * `linear`: barycentric interpolation in the containing triangle (found exactly by
//!   [`Locator`]). On a shared edge every containing triangle gives the same value up to
//!   rounding (the edge's own linear interpolation).
//! * `nearest`: the value of the nearest vertex. Distances are compared exactly (a float test
//!   with a proven bound, else an exact expansion sum); among vertices at exactly the same
//!   distance the one with the **smallest input index** wins.
//! * `natural`: Sibson's natural-neighbour interpolation (Sibson, "A brief description of
//!   natural neighbour interpolation", in *Interpreting Multivariate Data*, Wiley 1981). The
//!   natural neighbours of `q` are the vertices of its Bowyer–Watson cavity: the triangles
//!   whose circumcircle has `q` strictly inside, found by exact `incircle` signs from the
//!   containing triangle across edges (the cavity is connected and star-shaped from `q`;
//!   triangles with `q` exactly on their circumcircle steal no area, so leaving them out does
//!   not change any coordinate). Each triangle next to the cavity is tested once a query
//!   (twice when it borders two cavity triangles); most tests are decided by the float
//!   thresholds of its circumdisk ([`crate::geometry::Disk::enclosing_with_inner`],
//!   conservative both ways, proof there), kept in a per-thread cache of triangle records
//!   (`DiskCache`: corners, values, neighbours, circumcentre, thresholds, 160 bytes each)
//!   so that nearby queries set a triangle up once; the rest by the exact `incircle`. The
//!   walk that finds the containing triangle reads the same records. The set is exactly
//!   the one `incircle > 0` defines (tested against the plain search in the unit tests).
//!   The Sibson coordinate of a neighbour `p` is the area `q`'s new Voronoi cell takes from
//!   `p`'s cell, divided by the cell's area. Those areas are computed in `f64` from
//!   circumcentres, relative to `q`: every cavity triangle `T` with circumcentre `C` and edge
//!   `(u, v)` with midpoint `m` adds `m × C` to `u` and `C × m` to `v`; a cavity boundary
//!   edge adds, with `c` the circumcentre of `(q, u, v)`, `½ c × v` to `u` and `½ u × c` to
//!   `v` (shoelace pieces of the stolen polygons, split at points that lie on the same
//!   Voronoi edge, so no neighbour order is needed; each piece belongs to one neighbour, so
//!   the value `Σ piece·z / Σ piece` needs no grouping by neighbour; a cavity triangle's
//!   pieces sum to zero, and their `Σ piece·z` is one cross product with a per-triangle
//!   vector, see [`Interpolator::natural`]). **Accuracy**: the
//!   neighbours are exact; the value carries the rounding of the circumcentres and of the
//!   sum: an absolute error of about `(u·Σ|cross-product operands| + Σ_T e_T·|edges of T|) /
//!   area · max|z|`, where `e_T` is the error of `T`'s float circumcentre (a few units of
//!   `2⁻⁵³` times its size over the sine of its smallest angle, plus the rounding of its
//!   coordinates); the unit tests hold the implementation to 16 times that scale against the
//!   plain computation. A query exactly on a hull edge gets the edge's linear interpolation
//!   (the limit of Sibson's coordinates there); a query at a vertex gets that vertex's value.
//!
//! `linear` locates with a walk that also returns the three edge determinants of the
//! triangle found, certified to a relative `2⁻⁴⁰` (else recomputed by `area2`): the same
//! values as before, without computing them twice.
//!
//! Outside the triangulation (and in triangles left out by a `keep` mask) the result is NaN.
//! Queries can be split over threads ([`Interpolator::interpolate`]); each query's answer does
//! not depend on the split.

#![allow(clippy::needless_range_loop)] // index loops over the three corners read clearer

use std::fmt;
use std::str::FromStr;

use crate::geometry::{circumcentre_offset, Disk};
use crate::locate::{filtered_orient, Location, Locator};
use crate::options::UnknownName;
use crate::predicates::{incircle, Point};
use crate::triangulation::Triangulation;
use crate::NONE;

/// An interpolation method: `linear` (default), `natural`, `nearest`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Method {
    /// Barycentric in the containing triangle.
    #[default]
    Linear,
    /// Sibson's natural-neighbour coordinates.
    Natural,
    /// The nearest vertex (exact ties: smallest input index).
    Nearest,
}

impl Method {
    /// All methods.
    pub const ALL: [Method; 3] = [Method::Linear, Method::Natural, Method::Nearest];

    /// The names of [`Method::ALL`], in the same order.
    pub const NAMES: [&'static str; 3] = ["linear", "natural", "nearest"];

    /// The name used by the CLI and Python: `linear`, `natural`, `nearest`.
    pub fn name(self) -> &'static str {
        Method::NAMES[self as usize]
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        UnknownName::parse(&Method::ALL, Method::name, &Method::NAMES, s)
    }
}

/// Interpolates per-point values over a triangulation.
#[derive(Clone, Debug)]
pub struct Interpolator<'a> {
    locator: Locator<'a>,
    values: &'a [f64],
    keep: Option<&'a [bool]>,
}

/// Per-thread scratch space of the cavity computations (allocated once per thread; nothing
/// is allocated per query once the vectors have grown to the largest cavity seen).
struct Scratch {
    /// The cavity's triangles in discovery order (also the search's queue), each with its
    /// record in `disks` and, bit `i`, whether its edge `i` is on the cavity's boundary.
    cavity: Vec<CavityTriangle>,
    /// Per-triangle records (corners, values, neighbours, circumdisk) and this query's
    /// membership (see [`DiskCache`]).
    disks: DiskCache,
}

#[derive(Clone, Copy)]
struct CavityTriangle {
    triangle: u32,
    /// Where its record is ([`DiskCache::record`]).
    record: u32,
    boundary: u8,
    /// The edge the search entered through (its twin is in the cavity), or 3.
    entered: u8,
}

impl Scratch {
    /// Scratch space for `n` queries: a record cache of up to `2^DISK_CACHE_BITS` entries,
    /// smaller for few queries (a single query's cavity needs a dozen records, not 320 KiB).
    fn for_queries(n: usize) -> Scratch {
        let bits = (usize::BITS - n.leading_zeros() + 2).clamp(4, DISK_CACHE_BITS);
        Scratch {
            cavity: Vec::new(),
            disks: DiskCache::new(bits),
        }
    }
}

impl Default for Scratch {
    fn default() -> Self {
        Scratch {
            cavity: Vec::new(),
            disks: DiskCache::new(DISK_CACHE_BITS),
        }
    }
}

/// A small direct-mapped cache of per-triangle records, so that the triangles a run of
/// nearby queries tests are set up once, not once per query; it also records which
/// triangles the current query has tested, and with what answer.
///
/// Each record holds everything the cavity search and the Sibson sum read about a triangle,
/// in one place (the scattered loads of vertex indices, points, values and neighbours are
/// done once, when the record is made): its corners, their values, its three twin
/// half-edges, its float circumcentre *offset from its first vertex* (used by the Sibson
/// weights) and the conservative thresholds of [`Disk::enclosing_with_inner`] (used only to
/// skip the exact incircle when the float answer is certain). The data depend only on the
/// triangle, never on a query, so a hit and a miss give identical answers.
/// Membership: an entry whose `stamp` is the current query's is one of its cavity triangles
/// and is never evicted during it; a triangle whose slot holds such an entry gets a record in
/// `overflow` (found through a hash map once there are many, so cocircular data with huge
/// cavities stay linear). 2048 entries of 160 bytes: 320 KiB per thread (fewer entries
/// make each triangle's record several times per band of rows, see
/// [`crate::RasterGrid::fill_rows`]).
struct DiskCache {
    entries: Box<[DiskEntry]>,
    /// `32 − log₂(entries)`: a triangle's slot is the top bits of its hash.
    shift: u32,
    stamp: u32,
    overflow: Vec<DiskEntry>,
    overflow_index: rustc_hash::FxHashMap<u32, u32>,
}

#[derive(Clone, Copy)]
struct DiskEntry {
    triangle: u32,
    /// The query that last tested this triangle.
    stamp: u32,
    /// The twins of the triangle's three half-edges (`NONE` on the hull).
    twins: [u32; 3],
    /// That query's answer.
    inside: bool,
    /// The corners (working coordinates).
    corners: [Point; 3],
    /// The corners' values.
    z: [f64; 3],
    /// `½ Σᵢ zᵢ·(pᵢ₊₁ − pᵢ₋₁)`, the triangle's part of the Sibson sum (see
    /// [`Interpolator::natural`]).
    gradient: Point,
    /// Circumcentre minus the first vertex (float formula, [`crate::geometry::circumcentre_offset`]).
    offset: Point,
    /// Float centre of the enclosing disk.
    centre: Point,
    /// Computed squared distances above this: surely outside the closed circumdisk.
    reject: f64,
    /// Computed squared distances below this: surely inside the open circumdisk.
    accept: f64,
}

const DISK_CACHE_BITS: u32 = 11;
const _: () = assert!(std::mem::size_of::<DiskEntry>() == 160);
const DISK_CACHE_LEN: u32 = 1 << DISK_CACHE_BITS;
/// Overflow lists up to this length are searched linearly.
const SMALL_OVERFLOW: usize = 16;

impl DiskEntry {
    const EMPTY: DiskEntry = DiskEntry {
        triangle: NONE,
        stamp: 0,
        twins: [NONE; 3],
        inside: false,
        corners: [[0.0; 2]; 3],
        z: [0.0; 3],
        gradient: [0.0; 2],
        offset: [0.0; 2],
        centre: [0.0; 2],
        reject: f64::INFINITY,
        accept: 0.0,
    };

    /// Makes `self` the record of triangle `t` (in place: a record is 160 bytes).
    #[inline(never)]
    fn fill(&mut self, t: u32, interp: &Interpolator<'_>) {
        *self = DiskEntry::new(t, interp);
    }

    #[inline(always)]
    fn new(t: u32, interp: &Interpolator<'_>) -> DiskEntry {
        let base = 3 * t as usize;
        let tri = &interp.locator.triangles[base..base + 3];
        let corners = [0, 1, 2].map(|j| interp.locator.point(tri[j]));
        let z = [0, 1, 2].map(|j| interp.values[tri[j] as usize]);
        let h = &interp.locator.halfedges[base..base + 3];
        let twins = [h[0], h[1], h[2]];
        let [a, b, c] = corners;
        let offset = circumcentre_offset([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
        let mut gradient = [0.0; 2];
        for i in 0..3 {
            let (next, prev) = (corners[(i + 1) % 3], corners[(i + 2) % 3]);
            for k in 0..2 {
                gradient[k] += z[i] * (next[k] - prev[k]);
            }
        }
        let gradient = [0.5 * gradient[0], 0.5 * gradient[1]];
        match Disk::enclosing_with_inner(a, b, c) {
            Some((d, accept)) => DiskEntry {
                triangle: t,
                twins,
                corners,
                z,
                gradient,
                offset,
                centre: [d.cx, d.cy],
                reject: d.reject,
                accept,
                ..DiskEntry::EMPTY
            },
            // Too flat for a float bound: every test goes to the exact incircle.
            None => DiskEntry {
                triangle: t,
                twins,
                corners,
                z,
                gradient,
                offset,
                ..DiskEntry::EMPTY
            },
        }
    }

    /// Whether `q` is strictly inside the circumcircle of the triangle (exact): the float
    /// thresholds when they decide, else the exact `incircle`.
    #[inline(always)]
    fn contains(&self, q: Point) -> bool {
        let (dx, dy) = (q[0] - self.centre[0], q[1] - self.centre[1]);
        let d2 = dx * dx + dy * dy;
        if d2 > self.reject {
            false
        } else if d2 < self.accept {
            true
        } else {
            let [a, b, c] = self.corners;
            incircle(a, b, c, q) > 0.0
        }
    }
}

impl DiskCache {
    /// A cache of `2^bits` entries (`bits ≤ DISK_CACHE_BITS`).
    fn new(bits: u32) -> DiskCache {
        DiskCache {
            shift: 32 - bits.min(DISK_CACHE_BITS),
            // Allocated by the first query that searches a cavity (`begin`).
            entries: Box::default(),
            stamp: 0,
            overflow: Vec::new(),
            overflow_index: Default::default(),
        }
    }

    #[inline]
    fn slot(&self, t: u32) -> usize {
        (t.wrapping_mul(0x9E37_79B1) >> self.shift) as usize
    }

    /// The record `test` returned: a slot of the cache, or past them, an overflow record.
    #[inline(always)]
    fn record(&self, r: u32) -> &DiskEntry {
        if r < DISK_CACHE_LEN {
            &self.entries[r as usize]
        } else {
            &self.overflow[(r - DISK_CACHE_LEN) as usize]
        }
    }

    /// Triangle `t`'s record in its slot (made if the slot holds another triangle), for the
    /// walk that precedes a query's tests ([`Interpolator::locate_by_records`]).
    #[inline(always)]
    fn walk_record(&mut self, t: u32, interp: &Interpolator<'_>) -> &DiskEntry {
        let slot = self.slot(t);
        let e = &mut self.entries[slot];
        debug_assert!(e.stamp != self.stamp || e.triangle == t);
        if e.triangle != t {
            e.fill(t, interp);
        }
        e
    }

    /// Starts a query: nothing is tested yet.
    fn begin(&mut self) {
        if self.entries.is_empty() {
            self.entries = vec![DiskEntry::EMPTY; 1 << (32 - self.shift)].into_boxed_slice();
        }
        if self.stamp == u32::MAX {
            for e in self.entries.iter_mut() {
                e.stamp = 0;
            }
            self.stamp = 0;
        }
        self.stamp += 1;
        self.overflow.clear();
        self.overflow_index.clear();
    }

    /// Tests triangle `t` against `q` for this query: `(true, Some(record))` when `q` is
    /// inside and the triangle is not yet one of this query's cavity triangles (it is one
    /// from now on), `(true, None)` when it already is, `(false, None)` when `q` is not
    /// inside. `known` skips the test (the start triangle).
    ///
    /// Only cavity triangles are marked (`stamp`): their records must stay until the Sibson
    /// sum has read them, so a triangle whose slot holds one gets its record apart
    /// (`overflow`). A triangle outside the cavity may be tested again by the same query
    /// (when it borders two cavity triangles): the test is deterministic, so the answer is
    /// the same.
    #[inline(always)]
    fn test(
        &mut self,
        t: u32,
        q: Point,
        known: Option<bool>,
        interp: &Interpolator<'_>,
    ) -> (bool, Option<u32>) {
        let stamp = self.stamp;
        let slot = self.slot(t);
        let e = &mut self.entries[slot];
        if e.triangle != t {
            if e.stamp == stamp {
                // The slot holds a cavity triangle of this query: keep it, record this one
                // apart.
                return self.overflow_test(t, q, known, interp);
            }
            e.fill(t, interp);
        }
        let inside = match known {
            Some(inside) => inside,
            None => e.contains(q),
        };
        if !inside {
            return (false, None);
        }
        if e.stamp == stamp {
            return (true, None);
        }
        e.stamp = stamp;
        (true, Some(slot as u32))
    }

    #[cold]
    #[inline(never)]
    fn overflow_test(
        &mut self,
        t: u32,
        q: Point,
        known: Option<bool>,
        interp: &Interpolator<'_>,
    ) -> (bool, Option<u32>) {
        let found = if self.overflow.len() > SMALL_OVERFLOW {
            self.overflow_index.get(&t).copied()
        } else {
            (0..self.overflow.len() as u32).find(|&i| self.overflow[i as usize].triangle == t)
        };
        if let Some(i) = found {
            // Tested by this query already: its answer, and a cavity triangle only once.
            return (self.overflow[i as usize].inside, None);
        }
        let mut fresh = DiskEntry::new(t, interp);
        let inside = known.unwrap_or_else(|| fresh.contains(q));
        fresh.inside = inside;
        let i = self.overflow.len() as u32;
        self.overflow.push(fresh);
        if self.overflow.len() == SMALL_OVERFLOW + 1 {
            self.overflow_index
                .extend((0..=i).map(|k| (self.overflow[k as usize].triangle, k)));
        } else if self.overflow.len() > SMALL_OVERFLOW {
            self.overflow_index.insert(t, i);
        }
        (inside, Some(DISK_CACHE_LEN + i))
    }
}
impl<'a> Interpolator<'a> {
    /// Interpolates `values` (one per input point, indexed like the points the locator was
    /// built from).
    ///
    /// # Errors
    /// [`crate::Error::LengthMismatch`] when `values` does not have one value per point.
    pub fn new(locator: Locator<'a>, values: &'a [f64]) -> Result<Interpolator<'a>, crate::Error> {
        if values.len() != locator.points.len() {
            return Err(crate::Error::LengthMismatch {
                points: locator.points.len(),
                z: values.len(),
            });
        }
        Ok(Interpolator {
            locator,
            values,
            keep: None,
        })
    }

    /// Only triangles `t` with `keep[t]` count (for example a TIN trimmed by `--max-edge`):
    /// queries in other triangles get NaN. A query on an edge between a kept and a dropped
    /// triangle uses the kept one.
    ///
    /// # Panics
    /// If `keep` does not have one entry per triangle.
    pub fn with_keep(mut self, keep: &'a [bool]) -> Self {
        assert_eq!(keep.len(), self.locator.num_triangles());
        self.keep = Some(keep);
        self
    }

    /// The locator.
    pub fn locator(&self) -> &Locator<'a> {
        &self.locator
    }

    /// Interpolates at every query, on `threads` threads (`0`: all cores; `1`: this thread).
    pub fn interpolate(&self, queries: &[[f64; 2]], method: Method, threads: usize) -> Vec<f64> {
        let mut out = vec![f64::NAN; queries.len()];
        self.interpolate_into(queries, method, threads, &mut out);
        out
    }

    /// Like [`Interpolator::interpolate`], into `out` (one slot per query).
    ///
    /// # Panics
    /// If `out.len() != queries.len()`.
    pub fn interpolate_into(
        &self,
        queries: &[[f64; 2]],
        method: Method,
        threads: usize,
        out: &mut [f64],
    ) {
        assert_eq!(queries.len(), out.len());
        let threads = match threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            t => t,
        };
        const CHUNK: usize = 4096;
        if threads <= 1 || queries.len() <= CHUNK {
            self.run_serial(queries, method, out);
            return;
        }
        use rayon::prelude::*;
        let run = || {
            out.par_chunks_mut(CHUNK)
                .zip(queries.par_chunks(CHUNK))
                .for_each(|(o, q)| self.run_serial(q, method, o));
        };
        match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
            Ok(pool) => pool.install(run),
            Err(_) => self.run_serial(queries, method, out),
        }
    }

    fn run_serial(&self, queries: &[[f64; 2]], method: Method, out: &mut [f64]) {
        let mut hint = None;
        let mut scratch = Scratch::for_queries(queries.len());
        for (slot, &q) in out.iter_mut().zip(queries) {
            *slot = self.value_at(q, method, &mut hint, &mut scratch);
        }
    }

    /// The interpolated value at one query (NaN outside).
    pub fn value(&self, q: [f64; 2], method: Method) -> f64 {
        self.value_at(q, method, &mut None, &mut Scratch::for_queries(1))
    }

    fn value_at(
        &self,
        q: [f64; 2],
        method: Method,
        hint: &mut Option<u32>,
        scratch: &mut Scratch,
    ) -> f64 {
        let q = self.locator.working(q);
        if method == Method::Linear {
            let Some((loc, det, accurate)) = self.locator.locate_areas(q, *hint) else {
                return f64::NAN;
            };
            *hint = Some(loc.triangle);
            let t = loc.triangle as usize;
            if self.keep.is_none_or(|keep| keep[t]) {
                return self.linear_from(q, loc, det, accurate);
            }
            // A dropped triangle: the general path finds a kept one (or none).
            let Some(loc) = self.kept(q, loc) else {
                return f64::NAN;
            };
            let tri = &self.locator.triangles[3 * loc.triangle as usize..][..3];
            for i in 0..3 {
                if loc.on_edge[i] && loc.on_edge[(i + 2) % 3] {
                    return self.values[tri[i] as usize];
                }
            }
            return self.linear(q, tri);
        }
        let found = if method == Method::Natural {
            scratch.disks.begin();
            self.locate_by_records(q, *hint, &mut scratch.disks)
        } else {
            self.locator.locate_working(q, *hint)
        };
        let Some(loc) = found else {
            return f64::NAN;
        };
        *hint = Some(loc.triangle);
        let loc = match self.keep {
            None => loc,
            Some(_) => match self.kept(q, loc) {
                Some(loc) => loc,
                None => return f64::NAN,
            },
        };
        let t = loc.triangle as usize;
        let tri = &self.locator.triangles[3 * t..3 * t + 3];
        // At a vertex: its value, whatever the method.
        for i in 0..3 {
            if loc.on_edge[i] && loc.on_edge[(i + 2) % 3] {
                return self.values[tri[i] as usize];
            }
        }
        match method {
            Method::Linear => self.linear(q, tri),
            Method::Nearest => {
                scratch.disks.begin();
                self.cavity(q, loc.triangle, scratch);
                self.nearest(q, scratch)
            }
            Method::Natural => {
                for i in 0..3 {
                    if loc.on_edge[i] && self.locator.halfedges[3 * t + i] == NONE {
                        return self.linear(q, tri);
                    }
                }
                self.cavity(q, loc.triangle, scratch);
                let v = self.natural(q, scratch);
                if v.is_finite() {
                    v
                } else {
                    // q within rounding of a hull edge (a circumcentre at infinity in f64):
                    // the limit there, the edge's linear interpolation.
                    self.linear(q, tri)
                }
            }
        }
    }

    /// The location itself if its triangle is kept; else a kept neighbour across an edge the
    /// query lies on; else `None`.
    fn kept(&self, q: Point, loc: Location) -> Option<Location> {
        let Some(keep) = self.keep else {
            return Some(loc);
        };
        let t = loc.triangle as usize;
        if keep[t] {
            return Some(loc);
        }
        let halfedges = self.locator.halfedges;
        for i in 0..3 {
            if loc.on_edge[i] && loc.on_edge[(i + 2) % 3] {
                // At vertex i: any kept triangle of its fan (both ways round, to the hull).
                let start = (3 * t + i) as u32;
                let mut e = start;
                loop {
                    let twin = halfedges[Triangulation::prev_halfedge(e) as usize];
                    if twin == NONE || twin == start {
                        break;
                    }
                    if keep[twin as usize / 3] {
                        return self.locator.locate_working(q, Some(twin / 3));
                    }
                    e = twin;
                }
                let mut e = start;
                loop {
                    let twin = halfedges[e as usize];
                    if twin == NONE {
                        break;
                    }
                    let out = Triangulation::next_halfedge(twin);
                    if out == start {
                        break;
                    }
                    if keep[out as usize / 3] {
                        return self.locator.locate_working(q, Some(out / 3));
                    }
                    e = out;
                }
                return None;
            }
        }
        for i in 0..3 {
            if !loc.on_edge[i] {
                continue;
            }
            let twin = halfedges[3 * t + i];
            if twin != NONE && keep[twin as usize / 3] {
                // The neighbour contains q too (q is on their shared edge): the walk from it
                // stops at once and tells which of its edges q is on.
                return self.locator.locate_working(q, Some(twin / 3));
            }
        }
        None
    }

    /// [`Interpolator::linear`] from the walk's edge determinants: those the walk certified
    /// accurate (relative error below `2⁻⁴⁰`, the same bound and the same float formula as
    /// [`area2`], so the same values) are used as they are, the others recomputed by
    /// [`area2`]. At a vertex: its value.
    #[inline]
    fn linear_from(&self, q: Point, loc: Location, det: [f64; 3], accurate: u8) -> f64 {
        let t = loc.triangle as usize;
        let tri = &self.locator.triangles[3 * t..3 * t + 3];
        for i in 0..3 {
            if loc.on_edge[i] && loc.on_edge[(i + 2) % 3] {
                return self.values[tri[i] as usize];
            }
        }
        let mut area = det;
        if accurate != 0b111 {
            for i in 0..3 {
                if accurate & (1 << i) == 0 {
                    let a = self.locator.point(tri[i]);
                    let b = self.locator.point(tri[(i + 1) % 3]);
                    area[i] = area2(a, b, q);
                }
            }
        }
        // Edge i is opposite vertex i + 2: la = area[1], lb = area[2], lc = area[0].
        self.barycentric(tri, area[1], area[2], area[0])
    }

    /// Barycentric interpolation. The three sub-areas are accurate to a few ulps even in
    /// slivers ([`area2`]), so the weights are accurate, non-negative in the closed triangle,
    /// and the result lies between the smallest and the largest of the three values.
    fn linear(&self, q: Point, tri: &[u32]) -> f64 {
        let a = self.locator.point(tri[0]);
        let b = self.locator.point(tri[1]);
        let c = self.locator.point(tri[2]);
        let la = area2(b, c, q);
        let lb = area2(c, a, q);
        let lc = area2(a, b, q);
        self.barycentric(tri, la, lb, lc)
    }

    /// The values of `tri`'s vertices weighted by the sub-areas opposite them.
    #[inline(always)]
    fn barycentric(&self, tri: &[u32], la: f64, lb: f64, lc: f64) -> f64 {
        let sum = la + lb + lc;
        let (za, zb, zc) = (
            self.values[tri[0] as usize],
            self.values[tri[1] as usize],
            self.values[tri[2] as usize],
        );
        (la * za + lb * zb + lc * zc) / sum
    }

    /// [`Locator::locate_working`]'s answer for natural neighbours, walking over the
    /// triangles' records in `disks` (made on the way; the cavity search that follows reads
    /// the same records) instead of the vertex and point arrays: the visibility walk of
    /// [`crate::locate`] from the same start, crossing the first edge (in index order) that
    /// has `q` strictly on its other side, with each orientation's sign taken from the float
    /// determinant when it exceeds Shewchuk's stage-A bound `(3u + 16u²)(|l| + |r|)` (the
    /// bound of [`crate::predicates`], as in [`Locator::locate_areas`]), else from the exact
    /// [`orient2d`]. Ends in a triangle that contains `q` (closed), with `on_edge` exactly
    /// the edges whose exact orientation is zero, or `None` when `q` is outside; past the
    /// walk's step cap, the locator's own walk and scan decide.
    ///
    /// Called after [`DiskCache::begin`] and before the query tests anything, so making a
    /// record here never evicts one the query has tested.
    fn locate_by_records(
        &self,
        q: Point,
        hint: Option<u32>,
        disks: &mut DiskCache,
    ) -> Option<Location> {
        let mut t = self.locator.walk_start(q, hint)?;
        let cap = 2 * self.locator.num_triangles() + 8;
        for _ in 0..cap {
            let e = disks.walk_record(t, self);
            let mut on_edge = [false; 3];
            let mut next = NONE;
            for i in 0..3 {
                let (a, b) = (e.corners[i], e.corners[if i == 2 { 0 } else { i + 1 }]);
                let (sign, _, _) = filtered_orient(a, b, q);
                if sign < 0.0 {
                    next = i as u32;
                    break;
                }
                on_edge[i] = sign == 0.0;
            }
            if next == NONE {
                return Some(Location {
                    triangle: t,
                    on_edge,
                });
            }
            let twin = e.twins[next as usize];
            if twin == NONE {
                return None;
            }
            t = twin / 3;
        }
        self.locator.locate_working(q, hint)
    }

    /// Fills `scratch.cavity` with the triangles whose circumcircle has `q` strictly inside,
    /// starting from `start` (which contains `q`, not at a vertex, so it is one of them), and
    /// `scratch.boundary` with their cavity-boundary edges.
    ///
    /// Each triangle next to the cavity is tested once: first against the cached float
    /// thresholds of its circumdisk ([`Disk::enclosing_with_inner`], conservative both ways,
    /// proof there), and only when those cannot tell, by the exact `incircle`. So the set is
    /// exactly the one exact `incircle > 0` defines.
    fn cavity(&self, q: Point, start: u32, scratch: &mut Scratch) {
        scratch.cavity.clear();
        let (_, record) = scratch.disks.test(start, q, Some(true), self);
        scratch.cavity.push(CavityTriangle {
            triangle: start,
            record: record.unwrap_or_default(),
            boundary: 0,
            entered: 3,
        });
        let mut k = 0;
        while k < scratch.cavity.len() {
            let ct = scratch.cavity[k];
            let twins = scratch.disks.record(ct.record).twins;
            let entered = ct.entered as usize;
            let mut boundary = 0u8;
            for i in 0..3 {
                if i == entered {
                    continue;
                }
                let twin = twins[i];
                if twin == NONE {
                    boundary |= 1 << i;
                    continue;
                }
                let u = twin / 3;
                let (inside, first) = scratch.disks.test(u, q, None, self);
                if !inside {
                    boundary |= 1 << i;
                } else if let Some(record) = first {
                    scratch.cavity.push(CavityTriangle {
                        triangle: u,
                        record,
                        boundary: 0,
                        entered: (twin % 3) as u8,
                    });
                }
            }
            scratch.cavity[k].boundary = boundary;
            k += 1;
        }
    }

    /// The straightforward cavity (no float filter, no cache): the reference the tests
    /// compare [`Interpolator::cavity`] with.
    #[cfg(test)]
    fn cavity_reference(&self, q: Point, start: u32) -> Vec<u32> {
        let tris = self.locator.triangles;
        let halfedges = self.locator.halfedges;
        let mut cavity = vec![start];
        let mut stack = vec![start];
        while let Some(t) = stack.pop() {
            for i in 0..3 {
                let twin = halfedges[3 * t as usize + i];
                if twin == NONE || cavity.contains(&(twin / 3)) {
                    continue;
                }
                let base = 3 * (twin / 3) as usize;
                let p = [0, 1, 2].map(|j| self.locator.point(tris[base + j]));
                if incircle(p[0], p[1], p[2], q) > 0.0 {
                    cavity.push(twin / 3);
                    stack.push(twin / 3);
                }
            }
        }
        cavity
    }

    fn nearest(&self, q: Point, scratch: &Scratch) -> f64 {
        let tris = self.locator.triangles;
        let mut best: Option<u32> = None;
        for ct in &scratch.cavity {
            for k in 0..3 {
                let v = tris[3 * ct.triangle as usize + k];
                best = Some(match best {
                    None => v,
                    Some(b) if b == v => b,
                    Some(b) => match closer(q, self.locator.point(v), self.locator.point(b)) {
                        std::cmp::Ordering::Less => v,
                        std::cmp::Ordering::Greater => b,
                        std::cmp::Ordering::Equal => v.min(b),
                    },
                });
            }
        }
        best.map_or(f64::NAN, |v| self.values[v as usize])
    }

    /// Sibson's interpolation from the cavity (see the module docs for the decomposition).
    ///
    /// For a cavity triangle with vertices `p₀, p₁, p₂` and circumcentre `C` (all relative
    /// to `q`), the two pieces `mᵢ × C` (edge `i`, from `pᵢ` to `pᵢ₊₁`, midpoint `mᵢ`) and
    /// `C × mᵢ₋₁` that vertex `i` gets combine to `½(pᵢ₊₁ − pᵢ₋₁) × C`; a boundary edge `i`
    /// adds, with `c` the circumcentre of `(q, pᵢ, pᵢ₊₁)`, `½ c × pᵢ₊₁` to vertex `i` and
    /// `½ pᵢ × c` to vertex `i + 1`. Every piece belongs to one vertex, so the value is
    /// `Σ piece·z / Σ piece` over all pieces, without grouping them by vertex first.
    ///
    /// A cavity triangle's three pieces sum to `½(Σᵢ (pᵢ₊₁ − pᵢ₋₁)) × C = 0`, so only the
    /// boundary pieces count in `Σ piece`, and its part of `Σ piece·z` is
    /// `(½ Σᵢ zᵢ(pᵢ₊₁ − pᵢ₋₁)) × C`, whose first factor (edge vectors are differences of
    /// corners, the same relative to any origin) depends only on the triangle and is kept in
    /// its record (`gradient`). Rounding: the factor is within `4u·½Σ|zᵢ||pᵢ₊₁ − pᵢ₋₁|` of
    /// its true value (one rounding for each difference, product and sum), the cross product
    /// adds `2u·|gradient||C|`, and `C = (p₀ − q) + o` carries `u(|p₀| + |o| + |C|)`: the
    /// same scale, `u·|edges|·|C|·max|z|`, as the three pieces summed one by one, which the
    /// accuracy statement of the module docs (and its unit test) covers.
    fn natural(&self, q: Point, scratch: &mut Scratch) -> f64 {
        let (mut total, mut weighted) = (0.0, 0.0);
        for ct in &scratch.cavity {
            let e = scratch.disks.record(ct.record);
            let p0 = [e.corners[0][0] - q[0], e.corners[0][1] - q[1]];
            let cc = [p0[0] + e.offset[0], p0[1] + e.offset[1]];
            weighted += cross(e.gradient, cc);
            let boundary = ct.boundary;
            if boundary != 0 {
                let p = [p0, e.corners[1], e.corners[2]];
                let p = [
                    p[0],
                    [p[1][0] - q[0], p[1][1] - q[1]],
                    [p[2][0] - q[0], p[2][1] - q[1]],
                ];
                for i in 0..3 {
                    if boundary & (1 << i) != 0 {
                        let j = if i == 2 { 0 } else { i + 1 };
                        let (pu, pv) = (p[i], p[j]);
                        let c = circumcentre_offset(pu, pv);
                        let (au, av) = (0.5 * cross(c, pv), 0.5 * cross(pu, c));
                        total += au + av;
                        weighted += au * e.z[i] + av * e.z[j];
                    }
                }
            }
        }
        weighted / total
    }

    /// The straightforward Sibson value (the former implementation: pieces grouped by
    /// vertex, circumcentres computed per query): the reference of the tests.
    #[cfg(test)]
    fn natural_reference(&self, q: Point, cavity: &[u32]) -> f64 {
        let tris = self.locator.triangles;
        let halfedges = self.locator.halfedges;
        let mut parts: Vec<(u32, f64)> = Vec::new();
        for &t in cavity {
            let t = t as usize;
            let vs = [tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]];
            let p = vs.map(|v| {
                let p = self.locator.point(v);
                [p[0] - q[0], p[1] - q[1]]
            });
            let cc = crate::geometry::circumcentre(p[0], p[1], p[2]).centre;
            for i in 0..3 {
                let (u, v) = (vs[i], vs[(i + 1) % 3]);
                let (pu, pv) = (p[i], p[(i + 1) % 3]);
                let m = [0.5 * (pu[0] + pv[0]), 0.5 * (pu[1] + pv[1])];
                let mut au = cross(m, cc);
                let mut av = cross(cc, m);
                let twin = halfedges[3 * t + i];
                if twin == NONE || !cavity.contains(&(twin / 3)) {
                    let c = crate::geometry::circumcentre([0.0, 0.0], pu, pv).centre;
                    au += cross(c, m) + cross([0.5 * pu[0], 0.5 * pu[1]], c);
                    av += cross(m, c) + cross(c, [0.5 * pv[0], 0.5 * pv[1]]);
                }
                parts.push((u, au));
                parts.push((v, av));
            }
        }
        parts.sort_unstable_by_key(|&(v, _)| v);
        let (mut total, mut weighted) = (0.0, 0.0);
        let mut i = 0;
        while i < parts.len() {
            let v = parts[i].0;
            let mut area = 0.0;
            while i < parts.len() && parts[i].0 == v {
                area += parts[i].1;
                i += 1;
            }
            total += area;
            weighted += area * self.values[v as usize];
        }
        weighted / total
    }
}

/// `a × b`.
#[inline]
fn cross(a: Point, b: Point) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// Twice the signed area of `(a, b, c)` with a relative error below `2⁻⁴⁰` (far below in
/// practice).
///
/// Float first: `fl((ax − cx)(by − cy) − (ay − cy)(bx − cx))` is within Shewchuk's stage-A
/// bound `(3u + 16u²)·(|l| + |r|)` of the true value (u = 2⁻⁵³), so when the bound is at most
/// `2⁻⁴⁰` of the computed magnitude the relative error is below that. Otherwise (slivers) the
/// value is rounded from the exact expansion (error-free differences and products, exact
/// sum), whose components summed in increasing order are within a few ulps of the true value.
pub(crate) fn area2(a: Point, b: Point, c: Point) -> f64 {
    const U: f64 = f64::EPSILON * 0.5;
    let l = (a[0] - c[0]) * (b[1] - c[1]);
    let r = (a[1] - c[1]) * (b[0] - c[0]);
    let det = l - r;
    let bound = (3.0 * U + 16.0 * U * U) * (l.abs() + r.abs());
    if det.abs() * 2f64.powi(-40) >= bound {
        return det;
    }
    let (ax, axt) = two_diff(a[0], c[0]);
    let (ay, ayt) = two_diff(a[1], c[1]);
    let (bx, bxt) = two_diff(b[0], c[0]);
    let (by, byt) = two_diff(b[1], c[1]);
    let mut e = Expansion::default();
    for (x, y, sign) in [
        (ax, by, 1.0),
        (ax, byt, 1.0),
        (axt, by, 1.0),
        (axt, byt, 1.0),
        (ay, bx, -1.0),
        (ay, bxt, -1.0),
        (ayt, bx, -1.0),
        (ayt, bxt, -1.0),
    ] {
        let p = x * y;
        let t = x.mul_add(y, -p);
        e.grow(sign * t);
        e.grow(sign * p);
    }
    e.parts[..e.len].iter().sum()
}

#[inline]
fn two_diff(a: f64, b: f64) -> (f64, f64) {
    let x = a - b;
    let bv = a - x;
    let av = x + bv;
    (x, (a - av) + (bv - b))
}

/// A non-overlapping expansion of at most 32 components, increasing magnitude.
struct Expansion {
    parts: [f64; 32],
    len: usize,
}

impl Default for Expansion {
    fn default() -> Self {
        Expansion {
            parts: [0.0; 32],
            len: 0,
        }
    }
}

impl Expansion {
    /// Shewchuk's GROW-EXPANSION with zero elimination: adds `b` exactly.
    fn grow(&mut self, b: f64) {
        let mut q = b;
        let mut k = 0;
        for i in 0..self.len {
            let c = self.parts[i];
            let s = q + c;
            let bv = s - q;
            let av = s - bv;
            let err = (q - av) + (c - bv);
            q = s;
            if err != 0.0 {
                self.parts[k] = err;
                k += 1;
            }
        }
        if q != 0.0 {
            self.parts[k] = q;
            k += 1;
        }
        self.len = k;
    }
}

/// Exact comparison of `|q − a|` with `|q − b|`.
///
/// Float filter: each computed squared distance `fl(dx² + dy²)` is within a relative
/// `(1 + u)⁴ − 1 < 4.01u` of the true one when nothing underflows (one rounding for each
/// difference, squared, and the sum), so when `|fl(da) − fl(db)| > 8u·(fl(da) + fl(db))` the
/// order of the computed values is the true order (the bound exceeds the two errors plus the
/// rounding of the subtraction and of the bound itself). Underflow is ruled out by requiring
/// `fl(da) + fl(db) ≥ 2⁻⁹⁰⁰`. Otherwise the sign of `|a|² − |b|² − 2q·(a − b)` is summed
/// exactly from error-free products.
pub(crate) fn closer(q: Point, a: Point, b: Point) -> std::cmp::Ordering {
    use std::cmp::Ordering;
    const U: f64 = f64::EPSILON * 0.5;
    let da = (q[0] - a[0]) * (q[0] - a[0]) + (q[1] - a[1]) * (q[1] - a[1]);
    let db = (q[0] - b[0]) * (q[0] - b[0]) + (q[1] - b[1]) * (q[1] - b[1]);
    let sum = da + db;
    if sum >= 2f64.powi(-900) && sum.is_finite() {
        let bound = 8.0 * U * sum;
        if da - db > bound {
            return Ordering::Greater;
        }
        if db - da > bound {
            return Ordering::Less;
        }
    }
    // Exact: E = ax² + ay² − bx² − by² − 2qx·ax + 2qx·bx − 2qy·ay + 2qy·by; sign(E) =
    // sign(|q − a|² − |q − b|²).
    let terms = [
        (a[0], a[0]),
        (a[1], a[1]),
        (-b[0], b[0]),
        (-b[1], b[1]),
        (-2.0 * q[0], a[0]),
        (2.0 * q[0], b[0]),
        (-2.0 * q[1], a[1]),
        (2.0 * q[1], b[1]),
    ];
    let mut e = Expansion::default();
    for (x, y) in terms {
        let p = x * y;
        e.grow(x.mul_add(y, -p));
        e.grow(p);
    }
    // Non-overlapping with increasing magnitude: the sign is that of the last component.
    match e.parts[..e.len].last() {
        None => Ordering::Equal,
        Some(&c) if c > 0.0 => Ordering::Greater,
        Some(_) => Ordering::Less,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::predicates::orient2d;
    use rand::{Rng, SeedableRng};

    /// Point sets with and without cocircular quadruples, clustered and LiDAR-like, and a
    /// lattice at multiples of 10 (the circumcircle of every square passes through integer
    /// points of the neighbouring squares: exact ties for the queries below).
    fn families() -> Vec<(&'static str, Vec<Point>)> {
        let lattice: Vec<Point> = (0..12)
            .flat_map(|i| (0..12).map(move |j| [10.0 * i as f64, 10.0 * j as f64]))
            .collect();
        vec![
            ("uniform", tingrow_gen::uniform(1500, 11)),
            ("clustered", tingrow_gen::clustered(1500, 12)),
            ("lidar", tingrow_gen::lidar_tile(1500, 13)),
            ("grid", tingrow_gen::grid(30, 25)),
            ("rotated-grid", tingrow_gen::rotated_grid(25, 25, 0.3)),
            ("lattice", lattice),
            ("integer-circle", tingrow_gen::integer_circle(5, true)),
            ("circle", tingrow_gen::circle(300, 14)),
        ]
    }

    /// Raster-ordered cell centres (the cache's case), random points, vertices, edge
    /// midpoints and, on the lattice, integer points exactly on neighbouring circumcircles.
    fn queries(points: &[Point], tri: &Triangulation, seed: u64) -> Vec<Point> {
        let b = Rect::of_points(points);
        let (w, h) = (b.width(), b.height());
        let mut q = Vec::new();
        let n = 60;
        for r in 0..n {
            for c in 0..n {
                q.push([
                    b.min[0] + w * (c as f64 + 0.5) / n as f64,
                    b.max[1] - h * (r as f64 + 0.5) / n as f64,
                ]);
            }
        }
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        q.extend((0..1500).map(|_| {
            [
                b.min[0] + w * rng.gen::<f64>(),
                b.min[1] + h * rng.gen::<f64>(),
            ]
        }));
        for t in tri.triangle_iter().take(400) {
            let (a, c) = (points[t[0] as usize], points[t[1] as usize]);
            q.push(a);
            q.push([0.5 * (a[0] + c[0]), 0.5 * (a[1] + c[1])]);
        }
        for &p in points.iter().take(200) {
            for d in [
                [1.0, 7.0],
                [7.0, 1.0],
                [5.0, 5.0],
                [-1.0, 7.0],
                [7.0, -1.0],
                [3.0, 4.0],
            ] {
                q.push([p[0] + d[0], p[1] + d[1]]);
            }
        }
        q
    }

    use crate::geometry::Rect;

    /// The rounding scale of the Sibson sum, relative to its result: `(u·Σ|operands| +
    /// Σ e_T·|edges of T|) / |Σ piece|`, where the operand magnitudes are those of every
    /// cross product and `e_T` bounds the error of triangle `T`'s float circumcentre (the
    /// slack of its [`Disk::enclosing`], which covers the same formula's rounding; for
    /// slivers, whose circumcentres are ill-conditioned, it is large).
    fn rounding_scale(interp: &Interpolator<'_>, q: Point, scratch: &Scratch) -> f64 {
        let tris = interp.locator.triangles;
        let norm = |v: Point| v[0].hypot(v[1]);
        let (mut scale, mut total) = (0.0, 0.0);
        for ct in &scratch.cavity {
            let base = 3 * ct.triangle as usize;
            let abs = [0, 1, 2].map(|j| interp.locator.point(tris[base + j]));
            let p = abs.map(|a| [a[0] - q[0], a[1] - q[1]]);
            let offset = scratch.disks.record(ct.record).offset;
            let cc = [p[0][0] + offset[0], p[0][1] + offset[1]];
            let e_centre =
                Disk::enclosing(abs[0], abs[1], abs[2]).map_or(f64::INFINITY, |d| d.slack);
            for i in 0..3 {
                let (next, prev) = (p[(i + 1) % 3], p[(i + 2) % 3]);
                let edge = norm([next[0] - prev[0], next[1] - prev[1]]);
                scale +=
                    0.5 * edge * (f64::EPSILON * (norm(cc) + norm(p[0]) + norm(offset)) + e_centre);
                if ct.boundary & (1 << i) != 0 {
                    let (pu, pv) = (p[i], p[(i + 1) % 3]);
                    let c = circumcentre_offset(pu, pv);
                    scale += f64::EPSILON * norm(c) * (norm(pu) + norm(pv));
                    total += 0.5 * cross(c, pv) + 0.5 * cross(pu, c);
                }
            }
        }
        scale / total.abs()
    }

    /// The fast cavity (circumdisk cache, float thresholds, one test a triangle) is exactly
    /// the reference cavity (exact incircle only) as a set, its boundary edges are exactly
    /// the edges to triangles outside it, and the Sibson value agrees with the former
    /// implementation within `16·κ·max|z|` (κ the rounding scale of the sum, relative).
    #[test]
    fn fast_cavities_and_weights_match_the_reference() {
        for (name, points) in families() {
            let tri = crate::triangulate(&points).unwrap();
            let mut rng = rand::rngs::StdRng::seed_from_u64(7);
            let values: Vec<f64> = (0..points.len())
                .map(|_| rng.gen_range(-50.0..50.0))
                .collect();
            let interp = Interpolator::new(Locator::new(&points, &tri), &values).unwrap();
            let mut scratch = Scratch::default();
            let mut hint = None;
            let (mut checked, mut large) = (0, 0);
            for q in queries(&points, &tri, 3) {
                let q = interp.locator.working(q);
                let Some(loc) = interp.locator.locate_working(q, hint) else {
                    continue;
                };
                hint = Some(loc.triangle);
                let at_vertex = (0..3).any(|i| loc.on_edge[i] && loc.on_edge[(i + 2) % 3]);
                if at_vertex {
                    continue;
                }
                scratch.disks.begin();
                interp.cavity(q, loc.triangle, &mut scratch);
                let mut fast: Vec<u32> = scratch.cavity.iter().map(|c| c.triangle).collect();
                let mut reference = interp.cavity_reference(q, loc.triangle);
                let in_reference = |t: u32| reference.contains(&t);
                for ct in &scratch.cavity {
                    for i in 0..3 {
                        let twin = tri.halfedges[3 * ct.triangle as usize + i];
                        let outside = twin == NONE || !in_reference(twin / 3);
                        assert_eq!(
                            ct.boundary & (1 << i) != 0,
                            outside,
                            "{name}: boundary at {q:?}"
                        );
                    }
                }
                fast.sort_unstable();
                reference.sort_unstable();
                assert_eq!(fast, reference, "{name}: cavity of {q:?}");
                large += usize::from(fast.len() > SMALL_OVERFLOW);
                let v = interp.natural(q, &mut scratch);
                let r = interp.natural_reference(q, &reference);
                if v.is_finite() && r.is_finite() {
                    let kappa = rounding_scale(&interp, q, &scratch);
                    let zmax = reference
                        .iter()
                        .flat_map(|&t| &tri.triangles[3 * t as usize..3 * t as usize + 3])
                        .map(|&v| values[v as usize].abs())
                        .fold(0.0, f64::max);
                    let bound = 16.0 * kappa * zmax;
                    assert!(
                        (v - r).abs() <= bound,
                        "{name}: {v} vs {r} at {q:?} (bound {bound})"
                    );
                }
                checked += 1;
            }
            assert!(checked > 1000, "{name}: only {checked} queries checked");
            if name == "circle" {
                assert!(large > 0, "the circle must exercise the large-cavity path");
            }
        }
    }

    /// The walk with edge determinants finds a triangle that contains the query (exactly),
    /// flags exactly the edges the query is on, and its certified determinants are the
    /// values `area2` computes (so `linear` is unchanged).
    #[test]
    fn walk_determinants_are_the_exact_locations_and_area2_values() {
        for (name, points) in families() {
            let tri = crate::triangulate(&points).unwrap();
            let locator = Locator::new(&points, &tri);
            let mut hint = None;
            for q in queries(&points, &tri, 5) {
                let q = locator.working(q);
                let slow = locator.locate_working(q, None);
                let fast = locator.locate_areas(q, hint);
                assert_eq!(
                    slow.is_some(),
                    fast.is_some(),
                    "{name}: inside/outside at {q:?}"
                );
                let Some((loc, det, accurate)) = fast else {
                    continue;
                };
                hint = Some(loc.triangle);
                let t = &tri.triangles[3 * loc.triangle as usize..][..3];
                for i in 0..3 {
                    let (a, b) = (locator.point(t[i]), locator.point(t[(i + 1) % 3]));
                    let o = orient2d(a, b, q);
                    assert!(o >= 0.0, "{name}: {q:?} outside the triangle found");
                    assert_eq!(loc.on_edge[i], o == 0.0, "{name}: on-edge flag at {q:?}");
                    if accurate & (1 << i) != 0 {
                        let exact = if o == 0.0 { 0.0 } else { area2(a, b, q) };
                        assert_eq!(det[i], exact, "{name}: determinant at {q:?}");
                    }
                }
            }
        }
    }
}
