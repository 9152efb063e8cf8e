"""Type stubs and documentation of the native module ``tingrow._core``.

Everything here is re-exported by ``tingrow``; import it from there. The examples are run by
the test suite (python/tests/test_docs.py).
"""

import os
from typing import Callable, Iterable, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

class TriangulationError(ValueError):
    """A triangulation could not be made.

    ``kind`` is the core's stable error name (for example ``"all-collinear"``); each kind has
    its own subclass, named after it. The message comes from the core and names the point or
    count involved.

    >>> import tingrow
    >>> try:
    ...     tingrow.triangulate([[0, 0], [1, 1], [2, 2]])
    ... except tingrow.TriangulationError as e:
    ...     print(type(e).__name__, e.kind, e.distinct)
    AllCollinearError all-collinear 3
    """

    kind: str

class NonFiniteError(TriangulationError):
    """A coordinate is NaN or infinite; ``index`` is the offending point's row.

    >>> import math, tingrow
    >>> try:
    ...     tingrow.triangulate([[0, 0], [1, 0], [0, 1], [math.nan, 2]])
    ... except tingrow.NonFiniteError as e:
    ...     print(e.index, "-", e)
    3 - point 3 has a coordinate that is NaN or infinite
    """

    index: int

class TooFewPointsError(TriangulationError):
    """Fewer than three distinct points; ``distinct`` says how many."""

    distinct: int

class AllCollinearError(TriangulationError):
    """All distinct points lie on one line (no triangle exists); ``distinct`` says how many."""

    distinct: int

class TooManyPointsError(TriangulationError):
    """More points (``count``) than 32-bit half-edge ids can address (``max``)."""

    count: int
    max: int

class CoordinateSpreadError(TriangulationError):
    """The coordinates span more binary orders of magnitude (``bits``) than one exact
    power-of-two rescale can bring into the predicates' safe range (``max``), for example
    1e-200 and 1e+200 in one set. Round the input or split it."""

    bits: int
    max: int

class MissingZError(TriangulationError):
    """``duplicates="highest"`` or ``"lowest"`` compares z: pass an (n, 3) array."""

class LengthMismatchError(TriangulationError):
    """The z values do not match the points in number."""

    points: int
    z: int

class TriangleLimitError(TriangulationError):
    """An algorithm would make more triangles (``limit``) than any triangulation of the
    points has (the paper's algorithms stop here instead of running away)."""

    limit: int

class InternalError(TriangulationError):
    """An algorithm found one of its own invariants broken: a bug in tingrow, not in the
    input. No wrong mesh is returned; please report it with the input. ``algorithm`` names
    the algorithm (``"paper-a"``, ...), ``invariant`` the broken invariant
    (``"too-few-triangles"``, ``"edge-used-twice"``, ``"point-missing"``, ``"start-edge"``,
    ``"no-third-point"``, ``"constraint-walk"``, ``"not-delaunay"``); the invariant's numbers are attributes too
    (``made`` and ``expected``, ``a`` and ``b``, ``point``, or ``problems``)."""

    algorithm: str
    invariant: str

class CancelledError(TriangulationError):
    """The run was cancelled by a :class:`CancelToken` or by a progress callback that
    returned ``False``. (Ctrl-C raises ``KeyboardInterrupt`` itself.)"""

class ThreadPoolError(TriangulationError):
    """The worker threads of a multi-core run could not be started: the system refused
    them (``threads`` is the number asked for). Nothing about the input; a run with fewer
    threads may succeed."""

    threads: int

class ConstraintOutOfRangeError(TriangulationError):
    """A constraint names a point that does not exist: row ``constraint`` of the
    constraints gives ``index``, but there are ``points`` points."""

    constraint: int
    index: int
    points: int

class ZeroLengthConstraintError(TriangulationError):
    """A constraint's two ends are one point: the same index twice, or two exact duplicates
    merged into one vertex. ``constraint`` is its row, ``a`` and ``b`` its ends."""

    constraint: int
    a: int
    b: int

class ConstraintsCrossError(TriangulationError):
    """Two constraints cross at a point that is not an input point (segments that meet at
    an input point are split there and are fine). ``first`` and ``second`` are their
    ``(a, b)`` index pairs, the earlier row first.

    >>> import tingrow
    >>> try:
    ...     tingrow.triangulate([[0, 0], [2, 0], [2, 2], [0, 2]], constraints=[[0, 2], [1, 3]])
    ... except tingrow.ConstraintsCrossError as e:
    ...     print(e.kind, e.first, e.second)
    constraints-cross (0, 2) (1, 3)
    """

    first: tuple[int, int]
    second: tuple[int, int]

