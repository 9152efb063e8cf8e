//! Crossing constraint segments, split ([`Crossings::Split`]): the one place where the crate
//! constructs coordinates.
//!
//! **What is computed.** Two segments `a — b` and `c — d` *cross* when their open interiors
//! meet in one point with every endpoint strictly on a side of the other segment (exact
//! `orient2d` signs; segments that touch at an endpoint, pass through an endpoint of the other
//! or overlap collinearly do not cross: the insertion splits them at the shared vertices, and
//! overlapping collinear segments are merged — their union is covered by constrained edges).
//! The crossing point is `x = (b_x·O_a − a_x·O_b) / (O_a − O_b)` (and the same for `y`), with
//! `O_a = orient2d(c, d, a)`, `O_b = orient2d(c, d, b)`: numerator and denominator are computed
//! exactly in big integers (every `f64` is an integer times a power of two), and the quotient
//! is **rounded once to the nearest `f64`** (ties to even) in the caller's coordinates. So
//! each coordinate of the new vertex is within half an ulp of the exact crossing, the vertex
//! lies in both segments' bounding boxes (rounding is monotone), and a crossing that is
//! exactly representable (integer grids, an input point on both segments) is found exactly.
//!
//! **Rounding off the segments.** The rounded point is in general on neither segment. Each
//! segment is then replaced by the chain of pieces through its new vertices, in order along
//! the segment (the behaviour of Triangle's and CGAL's splitting): the pieces leave the
//! original segment by at most the rounding (half an ulp per coordinate at each new vertex).
//! A new vertex at exactly the coordinates of an input point (or of an earlier new vertex) is
//! that point: it is reused, not added, so three or more segments crossing at one
//! representable point share one vertex, and so do pairs whose crossings round to one point.
//! Pieces bent by rounding may cross segments they did not cross before (near-parallel
//! segments); the search is repeated on the new pieces until no two pieces cross, at most
//! [`MAX_ROUNDS`] times (then [`Error::ConstraintsCross`] names the two original segments).
//!
//! **z** of a new vertex: the mean of the linear interpolations of z along the two segments
//! of the crossing that made it, at the vertex's projection onto each (input points reused as
//! crossing vertices keep their z).
//!
//! **Cost.** Crossings are found with a sparse grid of square cells of side `h`, the mean
//! segment length (at least the extent over `2^40`): each segment is registered in every cell
//! its conservatively padded path meets (`O(len/h + 1)` cells), the (cell, segment) pairs are
//! sorted, and the segments of each cell are tested pairwise. Time `O(P log P + Σ_cells s_c²)`
//! with `P = O(k)` registrations for `k` segments and `s_c` the segments in cell `c`: for a
//! street grid (a bounded number of segments per block-sized cell) that is `O(k log k + I)`
//! for `I` crossings, never the `O(k²)` of all pairs. A cell that many segments cross (a star
//! of `s` segments through one point) costs `s²`, which is also the number of crossings. Each
//! round scans the points once to find input points at new vertices (no map of the points is
//! built). Nothing of this runs without constraints, or in [`Crossings::Error`] mode.

use num_bigint::{BigInt, Sign};
use rustc_hash::FxHashMap;

use crate::error::Error;
use crate::input::scale;
use crate::predicates::{Point, Predicates};

#[cfg(doc)]
use crate::options::Crossings;

/// Most rounds of crossing search (see the module docs).
pub const MAX_ROUNDS: usize = 16;

/// The outcome of splitting: the added vertices and the pieces, in indices of the input points
/// followed by the added ones.
#[derive(Clone, Debug, Default)]
pub(crate) struct Split {
    /// Added vertices, in the caller's coordinates.
    pub points: Vec<[f64; 2]>,
    /// Their z (empty without z).
    pub z: Vec<f64>,
    /// The pieces: the segments the triangulation must contain.
    pub pieces: Vec<[u32; 2]>,
    /// Crossing pairs found (over all rounds).
    pub crossings: usize,
    /// Seconds spent.
    pub seconds: f64,
}

/// Validates the segments (indices in range, distinct locations) against `coords`, the working
/// coordinates of the `n` input points (scaled by `2^scale_exponent`).
pub(crate) fn validate(coords: &[Point], segments: &[[u32; 2]]) -> Result<(), Error> {
    let n = coords.len();
    for (k, &[a, b]) in segments.iter().enumerate() {
        crate::constrain::in_range(k, [a, b], n)?;
        if coords[a as usize] == coords[b as usize] {
            return Err(Error::ZeroLengthConstraint {
                constraint: k,
                a,
                b,
            });
        }
    }
    Ok(())
}

