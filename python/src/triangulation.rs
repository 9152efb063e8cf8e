//! `tingrow.triangulate` and the objects it returns (`Triangulation`, `Stats`).
//!
//! One call: validate the options, copy the points into the engine's working arrays while the
//! GIL is held ([`crate::points`]), release the GIL for the engine, then hand the engine's
//! output vectors to NumPy without copying them (`u32` ids become `int32` in place; the hull
//! sentinel `u32::MAX` becomes −1). This module never parses input arrays and never builds an
//! exception itself.

use ndarray::{Array1, Array2, ArrayView1};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PySlice};

use crate::control::{CancelToken, PyControl};
use crate::errors;
use crate::points::{self, ids_to_i32, PointsArray};
use crate::stats::Stats;

/// A Delaunay triangulation in the indices of the input array. See `_core.pyi`.
#[pyclass(frozen, module = "tingrow")]
pub struct Triangulation {
    points: Py<PyAny>,
    triangles: Py<PyAny>,
    halfedges: Py<PyAny>,
    hull: Py<PyAny>,
    vertex_of: Py<PyAny>,
    stats: Py<Stats>,
    neighbors: PyOnceLock<Py<PyAny>>,
    /// Boolean flag of every half-edge (made on first use, all false, without constraints).
    constrained: PyOnceLock<Py<PyAny>>,
    /// (k, 2) int32: the constraint segments the triangulation contains.
    segments: Py<PyAny>,
    /// (m, 2) float64: vertices added at split crossings.
    added_points: Py<PyAny>,
}

#[pymethods]
impl Triangulation {
    /// The input points as given (an (n, 2) or (n, 3) array; not a copy when it was an array).
    #[getter]
    fn points(&self, py: Python<'_>) -> Py<PyAny> {
        self.points.clone_ref(py)
    }

    /// (m, 3) int32: vertex indices of each triangle, counter-clockwise.
    #[getter]
    fn triangles(&self, py: Python<'_>) -> Py<PyAny> {
        self.triangles.clone_ref(py)
    }

    /// (3m,) int32: twin of each half-edge, -1 on the hull.
    #[getter]
    fn halfedges(&self, py: Python<'_>) -> Py<PyAny> {
        self.halfedges.clone_ref(py)
    }

    /// (h,) int32: hull vertices, counter-clockwise, collinear boundary points included.
    #[getter]
    fn hull(&self, py: Python<'_>) -> Py<PyAny> {
        self.hull.clone_ref(py)
    }

    /// (n,) int32: input index of the point that represents each input point.
    #[getter]
    fn vertex_of(&self, py: Python<'_>) -> Py<PyAny> {
        self.vertex_of.clone_ref(py)
    }

    /// (3m,) bool: true on both sides of every edge that is (part of) a constraint.
    #[getter]
    fn constrained(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        if let Some(c) = self.constrained.get(py) {
            return Ok(c.clone_ref(py));
        }
        let n = self.halfedges.bind(py).len()?;
        let array = Array1::from_elem(n, false)
            .into_pyarray(py)
            .into_any()
            .unbind();
        Ok(self.constrained.get_or_init(py, || array).clone_ref(py))
    }

    /// (k, 2) int32: the constraint segments the result contains (the pieces of split
    /// crossings); (0, 2) without constraints.
    #[getter]
    fn segments(&self, py: Python<'_>) -> Py<PyAny> {
        self.segments.clone_ref(py)
    }

    /// (m, 2) float64: the vertices added at crossings with `crossings="split"`, rows n.. of
    /// `points`.
    #[getter]
    fn added_points(&self, py: Python<'_>) -> Py<PyAny> {
        self.added_points.clone_ref(py)
    }

    /// Counters and timings of the run.
    #[getter]
    fn stats(&self, py: Python<'_>) -> Py<Stats> {
        self.stats.clone_ref(py)
    }

    /// (m, 3) int32: the neighbour opposite each vertex, -1 on the hull (computed on first use).
    #[getter]
    fn neighbors(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        if let Some(n) = self.neighbors.get(py) {
            return Ok(n.clone_ref(py));
        }
        let halfedges = self.halfedges.bind(py);
        let computed = if let Ok(a) = halfedges.cast::<PyArray1<i32>>() {
            neighbors_of(a.try_readonly()?.as_array())
        } else {
            neighbors_of(
                halfedges
                    .cast::<PyArray1<i64>>()?
                    .try_readonly()?
                    .as_array(),
            )
        };
        let array = computed.into_pyarray(py).into_any().unbind();
        Ok(self.neighbors.get_or_init(py, || array).clone_ref(py))
    }