class CancelToken:
    """Cancels the :func:`triangulate` calls it is passed to, from any thread.

    The engine looks at the token about every 65 536 triangles; a cancelled run raises
    :class:`CancelledError` and leaves nothing behind.

    >>> import numpy as np, threading, tingrow
    >>> token = tingrow.CancelToken()
    >>> def on_progress(done, total):
    ...     # cancel from another thread, as a GUI's "Stop" button would
    ...     stopper = threading.Thread(target=token.cancel)
    ...     stopper.start()
    ...     stopper.join()
    >>> points = np.random.default_rng(1).random((200_000, 2))
    >>> try:
    ...     tingrow.triangulate(points, progress=on_progress, cancel=token)
    ... except tingrow.CancelledError as e:
    ...     print("stopped:", e, token.cancelled)
    stopped: cancelled True
    """

    def __init__(self) -> None: ...
    def cancel(self) -> None:
        """Asks every run that uses this token to stop."""
    @property
    def cancelled(self) -> bool:
        """True once :meth:`cancel` was called."""

class Stats:
    """Counters and timings of one run (the Rust ``tingrow::Stats``).

    ``triangles``, ``pending_peak`` (the paper's k), ``points_evaluated`` and
    ``closed_points`` are the counters of the paper's experiment.
    """

    algorithm: str
    """The algorithm that ran: "growth", "paper-a", "paper-b" or "paper-c"."""
    made_by: str
    """The engine that made the triangles: "growth", "convex" (points in strictly convex position) or "second-engine" (growth passed its work budget)."""
    input_points: int
    """Points given, duplicates included."""
    vertices: int
    """Distinct points, i.e. vertices."""
    duplicates: int
    """Input points merged into another point with the same (x, y)."""
    hull_vertices: int
    """Hull vertices, collinear boundary points included."""
    triangles: int
    """Triangles made."""
    pending_peak: int
    """Longest pending-edge list during growth (the paper's k)."""
    points_evaluated: int
    """Candidate points examined by third-point searches."""
    cells_visited: int
    """Index cells scanned by third-point searches (0 for the paper's brute-force algorithms)."""
    cells_bounded: int
    """Index cells and blocks of cells whose boxes the best-first phase of third-point searches tested."""
    searches: int
    """Third-point searches made."""
    search_rounds: int
    """Search rounds (query boxes) over all searches."""
    closed_points: int
    """Points closed (and removed from the candidate set) during growth."""
    predicates: dict[str, int]
    """Predicate calls: ``orient``, ``orient_exact``, ``incircle``, ``incircle_exact``."""
    scale_exponent: int
    """Power of two the coordinates were multiplied by internally (0 for ordinary inputs)."""
    engine_bytes: int
    """Bytes of the index and engine structures at their peak (outside points and output)."""
    seconds: dict[str, float]
    """Wall-clock seconds per phase: ``index``, ``hull``, ``growth``, ``output``."""
    parallel: dict[str, float] | None
    """How the multi-core engine split the work (``None`` with one thread): ``threads``,
    ``tiles``, ``tile_triangles`` and ``final_pass_triangles`` (the triangles each path made),
    ``loaded_points`` (over all tiles, halos included), ``tile_triangles_made``,
    ``tile_seconds``, ``stitch_seconds``, ``final_pass_seconds``, and the tiles' thread-seconds
    summed over tiles: ``tile_prep_seconds`` (loading points, own index and hull),
    ``tile_growth_seconds``, ``tile_keep_seconds`` (choosing final triangles),
    ``tile_merge_seconds`` (handing finished tiles over)."""
    constraints: dict[str, float] | None
    """What inserting the constraint segments did (``None`` without constraint segments):
    ``segments`` (given), ``crossings`` (crossing pairs split with ``crossings="split"``),
    ``added_vertices`` (new vertices at crossings), ``pieces`` (segments after splitting, the
    rows of ``Triangulation.segments``), ``constrained_edges`` (in the result),
    ``edges_crossed`` (Delaunay edges the segments crossed), ``triangles_remade``
    (re-triangulated) and ``seconds``."""
    def exact_share(self) -> float:
        """Share of predicate calls that needed the exact stage."""
    def as_dict(self) -> dict[str, object]:
        """All counters as a plain dict, in the order above (nested dicts for the groups)."""

