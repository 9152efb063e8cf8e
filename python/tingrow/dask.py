"""Delaunay TINs of point files on a Dask cluster: one task per tile.

``tingrow.dask.triangulate(sources, out=..., tile_size=...)`` runs the streaming engine's
tiled mode (``tingrow triangulate --tile-size S -o DIR/``) with its stages as Dask tasks:

1. **bucketing**: a planning task expands ``sources`` and plans the grid from the inputs'
   extent (LAS/LAZ headers) in a job folder inside ``out`` (``out/.tingrow-job-…``); then
   **one task per input file** puts its points into chunk files of its own (made apart and
   renamed into place, so a re-run task leaves one whole part); then a merging task joins
   the parts in input order into the job's chunk files, exactly as one pass over the files
   in order would (one CRS, all with z or none: the readers' checks), with the grid, the
   chunk counts and the whole set's hull in ``job.json``;
2. **one task per tile**: the tile's chunks and a halo, widened until every triangle at a
   point of the tile is final (no triangle dropped: the widening is the finishing step); its
   owned triangles (those whose lexicographically smallest vertex lies in it) are written to
   ``out/{col}_{row}.ply`` by renaming a complete temporary file, so a task re-run after its
   worker died leaves one whole file — no duplicate, no gap. The costly tasks go first
   (longest first, so that no long task is left running alone at the end): the tasks are
   submitted, with descending Dask ``priority``, in the order of the estimate
   ``tile_points × (1 + outline_chunks)`` that the merging task returns for each tile — its
   points, weighted by the chunks of its first window (the tile and one ring of chunks) at
   the data's outline: beyond the points' bounding box, empty, or holding under 1/16 of the
   tile's mean chunk count. Near a concave outline or a hole the triangles are far larger
   than a chunk and the window widens;
3. **finish** (one task): ``out/tiles.json``, and the job folder is removed.

``out`` must be a folder every worker can see (a shared file system; on one machine any
folder). The tiles are byte for byte those of ``tingrow triangulate --tile-size``, and
together the same triangle set as ``tingrow.triangulate`` of all the points: the perturbed
Delaunay triangulation is unique. Needs the ``tingrow[dask]`` extra (``dask[distributed]``).

Example (a local cluster of two single-threaded workers)::

    from dask.distributed import Client, LocalCluster
    import tingrow.dask

    with LocalCluster(n_workers=2, threads_per_worker=1) as cluster, Client(cluster) as client:
        result = tingrow.dask.triangulate("tiles/*.laz", out="tin/", tile_size=500, client=client)
    print(len(result.tiles), "tiles")
    tri = result.to_triangulation()  # moderate sizes: one Triangulation of every point
"""

from __future__ import annotations

import os
import uuid
from dataclasses import dataclass, field

from tingrow import _core

__all__ = ["DaskResult", "triangulate"]

_REFUSED = {
    "constraints": "breaklines are not streamed yet; use tingrow.triangulate(points, constraints=...) in memory",
    "progress": "watch the Dask dashboard or the futures instead",
    "cancel": "cancel the Dask futures (client.cancel) instead",
}


@dataclass
class DaskResult:
    """What ``tingrow.dask.triangulate`` wrote.

    ``tiles``: the tile files (``out/{col}_{row}.ply``, path strings, in row-major order);
    ``index``: ``out/tiles.json``; ``files`` and ``file_points``: the input files as read (patterns
    and folders expanded) and the points read from each; ``tile_results``: each tile task's
    counters (vertices, triangles, windows, widened retries, ...).
    """

    tiles: list
    index: str
    files: list
    file_points: list
    classes: object = None
    tile_results: list = field(default_factory=list)

    @property
    def points(self) -> int:
        return int(sum(self.file_points))

    def to_triangulation(self):
        """The tiles gathered into one ``tingrow.Triangulation`` (for moderate sizes: it holds
        every point), whose ``triangles`` index the points in the order
        ``tingrow.read_points(sources)`` gives them (a duplicate's ``vertex_of`` is the vertex
        at its place). Tiles that do not fit together raise ``ReadError``, never a partial mesh.
        """
        import tingrow

        cloud = tingrow.read_points(self.files, classes=self.classes)
        return _core._stream_gather(cloud.xyz if cloud.has_z else cloud.xy, self.file_points, self.tiles)


def _absolute(sources) -> list:
    if isinstance(sources, (str, os.PathLike)):
        sources = [sources]
    out = [os.path.abspath(os.fspath(s)) for s in sources]
    if not out:
        raise ValueError("sources: give a file, a folder, a pattern or a non-empty list of them")
    return out


def _tile_order(prepared) -> list:
    """The tiles of a merged job (the dict ``_core._stream_merge`` returns: ``tiles``,
    ``tile_points``, ``outline_chunks``), costliest first by the estimate
    ``tile_points × (1 + outline_chunks)``; equal estimates keep the sweep order (row by row).
    The estimate ranks tasks, it is not a time: a tile whose window meets the outline may
    widen it once or several times, which the chunk counts cannot tell."""
    tiles = [tuple(t) for t in prepared["tiles"]]
    estimate = [n * (1 + k) for n, k in zip(prepared["tile_points"], prepared["outline_chunks"])]
    return [tiles[i] for i in sorted(range(len(tiles)), key=lambda i: -estimate[i])]