    /// A containing triangle of each query point (int32, -1 outside); see `_core.pyi`.
    fn locate<'py>(
        &self,
        py: Python<'py>,
        xy: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<i32>>> {
        crate::interp::locate(
            py,
            self.points.bind(py),
            self.triangles.bind(py),
            self.halfedges.bind(py),
            xy,
        )
    }

    /// Values interpolated at each query point (float64, NaN outside); see `_core.pyi`.
    #[pyo3(signature = (xy, values = None, method = "linear", threads = 1))]
    fn interpolate<'py>(
        &self,
        py: Python<'py>,
        xy: &Bound<'py, PyAny>,
        values: Option<Bound<'py, PyAny>>,
        method: &str,
        threads: i64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        crate::interp::interpolate(
            py,
            self.points.bind(py),
            self.triangles.bind(py),
            self.halfedges.bind(py),
            xy,
            values,
            method,
            threads,
        )
    }

    /// Writes the mesh (PLY, OBJ, OFF, GeoJSON, Triangle .node/.ele, CSV); see `_core.pyi`.
    #[pyo3(signature = (path, *, format = None, crs = None))]
    fn write(
        &self,
        py: Python<'_>,
        path: std::path::PathBuf,
        format: Option<&str>,
        crs: Option<&str>,
    ) -> PyResult<Vec<std::path::PathBuf>> {
        crate::interp::write_mesh(
            py,
            path,
            self.points.bind(py),
            self.triangles.bind(py),
            format,
            crs,
        )
    }

    /// A `matplotlib.tri.Triangulation` of the same triangles (needs matplotlib).
    fn to_matplotlib<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let numpy = py.import("numpy")?;
        let points = self.points.bind(py);
        let column = |c: usize| -> PyResult<Bound<'py, PyAny>> {
            let col = points.get_item((PySlice::full(py), c))?;
            numpy.call_method1("asarray", (col, numpy.getattr("float64")?))
        };
        let mtri = py.import("matplotlib.tri")?;
        mtri.call_method1(
            "Triangulation",
            (column(0)?, column(1)?, self.triangles.bind(py)),
        )
    }

    /// Pickling (for multiprocessing and caches): the arrays and the counters.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyAny>,
        (
            Py<PyAny>,
            Py<PyAny>,
            Py<PyAny>,
            Py<PyAny>,
            Py<PyAny>,
            Bound<'py, PyDict>,
            Py<PyAny>,
            Py<PyAny>,
            Py<PyAny>,
        ),
    )> {
        let rebuild = py
            .import("tingrow._core")?
            .getattr("_rebuild_triangulation")?;
        Ok((
            rebuild,
            (
                self.points.clone_ref(py),
                self.triangles.clone_ref(py),
                self.halfedges.clone_ref(py),
                self.hull.clone_ref(py),
                self.vertex_of.clone_ref(py),
                self.stats.get().as_dict(py)?,
                self.constrained(py)?,
                self.segments.clone_ref(py),
                self.added_points.clone_ref(py),
            ),
        ))
    }

    fn __repr__(&self) -> String {
        let s = self.stats.get().inner();
        format!(
            "Triangulation({} points, {} vertices, {} triangles, algorithm='{}')",
            s.input_points, s.vertices, s.triangles, s.algorithm
        )
    }
}

/// `halfedges` → scipy-style neighbours: entry k of triangle t is the triangle across the edge
/// opposite vertex k, i.e. across half-edge 3t + (k + 1) % 3.
fn neighbors_of<T: Copy + Into<i64>>(halfedges: ArrayView1<'_, T>) -> Array2<i32> {
    let m = halfedges.len() / 3;
    let mut out = Array2::<i32>::from_elem((m, 3), -1);
    for t in 0..m {
        for k in 0..3 {
            let twin: i64 = halfedges[3 * t + (k + 1) % 3].into();
            if twin >= 0 {
                out[[t, k]] = (twin / 3) as i32;
            }
        }
    }
    out
}

fn halfedges_array(py: Python<'_>, halfedges: Vec<u32>) -> Py<PyAny> {
    if halfedges.len() <= i32::MAX as usize {
        Array1::from_vec(ids_to_i32(halfedges))
            .into_pyarray(py)
            .into_any()
            .unbind()
    } else {
        // More than 2^31 half-edges (over ~357 million points): int32 cannot hold the ids.
        let wide: Vec<i64> = halfedges
            .into_iter()
            .map(|e| if e == tingrow::NONE { -1 } else { e as i64 })
            .collect();
        Array1::from_vec(wide).into_pyarray(py).into_any().unbind()
    }
}