class Triangulation:
    """A Delaunay triangulation, in the indices of the input array.

    Made by :func:`triangulate`. Every index array is ``int32`` (``halfedges`` becomes
    ``int64`` only above 2**31 half-edges, about 357 million points); -1 is the hull
    sentinel. Orientation is counter-clockwise with y up.

    >>> import tingrow
    >>> tri = tingrow.triangulate([[0, 0], [4, 0], [0, 3], [4, 3], [2, 1]])
    >>> tri.triangles
    array([[0, 1, 4],
           [4, 1, 3],
           [0, 4, 2],
           [2, 4, 3]], dtype=int32)
    >>> tri.neighbors  # neighbours[t, k] is across the edge opposite vertex k
    array([[ 1,  2, -1],
           [-1,  3,  0],
           [ 3, -1,  0],
           [ 1, -1,  2]], dtype=int32)
    >>> tri.hull
    array([0, 1, 3, 2], dtype=int32)
    """

    @property
    def points(self) -> npt.NDArray[np.generic]:
        """The (n, 2) or (n, 3) input as given (the caller's array itself when it was a NumPy
        array of a numeric dtype; ``numpy.asarray`` of it otherwise)."""
    @property
    def triangles(self) -> npt.NDArray[np.int32]:
        """(m, 3) int32: the vertices of each triangle, counter-clockwise, as indices into
        ``points``. Merged duplicates never appear (see ``vertex_of``)."""
    @property
    def halfedges(self) -> npt.NDArray[np.int32]:
        """(3m,) int32: half-edge ``e`` belongs to triangle ``e // 3`` and runs from
        ``triangles.flat[e]`` to the next vertex of that triangle (counter-clockwise);
        ``halfedges[e]`` is the opposite half-edge in the neighbouring triangle, or -1 on
        the hull (Delaunator's layout, but counter-clockwise)."""
    @property
    def neighbors(self) -> npt.NDArray[np.int32]:
        """(m, 3) int32: ``neighbors[t, k]`` is the triangle across the edge opposite vertex
        ``k`` of triangle ``t``, or -1 on the hull (scipy's convention). Computed on first
        use."""
    @property
    def hull(self) -> npt.NDArray[np.int32]:
        """(h,) int32: the convex hull's vertices, counter-clockwise, collinear boundary
        points included."""
    @property
    def vertex_of(self) -> npt.NDArray[np.int32]:
        """(n,) int32: ``vertex_of[i]`` is the input index of the point that represents
        input point ``i`` (``i`` itself unless ``i`` was an exact duplicate).

        >>> import tingrow
        >>> tri = tingrow.triangulate([[0, 0], [1, 0], [0, 1], [1, 0]])
        >>> tri.vertex_of
        array([0, 1, 2, 1], dtype=int32)
        """
    @property
    def constrained(self) -> npt.NDArray[np.bool_]:
        """(3m,) bool: ``constrained[e]`` is true if half-edge ``e`` is (part of) one of the
        ``constraints`` given to :func:`triangulate`, on both sides of the edge; all false
        without constraints.

        >>> import tingrow
        >>> pts = [[0, 0], [2, 0], [2, 2], [0, 2], [0.9, 0.9]]
        >>> tri = tingrow.triangulate(pts, constraints=[[1, 3]])
        >>> int(tri.constrained.sum())  # the edge 1-3, both half-edges
        2
        """
    @property
    def segments(self) -> npt.NDArray[np.int32]:
        """(k, 2) int32: the constraint segments the triangulation contains, as rows of
        ``points``: the ``constraints`` given, or with ``crossings="split"`` the pieces they
        were split into at their crossings; (0, 2) without constraints."""
    @property
    def added_points(self) -> npt.NDArray[np.float64]:
        """(m, 2) float64: the vertices added where constraints cross (``crossings="split"``;
        (0, 2) otherwise). They are also rows ``n .. n + m`` of ``points`` (which is then a
        float64 copy of the input with them appended; a z column holds their z, interpolated
        along the two crossing segments), and ``vertex_of`` has ``n + m`` entries.

        >>> import tingrow
        >>> tri = tingrow.triangulate([[0, 0], [2, 0], [2, 2], [0, 2]],
        ...                           constraints=[[0, 2], [1, 3]], crossings="split")
        >>> tri.added_points
        array([[1., 1.]])
        >>> tri.points.shape, tri.segments.shape
        ((5, 2), (4, 2))
        >>> tingrow.check(tri.points, tri.triangles, constraints=tri.segments).is_valid()
        True
        """
    @property
    def stats(self) -> Stats:
        """Counters and timings of the run."""
    def to_matplotlib(self) -> object:
        """The same triangles as a ``matplotlib.tri.Triangulation`` (needs matplotlib).

        >>> import tingrow
        >>> tri = tingrow.triangulate([[0, 0], [4, 0], [0, 3], [4, 3], [2, 1]])
        >>> mtri = tri.to_matplotlib()
        >>> type(mtri).__name__, mtri.triangles.shape
        ('Triangulation', (4, 3))
        """
    def locate(self, xy: npt.ArrayLike) -> npt.NDArray[np.int32]:
        """A triangle containing each query point of the (k, 2) array ``xy``: int32 row
        indices into ``triangles``, -1 outside the convex hull (or for NaN). Decided by
        exact orientation tests; a point on an edge shared by two triangles gets either.

        >>> import tingrow
        >>> tri = tingrow.triangulate([[0, 0], [4, 0], [0, 3], [4, 3], [2, 1]])
        >>> tri.locate([[2.0, 0.5], [3.9, 2.9], [9.0, 9.0]])
        array([ 0,  1, -1], dtype=int32)
        """
    def interpolate(
        self,
        xy: npt.ArrayLike,
        values: Optional[npt.ArrayLike] = None,
        method: str = "linear",
        threads: int = 1,
    ) -> npt.NDArray[np.float64]:
        """Values interpolated at each query point of the (k, 2) array ``xy`` (float64, NaN
        outside the convex hull). ``values`` (one per input point) default to the points'
        z column (ValueError for (n, 2) points without ``values``). ``method``:

        * ``"linear"``: barycentric in the containing triangle;
        * ``"natural"``: Sibson's natural-neighbour interpolation; the neighbours (the
          Bowyer–Watson cavity) by exact incircle tests, the Voronoi areas in float64;
        * ``"nearest"``: the nearest vertex's value, distances compared exactly, exact ties
          to the smallest input index.

        ``threads`` splits the queries (0 = all cores); results do not depend on it. The GIL
        is released.

        >>> import tingrow
        >>> tri = tingrow.triangulate([[0, 0, 1], [4, 0, 5], [0, 4, 9], [4, 4, 13]])
        >>> tri.interpolate([[1.0, 1.0], [2.0, 3.0], [5.0, 0.0]])
        array([ 4.,  9., nan])
        >>> tri.interpolate([[1.0, 1.0]], method="natural"), tri.interpolate([[1.0, 1.2]], method="nearest")
        (array([4.]), array([1.]))
        """
    def write(
        self, path: Union[str, os.PathLike[str]], *, format: Optional[str] = None, crs: Optional[str] = None
    ) -> list[os.PathLike[str]]:
        """Writes the mesh in any format ``tingrow triangulate`` writes, chosen by the
        extension or ``format``: ``ply``, ``obj``, ``off``, ``geojson``, ``triangle``
        (``.node``/``.ele``), ``csv``, ``gpkg`` (layer ``tin``). z is the points' third column when they have one;
        ``crs`` (``"EPSG:n"`` or WKT) is stored where the format can hold it. Written to a
        temporary file and renamed when complete; returns the paths written.

        >>> import os, tempfile, tingrow
        >>> tri = tingrow.triangulate([[0, 0, 1], [4, 0, 5], [0, 4, 9]])
        >>> path = os.path.join(tempfile.mkdtemp(), "tin.ply")
        >>> [os.path.basename(p) for p in tri.write(path)]
        ['tin.ply']
        """

