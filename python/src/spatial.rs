//! The exact parts of `tingrow.Voronoi`, `tingrow.ConvexHull` and
//! `tingrow.Delaunay(furthest_site=True)`: every decision here is an exact predicate of the
//! core (`tingrow::predicates::{orient2d, incircle}`) on the engine's rescaled working
//! coordinates; the only constructed numbers are the Voronoi vertices (circumcentres), each
//! returned with a proven bound on its error.
//!
//! * [`voronoi`]: the dual of a triangulation. Two triangles sharing an edge whose four points
//!   are exactly cocircular have the same circumcircle, so they are one Voronoi vertex; the
//!   groups of such triangles (union-find over the exactly cocircular edges) are the vertices
//!   of the true Voronoi diagram, which is unique even where the triangulation is not. Ridges
//!   are the edges between different groups (and the boundary edges, as infinite ridges);
//!   regions are the groups around each point, counter-clockwise (an unbounded one: −1, then
//!   its chain from the end with the larger vertex id).
//! * [`exact_hull`]: the convex hull, every boundary point counter-clockwise with the corners
//!   (strictly convex points) marked, by exact orientations (Akl–Toussaint filter, Andrew's
//!   monotone chain).
//! * [`furthest_site`]: the furthest-site Delaunay triangulation of the hull corners, by the
//!   core's `tingrow::convex::furthest_site` (Chew's randomised algorithm for convex polygons
//!   with the incircle test reversed; expected linear time).

use ndarray::{Array1, Array2};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use tingrow::predicates::{incircle, orient2d, Point};

use crate::errors;
use crate::points::{self, ids_array, ids_to_i32};
use crate::triangulation::{parse_options, wrap, Triangulation};

use tingrow::NONE;
/// Unit roundoff of `f64` (2⁻⁵³).
const U: f64 = f64::EPSILON * 0.5;

/// The points in the engine's working units (one exact power of two times the input:
/// `set.working_coords()`, `set.scale_exponent()`): the one copy of them.
fn working_points(obj: &Bound<'_, PyAny>) -> PyResult<tingrow::PointSet> {
    let py = obj.py();
    let input = points::points_array(obj, "points")?;
    match points::engine_input(&input, false)? {
        Ok(e) => Ok(e.set),
        Err(e) => Err(errors::triangulation_error(py, &e)),
    }
}

/// `v · 2^e` exactly (barring overflow and underflow of the result itself).
fn scale(v: f64, e: i32) -> f64 {
    let mut v = v;
    let mut e = e;
    while e != 0 {
        let step = e.clamp(-1000, 1000);
        v *= 2f64.powi(step);
        e -= step;
    }
    v
}

/// The ids of `array` (int32, −1 for none) as `u32` ([`NONE`] for −1), each checked below `n`.
/// One pass that the compiler vectorises: `−1 as u32` is `NONE` already, and the range check is
/// a branch-free fold.
fn read_ids(array: &Bound<'_, PyAny>, what: &str, n: usize) -> PyResult<Vec<u32>> {
    read_checked(array, what, n, -1)
}

