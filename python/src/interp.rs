//! Point location, interpolation and rasterising over a triangulation, and writing it as a
//! mesh file: `Triangulation.locate`, `.interpolate`, `.write` and `tingrow.rasterize`'s core.
//!
//! Every function copies what it needs into the core's layout while the GIL is held (points
//! as `f64` pairs, triangles and half-edges as `u32`), releases the GIL for the work, and
//! hands the result to NumPy without another copy. Geometry is the core's
//! (`tingrow::Locator`, `tingrow::Interpolator`, `tingrow::RasterGrid`).

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::errors;
use crate::points;

/// The points of a triangulation as the core reads them, and z when there is a third column.
pub struct Vertices {
    pub xy: Vec<[f64; 2]>,
    pub z: Option<Vec<f64>>,
}

pub fn vertices(points: &Bound<'_, PyAny>) -> PyResult<Vertices> {
    let input = points::points_array(points, "points")?;
    let a = points::as_float64(&input.array)?;
    let ro = a.try_readonly()?;
    let v = ro.as_array();
    let xy = (0..input.n).map(|i| [v[[i, 0]], v[[i, 1]]]).collect();
    let z = (input.columns == 3).then(|| (0..input.n).map(|i| v[[i, 2]]).collect());
    Ok(Vertices { xy, z })
}

/// Triangles ((m, 3) integers) and half-edges ((3m,) integers, −1 on the hull) as `u32`,
/// checked against the number of points.
pub fn mesh_arrays(
    triangles: &Bound<'_, PyAny>,
    halfedges: &Bound<'_, PyAny>,
    n: usize,
) -> PyResult<(Vec<u32>, Vec<u32>)> {
    let tris = points::numeric_array(triangles, "triangles", "(m, 3)", "integers", "iu")?;
    let tris = points::as_int64(&tris)?;
    let ro = tris.try_readonly()?;
    let t = ro.as_array();
    if t.ncols() != 3 {
        return Err(errors::wrong_shape("triangles", "(m, 3)", t.shape()));
    }
    let mut flat = Vec::with_capacity(t.len());
    for ((row, col), &v) in t.indexed_iter() {
        if v < 0 || v as u64 >= n as u64 {
            return Err(errors::bad_index(row, col, v));
        }
        flat.push(v as u32);
    }
    let half = halfedges.call_method1(
        "astype",
        (halfedges.py().import("numpy")?.getattr("int64")?,),
    )?;
    let half = half.cast_into::<PyArray1<i64>>()?;
    let ro = half.try_readonly()?;
    let h = ro.as_array();
    if h.len() != flat.len() {
        return Err(errors::bad_argument(format!(
            "halfedges has {} entries for {} triangles",
            h.len(),
            flat.len() / 3
        )));
    }
    let mut twins = Vec::with_capacity(h.len());
    for &e in h.iter() {
        twins.push(if e < 0 {
            tingrow::NONE
        } else if (e as u64) < flat.len() as u64 {
            e as u32
        } else {
            return Err(errors::bad_argument(format!(
                "halfedges names half-edge {e}, which does not exist"
            )));
        });
    }
    Ok((flat, twins))
}

/// Query points: an (k, 2) array-like of numbers.
pub fn queries(xy: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 2]>> {
    let a = points::numeric_array(xy, "xy", "(k, 2)", "numbers", "fiu")?;
    let shape = a.shape().to_vec();
    if shape.len() != 2 || shape[1] != 2 {
        return Err(errors::wrong_shape("xy", "(k, 2)", &shape));
    }
    let a = points::as_float64(&a)?;
    let ro = a.try_readonly()?;
    let v = ro.as_array();
    Ok((0..shape[0]).map(|i| [v[[i, 0]], v[[i, 1]]]).collect())
}