def triangulate(
    points: npt.ArrayLike,
    *,
    algorithm: str = "growth",
    duplicates: str = "first",
    threads: int = 1,
    progress: Optional[Callable[[int, int], object]] = None,
    cancel: Optional[CancelToken] = None,
    constraints: Optional[npt.ArrayLike] = None,
    crossings: str = "error",
) -> Triangulation:
    """The Delaunay triangulation of the x, y columns of ``points``, computed exactly.

    Parameters
    ----------
    points
        An (n, 2) or (n, 3) array-like of numbers: float64, float32, any integer dtype, any
        order or strides, read-only arrays, lists. A third column (z) is carried, not used
        for triangulating, except by the ``"highest"``/``"lowest"`` duplicate policies.
    algorithm
        ``"growth"`` (the production engine) or the paper's ``"paper-a"``, ``"paper-b"``,
        ``"paper-c"`` (same triangles, slowly; for its experiment).
    duplicates
        Which of several points with identical (x, y) represents them: ``"first"``,
        ``"last"``, ``"highest"`` or ``"lowest"`` z (the last two need an (n, 3) array).
    threads
        Threads for the production engine: 1 (the default) or more, 0 for all cores. The
        triangles are the same for any count (their order may differ). With several threads
        the progress callback is called from each worker with that worker's own counts.
    progress
        Called as ``progress(done, total)`` about every 65 536 triangles, holding the GIL;
        returning ``False`` cancels (:class:`CancelledError`); an exception it raises stops
        the run and is re-raised.
    cancel
        A :class:`CancelToken`; cancelling it stops the run with :class:`CancelledError`.
    constraints
        A (k, 2) integer array-like of point indices: segments (breaklines) the result must
        contain. The result is then the *constrained* Delaunay triangulation: every segment
        is a union of edges (a segment through input points is split at them; see
        ``Triangulation.constrained``) and every other edge is locally Delaunay under the
        same tie-break, so it is unique, the same for any input order and thread count.
        An end that is an exact duplicate resolves to its representative. Raises
        :class:`ConstraintsCrossError` for segments that cross away from input points,
        :class:`ConstraintOutOfRangeError`, :class:`ZeroLengthConstraintError`.

        >>> import tingrow
        >>> pts = [[0, 0], [2, 0], [2, 2], [0, 2], [0.9, 0.9]]
        >>> tri = tingrow.triangulate(pts, constraints=[[1, 3]])
        >>> tingrow.check(pts, tri.triangles, constraints=[[1, 3]]).is_valid()
        True
        >>> tingrow.check(pts, tri.triangles).is_valid()  # not Delaunay without the constraint
        False

    crossings
        What constraints that cross away from input points do: ``"error"`` (the default)
        raises :class:`ConstraintsCrossError`; ``"split"`` splits both at their crossing,
        each coordinate rounded to the nearest float64 (the one place coordinates are
        constructed), added as a new vertex — or an input point at exactly those coordinates,
        reused. See ``Triangulation.added_points`` and ``Triangulation.segments``.
        Overlapping collinear constraints are merged in both modes.

    Returns
    -------
    Triangulation
        Triangles counter-clockwise, in the indices of ``points``.

    Raises
    ------
    TriangulationError
        A subclass named after the core's error kind (:class:`NonFiniteError` with
        ``index``, :class:`AllCollinearError`, :class:`TooFewPointsError`, ...).
    ValueError, TypeError
        ``points`` is not an (n, 2) or (n, 3) array-like of numbers, or an option is unknown.
    KeyboardInterrupt
        Ctrl-C during the run (checked by the engine about every 65 536 triangles).

    Notes
    -----
    The call reads ``points`` once, while it holds the GIL, into the engine's own working
    arrays (16 bytes a point, 24 with z for the z policies); no other copy is made (lists
    and exotic dtypes such as float16 are first turned into an array by NumPy). It then
    releases the GIL, so several threads can triangulate at once. The output arrays are
    the engine's own buffers, handed to NumPy without copying.

    Examples
    --------
    >>> import numpy as np, tingrow
    >>> points = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [4.0, 3.0], [2.0, 1.0]])
    >>> tri = tingrow.triangulate(points)
    >>> tri.triangles.tolist()
    [[0, 1, 4], [4, 1, 3], [0, 4, 2], [2, 4, 3]]

    A 4 x 4 integer grid (every square is cocircular) has exactly 2(V - 1) - H triangles:

    >>> grid = np.array([(x, y) for x in range(4) for y in range(4)], dtype=np.int32)
    >>> tri = tingrow.triangulate(grid)
    >>> len(tri.triangles), tingrow.check(grid, tri.triangles).is_valid()
    (18, True)

    Duplicates are merged; with z, the highest point can represent them:

    >>> xyz = [[0, 0, 1.0], [1, 0, 2.0], [0, 1, 3.0], [1, 0, 9.0]]
    >>> tingrow.triangulate(xyz, duplicates="highest").vertex_of.tolist()
    [0, 3, 2, 3]
    """

