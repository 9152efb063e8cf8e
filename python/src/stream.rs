//! The stages of a streamed tiled run (`tingrow_stream::job`) for `tingrow.dask`: prepare
//! (bucket the inputs into a job folder), one tile, finish (`tiles.json`). Each releases the
//! GIL; errors are the package's one family (`ReadError`, `FileNotFoundError`, the
//! `TriangulationError` kinds, `ValueError` for options).

use std::path::PathBuf;

use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use tingrow_stream::job::{self, TileResult};
use tingrow_stream::{StreamError, StreamOptions, TileInfo};

use crate::errors;

fn stream_error(py: Python<'_>, e: &StreamError) -> PyErr {
    match e {
        StreamError::Io(e) => errors::read_error(py, e),
        StreamError::Core(e) => errors::triangulation_error(py, e),
        StreamError::Options(m) => errors::bad_argument(m.clone()),
    }
}

fn result_dict<'py>(py: Python<'py>, r: &TileResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match &r.tile {
        Some(t) => {
            d.set_item("col", t.col)?;
            d.set_item("row", t.row)?;
            d.set_item("path", t.path.to_string_lossy().into_owned())?;
            d.set_item("vertices", t.vertices)?;
            d.set_item("triangles", t.triangles)?;
        }
        None => d.set_item("path", py.None())?,
    }
    d.set_item("dropped_by_max_edge", r.dropped_by_max_edge)?;
    d.set_item("duplicates", r.duplicates)?;
    d.set_item("windows", r.windows)?;
    d.set_item("widened", r.widened)?;
    d.set_item("peak_window_points", r.peak_window_points)?;
    Ok(d)
}

fn result_of(d: &Bound<'_, PyDict>) -> PyResult<TileResult> {
    let get = |k: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(k)?
            .ok_or_else(|| errors::bad_argument(format!("a tile result without '{k}'")))
    };
    let path = get("path")?;
    let tile = if path.is_none() {
        None
    } else {
        Some(TileInfo {
            col: get("col")?.extract()?,
            row: get("row")?.extract()?,
            path: path.extract::<PathBuf>()?,
            vertices: get("vertices")?.extract()?,
            triangles: get("triangles")?.extract()?,
        })
    };
    Ok(TileResult {
        tile,
        dropped_by_max_edge: get("dropped_by_max_edge")?.extract()?,
        duplicates: get("duplicates")?.extract()?,
        windows: get("windows")?.extract()?,
        widened: get("widened")?.extract()?,
        peak_window_points: get("peak_window_points")?.extract()?,
    })
}

/// `_core._stream_plan(sources, job, tile_size, duplicates, max_edge, classes)`: checks the
/// options and plans the job folder `job` (`tingrow_stream::job::plan`); returns a dict with
/// `files`, the input files in the order read (each bucketed by `_stream_bucket(job, k)`).
#[pyfunction]
#[pyo3(name = "_stream_plan", signature = (sources, job, tile_size, duplicates = "first", max_edge = None, classes = None))]
pub fn plan<'py>(
    py: Python<'py>,
    sources: &Bound<'py, PyAny>,
    job: PathBuf,
    tile_size: f64,
    duplicates: &str,
    max_edge: Option<f64>,
    classes: Option<Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let paths = crate::read::paths_of(sources)?;
    let read = crate::read::read_options(classes.as_ref(), None, None, None, None, true)?;
    let duplicates = duplicates
        .parse::<tingrow::Duplicates>()
        .map_err(|e| errors::unknown_name("duplicates", &e))?;
    if let Some(l) = max_edge {
        if !(l.is_finite() && l > 0.0) {
            return Err(errors::bad_argument(format!(
                "max_edge: {l} is not a positive length"
            )));
        }
    }
    let options = StreamOptions::default()
        .duplicates(duplicates)
        .max_edge(max_edge)
        .tile_size(Some(tile_size))
        .memory_limit(tingrow_stream::default_memory_limit());
    let planned = py
        .detach(|| job::plan(&paths, &read, &options, &job, &tingrow::NoControl))
        .map_err(|e| stream_error(py, &e))?;
    let d = PyDict::new(py);
    d.set_item("files", path_strings(&planned.files))?;
    Ok(d)
}

