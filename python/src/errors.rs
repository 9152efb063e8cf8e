//! The one place where Rust errors become Python exceptions.
//!
//! Every `tingrow::Error` becomes an instance of a subclass of `tingrow.TriangulationError`
//! (itself a `ValueError`) named after [`tingrow::Error::kind`], with the core's message and
//! the variant's fields as attributes (`kind` always; `index`, `distinct`, `count`, `max`,
//! `bits`, `points`, `z`, `limit`, `constraint`, `a`, `b`, `first`, `second` where the variant
//! has them; for `internal`, `algorithm`,
//! `invariant` and the invariant's fields). Wrong shapes and dtypes of
//! arguments are reported here too, as `ValueError` / `TypeError` naming the expected shape.
//! No other module builds an exception.

use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    tingrow,
    TriangulationError,
    PyValueError,
    "A triangulation could not be made. `kind` is the core's error kind (for example \
     \"all-collinear\"); the subclasses are named after the kinds."
);
create_exception!(
    tingrow,
    NonFiniteError,
    TriangulationError,
    "A coordinate is NaN or infinite; `index` is the offending point's row in the input."
);
create_exception!(
    tingrow,
    TooFewPointsError,
    TriangulationError,
    "Fewer than three distinct points; `distinct` says how many there are."
);
create_exception!(
    tingrow,
    AllCollinearError,
    TriangulationError,
    "All distinct points lie on one line, so no triangle exists; `distinct` says how many."
);
create_exception!(
    tingrow,
    TooManyPointsError,
    TriangulationError,
    "More points than 32-bit half-edge ids can address; `count` and `max` say how many."
);
create_exception!(
    tingrow,
    CoordinateSpreadError,
    TriangulationError,
    "The coordinates span more binary orders of magnitude (`bits`) than the exact predicates \
     support (`max`)."
);
create_exception!(
    tingrow,
    MissingZError,
    TriangulationError,
    "duplicates=\"highest\" or \"lowest\" needs z: pass an (n, 3) array."
);
create_exception!(
    tingrow,
    LengthMismatchError,
    TriangulationError,
    "The z values do not match the points in number (`points`, `z`)."
);
create_exception!(
    tingrow,
    TriangleLimitError,
    TriangulationError,
    "An algorithm would make more triangles (`limit`) than any triangulation of the points has."
);
create_exception!(
    tingrow,
    InternalError,
    TriangulationError,
    "An algorithm found one of its own invariants broken: a bug in tingrow, not in the input \
     (no wrong mesh is returned). `algorithm` names the algorithm, `invariant` the broken \
     invariant (\"edge-used-twice\", \"point-missing\", ...), with its fields (`a`, `b`, \
     `point`, `made`, `expected`, `problems`). Please report it with the input."
);
create_exception!(
    tingrow,
    CancelledError,
    TriangulationError,
    "The run was cancelled by a CancelToken or by a progress callback that returned False."
);
create_exception!(
    tingrow,
    ThreadPoolError,
    TriangulationError,
    "The worker threads of a multi-core run (`threads`, the number asked for) could not be \
     started: the system refused them. Nothing about the input; fewer threads may work."
);

create_exception!(
    tingrow,
    ConstraintOutOfRangeError,
    TriangulationError,
    "A constraint names a point that does not exist: row `constraint` of the constraints gives \
     `index`, but there are `points` points."
);
create_exception!(
    tingrow,
    ZeroLengthConstraintError,
    TriangulationError,
    "A constraint's two ends are one point (`a` == `b`, or exact duplicates merged into one \
     vertex); `constraint` is its row."
);
create_exception!(
    tingrow,
    ConstraintsCrossError,
    TriangulationError,
    "Two constraints cross at a point that is not an input point; `first` and `second` are \
     their (a, b) index pairs."
);

