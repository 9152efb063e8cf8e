//! Contour lines straight from a TIN with z: marching triangles, joined into maximal lines.
//!
//! **The rule at a level.** A vertex is *above* level `L` when `z >= L` and *below* when
//! `z < L` — a vertex exactly at the level counts as above, as if the level were lowered by an
//! infinitesimal. Both tests are exact comparisons of two `f64`s, so every edge's crossing is
//! decided once and the same way from both triangles that share it: an edge is crossed when
//! one end is above and the other below. A triangle then has 0 or exactly 2 crossed edges
//! (never 1 or 3), so it contributes at most one segment, and every crossed edge is shared by
//! at most two segments: lines never branch. A crossed edge's point is computed from its
//! below end `p` to its above end `q` as `p + t (q − p)` with `t = (L − z_p) / (z_q − z_p)` —
//! the same arithmetic from either triangle, so joined lines meet bit for bit; when
//! `z_q = L` the point is `q` itself, and the point is clamped to the edge's bounding box so
//! rounding never puts it off the edge's box.
//!
//! **Direction.** Every line has the higher ground on its right: within a counter-clockwise
//! triangle a segment runs from the edge crossed going up (below → above, in the triangle's
//! vertex order) to the edge crossed going down. Clockwise input triangles are reoriented by
//! the exact [`crate::predicates::orient2d`] sign first.
//!
//! **Joining.** Segments are chained through the crossed edges they share. A line that ends
//! does so on an edge with one triangle (the mesh boundary: the hull, or the rim of a trimmed
//! TIN); every other line closes ([`ContourLine::closed`]). Lines are maximal: no two can be
//! joined. A line through a vertex at the level repeats that vertex's point once per triangle
//! around it; consecutive equal points are merged in the output, and a line that shrinks to
//! one point (a peak or pit exactly at a level) is dropped.
//!
//! **Cost.** One pass over the triangles (each finds its levels by binary search), one hash
//! map of the mesh's edges, and one of the segments of each level: `O(T log L + S)` time for
//! `T` triangles, `L` levels and `S` segments.

use rustc_hash::FxHashMap;

use crate::error::Error;

/// One contour line: the polyline at one level.
#[derive(Clone, Debug, PartialEq)]
pub struct ContourLine {
    /// The level (the line's z).
    pub level: f64,
    /// The vertices in order, higher ground on the right. A closed line does not repeat its
    /// first point here; see [`ContourLine::points_closed`].
    pub points: Vec<[f64; 2]>,
    /// The line closes on itself (its last point joins its first).
    pub closed: bool,
}

impl ContourLine {
    /// The points as GIS formats store a LineString: a closed line repeats its first point.
    pub fn points_closed(&self) -> Vec<[f64; 2]> {
        let mut p = self.points.clone();
        if self.closed {
            if let Some(&first) = p.first() {
                p.push(first);
            }
        }
        p
    }
}

/// Contour levels `base + k · interval` (all integers `k`) from `zmin` to `zmax`, at most
/// `max_levels` of them.
///
/// ```
/// let levels = tingrow::contour_levels(0.3, 2.5, 0.5, 0.0, 100)?;
/// assert_eq!(levels, [0.5, 1.0, 1.5, 2.0, 2.5]);
/// # Ok::<(), tingrow::Error>(())
/// ```
pub fn contour_levels(
    zmin: f64,
    zmax: f64,
    interval: f64,
    base: f64,
    max_levels: usize,
) -> Result<Vec<f64>, Error> {
    if !(interval.is_finite() && interval > 0.0 && base.is_finite()) {
        return Err(Error::InvalidInterval);
    }
    if !(zmin.is_finite() && zmax.is_finite()) || zmin > zmax {
        return Ok(Vec::new());
    }
    let first = ((zmin - base) / interval).ceil();
    let last = ((zmax - base) / interval).floor();
    let count = last - first + 1.0;
    if count > max_levels as f64 {
        return Err(Error::TooManyLevels {
            count: if count.is_finite() && count < u64::MAX as f64 {
                count as u64
            } else {
                u64::MAX
            },
            max: max_levels as u64,
        });
    }
    let mut levels = Vec::new();
    let mut k = first;
    while k <= last {
        let level = base + k * interval;
        // The division above rounds; keep exactly the levels inside [zmin, zmax].
        if (zmin..=zmax).contains(&level) && levels.last() != Some(&level) {
            levels.push(level);
        }
        k += 1.0;
    }
    Ok(levels)
}