def check(
    points: npt.ArrayLike,
    triangles: npt.ArrayLike,
    constraints: Optional[npt.ArrayLike] = None,
) -> CheckReport:
    """Validates ``triangles`` as the Delaunay triangulation of ``points``, exactly.

    A mesh passes if and only if every triangle is strictly counter-clockwise, no directed
    edge repeats, every distinct point is used exactly once, the boundary is the convex hull
    (collinear hull points included), the triangle count is ``2V - H - 2`` and every interior
    edge is locally Delaunay by exact incircle. Exact duplicates in ``points`` are allowed
    (one of each set must be used). The validator shares no code with the engines.

    Parameters
    ----------
    points
        An (n, 2) or (n, 3) array-like of numbers (a third column is ignored).
    triangles
        An (m, 3) array-like of integer indices into ``points``.
    constraints
        A (k, 2) array-like of point indices: validate the *constrained* Delaunay
        triangulation instead. Every constraint must be a union of mesh edges, and every
        interior edge that is not part of one must be locally Delaunay (exact incircle, ties
        broken by the engines' symbolic perturbation, so the CDT is unique). Problems of
        kind "constraint-not-covered", "constraint-out-of-range", "zero-length-constraint".

    >>> import tingrow
    >>> points = [[0, 0], [1, 0], [0, 1], [1, 1]]
    >>> tingrow.check(points, [[0, 1, 2], [2, 1, 3]]).is_valid()
    True
    >>> report = tingrow.check(points, [[0, 2, 1], [2, 1, 3]])
    >>> report.is_valid(), report.problems[0].kind, str(report.problems[0])
    (False, 'clockwise', 'triangle 0 is clockwise')
    """

