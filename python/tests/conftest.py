"""Shared fixtures of the Python suite.

* No other triangulation library runs during the suite unless a test asks for a reference
  explicitly: scipy's Qhull classes (Delaunay, ConvexHull, Voronoi, HalfspaceIntersection),
  matplotlib's own Qhull and the ``triangle`` and ``startinpy`` packages all raise. So any
  result tingrow gives in a test was computed by tingrow.
* ``reference_delaunay(points)`` runs the real ``scipy.spatial.Delaunay`` for comparisons,
  ``reference("Voronoi", points, ...)`` any of scipy's Qhull classes.
* ``assert_valid`` runs the exact validator on every triangulation a test makes.
"""

from __future__ import annotations

import contextlib
import pathlib
import sys

import numpy as np
import pytest
import scipy.spatial
import scipy.spatial._qhull

import tingrow

REPO = pathlib.Path(__file__).resolve().parents[2]
DATA = REPO / "data"


class ForbiddenLibraryCall(AssertionError):
    """A triangulation library other than tingrow was called during the suite."""


_QHULL_CLASSES = ("Delaunay", "ConvexHull", "Voronoi", "HalfspaceIntersection")
_ORIGINAL_INIT = {name: getattr(scipy.spatial._qhull, name).__init__ for name in _QHULL_CLASSES}
_reference_depth = 0


def _forbidden(name):
    def init(self, *args, **kwargs):
        if _reference_depth > 0:
            return _ORIGINAL_INIT[name](self, *args, **kwargs)
        raise ForbiddenLibraryCall(f"scipy.spatial.{name} (Qhull) was called during the suite")

    return init


def _forbidden_function(what):
    def call(*args, **kwargs):
        raise ForbiddenLibraryCall(f"{what} was called during the suite")

    return call


@pytest.fixture(scope="session", autouse=True)
def no_other_triangulator():
    """Makes every other triangulation library raise for the whole session."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib._qhull

    patches = contextlib.ExitStack()
    mp = pytest.MonkeyPatch()
    patches.callback(mp.undo)
    for name in _QHULL_CLASSES:
        mp.setattr(getattr(scipy.spatial._qhull, name), "__init__", _forbidden(name))
    mp.setattr(matplotlib._qhull, "delaunay", _forbidden_function("matplotlib's Qhull"))
    for module in ("triangle", "startinpy"):
        mp.setitem(sys.modules, module, None)  # `import triangle` raises ImportError
    with patches:
        yield


@contextlib.contextmanager
def _scipy_allowed():
    global _reference_depth
    _reference_depth += 1
    try:
        yield
    finally:
        _reference_depth -= 1


def reference_delaunay(points):
    """The real scipy.spatial.Delaunay of `points` (Qhull), for comparisons only."""
    with _scipy_allowed():
        return scipy.spatial.Delaunay(points)


def reference(name, *args, **kwargs):
    """The real scipy.spatial class `name` (Qhull) on these arguments, for comparisons only."""
    with _scipy_allowed():
        return getattr(scipy.spatial._qhull, name)(*args, **kwargs)


def triangle_set(simplices):
    """The triangles as a set of sorted vertex triples (orientation and order ignored)."""
    return {tuple(sorted(map(int, t))) for t in np.asarray(simplices)}


def assert_valid(points, triangles):
    """The exact validator must accept the triangulation."""
    report = tingrow.check(points, triangles)
    assert report.is_valid(), str(report)
    return report


def data_file(relative):
    """A fixture file; a missing fixture fails the test (never skips)."""
    path = DATA / relative
    assert path.is_file(), f"missing fixture {path} (see data/README.md)"
    return path


def uniform(n, seed=0):
    return np.random.default_rng(seed).random((n, 2))


@contextlib.contextmanager
def reference_startinpy():
    """The real startinpy module, for comparisons only (it is blocked for the rest of the
    session, like every other triangulator)."""
    blocked = sys.modules.pop("startinpy", None)
    try:
        import startinpy

        yield startinpy
    finally:
        sys.modules["startinpy"] = blocked


@contextlib.contextmanager
def reference_triangle():
    """The real ``triangle`` module (Shewchuk's Triangle), for comparisons only (blocked for
    the rest of the session, like every other triangulator)."""
    blocked = sys.modules.pop("triangle", None)
    try:
        import triangle

        yield triangle
    finally:
        sys.modules["triangle"] = blocked