fn values_of(values: Option<&Bound<'_, PyAny>>, vertices: &mut Vertices) -> PyResult<Vec<f64>> {
    match values {
        None => vertices.z.take().ok_or_else(|| {
            errors::bad_argument(
                "the triangulation's points have no z (an (n, 2) array): pass values=, one per point"
                    .to_string(),
            )
        }),
        Some(v) => {
            let np = v.py().import("numpy")?;
            let arr = np.call_method1("asarray", (v, np.getattr("float64")?))?;
            let arr = arr.cast_into::<numpy::PyUntypedArray>()?;
            if arr.ndim() != 1 || arr.shape()[0] != vertices.xy.len() {
                return Err(errors::bad_argument(format!(
                    "values must have one number per point, shape ({},), got {:?}",
                    vertices.xy.len(),
                    arr.shape()
                )));
            }
            let arr = arr.cast_into::<PyArray1<f64>>()?;
            let ro = arr.try_readonly()?;
            Ok(ro.as_array().iter().copied().collect())
        }
    }
}

fn method_of(method: &str) -> PyResult<tingrow::Method> {
    method
        .parse()
        .map_err(|e| errors::unknown_name("method", &e))
}

fn threads_of(threads: i64) -> PyResult<usize> {
    if threads < 0 {
        return Err(errors::bad_argument(format!(
            "threads must be 0 (all cores) or more, got {threads}"
        )));
    }
    Ok(threads as usize)
}

#[pyfunction]
#[pyo3(name = "_locate")]
pub fn locate<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    halfedges: &Bound<'py, PyAny>,
    xy: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<i32>>> {
    let v = vertices(points)?;
    let (tris, twins) = mesh_arrays(triangles, halfedges, v.xy.len())?;
    let q = queries(xy)?;
    let out = py.detach(|| {
        let locator = tingrow::Locator::from_parts(&v.xy, &tris, &twins);
        locator.locate_many(&q)
    });
    Ok(out.into_pyarray(py))
}

#[pyfunction]
#[pyo3(name = "_interpolate", signature = (points, triangles, halfedges, xy, values, method, threads))]
#[allow(clippy::too_many_arguments)]
pub fn interpolate<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    halfedges: &Bound<'py, PyAny>,
    xy: &Bound<'py, PyAny>,
    values: Option<Bound<'py, PyAny>>,
    method: &str,
    threads: i64,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let method = method_of(method)?;
    let threads = threads_of(threads)?;
    let mut v = vertices(points)?;
    let (tris, twins) = mesh_arrays(triangles, halfedges, v.xy.len())?;
    let vals = values_of(values.as_ref(), &mut v)?;
    let q = queries(xy)?;
    let out = py.detach(|| {
        let locator = tingrow::Locator::from_parts(&v.xy, &tris, &twins);
        let interp = tingrow::Interpolator::new(locator, &vals).expect("lengths checked");
        interp.interpolate(&q, method, threads)
    });
    Ok(out.into_pyarray(py))
}

/// The raster of `tingrow.rasterize`: (values north-up (h, w) float64 with NaN for no data,
/// x_min, y_max, cell size).
#[pyfunction]
#[pyo3(name = "_rasterize", signature = (points, triangles, halfedges, values, resolution, bounds, method, max_edge, threads))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
pub fn rasterize<'py>(
    py: Python<'py>,
    points: &Bound<'py, PyAny>,
    triangles: &Bound<'py, PyAny>,
    halfedges: &Bound<'py, PyAny>,
    values: Option<Bound<'py, PyAny>>,
    resolution: f64,
    bounds: Option<[f64; 4]>,
    method: &str,
    max_edge: Option<f64>,
    threads: i64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, f64, f64, f64)> {
    let method = method_of(method)?;
    let threads = threads_of(threads)?;
    if let Some(l) = max_edge {
        if !(l.is_finite() && l > 0.0) {
            return Err(errors::bad_argument(format!(
                "max_edge must be a positive length, got {l}"
            )));
        }
    }
    let mut v = vertices(points)?;
    let (tris, twins) = mesh_arrays(triangles, halfedges, v.xy.len())?;
    let vals = values_of(values.as_ref(), &mut v)?;
    let mut data = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    for &t in &tris {
        let p = v.xy[t as usize];
        data = [
            data[0].min(p[0]),
            data[1].min(p[1]),
            data[2].max(p[0]),
            data[3].max(p[1]),
        ];
    }
    let grid = tingrow::RasterGrid::new(data, bounds, resolution)
        .map_err(|e| errors::bad_argument(e.to_string()))?;
    let (w, h) = (grid.width as usize, grid.height as usize);
    let out = py.detach(|| {
        let keep = max_edge.map(|l| tingrow::raster::max_edge_mask(&v.xy, &tris, l));
        let locator = tingrow::Locator::from_parts(&v.xy, &tris, &twins);
        let mut interp = tingrow::Interpolator::new(locator, &vals).expect("lengths checked");
        if let Some(k) = &keep {
            interp = interp.with_keep(k);
        }
        let mut out = vec![f64::NAN; w * h];
        // Row blocks keep the query buffer small.
        let block = (1 << 16) / w.max(1) + 1;
        for (i, chunk) in out.chunks_mut(block * w).enumerate() {
            grid.fill_rows(&interp, method, (i * block) as u32, threads, chunk);
        }
        out
    });
    let array = ndarray::Array2::from_shape_vec((h, w), out)
        .map_err(|e| pyo3::exceptions::PyRuntimeError::new_err(e.to_string()))?;
    Ok((
        array.into_pyarray(py),
        grid.x_min,
        grid.y_max,
        grid.cell_size,
    ))
}