class Problem:
    """One thing wrong with a mesh, as found by :func:`check`."""

    kind: str
    """Kebab-case name: "index-out-of-range", "non-finite-point", "clockwise", "degenerate",
    "repeated-edge", "shared-location", "missing-point", "not-hull-edge",
    "missing-hull-edge", "triangle-count" or "not-delaunay"."""
    message: str
    """One line naming the triangles or points involved."""
    data: dict[str, int]
    """The numbers the message names, e.g. ``{"triangle": 4, "neighbour": 9}``."""

class CheckReport:
    """The validator's verdict on a mesh; ``str(report)`` is a readable summary."""

    triangles: int
    """Triangles in the mesh."""
    distinct_points: int
    """Distinct point locations."""
    hull_points: int
    """Hull points (collinear boundary points included)."""
    interior_edges: int
    """Interior edges tested for the empty-circle property."""
    problems: list[Problem]
    """The first problems found (at most 100)."""
    problem_count: int
    """How many problems there are in all."""
    def is_valid(self) -> bool:
        """True if the mesh is a Delaunay triangulation of the points."""

class ReadError(OSError):
    """A point file could not be read (a missing file raises ``FileNotFoundError`` instead).

    ``kind`` is the reader's error kind: "parse", "corrupt", "truncated", "unsupported",
    "non-finite", "unknown-format", "invalid-option", "mixed-inputs" (several files that do not
    go together) or "io". ``path`` is the file,
    ``location`` the place in it ("line 3", "point 40") or None, ``line`` the 1-based line
    of a text file or None. The message is one line: ``FILE: [PLACE: ]what is wrong``.

    >>> import pathlib, tempfile, tingrow
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "bad.csv"
    >>> _ = path.write_text("x,y,z\\n0,0,1\\n1,oops,2\\n")
    >>> try:
    ...     tingrow.read_points(path)
    ... except tingrow.ReadError as e:
    ...     print(e.kind, e.line)
    parse 3
    """

    kind: str
    path: str
    location: Optional[str]
    line: Optional[int]

class PointCloud:
    """Points read by :func:`read_points`: columns of equal length, in file order.

    Coordinates are float64 in the file's units (LAS: ``X * scale + offset``).
    """

    @property
    def xy(self) -> npt.NDArray[np.float64]:
        """(n, 2) float64: x, y."""
    @property
    def z(self) -> npt.NDArray[np.float64]:
        """(n,) float64: z (zeros when the file has none, see ``has_z``)."""
    @property
    def xyz(self) -> npt.NDArray[np.float64]:
        """(n, 3) float64: x, y, z in one array, ready for :func:`triangulate` (a new array on
        each access)."""
    @property
    def has_z(self) -> bool:
        """False when the file has no z (two-column text, PLY without ``z``)."""
    @property
    def classification(self) -> Optional[npt.NDArray[np.uint8]]:
        """(n,) uint8 classification codes (LAS, or a ``classification`` column), or None."""
    @property
    def intensity(self) -> Optional[npt.NDArray[np.uint16]]:
        """(n,) uint16 intensities (LAS, or an ``intensity`` column), or None."""
    @property
    def crs(self) -> Optional[dict[str, object]]:
        """The coordinate reference system the file names, as ``{"epsg", "horizontal_epsg",
        "name", "wkt"}``, or None. A label only: coordinates are never transformed."""
    @property
    def source(self) -> dict[str, object]:
        """Facts about the file: ``format``, ``points_in_file``, ``filtered_out``,
        ``las_version``, ``las_point_format``, ``skipped_lines``."""
    def __len__(self) -> int: ...