/// Splits crossing segments. `coords`: the working coordinates (scaled by
/// `2^scale_exponent`); `z`: one per point, or none. Returns `None` when no two segments
/// cross (the segments are used as given).
pub(crate) fn split(
    coords: &[Point],
    z: Option<&[f64]>,
    scale_exponent: i32,
    segments: &[[u32; 2]],
) -> Result<Option<Split>, Error> {
    let started = std::time::Instant::now();
    validate(coords, segments)?;
    let n = coords.len() as u32;
    let mut preds = Predicates::default();
    let mut work = Work {
        coords,
        n,
        scale_exponent,
        added_scaled: Vec::new(),
        out: Split::default(),
    };
    let mut pieces: Vec<[u32; 2]> = segments.to_vec();
    let mut origin: Vec<u32> = (0..segments.len() as u32).collect();
    let mut fresh = vec![true; pieces.len()];
    let mut at_new: FxHashMap<(u64, u64), u32> = FxHashMap::default();
    for round in 0..=MAX_ROUNDS {
        let pairs = find_crossings(&work, &pieces, &fresh, &mut preds);
        if pairs.is_empty() {
            break;
        }
        if round == MAX_ROUNDS {
            let (i, j) = pairs[0];
            let (x, y) = (origin[i].min(origin[j]), origin[i].max(origin[j]));
            return Err(Error::ConstraintsCross {
                first: segments[x as usize],
                second: segments[y as usize],
            });
        }
        work.out.crossings += pairs.len();
        // The rounded crossing of every pair, in pair order.
        let raw: Vec<[f64; 2]> = pairs
            .iter()
            .map(|&(i, j)| {
                let [a, b] = pieces[i];
                let [c, d] = pieces[j];
                let p = |v: u32| work.point(v);
                intersection([p(a), p(b), p(c), p(d)], scale_exponent)
            })
            .collect();
        let ids = work.vertices_at(&raw, &pairs, &pieces, z, &mut at_new);
        // Split points of each piece.
        let mut splits: FxHashMap<usize, Vec<u32>> = FxHashMap::default();
        for (&(i, j), &v) in pairs.iter().zip(&ids) {
            for piece in [i, j] {
                if !pieces[piece].contains(&v) {
                    splits.entry(piece).or_default().push(v);
                }
            }
        }
        let mut next = Vec::with_capacity(pieces.len() + 2 * splits.len());
        let mut next_origin = Vec::with_capacity(next.capacity());
        let mut next_fresh = Vec::with_capacity(next.capacity());
        for (k, &[a, b]) in pieces.iter().enumerate() {
            match splits.get_mut(&k) {
                None => {
                    next.push([a, b]);
                    next_origin.push(origin[k]);
                    next_fresh.push(false);
                }
                Some(vs) => {
                    let (pa, pb) = (work.point(a), work.point(b));
                    let dir = [pb[0] - pa[0], pb[1] - pa[1]];
                    // Along the segment: by the dominant axis, then the other (exact and
                    // monotone on the rounded points, which rounding keeps in order).
                    let key = |v: u32| {
                        let p = work.point(v);
                        let (s0, s1) = (dir[0].signum(), dir[1].signum());
                        if dir[0].abs() >= dir[1].abs() {
                            (p[0] * s0, p[1] * s1)
                        } else {
                            (p[1] * s1, p[0] * s0)
                        }
                    };
                    vs.sort_unstable_by(|&u, &v| key(u).partial_cmp(&key(v)).expect("finite"));
                    vs.dedup();
                    let mut from = a;
                    for &v in vs.iter().chain(std::iter::once(&b)) {
                        // (An input point reused at a crossing may be an exact duplicate of
                        // the previous vertex: no zero-length piece; the duplicates merge.)
                        if v != from && work.point(v) != work.point(from) {
                            next.push([from, v]);
                            next_origin.push(origin[k]);
                            next_fresh.push(true);
                        }
                        from = v;
                    }
                }
            }
        }
        pieces = next;
        origin = next_origin;
        fresh = next_fresh;
    }
    if work.out.crossings == 0 {
        return Ok(None);
    }
    let mut out = work.out;
    out.pieces = pieces;
    out.seconds = started.elapsed().as_secs_f64();
    Ok(Some(out))
}

/// The state of one split.
struct Work<'a> {
    coords: &'a [Point],
    n: u32,
    /// The power of two of the working coordinates.
    scale_exponent: i32,
    /// The added vertices in working coordinates.
    added_scaled: Vec<Point>,
    out: Split,
}

