"""``Stats`` has one definition, the core's (``tingrow::Stats``, its record in
``crates/tingrow/src/stats.rs``): the attributes, ``as_dict()``, pickling and the stub
``_core.pyi`` must all agree with the core's schema (``_core._stats_schema()``)."""

from __future__ import annotations

import ast
import pickle
import re
from pathlib import Path

import pytest
from conftest import uniform

import tingrow
from tingrow import _core

STUB = Path(__file__).resolve().parents[1] / "tingrow" / "_core.pyi"
SCHEMA = _core._stats_schema()
# Above the multi-core engine's threshold (100,000 points), so `parallel` is reported.
MANY = 101_000


def stub_fields() -> list[tuple[str, str, str]]:
    """(name, annotation, docstring) of every annotated field of ``class Stats`` in the stub."""
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    (cls,) = [n for n in tree.body if isinstance(n, ast.ClassDef) and n.name == "Stats"]
    fields = []
    for k, node in enumerate(cls.body):
        if isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            doc = cls.body[k + 1] if k + 1 < len(cls.body) else None
            text = doc.value.value if isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant) else ""
            fields.append((node.target.id, ast.unparse(node.annotation), text))
    return fields


def kind(value: object) -> str:
    """The stub's annotation for a schema value."""
    if isinstance(value, dict):
        return "dict"
    return {str: "str", int: "int", float: "float"}[type(value)]


def test_the_stub_declares_the_schema_fields_in_order_with_their_kinds():
    fields = stub_fields()
    assert [name for name, _, _ in fields] == list(SCHEMA)
    for name, annotation, doc in fields:
        want = kind(SCHEMA[name])
        assert annotation.startswith(want), f"{name}: stub says {annotation}, core has {want}"
        if want == "dict":
            # The docstring names every key of the nested group, and no other.
            named = set(re.findall(r"``(\w+)``", doc)) - {"None"}
            assert named == set(SCHEMA[name]), f"{name}: stub names {sorted(named)}"


@pytest.mark.parametrize("threads", [1, 2])
def test_attributes_and_dict_have_the_schema_fields(threads):
    points = uniform(MANY if threads > 1 else 2000, seed=3)
    stats = tingrow.triangulate(points, threads=threads).stats
    assert (stats.parallel is None) == (threads == 1)
    d = stats.as_dict()
    assert list(d) == list(SCHEMA)
    for name, want in SCHEMA.items():
        got = d[name]
        assert getattr(stats, name) == got
        if isinstance(want, dict):
            if (name == "parallel" and threads == 1) or name == "constraints":
                assert got is None
                continue
            assert list(got) == list(want), name
            for key, v in want.items():
                assert kind(got[key]) == kind(v) or (kind(v) == "float" and kind(got[key]) == "int"), (name, key)
        else:
            assert kind(got) == kind(want), name
    assert d["input_points"] == len(points)
    assert set(dir(stats)) >= set(SCHEMA)
    with pytest.raises(AttributeError):
        stats.no_such_field  # noqa: B018


def test_pickle_and_dict_round_trip_through_the_core():
    stats = tingrow.triangulate(uniform(MANY, seed=4), threads=2).stats
    again = pickle.loads(pickle.dumps(stats))
    assert again.as_dict() == stats.as_dict()
    assert _core._rebuild_stats(stats.as_dict()).as_dict() == stats.as_dict()
    broken = stats.as_dict()
    del broken["parallel"]["tiles"]
    with pytest.raises(ValueError, match="parallel.tiles"):
        _core._rebuild_stats(broken)



def test_the_constraints_group_has_the_schema_keys():
    pts = [[0, 0], [2, 0], [2, 2], [0, 2], [3, 1]]
    stats = tingrow.triangulate(pts, constraints=[[0, 2], [1, 3]], crossings="split").stats
    c = stats.constraints
    assert list(c) == list(SCHEMA["constraints"])
    assert (c["segments"], c["crossings"], c["added_vertices"], c["pieces"]) == (2, 1, 1, 4)
    assert c["constrained_edges"] == 4
    assert stats.as_dict()["constraints"] == c