def read_points(
    path: Union[str, os.PathLike[str], Sequence[Union[str, os.PathLike[str]]]],
    *,
    classes: Optional[Iterable[Union[int, str]]] = None,
    format: Optional[str] = None,
    delimiter: Optional[str] = None,
    header: Optional[bool] = None,
    columns: Optional[Sequence[Union[int, str]]] = None,
    check_header: bool = True,
    progress: Optional[Callable[[int, int], object]] = None,
    cancel: Optional[CancelToken] = None,
) -> PointCloud:
    """Reads point files with tingrow's Rust readers (the ones the ``tingrow`` CLI uses).

    Formats: LAS and LAZ 1.0-1.4 (point formats 0-10, LASzip), delimited text (CSV, TXT,
    XYZ, PTS: delimiter and header detected) and PLY (ASCII and binary). The format comes
    from ``format`` or the extension. The columns are handed to NumPy without copies; the
    read runs without the GIL.

    Parameters
    ----------
    path
        The file, or a list (or tuple) of files: read in that order, points concatenated
        in that order, as the CLI reads several INPUTs. A folder stands for its
        ``.las``/``.laz`` files sorted by name, a pattern such as ``"tiles/*.laz"`` for the
        files it matches sorted by name. A file without a CRS takes the
        others'; two different CRSs, or files with and without z, raise ``ReadError`` of
        kind "mixed-inputs". Exact duplicates across files stay (``triangulate``'s
        ``duplicates`` policy merges them, in this order).
    classes
        Keep only points of these classes: codes or ASPRS LAS 1.4 names in kebab case
        (e.g. ``[2]`` or ``["ground"]``; ``"low-vegetation"``, ``"building"``, ...).
    format
        ``"las"``, ``"laz"``, ``"csv"`` (also ``"txt"``, ``"xyz"``), ``"ply"``.
    delimiter, header
        Text only: the field delimiter and whether there is a header line (detected if None).
    columns
        Text only: the (x, y) or (x, y, z) columns, each a 0-based index or a header name.
    check_header
        LAS/LAZ: check the points against the header's count and bounding box.
    progress, cancel
        As for :func:`triangulate` (units: points, or bytes for text).

    Raises
    ------
    FileNotFoundError
        The file does not exist (``errno`` 2, ``filename`` the path, ``kind`` "not-found").
    ReadError
        The file cannot be read; ``kind`` says why, ``location`` where.

    Examples
    --------
    >>> import pathlib, tempfile, tingrow
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "ground.csv"
    >>> _ = path.write_text("x,y,z\\n0,0,1\\n4,0,2\\n0,3,3\\n4,3,4\\n2,1,5\\n")
    >>> cloud = tingrow.read_points(path)
    >>> cloud.xyz.shape, cloud.has_z, cloud.source["format"]
    ((5, 3), True, 'csv')
    >>> tri = tingrow.triangulate(cloud.xyz)
    >>> len(tri.triangles)
    4
    >>> more = path.with_name("more.csv")
    >>> _ = more.write_text("x,y,z\\n2,4,6\\n")
    >>> len(tingrow.read_points([path, more]))
    6
    """

def _points_array(obj: npt.ArrayLike, argument: str = "points") -> npt.NDArray[np.generic]:
    """Validates an (n, 2) or (n, 3) array-like of numbers; returns it as an array (no copy
    when it already is one). For tingrow's own Python layer."""

def _rebuild_triangulation(
    points: npt.ArrayLike,
    triangles: npt.ArrayLike,
    halfedges: npt.ArrayLike,
    hull: npt.ArrayLike,
    vertex_of: npt.ArrayLike,
    stats: dict[str, object],
    constrained: Optional[npt.ArrayLike] = None,
    segments: Optional[npt.ArrayLike] = None,
    added_points: Optional[npt.ArrayLike] = None,
) -> Triangulation:
    """Unpickles a :class:`Triangulation` (what its ``__reduce__`` returns)."""

def _rebuild_stats(stats: dict[str, object]) -> Stats:
    """Unpickles a :class:`Stats`."""

def _stats_schema() -> dict[str, object]:
    """The fields of :class:`Stats` in order, nested groups as dicts, every optional group
    present (the Rust ``Stats::schema``). For the tests that compare ``Stats`` and this stub
    with the one definition."""

def _voronoi(
    points: npt.ArrayLike, triangles: npt.NDArray[np.int32], halfedges: npt.NDArray[np.int32]
) -> dict[str, npt.NDArray[np.generic]]:
    """The exact dual of a triangulation of ``points`` (used by ``tingrow.Voronoi``): a dict of
    ``triangle_vertex`` (m,), ``vertices`` (k, 2), ``vertex_error`` (k,), ``ridge_points``
    (r, 2), ``ridge_vertices`` (r, 2; -1: infinite end), and ``region``, ``region_start``,
    ``region_end`` (point p's region is ``region[region_start[p]:region_end[p]]``, -1:
    unbounded). Triangles whose four points are exactly cocircular across an edge are one
    vertex."""

def _voronoi_triangulation(
    points: npt.ArrayLike, duplicates: str, threads: int
) -> tuple[Triangulation, dict[str, npt.NDArray[Any]]]:
    """`triangulate(points, duplicates=..., threads=...)` and `_voronoi` of the result, in one
    call (the same values; the triangles go straight from the engine to the dual)."""