impl Work<'_> {
    /// Working coordinates of vertex `v` (input or added).
    fn point(&self, v: u32) -> Point {
        if v < self.n {
            self.coords[v as usize]
        } else {
            self.added_scaled[(v - self.n) as usize]
        }
    }

    /// The vertex at each rounded crossing `raw[i]` (caller's coordinates): an input point at
    /// exactly those coordinates (the smallest index), an earlier added vertex, or a new one.
    fn vertices_at(
        &mut self,
        raw: &[[f64; 2]],
        pairs: &[(usize, usize)],
        pieces: &[[u32; 2]],
        z: Option<&[f64]>,
        at_new: &mut FxHashMap<(u64, u64), u32>,
    ) -> Vec<u32> {
        let key = |p: [f64; 2]| ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits());
        let scale_exponent = self.scale_exponent;
        // Input points at the rounded crossings: one scan of the points.
        let mut wanted: FxHashMap<(u64, u64), u32> = raw
            .iter()
            .filter(|p| !at_new.contains_key(&key(**p)))
            .map(|&p| (key(p), u32::MAX))
            .collect();
        if !wanted.is_empty() {
            for (i, &q) in self.coords.iter().enumerate() {
                let p = [scale(q[0], -scale_exponent), scale(q[1], -scale_exponent)];
                if let Some(slot) = wanted.get_mut(&key(p)) {
                    if *slot == u32::MAX {
                        *slot = i as u32;
                    }
                }
            }
        }
        let mut ids = Vec::with_capacity(raw.len());
        for (r, &p) in raw.iter().enumerate() {
            let k = key(p);
            if let Some(&v) = at_new.get(&k) {
                ids.push(v);
                continue;
            }
            let found = wanted.get(&k).copied().unwrap_or(u32::MAX);
            if found != u32::MAX {
                ids.push(found);
                continue;
            }
            let v = self.n + self.out.points.len() as u32;
            let p = [p[0] + 0.0, p[1] + 0.0];
            self.out.points.push(p);
            let ps = [scale(p[0], scale_exponent), scale(p[1], scale_exponent)];
            self.added_scaled.push(ps);
            if let Some(z) = z {
                let (i, j) = pairs[r];
                let zi = self.interpolate(pieces[i], ps, z);
                let zj = self.interpolate(pieces[j], ps, z);
                self.out.z.push(0.5 * zi + 0.5 * zj);
            }
            at_new.insert(k, v);
            ids.push(v);
        }
        ids
    }

    /// z at `p` (working coordinates) along the piece `a — b`: linear in the projection
    /// parameter, clamped to the piece.
    fn interpolate(&self, [a, b]: [u32; 2], p: Point, z: &[f64]) -> f64 {
        let (pa, pb) = (self.point(a), self.point(b));
        let (za, zb) = (self.z_of(a, z), self.z_of(b, z));
        let d = [pb[0] - pa[0], pb[1] - pa[1]];
        let len2 = d[0] * d[0] + d[1] * d[1];
        let t = if len2 > 0.0 {
            (((p[0] - pa[0]) * d[0] + (p[1] - pa[1]) * d[1]) / len2).clamp(0.0, 1.0)
        } else {
            0.5
        };
        za + t * (zb - za)
    }

    fn z_of(&self, v: u32, z: &[f64]) -> f64 {
        if v < self.n {
            z[v as usize]
        } else {
            self.out.z[(v - self.n) as usize]
        }
    }
}

/// True if the open segments `a — b` and `c — d` cross in one point (exact signs).
fn cross(preds: &mut Predicates, a: Point, b: Point, c: Point, d: Point) -> bool {
    let (o1, o2) = (preds.orient(a, b, c), preds.orient(a, b, d));
    if o1 * o2 >= 0 {
        return false;
    }
    let (o3, o4) = (preds.orient(c, d, a), preds.orient(c, d, b));
    o3 * o4 < 0
}