/// Turns a finished core triangulation into the Python object.
pub fn wrap(
    py: Python<'_>,
    points: Py<PyAny>,
    tri: tingrow::Triangulation,
) -> PyResult<Triangulation> {
    let tingrow::Triangulation {
        triangles,
        halfedges,
        hull,
        vertex_of,
        constrained,
        stats,
        segments,
        added_points,
        added_z,
        ..
    } = tri;
    let points = if added_points.is_empty() {
        points
    } else {
        with_added(py, points, &added_points, &added_z)?
    };
    let segments = segments_array(py, &segments)?;
    let added_points = Array2::from_shape_vec(
        (added_points.len(), 2),
        added_points.iter().flatten().copied().collect(),
    )
    .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
    .into_pyarray(py)
    .into_any()
    .unbind();
    let flags = PyOnceLock::new();
    if !constrained.is_empty() {
        let array = Array1::from_vec(constrained)
            .into_pyarray(py)
            .into_any()
            .unbind();
        let _ = flags.set(py, array);
    }
    let m = triangles.len() / 3;
    let triangles = Array2::from_shape_vec((m, 3), ids_to_i32(triangles))
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(Triangulation {
        points,
        triangles: triangles.into_pyarray(py).into_any().unbind(),
        halfedges: halfedges_array(py, halfedges),
        hull: Array1::from_vec(ids_to_i32(hull))
            .into_pyarray(py)
            .into_any()
            .unbind(),
        vertex_of: Array1::from_vec(ids_to_i32(vertex_of))
            .into_pyarray(py)
            .into_any()
            .unbind(),
        stats: Py::new(py, Stats::new(stats))?,
        neighbors: PyOnceLock::new(),
        constrained: flags,
        segments,
        added_points,
    })
}

/// (k, 2) int32 of segments.
fn segments_array(py: Python<'_>, segments: &[[u32; 2]]) -> PyResult<Py<PyAny>> {
    let flat: Vec<i32> = segments.iter().flatten().map(|&v| v as i32).collect();
    Ok(Array2::from_shape_vec((segments.len(), 2), flat)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
        .into_pyarray(py)
        .into_any()
        .unbind())
}

/// The input points with the added vertices as rows after them (float64; a z column, when the
/// input has one, holds the added vertices' interpolated z), so that `points[triangles]`
/// holds for every vertex.
fn with_added(
    py: Python<'_>,
    points: Py<PyAny>,
    added: &[[f64; 2]],
    added_z: &[f64],
) -> PyResult<Py<PyAny>> {
    let np = py.import("numpy")?;
    let input = np.call_method1("asarray", (points.bind(py), "float64"))?;
    let columns: usize = input.getattr("shape")?.get_item(1)?.extract()?;
    let rows: Vec<f64> = added
        .iter()
        .enumerate()
        .flat_map(|(i, p)| {
            let z = added_z.get(i).copied().unwrap_or(f64::NAN);
            [p[0], p[1], z].into_iter().take(columns)
        })
        .collect();
    let extra = Array2::from_shape_vec((added.len(), columns), rows)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?
        .into_pyarray(py);
    Ok(np.call_method1("concatenate", ((input, extra),))?.unbind())
}

/// Unpickling of a `Triangulation` (the arrays as pickled; see `__reduce__`).
#[pyfunction]
#[pyo3(name = "_rebuild_triangulation", signature = (points, triangles, halfedges, hull, vertex_of, stats, constrained = None, segments = None, added_points = None))]
#[allow(clippy::too_many_arguments)]
pub fn rebuild_triangulation(
    py: Python<'_>,
    points: Py<PyAny>,
    triangles: Py<PyAny>,
    halfedges: Py<PyAny>,
    hull: Py<PyAny>,
    vertex_of: Py<PyAny>,
    stats: &Bound<'_, PyDict>,
    constrained: Option<Py<PyAny>>,
    segments: Option<Py<PyAny>>,
    added_points: Option<Py<PyAny>>,
) -> PyResult<Triangulation> {
    let flags = PyOnceLock::new();
    if let Some(c) = constrained {
        let _ = flags.set(py, c);
    }
    let segments = match segments {
        Some(s) => s,
        None => segments_array(py, &[])?,
    };
    let added_points = match added_points {
        Some(a) => a,
        None => Array2::<f64>::zeros((0, 2))
            .into_pyarray(py)
            .into_any()
            .unbind(),
    };
    Ok(Triangulation {
        points,
        triangles,
        halfedges,
        hull,
        vertex_of,
        stats: Py::new(py, Stats::from_dict(stats)?)?,
        neighbors: PyOnceLock::new(),
        constrained: flags,
        segments,
        added_points,
    })
}

/// Parsed options of a call.
pub struct Options {
    pub algorithm: tingrow::Algorithm,
    pub duplicates: tingrow::Duplicates,
    pub threads: usize,
}