def _id_lists(
    starts: npt.NDArray[np.int32],
    ends: npt.NDArray[np.int32],
    flat: npt.NDArray[np.int32],
    rows: npt.NDArray[np.int32],
    leading_empty: bool,
) -> list[list[int]]:
    """The lists ``flat[starts[i]:ends[i]]`` for each ``i`` in ``rows`` (after one empty list
    if ``leading_empty``), sharing one int object per id: scipy's ``regions`` and
    ``ridge_vertices``."""

def _convex_hull(points: npt.ArrayLike, exclude: Optional[int] = None) -> dict[str, npt.NDArray[np.generic]]:
    """The exact convex hull (used by ``tingrow.ConvexHull``): ``boundary`` (every boundary
    point, counter-clockwise, collinear ones included), ``corner`` (which of them are strict
    corners) and ``duplicates`` ([duplicate, kept] pairs); point ``exclude`` left out."""

def _orient(
    points: npt.ArrayLike,
    a: npt.NDArray[np.int32],
    b: npt.NDArray[np.int32],
    c: npt.NDArray[np.int32],
) -> npt.NDArray[np.int8]:
    """The exact orientation sign (-1, 0, 1) of each triple of point ids, positive for a left
    turn."""

def _furthest_site(
    points: npt.ArrayLike, corners: npt.NDArray[np.int32]
) -> tuple[npt.NDArray[np.int32], npt.NDArray[np.int32]]:
    """The furthest-site Delaunay triangulation of the hull corners ``corners`` (ids,
    counter-clockwise): counter-clockwise triangles (m, 3) and their twins (3m,)."""

def _locate(
    points: npt.ArrayLike, triangles: npt.ArrayLike, halfedges: npt.ArrayLike, xy: npt.ArrayLike
) -> npt.NDArray[np.int32]:
    """:meth:`Triangulation.locate` over plain arrays. For tingrow's own Python layer."""

def _interpolate(
    points: npt.ArrayLike,
    triangles: npt.ArrayLike,
    halfedges: npt.ArrayLike,
    xy: npt.ArrayLike,
    values: Optional[npt.ArrayLike],
    method: str,
    threads: int,
) -> npt.NDArray[np.float64]:
    """:meth:`Triangulation.interpolate` over plain arrays. For tingrow's own Python layer."""

def _rasterize(
    points: npt.ArrayLike,
    triangles: npt.ArrayLike,
    halfedges: npt.ArrayLike,
    values: Optional[npt.ArrayLike],
    resolution: float,
    bounds: Optional[tuple[float, float, float, float]],
    method: str,
    max_edge: Optional[float],
    threads: int,
) -> tuple[npt.NDArray[np.float64], float, float, float]:
    """The grid of :func:`tingrow.rasterize`: (north-up values with NaN for no data, x_min,
    y_max, cell size). For tingrow's own Python layer."""

def _write_mesh(
    path: Union[str, os.PathLike[str]],
    points: npt.ArrayLike,
    triangles: npt.ArrayLike,
    format: Optional[str] = None,
    crs: Optional[str] = None,
) -> list[os.PathLike[str]]:
    """:meth:`Triangulation.write` over plain arrays. For tingrow's own Python layer."""

def _stream_plan(
    sources: Any,
    job: str,
    tile_size: float,
    duplicates: str = "first",
    max_edge: float | None = None,
    classes: Any = None,
) -> dict[str, Any]:
    """Plans the job folder ``job`` for the points of ``sources`` (the first stage of
    ``tingrow.dask.triangulate``): a dict with ``files``, the inputs in the order read."""

def _stream_bucket(job: str, k: int, classes: Any = None) -> None:
    """Buckets input file ``k`` of the planned job into its part (one task a file)."""

def _stream_merge(job: str) -> dict[str, Any]:
    """Joins the job's bucketed parts in input order: a dict with ``tiles`` ((col, row) with
    points), ``files``, ``file_points``, ``points``, ``columns``, ``rows``."""

def _stream_tile(job: str, col: int, row: int, out: str) -> dict[str, Any]:
    """Grows tile ``(col, row)`` of the job and writes ``out/{col}_{row}.ply`` atomically; its
    counters (``path`` None when the tile owns no triangle)."""

def _stream_finish(job: str, out: str, results: list[dict[str, Any]]) -> str:
    """Writes ``out/tiles.json`` from every tile's result and removes the job folder."""

def _stream_remove(job: str) -> None:
    """Removes a job folder (after a failed run)."""

def _stream_gather(
    points: npt.NDArray[np.float64], file_points: list[int], tiles: list[str]
) -> Triangulation:
    """The ``Triangulation`` of ``points`` (the sources' points in input order) that the tile
    files hold together; tiles that do not fit together raise ``ReadError``."""