/// A segment of one level inside one triangle: from one crossed edge to another.
#[derive(Clone, Copy)]
struct Segment {
    level: u32,
    from: u32,
    to: u32,
}

/// The contour lines of the TIN (`xy`, `z`, flat `triangles`) at every level in `levels`
/// (sorted and deduplicated here), maximal and with the higher ground on the right; see the
/// module documentation for the exact rule at a vertex on a level. Lines come level by level
/// in increasing order.
///
/// ```
/// // A square of two triangles, z rising from 0 (left) to 2 (right).
/// let xy = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]];
/// let z = [0.0, 2.0, 2.0, 0.0];
/// let lines = tingrow::contours(&xy, &z, &[0, 1, 2, 0, 2, 3], &[1.0])?;
/// assert_eq!(lines.len(), 1);
/// assert_eq!(lines[0].points, [[1.0, 0.0], [1.0, 1.0], [1.0, 2.0]]); // higher (east) on the right
/// assert!(!lines[0].closed);
/// # Ok::<(), tingrow::Error>(())
/// ```
pub fn contours(
    xy: &[[f64; 2]],
    z: &[f64],
    triangles: &[u32],
    levels: &[f64],
) -> Result<Vec<ContourLine>, Error> {
    check_tin(xy, z, triangles)?;
    let mut levels: Vec<f64> = levels.iter().copied().filter(|l| l.is_finite()).collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    if levels.is_empty() {
        return Ok(Vec::new());
    }
    let (ends, segments) = segments(xy, z, triangles, &levels);
    let tin = Crossings { xy, z, ends };
    // Group by level (counting sort), then chain each level's segments.
    let mut count = vec![0usize; levels.len() + 1];
    for s in &segments {
        count[s.level as usize + 1] += 1;
    }
    for i in 1..count.len() {
        count[i] += count[i - 1];
    }
    let mut order = vec![0u32; segments.len()];
    let mut fill = count.clone();
    for (i, s) in segments.iter().enumerate() {
        order[fill[s.level as usize]] = i as u32;
        fill[s.level as usize] += 1;
    }
    let mut lines = Vec::new();
    let mut chains = Chains::default();
    for (li, &level) in levels.iter().enumerate() {
        let group: Vec<Segment> = order[count[li]..count[li + 1]]
            .iter()
            .map(|&s| segments[s as usize])
            .collect();
        chains.chain(&tin, level, &group, &mut lines);
    }
    Ok(lines)
}

/// The checks of the input: one finite z per point, every triangle vertex a point.
fn check_tin(xy: &[[f64; 2]], z: &[f64], triangles: &[u32]) -> Result<(), Error> {
    if z.len() != xy.len() {
        return Err(Error::LengthMismatch {
            points: xy.len(),
            z: z.len(),
        });
    }
    if let Some(index) = z.iter().position(|v| !v.is_finite()) {
        return Err(Error::NonFinite { index });
    }
    if let Some(pos) = triangles.iter().position(|&v| v as usize >= xy.len()) {
        return Err(Error::InvalidTriangle {
            triangle: pos / 3,
            vertex: triangles[pos],
        });
    }
    Ok(())
}

