//! `tingrow._core`: the native module of the `tingrow` Python package.
//!
//! A thin binding over the core crate: it owns the conversion of Python inputs into the
//! engine's working arrays ([`points`]), the release of the GIL around every engine run, the
//! handing of the engine's output to NumPy without copies ([`triangulation`]), progress and
//! cancellation ([`control`]), point files through the shared Rust readers ([`read`]) and the
//! one error mapping ([`errors`]). It never does geometry
//! itself: every geometric decision is the core's. The Python package (`python/tingrow/`)
//! re-exports this module and adds the scipy drop-in (`tingrow.Delaunay`).

use pyo3::prelude::*;

mod check;
mod control;
mod errors;
mod interp;
mod points;
mod read;
mod spatial;
mod stats;
mod stream;
mod triangulation;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(triangulation::triangulate, m)?)?;
    m.add_function(wrap_pyfunction!(check::check, m)?)?;
    m.add_function(wrap_pyfunction!(points::points_array_py, m)?)?;
    m.add_function(wrap_pyfunction!(triangulation::rebuild_triangulation, m)?)?;
    m.add_function(wrap_pyfunction!(stats::rebuild_stats, m)?)?;
    m.add_class::<triangulation::Triangulation>()?;
    m.add_class::<stats::Stats>()?;
    m.add_function(wrap_pyfunction!(stats::stats_schema, m)?)?;
    m.add_class::<check::CheckReport>()?;
    m.add_class::<check::Problem>()?;
    m.add_function(wrap_pyfunction!(read::read_points, m)?)?;
    m.add_function(wrap_pyfunction!(interp::locate, m)?)?;
    m.add_function(wrap_pyfunction!(interp::interpolate, m)?)?;
    m.add_function(wrap_pyfunction!(interp::rasterize, m)?)?;
    m.add_function(wrap_pyfunction!(interp::write_mesh, m)?)?;
    m.add_class::<read::PointCloud>()?;
    m.add_class::<control::CancelToken>()?;
    m.add_function(wrap_pyfunction!(spatial::voronoi, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::voronoi_triangulation, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::id_lists, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::convex_hull, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::orient, m)?)?;
    m.add_function(wrap_pyfunction!(spatial::furthest_site, m)?)?;
    m.add_function(wrap_pyfunction!(stream::plan, m)?)?;
    m.add_function(wrap_pyfunction!(stream::bucket, m)?)?;
    m.add_function(wrap_pyfunction!(stream::merge, m)?)?;
    m.add_function(wrap_pyfunction!(stream::tile, m)?)?;
    m.add_function(wrap_pyfunction!(stream::finish, m)?)?;
    m.add_function(wrap_pyfunction!(stream::remove, m)?)?;
    m.add_function(wrap_pyfunction!(stream::gather, m)?)?;
    errors::register(m)?;
    Ok(())
}
