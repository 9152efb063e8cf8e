//! `tingrow.read_points`: the Rust readers of `tingrow-io` (LAS/LAZ, CSV/TXT/XYZ, PLY), the
//! same ones the command-line tool uses, with their columns handed to NumPy without copies.
//!
//! Reading runs without the GIL, with the same progress and cancellation as `triangulate`.
//! This module never triangulates and never builds an exception itself.

use std::path::PathBuf;

use ndarray::{Array1, Array2};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString, PyTuple};

use crate::control::{CancelToken, PyControl};
use crate::errors;

/// Points read from a file. See `_core.pyi`.
#[pyclass(frozen, module = "tingrow")]
pub struct PointCloud {
    xy: Py<PyAny>,
    z: Py<PyAny>,
    has_z: bool,
    classification: Option<Py<PyAny>>,
    intensity: Option<Py<PyAny>>,
    crs: Option<Py<PyDict>>,
    source: Py<PyDict>,
}

#[pymethods]
impl PointCloud {
    /// (n, 2) float64: x, y in file order.
    #[getter]
    fn xy(&self, py: Python<'_>) -> Py<PyAny> {
        self.xy.clone_ref(py)
    }

    /// (n,) float64: z (zeros when the file has none; see `has_z`).
    #[getter]
    fn z(&self, py: Python<'_>) -> Py<PyAny> {
        self.z.clone_ref(py)
    }

    /// (n, 3) float64: x, y, z in one array (a new array on each access).
    #[getter]
    fn xyz<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let numpy = py.import("numpy")?;
        numpy.call_method1("column_stack", ((self.xy.bind(py), self.z.bind(py)),))
    }

    /// False when the file has no z.
    #[getter]
    fn has_z(&self) -> bool {
        self.has_z
    }

    /// (n,) uint8 classification codes, or None.
    #[getter]
    fn classification(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.classification.as_ref().map(|a| a.clone_ref(py))
    }

    /// (n,) uint16 intensities, or None.
    #[getter]
    fn intensity(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.intensity.as_ref().map(|a| a.clone_ref(py))
    }

    /// The coordinate reference system as {"epsg", "horizontal_epsg", "name", "wkt"}, or None.
    #[getter]
    fn crs(&self, py: Python<'_>) -> Option<Py<PyDict>> {
        self.crs.as_ref().map(|d| d.clone_ref(py))
    }

    /// Facts about the file: format, points_in_file, filtered_out, las_version, ...
    #[getter]
    fn source(&self, py: Python<'_>) -> Py<PyDict> {
        self.source.clone_ref(py)
    }

    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.z.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let n = self.z.bind(py).len()?;
        let format = self
            .source
            .bind(py)
            .get_item("format")?
            .map(|f| f.to_string())
            .unwrap_or_default();
        Ok(format!(
            "PointCloud({n} points, format='{format}', has_z={})",
            if self.has_z { "True" } else { "False" }
        ))
    }
}

fn column(obj: &Bound<'_, PyAny>) -> PyResult<tingrow_io::Column> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(tingrow_io::Column::Name(s.to_str()?.to_string()));
    }
    match obj.extract::<i64>() {
        Ok(i) if i >= 0 => Ok(tingrow_io::Column::Index(i as usize)),
        _ => Err(errors::bad_argument(format!(
            "columns: each column is a 0-based index or a header name, got {}",
            obj.repr()?
        ))),
    }
}

/// Builds the reader's options from the keyword arguments.
pub(crate) fn read_options(
    classes: Option<&Bound<'_, PyAny>>,
    format: Option<&str>,
    delimiter: Option<&str>,
    header: Option<bool>,
    columns: Option<&Bound<'_, PyAny>>,
    check_header: bool,
) -> PyResult<tingrow_io::ReadOptions> {
    let mut options = tingrow_io::ReadOptions::default().check_header(check_header);
    if let Some(classes) = classes {
        let mut codes = Vec::new();
        for item in classes.try_iter()? {
            let item = item?;
            if let Ok(name) = item.cast::<PyString>() {
                let name = name.to_str()?;
                match tingrow_io::class_code(name) {
                    Some(c) => codes.push(c),
                    None => {
                        return Err(errors::bad_argument(format!(
                            "classes: unknown class '{}' (a code 0-255 or a name: {})",
                            tingrow_io::shorten(name),
                            tingrow_io::CLASS_NAMES
                                .iter()
                                .map(|(n, _)| *n)
                                .collect::<Vec<_>>()
                                .join(", ")
                        )))
                    }
                }
                continue;
            }
            match item.extract::<i64>() {
                Ok(c) if (0..=255).contains(&c) => codes.push(c as u8),
                _ => {
                    return Err(errors::bad_argument(format!(
                    "classes: classification codes are integers 0 to 255 or ASPRS names, got {}",
                    item.repr()?
                )))
                }
            }
        }
        options = options.classes(codes);
    }
    if let Some(name) = format {
        let f = tingrow_io::PointFormat::from_name(name).ok_or_else(|| {
            errors::bad_argument(format!(
                "format: unknown value '{}' (expected one of: las, laz, csv, txt, xyz, ply)",
                tingrow_io::shorten(name)
            ))
        })?;
        options = options.format(f);
    }
    if let Some(d) = delimiter {
        let bytes = d.as_bytes();
        if bytes.len() != 1 {
            return Err(errors::bad_argument(format!(
                "delimiter must be one ASCII character, got '{}'",
                tingrow_io::shorten(d)
            )));
        }
        options = options.delimiter(bytes[0]);
    }
    if let Some(h) = header {
        options = options.header(h);
    }
    if let Some(columns) = columns {
        let items: Vec<Bound<'_, PyAny>> = columns.try_iter()?.collect::<PyResult<_>>()?;
        if !(items.len() == 2 || items.len() == 3) {
            return Err(errors::bad_argument(format!(
                "columns must be (x, y) or (x, y, z), got {} item(s)",
                items.len()
            )));
        }
        let z = items.get(2).map(column).transpose()?;
        options = options.columns(column(&items[0])?, column(&items[1])?, z);
    }
    Ok(options)
}