/// The crossing pairs `(i, j)`, `i < j`, sorted, among `pieces`, testing only pairs with a
/// fresh piece (see the module docs for the grid and its bound).
fn find_crossings(
    work: &Work<'_>,
    pieces: &[[u32; 2]],
    fresh: &[bool],
    preds: &mut Predicates,
) -> Vec<(usize, usize)> {
    if pieces.len() < 2 || !fresh.iter().any(|&f| f) {
        return Vec::new();
    }
    let ends = |k: usize| (work.point(pieces[k][0]), work.point(pieces[k][1]));
    // The extent and the mean length (halved coordinates: no overflow).
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut total = 0.0;
    for k in 0..pieces.len() {
        let (a, b) = ends(k);
        for p in [a, b] {
            for i in 0..2 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
        total += (0.5 * b[0] - 0.5 * a[0])
            .abs()
            .max((0.5 * b[1] - 0.5 * a[1]).abs());
    }
    let extent = (0.5 * hi[0] - 0.5 * lo[0]).max(0.5 * hi[1] - 0.5 * lo[1]);
    let h = (total / pieces.len() as f64).max(extent / 2f64.powi(40));
    if !(h > 0.0 && h.is_finite()) {
        return Vec::new();
    }
    // Cell units: u = x/h − lo/h is monotone in x (a composition of rounded monotone
    // operations), so a point's cell is monotone in its coordinates. The units of an exact
    // point of a segment lie within `err` of the segment between its endpoints' units (a few
    // rounding errors of values below `scale`); the padding of half a cell plus `err` makes
    // the registration conservative: two segments that meet both register the cell of their
    // meeting point.
    let unit = |v: f64, i: usize| v / h - lo[i] / h;
    let scale_units = (hi[0]
        .abs()
        .max(lo[0].abs())
        .max(hi[1].abs().max(lo[1].abs())))
        / h;
    let pad = 0.5 + 64.0 * f64::EPSILON * (scale_units + 1.0);
    let mut cells: Vec<(i64, i64, u32)> = Vec::with_capacity(4 * pieces.len());
    for k in 0..pieces.len() {
        let (a, b) = ends(k);
        let (mut ua, mut va, mut ub, mut vb) =
            (unit(a[0], 0), unit(a[1], 1), unit(b[0], 0), unit(b[1], 1));
        if ua > ub {
            std::mem::swap(&mut ua, &mut ub);
            std::mem::swap(&mut va, &mut vb);
        }
        let c0 = (ua - pad).floor() as i64;
        let c1 = (ub + pad).floor() as i64;
        for c in c0..=c1 {
            // The segment's v over the column's padded u-interval.
            let (s, t) = ((c as f64 - pad).max(ua), (c as f64 + 1.0 + pad).min(ub));
            let at = |u: f64| {
                if ub > ua {
                    va + (vb - va) * ((u - ua) / (ub - ua))
                } else {
                    va
                }
            };
            let (vs, vt) = if ub > ua { (at(s), at(t)) } else { (va, vb) };
            let (vlo, vhi) = (vs.min(vt), vs.max(vt));
            let r0 = (vlo - pad).floor() as i64;
            let r1 = (vhi + pad).floor() as i64;
            for r in r0..=r1 {
                cells.push((c, r, k as u32));
            }
        }
    }
    cells.sort_unstable();
    let mut pairs = Vec::new();
    let mut start = 0;
    while start < cells.len() {
        let (c, r) = (cells[start].0, cells[start].1);
        let mut end = start;
        while end < cells.len() && cells[end].0 == c && cells[end].1 == r {
            end += 1;
        }
        for x in start..end {
            for y in x + 1..end {
                let (i, j) = (cells[x].2 as usize, cells[y].2 as usize);
                if !(fresh[i] || fresh[j]) {
                    continue;
                }
                let (a, b) = ends(i);
                let (p, q) = ends(j);
                if cross(preds, a, b, p, q) {
                    pairs.push((i.min(j), i.max(j)));
                }
            }
        }
        start = end;
    }
    pairs.sort_unstable();
    pairs.dedup();
    pairs
}

/// A finite double as `m · 2^e` with an integer `m`.
fn decompose(v: f64) -> (i64, i32) {
    if v == 0.0 {
        return (0, 0);
    }
    let bits = v.to_bits();
    let sign = if bits >> 63 == 1 { -1 } else { 1 };
    let exp = ((bits >> 52) & 0x7ff) as i32;
    let frac = (bits & ((1 << 52) - 1)) as i64;
    if exp == 0 {
        (sign * frac, -1074)
    } else {
        (sign * (frac | (1 << 52)), exp - 1075)
    }
}

/// The crossing of the lines `p[0] — p[1]` and `p[2] — p[3]` (working coordinates, scaled by
/// `2^scale_exponent`; the segments cross), each coordinate rounded to the nearest double of
/// the caller's coordinates (ties to even).
pub(crate) fn intersection(p: [Point; 4], scale_exponent: i32) -> [f64; 2] {
    let parts: Vec<(i64, i32)> = p
        .iter()
        .flat_map(|q| [decompose(q[0]), decompose(q[1])])
        .collect();
    let e0 = parts
        .iter()
        .filter(|q| q.0 != 0)
        .map(|q| q.1)
        .min()
        .unwrap_or(0);
    let ints: Vec<BigInt> = parts
        .iter()
        .map(|&(m, e)| {
            if m == 0 {
                BigInt::from(0)
            } else {
                BigInt::from(m) << ((e - e0) as usize)
            }
        })
        .collect();
    let (ax, ay, bx, by) = (&ints[0], &ints[1], &ints[2], &ints[3]);
    let (cx, cy, dx, dy) = (&ints[4], &ints[5], &ints[6], &ints[7]);
    let orient = |px: &BigInt, py: &BigInt| (dx - cx) * (py - cy) - (dy - cy) * (px - cx);
    let oa = orient(ax, ay);
    let ob = orient(bx, by);
    let den = &oa - &ob;
    let x_num = bx * &oa - ax * &ob;
    let y_num = by * &oa - ay * &ob;
    // x = x_num / den · 2^e0, in working coordinates; the caller's are 2^-scale_exponent times.
    let e = i64::from(e0) - i64::from(scale_exponent);
    [round_ratio(&x_num, &den, e), round_ratio(&y_num, &den, e)]
}

/// `num / den · 2^e` rounded to the nearest double (ties to even); `den ≠ 0`, the result in
/// range (a crossing lies in the segments' bounding boxes).
fn round_ratio(num: &BigInt, den: &BigInt, e: i64) -> f64 {
    let negative = (num.sign() == Sign::Minus) != (den.sign() == Sign::Minus);
    let (n, d) = (num.magnitude(), den.magnitude());
    if n.bits() == 0 {
        return 0.0;
    }
    // q = floor(n · 2^shift / d) has 56 or 57 bits.
    let shift = 56 + d.bits() as i64 - n.bits() as i64;
    let (scaled_n, scaled_d) = if shift >= 0 {
        (n << (shift as usize), d.clone())
    } else {
        (n.clone(), d << ((-shift) as usize))
    };
    let (q, r) = (&scaled_n / &scaled_d, &scaled_n % &scaled_d);
    let sticky = r.bits() != 0;
    let q: u64 = q.try_into().expect("q has at most 57 bits");
    let len = 64 - i64::from(q.leading_zeros());
    // The value is q' · 2^(e − shift) with q' in [q, q + 1); its leading bit is at `top`.
    let low = e - shift;
    let top = low + len - 1;
    let precision = if top >= -1022 {
        53
    } else {
        (1074 + top + 1).max(0)
    };
    let drop = len - precision;
    let (keep, exp) = if drop >= 64 {
        (0u64, low + drop)
    } else {
        let keep = q >> drop;
        let rest = q & ((1u64 << drop) - 1);
        let half = 1u64 << (drop - 1);
        let up = rest > half || (rest == half && (sticky || keep & 1 == 1));
        (keep + u64::from(up), low + drop)
    };
    let mut v = keep as f64;
    let mut k = exp;
    while k != 0 {
        let step = k.clamp(-1000, 1000);
        v *= 2f64.powi(step as i32);
        k -= step;
    }
    if negative {
        -v
    } else {
        v
    }
}

/// Constraint segments with their crossings split, as [`split_crossings`] returns them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SplitSegments {
    /// The vertices added at crossings, numbered after the points (vertex `n + i`).
    pub added_points: Vec<[f64; 2]>,
    /// The pieces, in indices of the points followed by the added vertices (the segments as
    /// given when none cross).
    pub segments: Vec<[u32; 2]>,
    /// Crossing pairs split.
    pub crossings: usize,
}

/// Splits crossing constraint segments exactly as
/// [`TriangulationBuilder::crossings`](crate::TriangulationBuilder::crossings)`(Crossings::Split)`
/// does (the same added vertices and pieces), without triangulating: for validators that
/// check a constrained triangulation made with split crossings against its points.
///
/// ```
/// let points = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
/// let split = tingrow::split_crossings(&points, &[[0, 2], [1, 3]]).unwrap();
/// assert_eq!(split.added_points, vec![[1.0, 1.0]]);
/// assert_eq!(split.segments.len(), 4);
/// ```
pub fn split_crossings(points: &[[f64; 2]], segments: &[[u32; 2]]) -> Result<SplitSegments, Error> {
    let set = crate::input::PointSet::new(points)?;
    Ok(
        match split(&set.coords, None, set.scale_exponent, segments)? {
            None => SplitSegments {
                segments: segments.to_vec(),
                ..SplitSegments::default()
            },
            Some(s) => SplitSegments {
                added_points: s.points,
                segments: s.pieces,
                crossings: s.crossings,
            },
        },
    )
}