/// The triangles (m, 3) int32 as flat `u32` point ids, each checked below `n`.
fn read_triangles(array: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<u32>> {
    let a = array.cast::<PyArray2<i32>>()?.try_readonly()?;
    let view = a.as_array();
    checked_ids(view.iter().copied(), view.len(), "triangles", n, 0)
}

fn read_checked(array: &Bound<'_, PyAny>, what: &str, n: usize, low: i32) -> PyResult<Vec<u32>> {
    let a = array.cast::<PyArray1<i32>>()?.try_readonly()?;
    match a.as_slice() {
        Ok(s) => checked_ids(s.iter().copied(), s.len(), what, n, low),
        Err(_) => {
            let view = a.as_array();
            checked_ids(view.iter().copied(), view.len(), what, n, low)
        }
    }
}

fn checked_ids(
    values: impl Iterator<Item = i32> + Clone,
    len: usize,
    what: &str,
    n: usize,
    low: i32,
) -> PyResult<Vec<u32>> {
    let high = i64::try_from(n).unwrap_or(i64::MAX);
    let bad = values
        .clone()
        .fold(false, |bad, v| bad | (v < low) | (i64::from(v) >= high));
    if bad {
        let v = values
            .clone()
            .find(|&v| v < low || i64::from(v) >= high)
            .unwrap_or_default();
        return Err(errors::bad_argument(format!("{what}: id {v} out of range")));
    }
    let mut out = Vec::with_capacity(len);
    out.extend(values.map(|v| v as u32));
    Ok(out)
}

/// The circumcentre of the CCW triangle `(a, b, c)` and a bound on its error: the core's one
/// construction ([`tingrow::circumcentre`], whose doc has the error analysis), its bound
/// inflated by `1 + 16u` for the rounding of the bound itself. Flat triangles get the bound
/// +∞ (the centre is still computed, from the same formula).
fn circumcentre(a: Point, b: Point, c: Point) -> (Point, f64) {
    let cc = tingrow::circumcentre(a, b, c);
    let bound = cc.error * (1.0 + 16.0 * U);
    (
        cc.centre,
        if bound.is_finite() {
            bound
        } else {
            f64::INFINITY
        },
    )
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

#[inline]
fn prev(e: usize) -> usize {
    if e % 3 == 0 {
        e + 2
    } else {
        e - 1
    }
}

/// Everything of the dual that is decided exactly, in plain vectors.
struct Dual {
    /// Voronoi vertex (group) of each triangle.
    group: Vec<u32>,
    /// The vertices, in the working units.
    vertices: Vec<Point>,
    /// Error bound of each vertex, working units.
    error: Vec<f64>,
    /// Ridges: the two points and the two vertices (NONE for the infinite end, first).
    ridge_points: Vec<[u32; 2]>,
    ridge_vertices: Vec<[u32; 2]>,
    /// Region of point `p`: `region[region_start[p]..region_end[p]]`; NONE marks the
    /// infinite part.
    region_start: Vec<u32>,
    region_end: Vec<u32>,
    region: Vec<u32>,
    /// The points in the order their regions were made (the walk order, spatially coherent),
    /// then the points in no triangle, by index: scipy's region order is free, and listing
    /// regions in this order keeps neighbouring regions' vertex ids near each other.
    region_order: Vec<u32>,
}

/// The dual of a triangulation of `coords` (input ids): [`dual_in_walk_order`] on the points
/// renumbered in the order the triangles first use them. Triangles come in growth order, which
/// is spatially coherent while input ids need not be (a shuffled cloud), so every per-point read
/// and write of the dual then hits memory near the previous one; the renumbering is one pass
/// over the triangles and one gather of the points. The result is the same, in input ids: the
/// walk visits the points in the same order either way.
fn dual(coords: &[Point], tris: &[u32], halfedges: &[u32]) -> Dual {
    let n = coords.len();
    let mut local = vec![NONE; n];
    // Without a branch on "first use" (once per point, unpredictable): the next id is written
    // to every vertex's slot of `input_of` and kept only when the slot was new.
    let mut input_of: Vec<u32> = vec![0; n + 1];
    let mut used = 0usize;
    let local_tris: Vec<u32> = tris
        .iter()
        .map(|&v| {
            let slot = &mut local[v as usize];
            let new = *slot == NONE;
            let id = if new { used as u32 } else { *slot };
            *slot = id;
            input_of[used] = v;
            used += new as usize;
            id
        })
        .collect();
    input_of.truncate(used);
    drop(local);
    let local_coords: Vec<Point> = input_of.iter().map(|&v| coords[v as usize]).collect();
    let mut d = dual_in_walk_order(&local_coords, &local_tris, halfedges);
    drop((local_coords, local_tris));
    remap_points(&mut d, &input_of, n);
    d
}

/// The dual of the engine's own mesh ([`tingrow::WorkingMesh`]: distinct points in the
/// index's spatially coherent order), in input ids: [`dual_in_walk_order`] on it as it is, then
/// the points mapped to their input indices. Every working point is a vertex; the input points
/// left out of the working copy (merged duplicates) get empty regions, after the others.
fn dual_of_working(mesh: tingrow::WorkingMesh<'_>, input_points: usize) -> Dual {
    let mut d = dual_in_walk_order(mesh.coords, mesh.triangles, mesh.halfedges);
    remap_points(&mut d, mesh.input_ids, input_points);
    d
}

/// Maps the point ids of a dual made over renumbered points back to the input's: `input_of`
/// is the input index of each renumbered point, `n` the number of input points; the points
/// without a number follow the others in the region order, by index.
fn remap_points(d: &mut Dual, input_of: &[u32], n: usize) {
    let to_input = |v: &mut u32| *v = input_of[*v as usize];
    d.ridge_points.iter_mut().flatten().for_each(to_input);
    let used = input_of.len();
    let mut region_start = vec![0u32; n];
    let mut region_end = vec![0u32; n];
    let mut numbered = vec![false; n];
    for (l, &v) in input_of.iter().enumerate() {
        region_start[v as usize] = d.region_start[l];
        region_end[v as usize] = d.region_end[l];
        numbered[v as usize] = true;
    }
    d.region_start = region_start;
    d.region_end = region_end;
    // Every numbered point has a region (the walk's part of the order); the rest follow by index.
    d.region_order.truncate(used);
    d.region_order.iter_mut().for_each(to_input);
    d.region_order
        .extend((0..n as u32).filter(|&v| !numbered[v as usize]));
}

/// The dual of a triangulation whose points are numbered in a spatially coherent order (that
/// of first use by the triangles, see [`dual`], or the engine's own); points in no triangle
/// may follow.
fn dual_in_walk_order(coords: &[Point], tris: &[u32], halfedges: &[u32]) -> Dual {
    let m = tris.len() / 3;
    let n = coords.len();
    let p = |v: u32| coords[v as usize];
    // 1. Every triangle's circumcentre and its error bound, in triangle order (the points are
    // fetched once per triangle; triangles are in growth order, so neighbours are near in
    // memory).
    let (mut centres, mut bounds): (Vec<Point>, Vec<f64>) = (0..m)
        .map(|t| circumcentre(p(tris[3 * t]), p(tris[3 * t + 1]), p(tris[3 * t + 2])))
        .unzip();
    // 2. Groups of exactly cocircular neighbours (union-find over the edges whose four points
    // are exactly cocircular). The exact incircle is only needed where the two computed centres
    // could belong to one circle: if the four points are cocircular, both triangles have the
    // same true centre `O`, so `|c_t − c_u| ≤ |c_t − O| + |O − c_u| ≤ b_t + b_u`. Hence a
    // coordinate difference `D` of the two (stored, exact) centres with
    // `fl(|D|) > fl(fl(b_t + b_u)·(1 + 4u))` proves them different: `|D| ≥ fl(|D|)/(1 + u)`
    // and `fl(fl(b_t + b_u)·(1 + 4u)) ≥ (b_t + b_u)(1 − u)²(1 + 4u)`, so
    // `|D| > (b_t + b_u)(1 − u)²(1 + 4u)/(1 + u) > b_t + b_u`. An infinite bound never skips.
    let mut parent: Vec<u32> = (0..m as u32).collect();
    let mut merged = false;
    for (e, &twin) in halfedges.iter().enumerate() {
        if twin == NONE || (twin as usize) < e {
            continue;
        }
        let (t, u) = (e / 3, twin as usize / 3);
        let reach = (bounds[t] + bounds[u]) * (1.0 + 4.0 * U);
        let (ct, cu) = (centres[t], centres[u]);
        if (ct[0] - cu[0]).abs() > reach || (ct[1] - cu[1]).abs() > reach {
            continue;
        }
        let (a, b, c) = (tris[3 * t], tris[3 * t + 1], tris[3 * t + 2]);
        let opposite = tris[prev(twin as usize)];
        if incircle(p(a), p(b), p(c), p(opposite)) == 0.0 {
            let (ra, rb) = (find(&mut parent, t as u32), find(&mut parent, u as u32));
            if ra != rb {
                // The smaller triangle id is the root: group ids follow the first triangle.
                let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
                parent[hi as usize] = lo;
                merged = true;
            }
        }
    }
    // 3. Group ids in the order of their first triangle, each with the best-conditioned
    // centre of its triangles (the first on ties). Compacted in place: group `g` of a triangle
    // `t` satisfies `g ≤ t`, and slots below `t` are only read for groups already started.
    // Without a merge every triangle is its own group, in order.
    let group = if merged {
        let mut group = vec![NONE; m];
        let mut k = 0usize;
        for t in 0..m {
            let root = find(&mut parent, t as u32) as usize;
            let (centre, bound) = (centres[t], bounds[t]);
            if root == t {
                group[t] = k as u32;
                centres[k] = centre;
                bounds[k] = bound;
                k += 1;
            } else {
                let g = group[root];
                group[t] = g;
                if bound < bounds[g as usize] {
                    centres[g as usize] = centre;
                    bounds[g as usize] = bound;
                }
            }
        }
        centres.truncate(k);
        bounds.truncate(k);
        group
    } else {
        parent
    };
    let (vertices, error) = (centres, bounds);
    // 4. Ridges: edges between different groups; boundary edges are infinite ridges.
    // Every edge once: the interior ones by their larger half-edge, the boundary ones alone.
    // Written without a branch on which half-edge of a pair comes first (a coin toss on
    // every edge): each candidate is stored at the next free slot, which advances only when
    // it is kept; one spare slot takes the last write.
    let boundary_edges = halfedges.iter().filter(|&&t| t == NONE).count();
    let edges = (tris.len() + boundary_edges) / 2;
    let mut ridge_points = vec![[0u32; 2]; edges + 1];
    let mut ridge_vertices = vec![[0u32; 2]; edges + 1];
    let mut r = 0usize;
    for t in 0..m {
        let g = group[t];
        for k in 0..3 {
            let e = 3 * t + k;
            let twin = halfedges[e];
            let ends = [tris[e], tris[3 * t + (k + 1) % 3]];
            let (other, keep) = if twin == NONE {
                (NONE, true)
            } else {
                let h = group[twin as usize / 3];
                (h, ((twin as usize) > e) & (g != h))
            };
            ridge_points[r] = ends;
            // The infinite end first, as scipy lists it.
            ridge_vertices[r] = if other == NONE { [NONE, g] } else { [g, other] };
            r += keep as usize;
        }
    }
    ridge_points.truncate(r);
    ridge_vertices.truncate(r);
    // 5. Regions: around each point, counter-clockwise; a boundary point's starts with the
    // infinite part, then its chain of vertices from the chain's end with the larger id.
    // Points are visited in the order the triangles first use them (the growth order,
    // spatially coherent), which is their index order here, so the walk around each one
    // touches triangles near the previous one in memory.
    let mut start = vec![NONE; n];
    for (e, &twin) in halfedges.iter().enumerate() {
        let v = tris[e] as usize;
        let here = (start[v] == NONE) | (twin == NONE);
        start[v] = if here { e as u32 } else { start[v] };
    }
    let mut region_start = vec![0u32; n];
    let mut region_end = vec![0u32; n];
    let mut region = Vec::with_capacity(tris.len() + n);
    let mut region_order = Vec::with_capacity(n);
    for v in 0..n {
        let s = start[v];
        if s == NONE {
            continue; // in no triangle
        }
        let s = s as usize;
        let boundary = halfedges[s] == NONE;
        let first = region.len();
        if boundary {
            region.push(NONE);
        }
        let mut e = s;
        loop {
            let g = group[e / 3];
            if region.len() == first || *region.last().unwrap_or(&NONE) != g {
                region.push(g);
            }
            let back = halfedges[prev(e)];
            if back == NONE || back as usize == s {
                break;
            }
            e = back as usize;
        }
        // A closed region whose walk ends in the group it began with lists it once.
        if !boundary && region.len() > first + 1 && region[first] == region[region.len() - 1] {
            region.pop();
        }
        // An unbounded region runs from its chain's end with the larger vertex id (Qhull's
        // direction around such a region varies; this one is fixed, and agrees with the
        // qvoronoi outputs quoted in scipy's tests).
        if boundary && region[region.len() - 1] > region[first + 1] {
            region[first + 1..].reverse();
        }
        region_start[v] = first as u32;
        region_end[v] = region.len() as u32;
        region_order.push(v as u32);
    }
    // Every region made is non-empty, so `region_end` is 0 exactly for the points left.
    region_order.extend((0..n as u32).filter(|&v| region_end[v as usize] == 0));
    Dual {
        group,
        vertices,
        error,
        ridge_points,
        ridge_vertices,
        region_start,
        region_end,
        region,
        region_order,
    }
}

/// `tingrow._core._voronoi(points, triangles, halfedges)`: the exact dual of a triangulation
/// of `points` (see the module docs), as a dict of NumPy arrays: `triangle_vertex` (m,),
/// `vertices` (k, 2), `vertex_error` (k,), `ridge_points` (r, 2), `ridge_vertices` (r, 2, −1
/// for the infinite end), and the regions of all points: point `p`'s is
/// `region[region_start[p]:region_end[p]]` (−1 for the infinite part), with `region_order`
/// (n,), every point once, in the order to list their regions. [`id_lists`] turns them into
/// scipy's lists.
#[pyfunction]
#[pyo3(name = "_voronoi")]
pub fn voronoi<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    halfedges: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyDict>> {
    let set = working_points(points)?;
    let (coords, exponent) = (set.working_coords(), set.scale_exponent());
    let n = coords.len();
    let tris = read_triangles(triangles, n)?;
    let twins = read_ids(halfedges, "halfedges", tris.len())?;
    if twins.len() != tris.len() {
        return Err(errors::bad_argument(
            "halfedges must have 3 entries per triangle".to_string(),
        ));
    }
    let d = py.detach(|| dual(coords, &tris, &twins));
    drop((set, tris, twins));
    dual_dict(py, d, exponent)
}

/// The dual as the dict of NumPy arrays [`voronoi`] returns, its coordinates scaled back from
/// the working units by `2^-exponent` (exact).
fn dual_dict(py: Python<'_>, d: Dual, exponent: i32) -> PyResult<Bound<'_, PyDict>> {
    let k = d.vertices.len();
    let back = -exponent;
    // Back to input units in place (an exact power of two), then flattened without a copy.
    let mut flat: Vec<f64> = d.vertices.into_flattened();
    let mut error = d.error;
    if back != 0 {
        flat.iter_mut().for_each(|v| *v = scale(*v, back));
        error.iter_mut().for_each(|e| *e = scale(*e, back));
    }
    let r = d.ridge_points.len();
    let rp: Vec<u32> = d.ridge_points.into_flattened();
    let rv: Vec<u32> = d.ridge_vertices.into_flattened();
    let shape_err = |e: ndarray::ShapeError| errors::bad_argument(e.to_string());
    let out = PyDict::new(py);
    out.set_item("triangle_vertex", ids_array(py, d.group))?;
    out.set_item(
        "vertices",
        Array2::from_shape_vec((k, 2), flat)
            .map_err(shape_err)?
            .into_pyarray(py),
    )?;
    out.set_item("vertex_error", Array1::from_vec(error).into_pyarray(py))?;
    out.set_item(
        "ridge_points",
        Array2::from_shape_vec((r, 2), ids_to_i32(rp))
            .map_err(shape_err)?
            .into_pyarray(py),
    )?;
    out.set_item(
        "ridge_vertices",
        Array2::from_shape_vec((r, 2), ids_to_i32(rv))
            .map_err(shape_err)?
            .into_pyarray(py),
    )?;
    out.set_item("region_start", ids_array(py, d.region_start))?;
    out.set_item("region_end", ids_array(py, d.region_end))?;
    out.set_item("region", ids_array(py, d.region))?;
    out.set_item("region_order", ids_array(py, d.region_order))?;
    Ok(out)
}

/// `tingrow._core._voronoi_triangulation(points, duplicates, threads)`: `tingrow.triangulate`
/// of `points` and [`voronoi`] of the result in one call, as `(triangulation, dual)`. The same
/// values as the two calls; it skips what the second would redo (a second working copy of the
/// points, reading and checking the triangles back from NumPy), since the triangles come
/// straight from the engine.
#[pyfunction]
#[pyo3(name = "_voronoi_triangulation")]
pub fn voronoi_triangulation<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    duplicates: &str,
    threads: i64,
) -> PyResult<(Triangulation, Bound<'py, PyDict>)> {
    let options = parse_options("growth", duplicates, threads)?;
    let input = points::points_array(points, "points")?;
    let set = match points::engine_input(&input, options.duplicates.needs_z())? {
        Ok(engine_input) => engine_input.set,
        Err(e) => return Err(errors::triangulation_error(py, &e)),
    };
    let exponent = set.scale_exponent();
    let input_points = set.len();
    let built = py.detach(|| {
        tingrow::Triangulation::builder()
            .algorithm(options.algorithm)
            .duplicates(options.duplicates)
            .threads(options.threads)
            .build_point_set_observed(set, |mesh| dual_of_working(mesh, input_points))
    });
    match built {
        Ok((tri, d)) => {
            let dict = dual_dict(py, d, exponent)?;
            Ok((wrap(py, input.array.into_any().unbind(), tri)?, dict))
        }
        Err(e) => Err(errors::triangulation_error(py, &e)),
    }
}

/// `tingrow._core._id_lists(starts, ends, flat, rows, leading_empty)`: the Python lists
/// `flat[starts[i]:ends[i]]` for each `i` of `rows` (after one empty list when
/// `leading_empty`): scipy's `regions` and `ridge_vertices`. Every id ≥ −1; the lists share
/// one int object per id, so they cost their pointers only.
#[pyfunction]
#[pyo3(name = "_id_lists")]
pub fn id_lists<'py>(
    py: Python<'py>,
    starts: &Bound<'py, PyAny>,
    ends: &Bound<'py, PyAny>,
    flat: &Bound<'py, PyAny>,
    rows: &Bound<'py, PyAny>,
    leading_empty: bool,
) -> PyResult<Bound<'py, PyList>> {
    let read = |a: &Bound<'py, PyAny>| -> PyResult<Vec<i32>> {
        Ok(a.cast::<PyArray1<i32>>()?
            .try_readonly()?
            .as_array()
            .iter()
            .copied()
            .collect())
    };
    let (starts, ends, flat, rows) = (read(starts)?, read(ends)?, read(flat)?, read(rows)?);
    if flat.iter().any(|&v| v < -1) || starts.len() != ends.len() {
        return Err(errors::bad_argument(
            "flat: ids must be >= -1; starts and ends equally long".to_string(),
        ));
    }
    let top = flat.iter().copied().max().unwrap_or(-1).max(-1);
    let ints: Vec<Bound<'py, PyAny>> = (-1..=top as i64)
        .map(|v| {
            let Ok(int) = v.into_pyobject(py);
            int.into_any()
        })
        .collect();
    let mut lists = Vec::with_capacity(rows.len() + 1);
    if leading_empty {
        lists.push(PyList::empty(py));
    }
    for &row in &rows {
        let i = usize::try_from(row)
            .ok()
            .filter(|&i| i < starts.len())
            .ok_or_else(|| errors::bad_argument(format!("rows: {row} out of range")))?;
        let (lo, hi) = (starts[i], ends[i]);
        if lo < 0 || hi < lo || hi as usize > flat.len() {
            return Err(errors::bad_argument(format!("bad range at row {row}")));
        }
        let items = (lo as usize..hi as usize).map(|j| &ints[(flat[j] + 1) as usize]);
        lists.push(PyList::new(py, items)?);
    }
    PyList::new(py, lists)
}

