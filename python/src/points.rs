//! Reading the caller's array-likes: points into the engine's one working copy, and the plain
//! arrays `check` needs.
//!
//! NumPy arrays of a native numeric dtype (float64, float32, any native int or uint) are read
//! in place, whatever their strides or order, straight into [`tingrow::PointSet`]: that is
//! the one copy. Other array-likes (lists, tuples, pandas frames, ...) go through
//! `numpy.asarray` first, and exotic arrays (float16, byte-swapped, unaligned) through one
//! `astype(float64)`. All reading happens while the GIL is held, before the engine runs.
//! This module never triangulates and never raises except through [`crate::errors`].

use numpy::{
    Element, PyArray2, PyArrayDescrMethods, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::PyAny;

use crate::errors;

/// The shape text used in messages about points.
pub const POINTS_SHAPE: &str = "(n, 2) or (n, 3)";

/// An input array of points, validated for dtype and shape.
pub struct PointsArray<'py> {
    /// The array (the caller's own when it was a NumPy array of a numeric dtype).
    pub array: Bound<'py, PyUntypedArray>,
    /// Number of points.
    pub n: usize,
    /// 2 or 3.
    pub columns: usize,
}

/// Validates `obj` as an (n, 2) or (n, 3) array-like of numbers. `argument` names it in errors.
pub fn points_array<'py>(obj: &Bound<'py, PyAny>, argument: &str) -> PyResult<PointsArray<'py>> {
    let array = numeric_array(obj, argument, POINTS_SHAPE, "numbers", "fiu")?;
    let shape = array.shape().to_vec();
    if shape.len() != 2 || !(shape[1] == 2 || shape[1] == 3) {
        return Err(errors::wrong_shape(argument, POINTS_SHAPE, &shape));
    }
    Ok(PointsArray {
        array,
        n: shape[0],
        columns: shape[1],
    })
}

/// `obj` as a NumPy array whose dtype kind is one of `kinds` (NumPy's kind letters).
pub fn numeric_array<'py>(
    obj: &Bound<'py, PyAny>,
    argument: &str,
    expected_shape: &str,
    wanted: &str,
    kinds: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    let py = obj.py();
    let numpy = py.import("numpy")?;
    if numpy
        .getattr("ma")?
        .call_method1("isMaskedArray", (obj,))?
        .is_truthy()?
    {
        return Err(errors::masked(argument));
    }
    let array = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => match numpy.call_method1("asarray", (obj,)) {
            Ok(a) => a.cast_into::<PyUntypedArray>()?,
            Err(e) if e.is_instance_of::<pyo3::exceptions::PyValueError>(py) => {
                return Err(errors::not_rectangular(argument, expected_shape, e, py))
            }
            Err(e) => return Err(e),
        },
    };
    let kind = array.dtype().kind() as char;
    if !kinds.contains(kind) {
        let name = array.dtype().str()?.to_string();
        return Err(errors::wrong_dtype(argument, expected_shape, wanted, &name));
    }
    Ok(array)
}

/// What the engine gets from the caller's points.
pub struct EngineInput {
    /// The working copy.
    pub set: tingrow::PointSet,
}

/// Copies the points (and z, when `with_z` and the array has three columns) into the engine's
/// working arrays. Errors of the core (non-finite values, spread) come back as `Err(Ok(_))`,
/// Python errors as `Err(Err(_))`.
pub fn engine_input(
    points: &PointsArray<'_>,
    with_z: bool,
) -> PyResult<Result<EngineInput, tingrow::Error>> {
    let want_z = with_z && points.columns == 3;
    macro_rules! try_native {
        ($($t:ty),*) => {
            $(
                if let Ok(a) = points.array.cast::<PyArray2<$t>>() {
                    if readable_in_place(a) {
                        return read_points(a, points.n, want_z);
                    }
                }
            )*
        };
    }
    try_native!(f64, f32, i64, i32, i16, i8, u64, u32, u16, u8);
    // float16, byte-swapped, unaligned or oddly strided arrays: one conversion first.
    let converted = as_float64(&points.array)?;
    read_points(&converted, points.n, want_z)
}

/// The array as a native, aligned float64 array (no copy when it already is one).
pub fn as_float64<'py>(array: &Bound<'py, PyUntypedArray>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if let Ok(a) = array.cast::<PyArray2<f64>>() {
        if readable_in_place(a) {
            return Ok(a.clone());
        }
    }
    let py = array.py();
    let f64_type = py.import("numpy")?.getattr("float64")?;
    let converted = array.call_method1("astype", (f64_type,))?;
    Ok(converted.cast_into::<PyArray2<f64>>()?)
}

/// The array as a native int64 array (no copy when it already is one).
pub fn as_int64<'py>(array: &Bound<'py, PyUntypedArray>) -> PyResult<Bound<'py, PyArray2<i64>>> {
    if let Ok(a) = array.cast::<PyArray2<i64>>() {
        if readable_in_place(a) {
            return Ok(a.clone());
        }
    }
    let py = array.py();
    let i64_type = py.import("numpy")?.getattr("int64")?;
    let converted = array.call_method1("astype", (i64_type,))?;
    Ok(converted.cast_into::<PyArray2<i64>>()?)
}