fn crs_dict<'py>(py: Python<'py>, crs: &tingrow_io::Crs) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("epsg", crs.epsg)?;
    d.set_item("horizontal_epsg", crs.horizontal_epsg)?;
    d.set_item("name", crs.name.as_deref())?;
    d.set_item("wkt", crs.wkt.as_deref())?;
    Ok(d)
}

fn source_dict<'py>(py: Python<'py>, s: &tingrow_io::SourceInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("format", s.format.map(|f| f.name()))?;
    d.set_item("points_in_file", s.points_in_file)?;
    d.set_item("filtered_out", s.filtered_out)?;
    d.set_item("las_version", s.las_version.as_deref())?;
    d.set_item("las_point_format", s.las_point_format)?;
    d.set_item("skipped_lines", s.skipped_lines)?;
    Ok(d)
}

/// `path` of `read_points`: one path, or a list or tuple of them (read in that order).
pub(crate) fn paths_of(path: &Bound<'_, PyAny>) -> PyResult<Vec<PathBuf>> {
    if path.is_instance_of::<PyList>() || path.is_instance_of::<PyTuple>() {
        let paths: Vec<PathBuf> = path
            .try_iter()?
            .map(|p| p.and_then(|p| p.extract::<PathBuf>()))
            .collect::<PyResult<_>>()?;
        if paths.is_empty() {
            return Err(errors::bad_argument(
                "path: give a file or a non-empty list of files".to_string(),
            ));
        }
        return Ok(paths);
    }
    Ok(vec![path.extract::<PathBuf>()?])
}

/// Reads LAS/LAZ, CSV/TXT/XYZ or PLY point files with tingrow's Rust readers into a
/// `PointCloud` (xy, z, classification, intensity, crs). `path` is a file, a folder (its
/// .las/.laz files by name), a pattern (`"tiles/*.laz"`) or a list of these,
/// read in that order and concatenated as the CLI does with several INPUTs
/// (`tingrow_io::read_points_many`). `classes` keeps only those LAS classes (codes or ASPRS
/// names); `format` overrides the extension; `delimiter`, `header` and `columns` (0-based
/// indices or header names) are for text files. Raises `FileNotFoundError` or `ReadError`
/// (with `kind`, `path`, `location`).
#[pyfunction]
#[pyo3(signature = (path, *, classes = None, format = None, delimiter = None, header = None, columns = None, check_header = true, progress = None, cancel = None))]
#[allow(clippy::too_many_arguments)]
pub fn read_points(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    classes: Option<Bound<'_, PyAny>>,
    format: Option<&str>,
    delimiter: Option<&str>,
    header: Option<bool>,
    columns: Option<Bound<'_, PyAny>>,
    check_header: bool,
    progress: Option<Bound<'_, PyAny>>,
    cancel: Option<Bound<'_, CancelToken>>,
) -> PyResult<PointCloud> {
    let paths = paths_of(path)?;
    let options = read_options(
        classes.as_ref(),
        format,
        delimiter,
        header,
        columns.as_ref(),
        check_header,
    )?;
    if let Some(p) = &progress {
        if !p.is_callable() {
            return Err(errors::not_callable("progress", p)?);
        }
    }
    let control = PyControl::new(
        py,
        cancel.as_ref().map(|c| c.get()),
        progress.map(Bound::unbind),
    )?;
    let result = control.run(py, || {
        tingrow_io::read_points_many(&paths, &options, &control)
    });
    if let Some(e) = control.take_error() {
        return Err(e);
    }
    let cloud = result.map_err(|e| errors::read_error(py, &e))?;
    let n = cloud.xy.len();
    let xy = Array2::from_shape_vec((n, 2), cloud.xy.into_flattened())
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok(PointCloud {
        xy: xy.into_pyarray(py).into_any().unbind(),
        z: Array1::from_vec(cloud.z)
            .into_pyarray(py)
            .into_any()
            .unbind(),
        has_z: cloud.has_z,
        classification: cloud
            .classification
            .map(|c| Array1::from_vec(c).into_pyarray(py).into_any().unbind()),
        intensity: cloud
            .intensity
            .map(|c| Array1::from_vec(c).into_pyarray(py).into_any().unbind()),
        crs: cloud
            .crs
            .as_ref()
            .map(|c| crs_dict(py, c).map(Bound::unbind))
            .transpose()?,
        source: source_dict(py, &cloud.source)?.unbind(),
    })
}