/// Whether `q` is strictly left of every edge of the closed polygon `poly` (exact). Such a
/// point is strictly inside the convex hull of `poly`'s vertices whatever their order: seen
/// from `q`, every edge then turns counter-clockwise by an angle in (0, π), so the polygon
/// winds around `q` at least once, which a point outside the hull of the vertices cannot see.
fn inside_all(poly: &[Point], q: Point) -> bool {
    let m = poly.len();
    (0..m).all(|k| orient2d(poly[k], poly[(k + 1) % m], q) > 0.0)
}

/// An axis-aligned box (`[x0, y0, x1, y1]`, closed) of points that [`inside_all`] accepts, so
/// the Akl–Toussaint filter can drop most points with four comparisons instead of eight exact
/// orientations. `ext` are the extreme points W, SW, S, SE, E, NE, N, NW; the first candidate
/// box lies between them. Proof of the shortcut: the set accepted by `inside_all` is an
/// intersection of open half-planes, hence convex, so if the box's four corners (float
/// numbers, tested exactly) are accepted, every point of the box is. A candidate whose corners
/// are not all accepted is shrunk about its centre (to 99%, 95%, 90%, 75%, then 50% of its
/// size); if none passes there is no box, and only the exact test runs.
fn inner_box(octagon: &[Point], ext: [Point; 8]) -> Option<[f64; 4]> {
    let [w, sw, s, se, e, ne, nn, nw] = ext;
    let x0 = w[0].max(sw[0]).max(nw[0]);
    let x1 = e[0].min(se[0]).min(ne[0]);
    let y0 = s[1].max(sw[1]).max(se[1]);
    let y1 = nn[1].min(nw[1]).min(ne[1]);
    let (cx, cy) = (0.5 * x0 + 0.5 * x1, 0.5 * y0 + 0.5 * y1);
    let (hx, hy) = (0.5 * x1 - 0.5 * x0, 0.5 * y1 - 0.5 * y0);
    if !(hx > 0.0 && hy > 0.0) {
        return None;
    }
    for f in [1.0, 0.99, 0.95, 0.9, 0.75, 0.5] {
        let (x0, x1, y0, y1) = (cx - f * hx, cx + f * hx, cy - f * hy, cy + f * hy);
        if [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]
            .iter()
            .all(|&c| inside_all(octagon, c))
        {
            return Some([x0, y0, x1, y1]);
        }
    }
    None
}