create_exception!(
    tingrow,
    ReadError,
    PyOSError,
    "A point file could not be read. `kind` is the reader's error kind (\"parse\", \"corrupt\", \
     \"truncated\", \"unsupported\", \"non-finite\", ...), `path` the file, `location` the \
     place in it (\"line 12\", \"point 40\") or None, `line` the line number for text files."
);

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TriangulationError", py.get_type::<TriangulationError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("TooFewPointsError", py.get_type::<TooFewPointsError>())?;
    m.add("AllCollinearError", py.get_type::<AllCollinearError>())?;
    m.add("TooManyPointsError", py.get_type::<TooManyPointsError>())?;
    m.add(
        "CoordinateSpreadError",
        py.get_type::<CoordinateSpreadError>(),
    )?;
    m.add("MissingZError", py.get_type::<MissingZError>())?;
    m.add("LengthMismatchError", py.get_type::<LengthMismatchError>())?;
    m.add("TriangleLimitError", py.get_type::<TriangleLimitError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add("CancelledError", py.get_type::<CancelledError>())?;
    m.add("ThreadPoolError", py.get_type::<ThreadPoolError>())?;
    m.add(
        "ConstraintOutOfRangeError",
        py.get_type::<ConstraintOutOfRangeError>(),
    )?;
    m.add(
        "ZeroLengthConstraintError",
        py.get_type::<ZeroLengthConstraintError>(),
    )?;
    m.add(
        "ConstraintsCrossError",
        py.get_type::<ConstraintsCrossError>(),
    )?;
    m.add("ReadError", py.get_type::<ReadError>())?;
    Ok(())
}

/// The Python exception for a core error.
pub fn triangulation_error(py: Python<'_>, error: &tingrow::Error) -> PyErr {
    use tingrow::Error as E;
    let message = error.to_string();
    let (err, fields): (PyErr, Vec<(&str, usize)>) = match *error {
        E::NonFinite { index } => (NonFiniteError::new_err(message), vec![("index", index)]),
        E::TooFewPoints { distinct } => (
            TooFewPointsError::new_err(message),
            vec![("distinct", distinct)],
        ),
        E::AllCollinear { distinct } => (
            AllCollinearError::new_err(message),
            vec![("distinct", distinct)],
        ),
        E::TooManyPoints { count, max } => (
            TooManyPointsError::new_err(message),
            vec![("count", count), ("max", max)],
        ),
        E::CoordinateSpread { bits, max } => (
            CoordinateSpreadError::new_err(message),
            vec![("bits", bits as usize), ("max", max as usize)],
        ),
        E::MissingZ => (
            MissingZError::new_err(format!(
                "{message} (pass an (n, 3) array whose third column is z)"
            )),
            vec![],
        ),
        E::LengthMismatch { points, z } => (
            LengthMismatchError::new_err(message),
            vec![("points", points), ("z", z)],
        ),
        E::TriangleLimit { limit } => {
            (TriangleLimitError::new_err(message), vec![("limit", limit)])
        }
        E::Cancelled => (CancelledError::new_err(message), vec![]),
        E::ThreadPool { threads } => (
            ThreadPoolError::new_err(message),
            vec![("threads", threads)],
        ),
        E::Internal { invariant, .. } => (InternalError::new_err(message), invariant.fields()),
        E::ConstraintOutOfRange {
            constraint,
            index,
            points,
        } => (
            ConstraintOutOfRangeError::new_err(message),
            vec![
                ("constraint", constraint),
                ("index", index as usize),
                ("points", points),
            ],
        ),
        E::ZeroLengthConstraint { constraint, a, b } => (
            ZeroLengthConstraintError::new_err(message),
            vec![
                ("constraint", constraint),
                ("a", a as usize),
                ("b", b as usize),
            ],
        ),
        E::ConstraintsCross { .. } => (ConstraintsCrossError::new_err(message), vec![]),
        // A kind added to the core later still arrives as the family's base class.
        _ => (TriangulationError::new_err(message), vec![]),
    };
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail short of memory errors; if
    // it does, the exception still carries the message.
    let _ = value.setattr("kind", error.kind());
    if let E::Internal {
        algorithm,
        invariant,
    } = error
    {
        let _ = value.setattr("algorithm", algorithm.name());
        let _ = value.setattr("invariant", invariant.name());
    }
    for (name, v) in fields {
        let _ = value.setattr(name, v);
    }
    if let E::ConstraintsCross { first, second } = *error {
        let _ = value.setattr("first", (first[0], first[1]));
        let _ = value.setattr("second", (second[0], second[1]));
    }
    err
}

