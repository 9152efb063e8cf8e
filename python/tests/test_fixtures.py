"""The shared fixtures of data/ (see data/README.md for where they come from and the counts)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import assert_valid, data_file

import tingrow

# name: (points, exact duplicates, hull points, triangles), from data/README.md
FIXTURES = {
    "delaunator_fixtures/ukraine.csv": (874, 7, 21, 1711),
    "delaunator_fixtures/robustness1.csv": (79, 0, 15, 141),
    "delaunator_fixtures/issue13.csv": (17, 0, 17, 15),
    "delaunator_fixtures/issue43.csv": (5, 0, 3, 5),
    "lidar_delft_small/small_xyz.csv": (39233, 1, 32, 78430),
}


def load(name):
    return np.loadtxt(data_file(name), delimiter=",", skiprows=1)


@pytest.mark.parametrize("name", list(FIXTURES))
def test_fixture_counts(name):
    points, duplicates, hull, triangles = FIXTURES[name]
    data = load(name)
    assert len(data) == points
    tri = tingrow.triangulate(data)
    assert_valid(data, tri.triangles)
    assert tri.stats.duplicates == duplicates
    assert len(tri.hull) == hull
    assert len(tri.triangles) == triangles


@pytest.mark.parametrize("scale", [1e-9, 1e-2, 1.0, 1e2, 1e9])
def test_robustness1_at_delaunators_scales(scale):
    data = load("delaunator_fixtures/robustness1.csv") * scale
    tri = tingrow.triangulate(data)
    assert_valid(data, tri.triangles)
    # Decimal scaling rounds the coordinates, so collinear hull points may stop being collinear.
    assert len(tri.triangles) == 2 * 79 - len(tri.hull) - 2
    if scale == 1.0:
        assert len(tri.triangles) == 141


def test_delaunators_small_orientation_example_is_counter_clockwise_here():
    tri = tingrow.triangulate([[5, 5], [7, 5], [7, 6]])
    assert tri.triangles.tolist()[0] in ([0, 1, 2], [1, 2, 0], [2, 0, 1])