/// The exact convex hull of `coords` (without point `exclude`, if given): every boundary
/// point counter-clockwise from the lexicographically smallest (collinear ones included,
/// exact duplicates once, by their smallest index), whether each is a corner, and the
/// `[duplicate, kept]` pairs among the boundary candidates.
///
/// Akl–Toussaint: the points extreme in x, y, x + y and x − y (found in floating point; they
/// are input points whatever the rounding) span a polygon; a point strictly left of each of
/// its edges (exact orientation) is strictly inside the hull and is dropped, with no effect on
/// the result. The rest are sorted lexicographically and go through Andrew's monotone chain
/// with exact orientations, keeping collinear points; a boundary point is a corner when its
/// neighbours make a strict left turn.
#[allow(clippy::type_complexity)]
fn exact_hull(
    coords: &[Point],
    exclude: Option<usize>,
) -> Result<(Vec<u32>, Vec<bool>, Vec<[u32; 2]>), tingrow::Error> {
    let n = coords.len();
    let keep = |i: usize| Some(i) != exclude;
    // The extreme points in the 8 directions W, SW, S, SE, E, NE, N, NW (the keys are
    // rounded, so an "extreme" may be nearly so: the filter below is correct for any input
    // points listed in this order, see `inside_all`).
    let keys = |[x, y]: Point| [-x, -x - y, -y, x - y, x, x + y, y, y - x];
    let first = (0..n).find(|&i| keep(i));
    let mut ext = [first.unwrap_or(usize::MAX); 8];
    let mut best = first.map_or([f64::NEG_INFINITY; 8], |i| keys(coords[i]));
    for (i, &q) in coords.iter().enumerate() {
        let keys = keys(q);
        for k in 0..8 {
            if keys[k] > best[k] && keep(i) {
                ext[k] = i;
                best[k] = keys[k];
            }
        }
    }
    let mut octagon: Vec<Point> = Vec::with_capacity(8);
    for &e in ext.iter().filter(|&&e| e != usize::MAX) {
        let q = coords[e];
        if octagon.last() != Some(&q) && octagon.first() != Some(&q) {
            octagon.push(q);
        }
    }
    let filter = octagon.len() >= 3;
    let inner = if filter {
        inner_box(&octagon, ext.map(|e| coords[e]))
    } else {
        None
    };
    let mut cand: Vec<u32> = (0..n)
        .filter(|&i| keep(i))
        .filter(|&i| {
            let [x, y] = coords[i];
            if let Some([x0, y0, x1, y1]) = inner {
                if x >= x0 && x <= x1 && y >= y0 && y <= y1 {
                    return false; // strictly inside the octagon (see `inner_box`)
                }
            }
            !filter || !inside_all(&octagon, coords[i])
        })
        .map(|i| i as u32)
        .collect();
    let c = |i: u32| coords[i as usize];
    cand.sort_unstable_by(|&a, &b| {
        let (p, q) = (c(a), c(b));
        p[0].total_cmp(&q[0])
            .then(p[1].total_cmp(&q[1]))
            .then(a.cmp(&b))
    });
    let mut distinct: Vec<u32> = Vec::with_capacity(cand.len());
    let mut duplicates = Vec::new();
    for &i in &cand {
        match distinct.last() {
            Some(&j) if c(j) == c(i) => duplicates.push([i, j]),
            _ => distinct.push(i),
        }
    }
    if distinct.len() < 3 {
        let total = {
            let mut all: Vec<Point> = (0..n).filter(|&i| keep(i)).map(|i| coords[i]).collect();
            all.sort_unstable_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])));
            all.dedup();
            all.len()
        };
        return Err(if total < 3 {
            tingrow::Error::TooFewPoints { distinct: total }
        } else {
            tingrow::Error::AllCollinear { distinct: total }
        });
    }
    let turn = |a: u32, b: u32, d: u32| orient2d(c(a), c(b), c(d));
    let mut chain: Vec<u32> = Vec::with_capacity(distinct.len() + 1);
    for pass in 0..2 {
        let start = chain.len();
        let iter: Box<dyn Iterator<Item = &u32>> = if pass == 0 {
            Box::new(distinct.iter())
        } else {
            Box::new(distinct.iter().rev())
        };
        for &i in iter {
            while chain.len() >= start + 2
                && turn(chain[chain.len() - 2], chain[chain.len() - 1], i) < 0.0
            {
                chain.pop();
            }
            chain.push(i);
        }
        chain.pop(); // the last point starts the other chain
    }
    let h = chain.len();
    let corner: Vec<bool> = (0..h)
        .map(|k| turn(chain[(k + h - 1) % h], chain[k], chain[(k + 1) % h]) > 0.0)
        .collect();
    if corner.iter().filter(|&&b| b).count() < 3 {
        return Err(tingrow::Error::AllCollinear {
            distinct: distinct.len(),
        });
    }
    Ok((chain, corner, duplicates))
}

