"""The documentation is tested: docstring examples run, stubs match the native module, the
installed package is typed."""

from __future__ import annotations

import ast
import doctest
import importlib.resources
import inspect
import pathlib

import pytest

import tingrow
import tingrow._core
import tingrow._scipy

PACKAGE = pathlib.Path(tingrow.__file__).parent
STUB = PACKAGE / "_core.pyi"


def stub_docstrings():
    """(qualified name, docstring) of every documented item in the installed _core.pyi."""
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    found = [("_core", ast.get_docstring(tree))]

    def walk(node, prefix):
        for child in node.body:
            if isinstance(child, (ast.FunctionDef, ast.ClassDef)):
                found.append((prefix + child.name, ast.get_docstring(child)))
                if isinstance(child, ast.ClassDef):
                    walk(child, prefix + child.name + ".")

    walk(tree, "")
    return found


def run_examples(name, text):
    parser = doctest.DocTestParser()
    test = parser.get_doctest(text, {}, name, str(STUB), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    runner.run(test)
    return runner.summarize(verbose=False), len(test.examples)


def test_the_stub_and_py_typed_are_installed():
    assert STUB.is_file()
    assert (PACKAGE / "py.typed").is_file()
    assert importlib.resources.files("tingrow").joinpath("py.typed").is_file()


STUB_ITEMS = [(name, text) for name, text in stub_docstrings() if text and ">>>" in text]


@pytest.mark.parametrize(("name", "text"), STUB_ITEMS, ids=[n for n, _ in STUB_ITEMS])
def test_stub_examples(name, text):
    result, count = run_examples(name, text)
    assert count > 0
    assert result.failed == 0, f"{result.failed} of {count} examples in {name} failed"


def test_enough_of_the_api_has_examples():
    documented = {name for name, _ in STUB_ITEMS}
    for required in ("triangulate", "check", "Triangulation", "CancelToken", "TriangulationError", "NonFiniteError"):
        assert required in documented


@pytest.mark.parametrize("module", [tingrow, tingrow._scipy], ids=lambda m: m.__name__)
def test_module_docstring_examples(module):
    finder = doctest.DocTestFinder()
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = [t for t in finder.find(module) if t.examples]
    assert tests
    for t in tests:
        runner.run(t)
    assert runner.summarize(verbose=False).failed == 0


def stub_tree():
    return ast.parse(STUB.read_text(encoding="utf-8"))


def test_every_stub_name_exists_and_every_public_name_has_a_stub():
    tree = stub_tree()
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            stubbed.add(node.target.id)
    native = {n for n in dir(tingrow._core) if not n.startswith("__") or n == "__version__"}
    assert stubbed == native


def test_stub_signatures_match_the_native_functions():
    tree = stub_tree()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            native = inspect.signature(getattr(tingrow._core, node.name))
            args = node.args
            stub_params = [a.arg for a in args.posonlyargs + args.args] + (
                [args.vararg.arg] if args.vararg else []
            ) + [a.arg for a in args.kwonlyargs]
            assert list(native.parameters) == stub_params, node.name
            kwonly = [p.name for p in native.parameters.values() if p.kind is p.KEYWORD_ONLY]
            assert kwonly == [a.arg for a in args.kwonlyargs], node.name
            stub_defaults = [ast.literal_eval(d) for d in args.defaults + [d for d in args.kw_defaults if d]]
            native_defaults = [p.default for p in native.parameters.values() if p.default is not p.empty]
            assert stub_defaults == native_defaults, node.name


def test_stub_class_members_exist():
    tree = stub_tree()
    for node in tree.body:
        if not isinstance(node, ast.ClassDef):
            continue
        cls = getattr(tingrow._core, node.name)
        for member in node.body:
            if isinstance(member, ast.FunctionDef) and member.name != "__init__":
                assert hasattr(cls, member.name), f"{node.name}.{member.name}"
            elif isinstance(member, ast.AnnAssign) and isinstance(member.target, ast.Name):
                if issubclass(cls, BaseException):
                    continue  # exception fields are instance attributes set when raised
                if cls is tingrow._core.Stats:
                    continue  # made from the core's record per instance: test_stats_schema.py
                assert hasattr(cls, member.target.id), f"{node.name}.{member.target.id}"


def test_public_names():
    assert set(tingrow.__all__) <= set(dir(tingrow))
    assert tingrow.Delaunay is tingrow._scipy.Delaunay
    for name in tingrow.__all__:
        assert getattr(tingrow, name) is not None
    for name in ("TriangulationError", "NonFiniteError", "CancelledError", "Triangulation", "CancelToken"):
        assert getattr(tingrow, name).__module__ == "tingrow"
    for error in (
        tingrow.NonFiniteError,
        tingrow.TooFewPointsError,
        tingrow.AllCollinearError,
        tingrow.TooManyPointsError,
        tingrow.CoordinateSpreadError,
        tingrow.MissingZError,
        tingrow.LengthMismatchError,
        tingrow.TriangleLimitError,
        tingrow.InternalError,
        tingrow.CancelledError,
        tingrow.ThreadPoolError,
        tingrow.ConstraintOutOfRangeError,
        tingrow.ZeroLengthConstraintError,
        tingrow.ConstraintsCrossError,
    ):
        assert issubclass(error, tingrow.TriangulationError) and issubclass(error, ValueError)


def test_readme_examples(monkeypatch):
    readme = pathlib.Path(__file__).resolve().parents[1] / "README.md"
    assert readme.is_file()
    monkeypatch.chdir(readme.parents[1])  # the examples use paths relative to the repository
    result = doctest.testfile(
        str(readme),
        module_relative=False,
        optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE,
        verbose=False,
    )
    assert result.attempted > 20
    assert result.failed == 0