/// `Triangulation.write(path)`: every mesh format tingrow-io writes, chosen by the extension
/// (or `format`). z is the third column of the points when there is one.
#[pyfunction]
#[pyo3(name = "_write_mesh", signature = (path, points, triangles, format = None, crs = None))]
pub fn write_mesh(
    py: Python<'_>,
    path: std::path::PathBuf,
    points: &Bound<'_, PyAny>,
    triangles: &Bound<'_, PyAny>,
    format: Option<&str>,
    crs: Option<&str>,
) -> PyResult<Vec<std::path::PathBuf>> {
    let v = vertices(points)?;
    let n = v.xy.len();
    let tris = points::numeric_array(triangles, "triangles", "(m, 3)", "integers", "iu")?;
    let tris = points::as_int64(&tris)?;
    let ro = tris.try_readonly()?;
    let t = ro.as_array();
    let mut flat = Vec::with_capacity(t.len());
    for ((row, col), &x) in t.indexed_iter() {
        if x < 0 || x as u64 >= n as u64 {
            return Err(errors::bad_index(row, col, x));
        }
        flat.push(x as u32);
    }
    drop(ro);
    let format = match format {
        None => None,
        Some(name) => Some(tingrow_io::MeshFormat::from_name(name).ok_or_else(|| {
            errors::bad_argument(format!(
                "unknown mesh format '{}' (expected ply, obj, off, geojson, triangle, csv or gpkg)",
                tingrow_io::shorten(name)
            ))
        })?),
    };
    if format.is_none() && tingrow_io::MeshFormat::from_path(&path).is_none() {
        return Err(errors::bad_argument(format!(
            "{}: unknown mesh extension (known: .ply .obj .off .geojson .node .csv .gpkg; or give format=)",
            path.display()
        )));
    }
    let crs = match crs {
        None => None,
        Some(s) => Some(parse_crs(s)?),
    };
    let result = py.detach(|| {
        let mesh = tingrow_io::MeshRef {
            xy: &v.xy,
            z: v.z.as_deref(),
            triangles: &flat,
            classification: None,
            intensity: None,
            crs: crs.as_ref(),
        };
        tingrow_io::write_mesh(&path, format, &mesh)
    });
    match result {
        Ok(written) => Ok(written.paths),
        Err(e) => Err(errors::read_error(py, &e)),
    }
}

/// `"EPSG:n"` (or a WKT string) as a CRS label.
fn parse_crs(s: &str) -> PyResult<tingrow_io::Crs> {
    if let Some(code) = s.strip_prefix("EPSG:").or_else(|| s.strip_prefix("epsg:")) {
        return code
            .parse::<u32>()
            .map(tingrow_io::Crs::from_epsg)
            .map_err(|_| {
                errors::bad_argument(format!(
                    "crs: '{}' is not EPSG:<number>",
                    tingrow_io::shorten(s)
                ))
            });
    }
    Ok(tingrow_io::Crs::from_wkt(s))
}