/// `tingrow._core._convex_hull(points, exclude=None)`: the exact hull (see [`exact_hull`]) as a
/// dict of `boundary` (h,) int32, `corner` (h,) bool and `duplicates` (k, 2) int32.
#[pyfunction]
#[pyo3(name = "_convex_hull", signature = (points, exclude = None))]
pub fn convex_hull<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    exclude: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let set = working_points(points)?;
    let (boundary, corner, duplicates) = py
        .detach(|| exact_hull(set.working_coords(), exclude))
        .map_err(|e| errors::triangulation_error(py, &e))?;
    let out = PyDict::new(py);
    out.set_item("boundary", ids_array(py, boundary))?;
    out.set_item("corner", Array1::from_vec(corner).into_pyarray(py))?;
    let k = duplicates.len();
    let flat: Vec<u32> = duplicates.into_iter().flatten().collect();
    out.set_item(
        "duplicates",
        Array2::from_shape_vec((k, 2), ids_to_i32(flat))
            .map_err(|e| errors::bad_argument(e.to_string()))?
            .into_pyarray(py),
    )?;
    Ok(out)
}

/// `tingrow._core._orient(points, a, b, c)`: the exact sign (−1, 0, 1) of the orientation of
/// each triple `(points[a[i]], points[b[i]], points[c[i]])`, positive for a left turn.
#[pyfunction]
#[pyo3(name = "_orient")]
pub fn orient<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    c: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<i8>>> {
    let set = working_points(points)?;
    let coords = set.working_coords();
    let n = coords.len();
    let (a, b, c) = (
        read_ids(a, "a", n)?,
        read_ids(b, "b", n)?,
        read_ids(c, "c", n)?,
    );
    if a.len() != b.len() || a.len() != c.len() || [&a, &b, &c].iter().any(|v| v.contains(&NONE)) {
        return Err(errors::bad_argument(
            "a, b and c must be equally long arrays of point ids".to_string(),
        ));
    }
    let signs: Vec<i8> = (0..a.len())
        .map(|i| {
            let v = orient2d(
                coords[a[i] as usize],
                coords[b[i] as usize],
                coords[c[i] as usize],
            );
            (v > 0.0) as i8 - (v < 0.0) as i8
        })
        .collect();
    Ok(Array1::from_vec(signs).into_pyarray(py))
}