/// True if the array can be viewed as an `ndarray` view: aligned, with strides that are whole
/// multiples of the element size (NumPy allows neither to fail, rust-numpy needs both).
fn readable_in_place<T: Element>(a: &Bound<'_, PyArray2<T>>) -> bool {
    let size = std::mem::size_of::<T>() as isize;
    let aligned = (a.data() as usize) % std::mem::align_of::<T>() == 0;
    aligned && a.strides().iter().all(|s| s % size == 0)
}

trait ToF64: Copy {
    fn to_f64(self) -> f64;
}

macro_rules! impl_to_f64 {
    ($($t:ty),*) => { $( impl ToF64 for $t { #[inline] fn to_f64(self) -> f64 { self as f64 } } )* };
}
impl_to_f64!(f64, f32, i64, i32, i16, i8, u64, u32, u16, u8);

fn read_points<T: Element + ToF64>(
    a: &Bound<'_, PyArray2<T>>,
    n: usize,
    want_z: bool,
) -> PyResult<Result<EngineInput, tingrow::Error>> {
    let readonly = a.try_readonly()?;
    let view = readonly.as_array();
    let set =
        match tingrow::PointSet::from_fn(n, |i| [view[[i, 0]].to_f64(), view[[i, 1]].to_f64()]) {
            Ok(s) => s,
            Err(e) => return Ok(Err(e)),
        };
    let set = if want_z {
        let z: Vec<f64> = (0..n).map(|i| view[[i, 2]].to_f64()).collect();
        match set.with_z(z) {
            Ok(s) => s,
            Err(e) => return Ok(Err(e)),
        }
    } else {
        set
    };
    Ok(Ok(EngineInput { set }))
}

/// Plain copy of the x, y columns for the validator (no rescaling, NaN allowed: the validator
/// reports it).
pub fn xy_copy(points: &PointsArray<'_>) -> PyResult<Vec<[f64; 2]>> {
    let a = as_float64(&points.array)?;
    let readonly = a.try_readonly()?;
    let view = readonly.as_array();
    Ok((0..points.n)
        .map(|i| [view[[i, 0]], view[[i, 1]]])
        .collect())
}

/// The triangles argument of `check`: an (m, 3) array-like of integers, as `u32` triples.
pub fn triangles_copy(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u32; 3]>> {
    index_rows::<3>(obj, "triangles", "(m, 3)")
}

/// The constraints argument of `triangulate` and `check`: a (k, 2) array-like of integers
/// (point indices), as `u32` pairs.
pub fn constraints_copy(obj: &Bound<'_, PyAny>) -> PyResult<Vec<[u32; 2]>> {
    index_rows::<2>(obj, "constraints", "(k, 2)")
}

/// An (m, K) array-like of non-negative integers below 2^32 − 1, as rows.
fn index_rows<const K: usize>(
    obj: &Bound<'_, PyAny>,
    argument: &str,
    shape_text: &str,
) -> PyResult<Vec<[u32; K]>> {
    let array = numeric_array(obj, argument, shape_text, "integers", "iuf")?;
    let shape = array.shape().to_vec();
    // An empty list arrives as a 1-D float array: "no rows".
    if shape == [0] {
        return Ok(Vec::new());
    }
    if array.dtype().kind() == b'f' {
        let name = array.dtype().str()?.to_string();
        return Err(errors::wrong_dtype(argument, shape_text, "integers", &name));
    }
    if shape.len() != 2 || shape[1] != K {
        return Err(errors::wrong_shape(argument, shape_text, &shape));
    }
    let a = as_int64(&array)?;
    let readonly = a.try_readonly()?;
    let view = readonly.as_array();
    let mut out = Vec::with_capacity(shape[0]);
    for (row, t) in view.outer_iter().enumerate() {
        let mut r = [0u32; K];
        for k in 0..K {
            let v = t[k];
            if !(0..u32::MAX as i64).contains(&v) {
                return Err(errors::bad_index_in(argument, row, k, v));
            }
            r[k] = v as u32;
        }
        out.push(r);
    }
    Ok(out)
}

/// `tingrow._core._points_array`: the validated array (no copy when `obj` already is a NumPy
/// array of a numeric dtype), for the Python layer's own use.
#[pyfunction]
#[pyo3(name = "_points_array", signature = (obj, argument = "points"))]
pub fn points_array_py<'py>(
    obj: &Bound<'py, PyAny>,
    argument: &str,
) -> PyResult<Bound<'py, PyUntypedArray>> {
    Ok(points_array(obj, argument)?.array)
}

/// `u32` ids as `int32`, in place (`u32::MAX`, the sentinel [`tingrow::NONE`], becomes −1).
/// Callers guarantee every other value is below 2^31. The one conversion of output ids for
/// NumPy (triangulation arrays, the Voronoi dual, hulls).
pub fn ids_to_i32(v: Vec<u32>) -> Vec<i32> {
    // Same size and alignment: the standard library reuses the allocation.
    v.into_iter().map(|x| x as i32).collect()
}

/// `u32` ids as a NumPy `int32` array (see [`ids_to_i32`]).
pub fn ids_array(py: Python<'_>, v: Vec<u32>) -> Bound<'_, numpy::PyArray1<i32>> {
    use numpy::IntoPyArray;
    ndarray::Array1::from_vec(ids_to_i32(v)).into_pyarray(py)
}