/// `_core._stream_bucket(job, k, classes)`: buckets input file `k` of the planned job into its
/// part (`tingrow_stream::job::bucket_part`; `classes` as given to `_stream_plan`).
#[pyfunction]
#[pyo3(name = "_stream_bucket", signature = (job, k, classes = None))]
pub fn bucket<'py>(
    py: Python<'py>,
    job: PathBuf,
    k: usize,
    classes: Option<Bound<'py, PyAny>>,
) -> PyResult<()> {
    let read = crate::read::read_options(classes.as_ref(), None, None, None, None, true)?;
    py.detach(|| job::bucket_part(&job, k, &read, &tingrow::NoControl))
        .map_err(|e| stream_error(py, &e))
}

/// `_core._stream_merge(job)`: joins the job's bucketed parts (`tingrow_stream::job::merge`);
/// returns a dict with `tiles` (list of `(col, row)` with points), `tile_points` and
/// `outline_chunks` (one a tile: its points, and its first window's chunks at the data's
/// outline, `job::Prepared`), `files`, `file_points`, `points`, `columns`, `rows`.
#[pyfunction]
#[pyo3(name = "_stream_merge")]
pub fn merge(py: Python<'_>, job: PathBuf) -> PyResult<Bound<'_, PyDict>> {
    let prepared = py
        .detach(|| job::merge(&job))
        .map_err(|e| stream_error(py, &e))?;
    let d = PyDict::new(py);
    d.set_item("tiles", PyList::new(py, &prepared.tiles)?)?;
    d.set_item("tile_points", prepared.tile_points)?;
    d.set_item("outline_chunks", prepared.outline_chunks)?;
    d.set_item("files", path_strings(&prepared.files))?;
    d.set_item("file_points", prepared.file_points)?;
    d.set_item("points", prepared.points)?;
    d.set_item("columns", prepared.columns)?;
    d.set_item("rows", prepared.rows)?;
    Ok(d)
}

fn path_strings(paths: &[PathBuf]) -> Vec<String> {
    paths
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect()
}

/// `_core._stream_tile(job, col, row, out)`: grows tile `(col, row)` of the job and writes
/// `out/{col}_{row}.ply` atomically; returns its result dict (`path` None when the tile owns
/// no triangle).
#[pyfunction]
#[pyo3(name = "_stream_tile")]
pub fn tile<'py>(
    py: Python<'py>,
    job: PathBuf,
    col: usize,
    row: usize,
    out: PathBuf,
) -> PyResult<Bound<'py, PyDict>> {
    let r = py
        .detach(|| job::run_tile(&job, col, row, &out))
        .map_err(|e| stream_error(py, &e))?;
    result_dict(py, &r)
}

/// `_core._stream_finish(job, out, results)`: writes `out/tiles.json` from every tile's
/// result and removes the job folder; returns the index's path.
#[pyfunction]
#[pyo3(name = "_stream_finish")]
pub fn finish(
    py: Python<'_>,
    job: PathBuf,
    out: PathBuf,
    results: Vec<Bound<'_, PyDict>>,
) -> PyResult<String> {
    let results: Vec<TileResult> = results.iter().map(result_of).collect::<PyResult<_>>()?;
    let path = py
        .detach(|| job::finish(&job, &out, &results))
        .map_err(|e| stream_error(py, &e))?;
    Ok(path.to_string_lossy().into_owned())
}

/// `_core._stream_remove(job)`: removes a job folder (after a failed run).
#[pyfunction]
#[pyo3(name = "_stream_remove")]
pub fn remove(py: Python<'_>, job: PathBuf) -> PyResult<()> {
    py.detach(|| job::remove(&job))
        .map_err(|e| stream_error(py, &e))
}

/// `_core._stream_gather(points, file_points, tiles)`: the `Triangulation` of `points` (a
/// float64 (n, 2) or (n, 3) array: the sources' points in input order) that the tile files
/// hold together (see `tingrow_stream::job::gather`).
#[pyfunction]
#[pyo3(name = "_stream_gather")]
pub fn gather(
    py: Python<'_>,
    points: Bound<'_, PyAny>,
    file_points: Vec<u64>,
    tiles: Vec<PathBuf>,
) -> PyResult<crate::triangulation::Triangulation> {
    let array = points.cast::<numpy::PyArray2<f64>>()?.try_readonly()?;
    let view = array.as_array();
    if view.ncols() < 2 {
        return Err(errors::bad_argument(
            "points must have 2 or 3 columns".to_string(),
        ));
    }
    let xy: Vec<[f64; 2]> = view.rows().into_iter().map(|r| [r[0], r[1]]).collect();
    drop(array);
    let tri = py
        .detach(|| job::gather(&xy, &file_points, &tiles))
        .map_err(|e| stream_error(py, &e))?;
    crate::triangulation::wrap(py, points.unbind(), tri)
}
