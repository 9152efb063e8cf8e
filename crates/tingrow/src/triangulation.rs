//! The public result type: a triangulation in the indices of the input array.

use crate::stats::Stats;

/// A Delaunay triangulation, in the indices of the input array.
///
/// * `triangles`: 3 vertex indices per triangle (`u32`), counter-clockwise in y-up coordinates
///   (`orient2d > 0`). Triangle `t` is `triangles[3t..3t + 3]`.
/// * `halfedges`: half-edge `e` belongs to triangle `e / 3` and runs from `triangles[e]` to
///   `triangles[next(e)]`, with `next(e) = e − e % 3 + (e + 1) % 3`; `halfedges[e]` is the
///   opposite half-edge in the neighbouring triangle, or [`NONE`](crate::NONE) (`u32::MAX`) on the hull.
///   (This is Delaunator's layout, but counter-clockwise in y-up coordinates.)
/// * `hull`: the convex hull's vertices, counter-clockwise, collinear boundary points included.
/// * `vertex_of[i]`: the input index whose point represents input point `i` (`i` itself unless
///   `i` was an exact duplicate merged into another point).
/// * `constrained`: with constraint segments ([`TriangulationBuilder::constraints`](crate::TriangulationBuilder::constraints)), one flag per half-edge,
///   true on both sides of every edge that is (part of) a segment; empty without segments.
/// * `segments`: the constraint segments the triangulation contains (empty without
///   constraints): the given ones, or with [`Crossings::Split`](crate::Crossings::Split) and
///   crossing segments the pieces they were split into.
/// * `added_points` (and `added_z` when z was given): the vertices added at crossings with
///   [`Crossings::Split`](crate::Crossings::Split), in the caller's coordinates. They are
///   numbered after the input points: vertex `n + i` is `added_points[i]`, and `vertex_of`
///   has `n + added_points.len()` entries. [`Triangulation::points`] gives the whole list.
#[derive(Clone, Debug, Default)]
pub struct Triangulation {
    /// Vertex indices, 3 per triangle, counter-clockwise.
    pub triangles: Vec<u32>,
    /// Twin half-edge of each half-edge, or [`NONE`](crate::NONE) on the hull.
    pub halfedges: Vec<u32>,
    /// Hull vertices, counter-clockwise.
    pub hull: Vec<u32>,
    /// Representative input index of every input point.
    pub vertex_of: Vec<u32>,
    /// Constrained flag of every half-edge (empty when no constraints were given).
    pub constrained: Vec<bool>,
    /// The constraint segments the triangulation contains, in vertex indices.
    pub segments: Vec<[u32; 2]>,
    /// Vertices added at crossing segments ([`Crossings::Split`](crate::Crossings::Split)).
    pub added_points: Vec<[f64; 2]>,
    /// The z of the added vertices (empty when the run had no z).
    pub added_z: Vec<f64>,
    /// Counters and timings.
    pub stats: Stats,
}

impl Triangulation {
    /// Number of triangles.
    pub fn num_triangles(&self) -> usize {
        self.triangles.len() / 3
    }

    /// The three vertices of triangle `t`, counter-clockwise.
    pub fn triangle(&self, t: usize) -> [u32; 3] {
        [
            self.triangles[3 * t],
            self.triangles[3 * t + 1],
            self.triangles[3 * t + 2],
        ]
    }

    /// Iterator over all triangles as vertex triples.
    pub fn triangle_iter(&self) -> impl ExactSizeIterator<Item = [u32; 3]> + '_ {
        self.triangles.chunks_exact(3).map(|c| [c[0], c[1], c[2]])
    }

    /// The vertices the indices refer to: `input` (the points given to the builder) followed
    /// by [`Triangulation::added_points`].
    pub fn points(&self, input: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let mut all = Vec::with_capacity(input.len() + self.added_points.len());
        all.extend_from_slice(input);
        all.extend_from_slice(&self.added_points);
        all
    }

    /// True if half-edge `e` is (part of) a constraint segment.
    pub fn is_constrained(&self, e: u32) -> bool {
        self.constrained.get(e as usize).copied().unwrap_or(false)
    }

    /// The constrained edges, once each, as `[from, to]` input indices (the side whose twin is
    /// larger or absent).
    pub fn constrained_edges(&self) -> Vec<[u32; 2]> {
        (0..self.constrained.len() as u32)
            .filter(|&e| {
                self.constrained[e as usize] && {
                    let t = self.halfedges[e as usize];
                    t == crate::NONE || t > e
                }
            })
            .map(|e| {
                [
                    self.triangles[e as usize],
                    self.triangles[Self::next_halfedge(e) as usize],
                ]
            })
            .collect()
    }

    /// True if `u — v` is an edge of the mesh (either direction). Linear in the mesh size.
    pub fn has_edge(&self, u: u32, v: u32) -> bool {
        (0..self.triangles.len() as u32).any(|e| {
            self.triangles[e as usize] == u && self.triangles[Self::next_halfedge(e) as usize] == v
                || self.triangles[e as usize] == v
                    && self.triangles[Self::next_halfedge(e) as usize] == u
        })
    }

    /// The next half-edge in the same triangle (counter-clockwise).
    pub fn next_halfedge(e: u32) -> u32 {
        crate::mesh::next_halfedge(e)
    }

    /// The previous half-edge in the same triangle.
    pub fn prev_halfedge(e: u32) -> u32 {
        crate::mesh::prev_halfedge(e)
    }
}

/// Two triangulations are equal when their meshes are: `triangles`, `halfedges`, `hull` and
/// `vertex_of` (and `constrained`, `segments`, `added_points`, `added_z`). `stats` is not compared (it holds wall-clock seconds, which differ from run to
/// run of the same input).
impl PartialEq for Triangulation {
    fn eq(&self, other: &Self) -> bool {
        self.triangles == other.triangles
            && self.halfedges == other.halfedges
            && self.hull == other.hull
            && self.vertex_of == other.vertex_of
            && self.constrained == other.constrained
            && self.segments == other.segments
            && self.added_points == other.added_points
            && self.added_z == other.added_z
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn equality_compares_the_mesh_and_ignores_the_stats() {
        let points = [[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [4.0, 3.0], [2.0, 1.0]];
        let a = crate::triangulate(&points).expect("triangulation");
        let mut b = a.clone();
        b.stats.seconds.growth += 1.0;
        b.stats.points_evaluated += 7;
        assert_eq!(a, b);
        assert_ne!(a.stats, b.stats);
        let mut c = a.clone();
        c.triangles.swap(0, 1);
        assert_ne!(a, c);
        let mut d = a.clone();
        d.vertex_of[0] = 1;
        assert_ne!(a, d);
    }
}