/// The segments of every (sorted, distinct) level in every triangle, each from the edge the
/// level enters by to the edge it leaves by (higher ground on the right), and the endpoints of
/// each crossed edge (edge ids: one per undirected edge).
fn segments(
    xy: &[[f64; 2]],
    z: &[f64],
    triangles: &[u32],
    levels: &[f64],
) -> (Vec<[u32; 2]>, Vec<Segment>) {
    let mut edge_of: FxHashMap<(u32, u32), u32> = FxHashMap::default();
    edge_of.reserve(triangles.len());
    let mut ends: Vec<[u32; 2]> = Vec::new();
    let mut segments: Vec<Segment> = Vec::new();
    for t in triangles.chunks_exact(3) {
        let (a, b, c) = (t[0], t[1], t[2]);
        let za = z[a as usize];
        let (lo, hi) = (
            za.min(z[b as usize]).min(z[c as usize]),
            za.max(z[b as usize]).max(z[c as usize]),
        );
        // Crossed at L iff some vertex is below (z < L) and some above (z >= L): lo < L <= hi.
        let start = levels.partition_point(|&l| l <= lo);
        let end = levels.partition_point(|&l| l <= hi);
        let ccw =
            crate::predicates::orient2d(xy[a as usize], xy[b as usize], xy[c as usize]) >= 0.0;
        let v = if ccw { [a, b, c] } else { [a, c, b] };
        let mut edge = [0u32; 3];
        if start < end {
            for k in 0..3 {
                let (p, q) = (v[k], v[(k + 1) % 3]);
                let key = (p.min(q), p.max(q));
                let next = ends.len() as u32;
                edge[k] = *edge_of.entry(key).or_insert_with(|| {
                    ends.push([key.0, key.1]);
                    next
                });
            }
        }
        for (li, &level) in levels.iter().enumerate().take(end).skip(start) {
            let above = [
                z[v[0] as usize] >= level,
                z[v[1] as usize] >= level,
                z[v[2] as usize] >= level,
            ];
            let (mut up, mut down) = (u32::MAX, u32::MAX);
            for k in 0..3 {
                match (above[k], above[(k + 1) % 3]) {
                    (false, true) => up = edge[k],
                    (true, false) => down = edge[k],
                    _ => {}
                }
            }
            debug_assert!(up != u32::MAX && down != u32::MAX);
            segments.push(Segment {
                level: li as u32,
                from: up,
                to: down,
            });
        }
    }
    (ends, segments)
}

/// Where levels cross the TIN's edges.
struct Crossings<'a> {
    xy: &'a [[f64; 2]],
    z: &'a [f64],
    /// Endpoints of each crossed edge.
    ends: Vec<[u32; 2]>,
}

impl Crossings<'_> {
    /// The point where `level` crosses edge `e` (its upper vertex itself when that is on the
    /// level), clamped to the edge.
    fn point(&self, e: u32, level: f64) -> [f64; 2] {
        let (xy, z) = (self.xy, self.z);
        let [a, b] = self.ends[e as usize];
        let (p, q) = if z[a as usize] < level {
            (a, b)
        } else {
            (b, a)
        };
        let (zp, zq) = (z[p as usize], z[q as usize]);
        let (pp, pq) = (xy[p as usize], xy[q as usize]);
        if zq == level {
            return pq;
        }
        let t = ((level - zp) / (zq - zp)).clamp(0.0, 1.0);
        let lerp = |k: usize| {
            let v = pp[k] + t * (pq[k] - pp[k]);
            v.clamp(pp[k].min(pq[k]), pp[k].max(pq[k]))
        };
        [lerp(0), lerp(1)]
    }
}

/// The chaining of one level's segments into maximal lines (scratch reused level to level).
#[derive(Default)]
struct Chains {
    /// The segment starting at each edge, and the edges some segment ends at.
    starting: FxHashMap<u32, u32>,
    ending: FxHashMap<u32, ()>,
    used: Vec<bool>,
}

impl Chains {
    /// Joins the segments `group` of `level` through shared edges and appends the lines (of at
    /// least two points): open lines first, from a boundary edge, then the closed ones.
    fn chain(
        &mut self,
        tin: &Crossings<'_>,
        level: f64,
        group: &[Segment],
        lines: &mut Vec<ContourLine>,
    ) {
        if group.is_empty() {
            return;
        }
        self.starting.clear();
        self.ending.clear();
        self.used.clear();
        self.used.resize(group.len(), false);
        for (k, s) in group.iter().enumerate() {
            self.starting.insert(s.from, k as u32);
            self.ending.insert(s.to, ());
        }
        // Open lines start on a boundary edge (no segment ends there); what remains is cycles.
        for k in 0..group.len() {
            if !self.used[k] && !self.ending.contains_key(&group[k].from) {
                let line = self.trace(tin, level, group, k);
                if line.points.len() >= 2 {
                    lines.push(line);
                }
            }
        }
        for k in 0..group.len() {
            if !self.used[k] {
                let line = self.trace(tin, level, group, k);
                if line.points.len() >= 2 {
                    lines.push(line);
                }
            }
        }
    }