/// `tingrow._core._furthest_site(points, corners)`: the furthest-site Delaunay triangulation
/// of the hull corners `corners` (ids into `points`, counter-clockwise, each a strict corner):
/// `(triangles (m, 3) int32 CCW, halfedges (3m,) int32)` in the ids of `points`.
#[pyfunction]
#[pyo3(name = "_furthest_site")]
pub fn furthest_site<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    corners: &Bound<'py, PyAny>,
) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
    let input = points::points_array(points, "points")?;
    let a = points::as_float64(&input.array)?;
    let corner_ids = read_ids(corners, "corners", input.n)?;
    if corner_ids.len() < 3 || corner_ids.contains(&NONE) {
        return Err(errors::bad_argument(
            "corners: at least 3 ids, each >= 0".to_string(),
        ));
    }
    let set = {
        let ro = a.try_readonly()?;
        let view = ro.as_array();
        tingrow::PointSet::from_fn(corner_ids.len(), |i| {
            let v = corner_ids[i] as usize;
            [view[[v, 0]], view[[v, 1]]]
        })
        .map_err(|e| errors::triangulation_error(py, &e))?
    };
    let positions: Vec<u32> = (0..corner_ids.len() as u32).collect();
    let (tris, twins) =
        py.detach(|| tingrow::convex::furthest_site(set.working_coords(), &positions));
    let m = tris.len() / 3;
    let mapped: Vec<i32> = tris
        .iter()
        .map(|&t| corner_ids[t as usize] as i32)
        .collect();
    let triangles = Array2::from_shape_vec((m, 3), mapped)
        .map_err(|e| errors::bad_argument(e.to_string()))?
        .into_pyarray(py)
        .into_any();
    let halfedges = ids_array(py, twins).into_any();
    Ok((triangles, halfedges))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_is_one_voronoi_vertex() {
        let c = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        let tris = [0, 1, 2, 0, 2, 3];
        let twins = [NONE, NONE, 5, NONE, NONE, 2];
        let d = dual(&c, &tris, &twins);
        assert_eq!(d.group, vec![0, 0]);
        assert_eq!(d.vertices, vec![[0.5, 0.5]]);
        assert_eq!(d.ridge_points.len(), 4, "the diagonal is no ridge");
        assert!(d.error[0] < 1e-14);
    }

    #[test]
    fn circumcentre_bound_holds() {
        let (centre, bound) = circumcentre([0.0, 0.0], [4.0, 0.0], [0.0, 2.0]);
        assert!((centre[0] - 2.0).abs() <= bound && (centre[1] - 1.0).abs() <= bound);
        // d = 2^-51 is below the rounding bound of its two products (about 32u): no bound.
        let (_, flat) = circumcentre([0.0, 0.0], [1.0, 1.0], [2.0, 2.0 + 2f64.powi(-51)]);
        assert!(flat.is_infinite());
    }
}
