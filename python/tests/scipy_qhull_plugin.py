"""pytest plugin that runs scipy's own ``scipy/spatial/tests/test_qhull.py`` against tingrow.

Loaded by ``test_scipy_qhull.py`` (``python -m pytest -p scipy_qhull_plugin <scipy's file>``)
in a separate pytest process, or by hand (``python/scripts/scipy-qhull-tests.sh``). It

* replaces ``scipy.spatial.Delaunay``, ``Voronoi`` and ``ConvexHull`` and their
  ``scipy.spatial._qhull`` names by tingrow's before the test file is imported, and makes the
  original classes raise if anything still calls them, so every result is tingrow's;
* skips what is not 2-D (tingrow is a 2-D library) or not one of the replaced classes, each
  with its reason;
* marks the excluded tests (``EXCLUDED``) as strict xfail: if one starts passing, the run
  fails, so the list stays true. Their reasons are in python/README.md ("scipy's own tests"),
  and ``test_scipy_qhull.py`` shows for each that tingrow's answer is a correct one.
"""

from __future__ import annotations

import re

import pytest
import scipy.spatial
import scipy.spatial._qhull

import tingrow

REPLACED = ("Delaunay", "Voronoi", "ConvexHull")

# Tests that assert something of Qhull itself rather than of the diagram: Qhull's order (on
# cocircular input, and in three more places), the Qhull-only joggle option, Qhull's merging of
# nearly degenerate input, Qhull's count of near-degenerate triangles.
EXCLUDED = {
    "TestUtilities::test_find_simplex": "asserts Qhull's simplices, in Qhull's order, for the "
    "4 cocircular corners of a square (either diagonal is Delaunay)",
    "TestUtilities::test_convex_hull": "asserts Qhull's order of the hull edges of the same "
    "square",
    "TestDelaunay::test_2d_square": "asserts Qhull's simplices and neighbours, in Qhull's order, "
    "for the same square",
    "TestDelaunay::test_joggle": "uses option QJ (joggle), a Qhull-only option tingrow refuses: "
    "tingrow keeps every distinct point without it",
    "TestDelaunay::test_incremental[some-points-chunk-1]": "uses option QJ (joggle)",
    "TestDelaunay::test_incremental[some-points-chunk-4]": "uses option QJ (joggle)",
    "TestDelaunay::test_incremental[some-points-chunk-16]": "uses option QJ (joggle)",
    "TestVoronoi::test_incremental[some-points-chunk-1]": "uses option QJ (joggle)",
    "TestVoronoi::test_incremental[some-points-chunk-4]": "uses option QJ (joggle)",
    "TestVoronoi::test_incremental[some-points-chunk-16]": "uses option QJ (joggle)",
    "TestVoronoi::test_simple": "asserts Qhull's order of the vertices and of each region's "
    "vertex list for a 3 x 3 grid (cocircular): Qhull lists some regions clockwise and some "
    "counter-clockwise",
    "TestConvexHull::test_good2d[False]": "asserts Qhull's order of the hull edges of a square "
    "(cocircular corners): good marks the same edge, at another index",
    "TestConvexHull::test_good2d[True]": "as test_good2d[False]",
    "TestVoronoi::test_ridges[pathological-2]": "nearly degenerate input that Qhull merges: the "
    "exact diagram has a vertex at y = -4.5e15 (circumcentre of a Delaunay sliver), where the "
    "test's floating-point KDTree check cannot tell the sites apart",
    "TestVoronoi::test_incremental[pathological-2-chunk-1]": "the exact diagram has two "
    "vertices 1e-16 apart (Qhull merges them); the test's np.allclose vertex matching maps both "
    "to one",
    "TestVoronoi::test_incremental[pathological-2-chunk-4]": "as chunk-1",
    "TestVoronoi::test_incremental[pathological-2-chunk-16]": "as chunk-1",
    "TestUtilities::test_degenerate_barycentric_transforms": "asserts Qhull's count of "
    "near-degenerate triangles (< 23): the exact, valid triangulation of this set of nearly "
    "collinear runs has 31; Qhull's has 22 but is not a valid triangulation",
}

# Not 2-D, or not a replaced class: skipped, with the reason.
ND = re.compile(r"random-[3-8]d")
SKIPPED = {
    "Test_Qhull::test_swapping": "tests scipy's internal _Qhull object, which tingrow does not "
    "replace",
    "TestUtilities::test_volume_area": "3-D",
    "TestUtilities::test_random_volume_area": "3-D",
    "TestUtilities::test_incremental_volume_area_random_input": "3-D",
    "TestUtilities::test_more_barycentric_transforms": "loops over 2-D to 5-D grids "
    "(test_scipy_qhull.py runs its 2-D part)",
    "TestDelaunay::test_nd_simplex": "loops over 2-D to 7-D simplices",
    "TestConvexHull::test_volume_area": "3-D",
}


def _key(item):
    cls = item.cls.__name__ + "::" if item.cls is not None else ""
    return cls + item.name


def pytest_configure(config):
    for marker in ("slow", "fail_slow(seconds)", "thread_unsafe", "xslow", "timeout(seconds)"):
        config.addinivalue_line("markers", f"{marker}: a marker of scipy's test suite")

    def forbidden(name):
        def init(self, *args, **kwargs):
            raise AssertionError(f"scipy.spatial.{name} (Qhull) was called")

        return init

    for name in REPLACED:
        original = getattr(scipy.spatial._qhull, name)
        original.__init__ = forbidden(name)
        ours = getattr(tingrow, name)
        setattr(scipy.spatial, name, ours)
        setattr(scipy.spatial._qhull, name, ours)


def pytest_collection_modifyitems(config, items):
    for item in items:
        key = _key(item)
        if key.startswith("Test_HalfspaceIntersection::"):
            item.add_marker(pytest.mark.skip(reason="HalfspaceIntersection: not replaced"))
        elif key in SKIPPED:
            item.add_marker(pytest.mark.skip(reason=SKIPPED[key]))
        elif (
            ND.search(item.name)
            or key.startswith("TestConvexHull::test_good3d")
            or key.startswith("TestVoronoi::test_point_region_structure[3-")
        ):
            item.add_marker(pytest.mark.skip(reason="N-D input"))
        elif key in EXCLUDED:
            item.add_marker(pytest.mark.xfail(reason=EXCLUDED[key], strict=True))