/// The Python exception for a reader error: `FileNotFoundError` for a missing file,
/// `CancelledError` for a cancelled read, `ReadError` (an `OSError`) for everything else.
pub fn read_error(py: Python<'_>, error: &tingrow_io::IoError) -> PyErr {
    use tingrow_io::{IoErrorKind, Location};
    let message = error.to_string();
    let path = error.path().to_string_lossy().to_string();
    let err = match error.kind() {
        // The standard form: errno, text and filename ("[Errno 2] no such file: 'a.laz'").
        IoErrorKind::NotFound => {
            PyFileNotFoundError::new_err((2, error.message().to_string(), path.clone()))
        }
        IoErrorKind::Cancelled => CancelledError::new_err(message),
        _ => ReadError::new_err(message),
    };
    let value = err.value(py);
    let _ = value.setattr("kind", error.kind().name());
    let _ = value.setattr("path", path);
    let _ = value.setattr("location", error.location().map(|l| l.to_string()));
    let line = match error.location() {
        Some(Location::Line(n)) => Some(n),
        _ => None,
    };
    let _ = value.setattr("line", line);
    err
}

/// `TypeError` for a callback argument that cannot be called.
pub fn not_callable(argument: &str, value: &Bound<'_, PyAny>) -> PyResult<PyErr> {
    Ok(PyTypeError::new_err(format!(
        "{argument} must be a callable taking (done, total), got {}",
        value.get_type().name()?
    )))
}

/// `ValueError` for an option whose value is not one of the allowed names.
pub fn unknown_name(option: &str, error: &tingrow::UnknownName) -> PyErr {
    PyValueError::new_err(format!(
        "{option}: unknown value '{}' (expected one of: {})",
        error.given,
        error.allowed.join(", ")
    ))
}

/// `ValueError` for an argument of the wrong shape.
pub fn wrong_shape(argument: &str, expected: &str, shape: &[usize]) -> PyErr {
    PyValueError::new_err(format!(
        "{argument} must be an array of shape {expected}, got shape {}",
        shape_text(shape)
    ))
}

/// `ValueError` for an array-like that NumPy cannot turn into a rectangular array.
pub fn not_rectangular(argument: &str, expected: &str, cause: PyErr, py: Python<'_>) -> PyErr {
    let err = PyValueError::new_err(format!(
        "{argument} must be an array-like of shape {expected}: {}",
        cause.value(py)
    ));
    err.set_cause(py, Some(cause));
    err
}

/// `TypeError` for an argument whose element type is wrong.
pub fn wrong_dtype(argument: &str, expected: &str, wanted: &str, dtype: &str) -> PyErr {
    PyTypeError::new_err(format!(
        "{argument} must be an array of shape {expected} of {wanted}, got dtype {dtype}"
    ))
}

/// `ValueError` for masked arrays, whose mask would silently be ignored.
pub fn masked(argument: &str) -> PyErr {
    PyValueError::new_err(format!(
        "{argument} cannot be a masked array (the mask would be ignored); pass the unmasked rows"
    ))
}

/// `ValueError` for a triangle index that cannot be a point index at all.
pub fn bad_index(row: usize, column: usize, value: i64) -> PyErr {
    bad_index_in("triangles", row, column, value)
}

/// `ValueError` for an entry of an index array (`argument`) that is not a point index.
pub fn bad_index_in(argument: &str, row: usize, column: usize, value: i64) -> PyErr {
    PyValueError::new_err(format!(
        "{argument}[{row}, {column}] = {value} is not a point index (indices are 0 .. 2**32 - 2)"
    ))
}

/// `ValueError` for a bad scalar argument.
pub fn bad_argument(message: String) -> PyErr {
    PyValueError::new_err(message)
}

fn shape_text(shape: &[usize]) -> String {
    match shape {
        [] => "()".to_string(),
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}