    /// The line through segment `k0` onward, until it closes or reaches the boundary.
    fn trace(
        &mut self,
        tin: &Crossings<'_>,
        level: f64,
        group: &[Segment],
        k0: usize,
    ) -> ContourLine {
        let mut points: Vec<[f64; 2]> = Vec::new();
        let push = |p: [f64; 2], points: &mut Vec<[f64; 2]>| {
            if points.last() != Some(&p) {
                points.push(p);
            }
        };
        push(tin.point(group[k0].from, level), &mut points);
        let mut k = k0;
        let closed = loop {
            self.used[k] = true;
            let s = group[k];
            match self.starting.get(&s.to) {
                Some(&next) if next as usize == k0 => break true, // back at the start
                Some(&next) if !self.used[next as usize] => {
                    push(tin.point(s.to, level), &mut points);
                    k = next as usize;
                }
                // A boundary edge, or (only in a mesh that is not a consistently oriented
                // 2-manifold) an edge whose other segment is taken already.
                _ => {
                    push(tin.point(s.to, level), &mut points);
                    break false;
                }
            }
        };
        if closed && points.len() > 1 && points.first() == points.last() {
            points.pop();
        }
        ContourLine {
            level,
            points,
            closed,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pyramid_gives_one_closed_ring_per_level() {
        // A square with a peak in the middle: four triangles.
        let xy = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]];
        let z = [0.0, 0.0, 0.0, 0.0, 4.0];
        let tris = [0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4];
        let lines = contours(&xy, &z, &tris, &[1.0, 2.0, 3.0]).unwrap();
        assert_eq!(lines.len(), 3);
        for l in &lines {
            assert!(l.closed);
            assert_eq!(l.points.len(), 4);
            // Higher ground (the peak) on the right: the ring runs clockwise.
            let area: f64 = (0..4)
                .map(|i| {
                    let (p, q) = (l.points[i], l.points[(i + 1) % 4]);
                    p[0] * q[1] - q[0] * p[1]
                })
                .sum();
            assert!(area < 0.0);
        }
    }

    #[test]
    fn a_level_through_vertices_does_not_branch() {
        // Every vertex on the boundary is at the level: the vertices count as above, so
        // only edges to the lower middle vertex are crossed, one ring around it.
        let xy = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0], [1.0, 1.0]];
        let z = [1.0, 1.0, 1.0, 1.0, 0.0];
        let tris = [0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4];
        let lines = contours(&xy, &z, &tris, &[1.0]).unwrap();
        assert_eq!(lines.len(), 1);
        assert!(lines[0].closed);
        assert_eq!(lines[0].points.len(), 4);
        // A level at the lowest vertex: everything is above, nothing is crossed.
        assert!(contours(&xy, &z, &tris, &[0.0]).unwrap().is_empty());
    }

    #[test]
    fn bad_inputs_are_errors() {
        let xy = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(
            contours(&xy, &[0.0, 1.0], &[0, 1, 2], &[0.5]),
            Err(Error::LengthMismatch { points: 3, z: 2 })
        );
        assert_eq!(
            contours(&xy, &[0.0, f64::NAN, 1.0], &[0, 1, 2], &[0.5]),
            Err(Error::NonFinite { index: 1 })
        );
        assert_eq!(
            contours(&xy, &[0.0, 1.0, 1.0], &[0, 1, 5], &[0.5]),
            Err(Error::InvalidTriangle {
                triangle: 0,
                vertex: 5
            })
        );
        assert_eq!(
            contour_levels(0.0, 1.0, 0.0, 0.0, 10),
            Err(Error::InvalidInterval)
        );
        assert!(matches!(
            contour_levels(0.0, 1e9, 1e-3, 0.0, 1000),
            Err(Error::TooManyLevels { .. })
        ));
    }
}
