//! `tingrow.Stats`: the core's [`tingrow::Stats`] as a Python object. Its attributes and
//! `as_dict()` are made from the core's record ([`tingrow::Stats::to_record`]), and pickling
//! reads the dict back through [`tingrow::Stats::from_record`], so no field name is written
//! here; `python/tests/test_stats_schema.py` compares them and `_core.pyi` with
//! `_stats_schema()` (the core's [`tingrow::Stats::schema`]).

use pyo3::exceptions::{PyAttributeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use tingrow::{StatRecord, StatValue};

/// Counters and timings of one run (see the Rust `tingrow::Stats` and `_core.pyi`).
#[pyclass(frozen, module = "tingrow")]
pub struct Stats {
    inner: tingrow::Stats,
}

impl Stats {
    pub fn new(inner: tingrow::Stats) -> Stats {
        Stats { inner }
    }

    /// The statistics of a dict made by `as_dict()`.
    pub fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Stats> {
        let record = dict_record(d)?;
        let inner = tingrow::Stats::from_record(&record)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Stats { inner })
    }

    pub fn inner(&self) -> &tingrow::Stats {
        &self.inner
    }
}

#[pymethods]
impl Stats {
    /// Share of predicate calls that needed the exact stage.
    fn exact_share(&self) -> f64 {
        self.inner.exact_share()
    }

    /// All counters as a plain dict (nested dicts for `predicates`, `seconds`, `parallel`).
    pub fn as_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        record_dict(py, &self.inner.to_record())
    }

    /// The fields, as attributes (nested groups as fresh dicts).
    fn __getattr__(&self, py: Python<'_>, name: &str) -> PyResult<Py<PyAny>> {
        match self.inner.to_record().get(name) {
            Some(v) => value_py(py, v),
            None => Err(PyAttributeError::new_err(format!(
                "'Stats' object has no attribute '{name}'"
            ))),
        }
    }

    fn __dir__(&self) -> Vec<String> {
        let mut names: Vec<String> = tingrow::Stats::schema().names().map(String::from).collect();
        names.extend(["as_dict", "exact_share"].map(String::from));
        names
    }

    fn __reduce__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let rebuild = py.import("tingrow._core")?.getattr("_rebuild_stats")?;
        Ok((rebuild, (self.as_dict(py)?,)))
    }

    fn __repr__(&self) -> String {
        let s = &self.inner;
        format!(
            "Stats(algorithm='{}', input_points={}, vertices={}, duplicates={}, hull_vertices={}, triangles={})",
            s.algorithm, s.input_points, s.vertices, s.duplicates, s.hull_vertices, s.triangles
        )
    }
}

/// A core record as a dict, in the record's order.
fn record_dict<'py>(py: Python<'py>, r: &StatRecord) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, v) in &r.0 {
        d.set_item(name, value_py(py, v)?)?;
    }
    Ok(d)
}

fn value_py(py: Python<'_>, v: &StatValue) -> PyResult<Py<PyAny>> {
    Ok(match v {
        StatValue::Text(t) => t.into_pyobject(py)?.into_any().unbind(),
        StatValue::Count(c) => c.into_pyobject(py)?.into_any().unbind(),
        StatValue::Integer(i) => i.into_pyobject(py)?.into_any().unbind(),
        StatValue::Seconds(s) => s.into_pyobject(py)?.into_any().unbind(),
        StatValue::Record(r) => record_dict(py, r)?.into_any().unbind(),
        StatValue::Absent => py.None(),
    })
}

/// A dict (as `as_dict()` makes it) as a core record; values by their Python type.
fn dict_record(d: &Bound<'_, PyDict>) -> PyResult<StatRecord> {
    let mut fields = Vec::with_capacity(d.len());
    for (k, v) in d.iter() {
        let name: String = k.extract()?;
        let value = if v.is_none() {
            StatValue::Absent
        } else if v.is_instance_of::<PyString>() {
            StatValue::Text(v.extract()?)
        } else if v.is_instance_of::<PyBool>() {
            return Err(PyTypeError::new_err(format!(
                "stats field '{name}': a bool"
            )));
        } else if v.is_instance_of::<PyInt>() {
            match v.extract::<u64>() {
                Ok(c) => StatValue::Count(c),
                Err(_) => StatValue::Integer(v.extract()?),
            }
        } else if v.is_instance_of::<PyFloat>() {
            StatValue::Seconds(v.extract()?)
        } else if let Ok(inner) = v.cast::<PyDict>() {
            StatValue::Record(dict_record(inner)?)
        } else {
            return Err(PyTypeError::new_err(format!(
                "stats field '{name}': unexpected {}",
                v.get_type().name()?
            )));
        };
        fields.push((name, value));
    }
    Ok(StatRecord(fields))
}

/// The core's schema of the statistics (every optional group present), for the tests that
/// compare `Stats`, `as_dict()` and `_core.pyi` with it.
#[pyfunction]
#[pyo3(name = "_stats_schema")]
pub fn stats_schema(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    record_dict(py, &tingrow::Stats::schema())
}

/// Unpickling of a `Stats`.
#[pyfunction]
#[pyo3(name = "_rebuild_stats")]
pub fn rebuild_stats(stats: &Bound<'_, PyDict>) -> PyResult<Stats> {
    Stats::from_dict(stats)
}
