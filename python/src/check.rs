//! `tingrow.check`: the core's exact validator, and its report as Python objects.
//!
//! The validator shares no code with the engines (see the core's `check` module); this module
//! only copies the arrays, runs it without the GIL and exposes the verdict.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::points;

/// One thing wrong with a mesh.
#[pyclass(frozen, get_all, module = "tingrow")]
pub struct Problem {
    /// Kebab-case name, e.g. "not-delaunay", "clockwise", "missing-point".
    kind: String,
    /// One-line description naming the triangles or points involved.
    message: String,
    /// The numbers the message names, e.g. {"triangle": 4, "neighbour": 9}.
    data: Py<PyDict>,
}

#[pymethods]
impl Problem {
    fn __repr__(&self) -> String {
        format!("Problem(kind='{}', message='{}')", self.kind, self.message)
    }

    fn __str__(&self) -> String {
        self.message.clone()
    }
}

/// The validator's verdict on a mesh.
#[pyclass(frozen, get_all, module = "tingrow")]
pub struct CheckReport {
    /// Triangles in the mesh.
    triangles: usize,
    /// Distinct point locations.
    distinct_points: usize,
    /// Hull points (collinear boundary points included).
    hull_points: usize,
    /// Interior edges tested for the empty-circle property.
    interior_edges: usize,
    /// The first problems found (at most 100).
    problems: Vec<Py<Problem>>,
    /// How many problems there are in all.
    problem_count: usize,
    text: String,
}

#[pymethods]
impl CheckReport {
    /// True if the mesh is a Delaunay triangulation of the points.
    fn is_valid(&self) -> bool {
        self.problem_count == 0
    }

    fn __str__(&self) -> String {
        self.text.clone()
    }

    fn __repr__(&self) -> String {
        format!(
            "CheckReport(valid={}, triangles={}, distinct_points={}, hull_points={}, problem_count={})",
            if self.problem_count == 0 { "True" } else { "False" },
            self.triangles,
            self.distinct_points,
            self.hull_points,
            self.problem_count
        )
    }
}

fn problem(py: Python<'_>, p: &tingrow::Problem) -> PyResult<Problem> {
    use tingrow::Problem as P;
    let (kind, data): (&str, Vec<(&str, u64)>) = match *p {
        P::IndexOutOfRange { triangle, index } => (
            "index-out-of-range",
            vec![("triangle", triangle as u64), ("index", index as u64)],
        ),
        P::NonFinitePoint { index } => ("non-finite-point", vec![("index", index as u64)]),
        P::Clockwise { triangle } => ("clockwise", vec![("triangle", triangle as u64)]),
        P::Degenerate { triangle } => ("degenerate", vec![("triangle", triangle as u64)]),
        P::RepeatedEdge { from, to } => (
            "repeated-edge",
            vec![("from", from as u64), ("to", to as u64)],
        ),
        P::SharedLocation { first, second } => (
            "shared-location",
            vec![("first", first as u64), ("second", second as u64)],
        ),
        P::MissingPoint { index } => ("missing-point", vec![("index", index as u64)]),
        P::NotHullEdge { from, to } => (
            "not-hull-edge",
            vec![("from", from as u64), ("to", to as u64)],
        ),
        P::MissingHullEdge { from, to } => (
            "missing-hull-edge",
            vec![("from", from as u64), ("to", to as u64)],
        ),
        P::TriangleCount { expected, found } => (
            "triangle-count",
            vec![("expected", expected as u64), ("found", found as u64)],
        ),
        P::NotDelaunay {
            triangle,
            neighbour,
        } => (
            "not-delaunay",
            vec![
                ("triangle", triangle as u64),
                ("neighbour", neighbour as u64),
            ],
        ),
        P::ConstraintOutOfRange { constraint, index } => (
            "constraint-out-of-range",
            vec![("constraint", constraint as u64), ("index", index as u64)],
        ),
        P::ZeroLengthConstraint { constraint } => (
            "zero-length-constraint",
            vec![("constraint", constraint as u64)],
        ),
        P::ConstraintNotCovered { constraint, at } => (
            "constraint-not-covered",
            vec![("constraint", constraint as u64), ("at", at as u64)],
        ),
        _ => ("other", vec![]),
    };
    let dict = PyDict::new(py);
    for (k, v) in data {
        dict.set_item(k, v)?;
    }
    Ok(Problem {
        kind: kind.to_string(),
        message: p.to_string(),
        data: dict.unbind(),
    })
}

/// Validates `triangles` ((m, 3) integer indices) as the Delaunay triangulation of `points`
/// ((n, 2) or (n, 3)), exactly: orientation, overlap, coverage of every distinct point, the
/// convex hull and the empty-circle property of every interior edge. Returns a `CheckReport`;
/// `report.is_valid()` says whether it passed, `report.problems` what is wrong. With
/// `constraints` ((k, 2) point indices) it validates the constrained Delaunay triangulation.
#[pyfunction]
#[pyo3(signature = (points, triangles, constraints = None))]
pub fn check(
    py: Python<'_>,
    points: &Bound<'_, PyAny>,
    triangles: &Bound<'_, PyAny>,
    constraints: Option<Bound<'_, PyAny>>,
) -> PyResult<CheckReport> {
    let input = points::points_array(points, "points")?;
    let xy = points::xy_copy(&input)?;
    let tris = points::triangles_copy(triangles)?;
    let segments = constraints
        .map(|c| points::constraints_copy(&c))
        .transpose()?;
    let report = py.detach(|| match &segments {
        Some(segs) => tingrow::check_constrained(&xy, &tris, segs),
        None => tingrow::check(&xy, &tris),
    });
    let problems = report
        .problems
        .iter()
        .map(|p| problem(py, p).and_then(|p| Py::new(py, p)))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(CheckReport {
        triangles: report.triangles,
        distinct_points: report.distinct_points,
        hull_points: report.hull_points,
        interior_edges: report.interior_edges,
        problems,
        problem_count: report.problem_count,
        text: report.to_string(),
    })
}