def _results(client, futures) -> list:
    """The futures' results as they complete; the first error cancels the others and is raised."""
    from dask.distributed import as_completed

    try:
        return [future.result() for future in as_completed(futures)]
    except BaseException:
        client.cancel(futures)
        raise


def _release(futures) -> None:
    """Lets the cluster forget finished tasks whose output a later stage has consumed.

    While the client holds a future, the scheduler re-runs its task when the worker holding
    its result dies: a bucketing task would then write its part into the job folder again,
    after the merge read it, while the tile tasks or ``finish`` (which removes the folder)
    run. Found by ``test_a_killed_worker_changes_nothing``: ``finish`` failed with
    "Directory not empty".
    """
    for future in futures:
        future.release()


def triangulate(
    sources,
    *,
    out,
    tile_size,
    client=None,
    algorithm="growth",
    duplicates="first",
    threads=1,
    max_edge=None,
    classes=None,
    retries=3,
    **options,
) -> DaskResult:
    """Triangulates the points of ``sources`` on a Dask cluster, one task per tile of side
    ``tile_size`` (see the module docs); returns a :class:`DaskResult`.

    ``sources``: files, folders (every ``.las``/``.laz`` inside) and patterns, as for
    ``tingrow.read_points``; ``out``: a folder every worker can see; ``client``: a
    ``dask.distributed.Client`` (default: the current one). Options as in
    ``tingrow.triangulate``: ``duplicates`` (``first``, ``last``, ``highest``, ``lowest``);
    ``algorithm`` must be ``"growth"`` and ``threads`` 1 (each task is one thread: the
    cluster's workers are the parallelism); plus ``max_edge`` (drop triangles with a longer
    2-D edge), ``classes`` (LAS classes to keep) and ``retries`` (re-runs of a task whose
    worker died). Bad input (an unreadable file, mixed CRSs) raises the reader's or the
    engine's error from the bucketing tasks; the job folder is removed.
    """
    for name in options:
        if name in _REFUSED:
            raise ValueError(f"tingrow.dask.triangulate: option {name!r} is not supported: {_REFUSED[name]}")
        raise TypeError(f"tingrow.dask.triangulate() got an unexpected keyword argument {name!r}")
    if algorithm != "growth":
        raise ValueError(
            f"algorithm: tingrow.dask.triangulate runs the streaming growth engine only, got {algorithm!r}; "
            "use tingrow.triangulate for the paper's algorithms"
        )
    if threads != 1:
        raise ValueError(
            f"threads: each tile task runs on one thread (got {threads!r}); give the cluster more workers instead"
        )
    try:
        size = float(tile_size)
    except (TypeError, ValueError):
        raise ValueError(f"tile_size must be a positive length, got {tile_size!r}") from None
    if not (size > 0 and size != float("inf")):
        raise ValueError(f"tile_size must be a positive length, got {tile_size!r}")
    try:
        from dask.distributed import get_client
    except ImportError as e:  # pragma: no cover - the extra is installed in the tests
        raise ImportError("tingrow.dask needs dask[distributed]: pip install 'tingrow[dask]'") from e
    if client is None:
        client = get_client()
    classes = None if classes is None else list(classes)
    out = os.path.abspath(os.fspath(out))
    os.makedirs(out, exist_ok=True)
    token = uuid.uuid4().hex
    job = os.path.join(out, f".tingrow-job-{token}")
    paths = _absolute(sources)
    try:
        planned = client.submit(
            _core._stream_plan,
            paths,
            job,
            size,
            duplicates,
            max_edge,
            classes,
            key=f"tingrow-plan-{token}",
            pure=False,
        ).result()
        parts = [
            client.submit(
                _core._stream_bucket,
                job,
                k,
                classes,
                key=f"tingrow-bucket-{k}-{token}",
                retries=retries,
                pure=False,
            )
            for k in range(len(planned["files"]))
        ]
        _results(client, parts)
        prepared = client.submit(_core._stream_merge, job, key=f"tingrow-merge-{token}", pure=False).result()
        _release(parts)
        # Costliest first: submitted in that order (the first tasks reach idle workers before
        # the rest arrive) and with that priority (the scheduler's queue and each worker's).
        order = _tile_order(prepared)
        futures = [
            client.submit(
                _core._stream_tile,
                job,
                col,
                row,
                out,
                key=f"tingrow-tile-{col}-{row}-{token}",
                retries=retries,
                pure=False,
                priority=len(order) - rank,
            )
            for rank, (col, row) in enumerate(order)
        ]
        results = _results(client, futures)
        _release(futures)
        index = client.submit(
            _core._stream_finish, job, out, results, key=f"tingrow-finish-{token}", pure=False
        ).result()
    except BaseException:
        try:
            client.submit(_core._stream_remove, job, key=f"tingrow-clean-{token}", pure=False).result()
        except Exception:  # the first error is the one to report
            pass
        raise
    written = sorted((r for r in results if r["path"] is not None), key=lambda r: (r["row"], r["col"]))
    return DaskResult(
        tiles=[r["path"] for r in written],
        index=index,
        files=prepared["files"],
        file_points=prepared["file_points"],
        classes=classes,
        tile_results=written,
    )