/// Parses the keyword options shared by `triangulate` and `Delaunay`.
pub fn parse_options(algorithm: &str, duplicates: &str, threads: i64) -> PyResult<Options> {
    let algorithm = algorithm
        .parse()
        .map_err(|e| errors::unknown_name("algorithm", &e))?;
    let duplicates = duplicates
        .parse()
        .map_err(|e| errors::unknown_name("duplicates", &e))?;
    if threads < 0 {
        return Err(errors::bad_argument(format!(
            "threads must be 0 (all cores) or more, got {threads}"
        )));
    }
    Ok(Options {
        algorithm,
        duplicates,
        threads: threads as usize,
    })
}

/// The Delaunay triangulation of the x, y columns of `points`, computed exactly.
///
/// `points` is an (n, 2) or (n, 3) array-like of numbers (z is carried, and used only by the
/// "highest"/"lowest" duplicate policies). `algorithm` is "growth", "paper-a", "paper-b" or
/// "paper-c"; `duplicates` is "first", "last", "highest" or "lowest"; `threads` is 1 by
/// default, 0 for all cores. `progress(done, total)` is called about every 65 536 triangles
/// (returning False cancels); `cancel` is a `CancelToken`. `constraints`: a (k, 2) integer
/// array of point indices, segments every one of which the result contains as a union of
/// edges (the constrained Delaunay triangulation). `crossings`: "error" (default) refuses
/// crossing constraints, "split" splits them at their rounded crossing, a new vertex appended
/// to `points` (see `_core.pyi`).
///
/// Returns a `Triangulation` whose `triangles` (int32, counter-clockwise) index `points`.
/// Raises a `TriangulationError` subclass named after the core's error kind, `ValueError` or
/// `TypeError` for a wrong shape or dtype, `KeyboardInterrupt` on Ctrl-C.
///
/// >>> import tingrow
/// >>> tingrow.triangulate([[0, 0], [1, 0], [0, 1], [1, 1]]).triangles.shape
/// (2, 3)
#[pyfunction]
#[pyo3(signature = (points, *, algorithm = "growth", duplicates = "first", threads = 1, progress = None, cancel = None, constraints = None, crossings = "error"))]
#[allow(clippy::too_many_arguments)]
pub fn triangulate(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    algorithm: &str,
    duplicates: &str,
    threads: i64,
    progress: Option<Bound<'_, PyAny>>,
    cancel: Option<Bound<'_, CancelToken>>,
    constraints: Option<Bound<'_, PyAny>>,
    crossings: &str,
) -> PyResult<Triangulation> {
    let options = parse_options(algorithm, duplicates, threads)?;
    let crossings: tingrow::Crossings = crossings
        .parse()
        .map_err(|e| errors::unknown_name("crossings", &e))?;
    let segments = match &constraints {
        Some(c) => points::constraints_copy(c)?,
        None => Vec::new(),
    };
    if let Some(p) = &progress {
        if !p.is_callable() {
            return Err(errors::not_callable("progress", p)?);
        }
    }
    let input: PointsArray<'_> = points::points_array(points, "points")?;
    let control = PyControl::new(
        py,
        cancel.as_ref().map(|c| c.get()),
        progress.map(Bound::unbind),
    )?;
    // The one copy, made while the GIL is held.
    // Split crossings take z for their new vertices from a z column.
    let split = crossings == tingrow::Crossings::Split && !segments.is_empty();
    let set = match points::engine_input(&input, options.duplicates.needs_z() || split)? {
        Ok(engine_input) => engine_input.set,
        Err(e) => return Err(errors::triangulation_error(py, &e)),
    };
    let result = control.run(py, || {
        tingrow::Triangulation::builder()
            .algorithm(options.algorithm)
            .duplicates(options.duplicates)
            .threads(options.threads)
            .control(&control)
            .constraints(&segments)
            .crossings(crossings)
            .build_point_set(set)
    });
    if let Some(e) = control.take_error() {
        return Err(e);
    }
    match result {
        Ok(tri) => wrap(py, input.array.into_any().unbind(), tri),
        Err(e) => Err(errors::triangulation_error(py, &e)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ids_become_int32_with_the_sentinel_as_minus_one() {
        assert_eq!(ids_to_i32(vec![0, 7, tingrow::NONE, 2]), vec![0, 7, -1, 2]);
    }

    #[test]
    fn neighbours_are_across_the_edge_opposite_each_vertex() {
        // Two triangles sharing the edge 1-2: t0 = (0, 1, 2), t1 = (2, 1, 3).
        // Half-edge 1 (1 -> 2 in t0) is the twin of half-edge 3 (2 -> 1 in t1).
        let halfedges = ndarray::arr1(&[-1i32, 3, -1, 1, -1, -1]);
        let n = neighbors_of(halfedges.view());
        assert_eq!(n, ndarray::arr2(&[[1, -1, -1], [-1, -1, 0]]));
    }
}
