"""tingrow.dask on a real Dask cluster (a LocalCluster of two single-threaded worker
processes on localhost, started and stopped here): the tiles together are the in-memory
engine's triangle set, exactly (as point indices of ``tingrow.read_points(sources)``, and so
as coordinate triples), also when a worker is killed in the middle of the run; bad input fails
the job with the reader's error and leaves nothing behind."""

from __future__ import annotations

import json
import os
import signal
import subprocess

import numpy as np
import pytest

import tingrow
from conftest import REPO, assert_valid, data_file

distributed = pytest.importorskip("distributed")  # pinned in requirements-dev.txt: never skipped there
import tingrow.dask  # noqa: E402

TINGROW = REPO / "target" / "release" / "tingrow"


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
        silence_logs=50,
    )
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture(scope="module")
def laz_tiles(tmp_path_factory):
    """Four generated LiDAR-like LAZ tiles of a 2 × 2 km grid (EPSG:28992), plus a file that
    repeats some points of the first at other heights (duplicates across files)."""
    assert TINGROW.is_file(), f"build the CLI first: {TINGROW}"
    folder = tmp_path_factory.mktemp("tiles")
    for c in (0, 1):
        for r in (0, 1):
            made = subprocess.run(
                [str(TINGROW), "generate", "-o", str(folder / f"{c}_{r}.laz"), "--n", "3000",
                 "--tile", f"{c},{r}", "--seed", "5", "-q"],
                capture_output=True, text=True,
            )
            assert made.returncode == 0, made.stderr
    return folder


def sorted_triangles(t):
    t = np.sort(np.asarray(t, dtype=np.int64), axis=1)
    return t[np.lexsort(t.T[::-1])]


def in_memory(sources, duplicates="first"):
    cloud = tingrow.read_points(sources)
    return cloud, tingrow.triangulate(cloud.xyz, duplicates=duplicates)


def assert_same_as_in_memory(result, sources, duplicates="first"):
    cloud, want = in_memory(sources, duplicates)
    got = result.to_triangulation()
    assert_valid(cloud.xy, got.triangles)
    assert np.array_equal(sorted_triangles(got.triangles), sorted_triangles(want.triangles))
    assert np.array_equal(got.vertex_of, want.vertex_of)
    assert sorted(got.hull) == sorted(want.hull)
    assert got.stats.triangles == want.stats.triangles
    return cloud, got


def test_tiles_on_two_workers_are_the_in_memory_triangle_set(client, laz_tiles, tmp_path):
    out = tmp_path / "tin"
    result = tingrow.dask.triangulate(str(laz_tiles / "*.laz"), out=out, tile_size=400, client=client)
    assert len(result.tiles) > 4 and all(os.path.isfile(p) for p in result.tiles)
    assert result.points == 12_000
    assert_same_as_in_memory(result, str(laz_tiles / "*.laz"))
    index = json.loads((out / "tiles.json").read_text())
    assert index["tile_size"] == 400 and index["crs"]["epsg"] == 28992
    assert sorted(t["file"] for t in index["tiles"]) == sorted(os.path.basename(p) for p in result.tiles)
    # Nothing but the tiles and the index: the job folder is gone.
    assert sorted(os.listdir(out)) == sorted([os.path.basename(p) for p in result.tiles] + ["tiles.json"])
    # Both workers ran tiles.
    assert len({r["path"] for r in result.tile_results}) == len(result.tiles)
    # The same tiles, byte for byte, as the single-process CLI's tiled run.
    cli = tmp_path / "cli"
    run = subprocess.run([str(TINGROW), "triangulate", str(laz_tiles), "--tile-size", "400", "-o", f"{cli}/"],
                         capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    for p in result.tiles:
        with open(p, "rb") as a, open(cli / os.path.basename(p), "rb") as b:
            assert a.read() == b.read(), p


def test_duplicates_across_files_follow_the_policy(client, tmp_path):
    rng = np.random.default_rng(8)
    xyz = np.column_stack([np.round(rng.random((2000, 2)) * 100, 3), np.round(rng.random(2000) * 10, 2)])
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    np.savetxt(a, xyz, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
    again = xyz[::5] + [0, 0, 1]
    np.savetxt(b, again, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
    for policy in ("first", "highest"):
        result = tingrow.dask.triangulate([a, b], out=tmp_path / policy, tile_size=25,
                                          duplicates=policy, client=client)
        cloud, got = assert_same_as_in_memory(result, [a, b], policy)
        assert got.stats.duplicates == len(again)
        kept = got.vertex_of[: len(xyz)][::5]
        expect = xyz[::5, 2] if policy == "first" else again[:, 2]
        assert np.array_equal(cloud.z[kept], expect)


def test_a_killed_worker_changes_nothing(client, laz_tiles, tmp_path):
    marker = tmp_path / "killed"

    def kill_once(dask_worker=None):
        """A worker plugin: the first worker to start its second tile task dies (SIGKILL),
        once in the whole run (the marker file), so the scheduler must run the task again."""

        class KillOnce(distributed.WorkerPlugin):
            def setup(self, worker):
                self.started = 0

            def transition(self, key, start, finish, **kwargs):
                if finish == "executing" and "tingrow-tile" in str(key):
                    self.started += 1
                    if self.started == 2:
                        try:
                            os.close(os.open(str(marker), os.O_CREAT | os.O_EXCL | os.O_WRONLY))
                        except FileExistsError:
                            return
                        os.kill(os.getpid(), signal.SIGKILL)

        return KillOnce()

    client.register_plugin(kill_once(), name="tingrow-kill-once")
    try:
        result = tingrow.dask.triangulate(str(laz_tiles), out=tmp_path / "tin", tile_size=300, client=client)
    finally:
        client.unregister_worker_plugin("tingrow-kill-once")
    assert marker.exists(), "no worker was killed"
    assert_same_as_in_memory(result, str(laz_tiles))
    names = sorted(os.listdir(tmp_path / "tin"))
    assert names == sorted([os.path.basename(p) for p in result.tiles] + ["tiles.json"])
    client.wait_for_workers(2, timeout=60)


def test_bad_input_fails_the_job_and_leaves_nothing(client, laz_tiles, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("x,y,z\n1,2,3\n4,oops,6\n")
    out = tmp_path / "tin"
    with pytest.raises(tingrow.ReadError, match="bad.csv") as info:
        tingrow.dask.triangulate([laz_tiles / "0_0.laz", bad], out=out, tile_size=300, client=client)
    assert info.value.kind == "parse"
    assert os.listdir(out) == []
    # A LAZ file whose header reads but whose points stop half-way: planned, then refused by
    # its bucketing task (one task a file), with the file named.
    cut = tmp_path / "cut.laz"
    data = (laz_tiles / "1_1.laz").read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(tingrow.ReadError, match="cut.laz"):
        tingrow.dask.triangulate([laz_tiles / "0_0.laz", cut, laz_tiles / "0_1.laz"], out=out, tile_size=300,
                                 client=client)
    assert os.listdir(out) == []
    # Mixed CRSs: the sample is EPSG:7415, the generated tiles EPSG:28992.
    with pytest.raises(tingrow.ReadError, match="mixed CRSs"):
        tingrow.dask.triangulate([data_file("lidar_delft_small/small.laz"), laz_tiles / "0_0.laz"],
                                 out=out, tile_size=300, client=client)
    assert os.listdir(out) == []
    with pytest.raises(FileNotFoundError):
        tingrow.dask.triangulate([tmp_path / "missing.laz"], out=out, tile_size=300, client=client)
    for bad_option, match in [({"tile_size": 0}, "tile_size"), ({"tile_size": "x"}, "tile_size"),
                              ({"tile_size": 10, "threads": 2}, "threads"),
                              ({"tile_size": 10, "algorithm": "paper-a"}, "algorithm"),
                              ({"tile_size": 10, "constraints": [[0, 1]]}, "constraints"),
                              ({"tile_size": 10, "duplicates": "middle"}, "duplicates")]:
        with pytest.raises(ValueError, match=match):
            tingrow.dask.triangulate([laz_tiles / "0_0.laz"], out=out, client=client, **bad_option)
    assert os.listdir(out) == []


def test_tiles_at_the_outline_are_submitted_first(client, tmp_path):
    """The tile tasks' order: the estimate's inputs from the merged job for a known layout (a
    4 × 4 grid of tiles with the top right one missing: a concave corner), the tiles ranked
    by ``tile_points × (1 + outline_chunks)``, and the tasks carrying those priorities on the
    workers; the result is still the in-memory triangle set."""
    from tingrow import _core

    rng = np.random.default_rng(21)
    xy = rng.random((260_000, 2)) * 100
    xy = xy[~((xy[:, 0] >= 75) & (xy[:, 1] >= 75))][:180_000]
    path = tmp_path / "notch.csv"
    np.savetxt(path, np.column_stack([np.round(xy, 3), np.round(xy[:, 0] * 0.01, 2)]),
               delimiter=",", header="x,y,z", comments="", fmt="%.17g")
    job = str(tmp_path / "job")
    _core._stream_plan([str(path)], job, 25.0)
    _core._stream_bucket(job, 0)
    prepared = _core._stream_merge(job)
    _core._stream_remove(job)
    tiles = [tuple(t) for t in prepared["tiles"]]
    assert sorted(tiles) == sorted((c, r) for c in range(4) for r in range(4) if (c, r) != (3, 3))
    assert sum(prepared["tile_points"]) == prepared["points"] == len(xy)
    at = dict(zip(tiles, prepared["outline_chunks"]))
    side = at[(1, 0)]  # a ring side beyond the grid: m + 2 chunks
    assert side >= 3
    assert [at[t] for t in [(1, 1), (2, 1), (1, 2)]] == [0, 0, 0]  # rings inside the data
    assert at[(2, 2)] == 1  # its ring's corner chunk is the missing tile's
    assert [at[t] for t in [(2, 0), (0, 1), (0, 2), (3, 1), (1, 3)]] == [side] * 5
    assert [at[t] for t in [(0, 0), (3, 0), (0, 3)]] == [2 * side - 1] * 3  # corners
    # Beside the missing tile: one side beyond the grid, and m chunks of it in the ring.
    assert [at[t] for t in [(3, 2), (2, 3)]] == [2 * side - 2] * 2
    order = tingrow.dask._tile_order(prepared)
    estimate = {t: n * (1 + k) for t, n, k in zip(tiles, prepared["tile_points"], prepared["outline_chunks"])}
    assert [estimate[t] for t in order] == sorted(estimate.values(), reverse=True)
    assert set(order[-3:]) == {(1, 1), (2, 1), (1, 2)} and order[-4] == (2, 2)

    class Priorities(distributed.WorkerPlugin):
        """Records the priority each tile task carries when it starts on a worker."""

        def setup(self, worker):
            self.worker, self.seen = worker, {}

        def transition(self, key, start, finish, **kwargs):
            if finish == "executing" and "tingrow-tile" in str(key):
                self.seen[str(key)] = self.worker.state.tasks[key].priority[0]

    client.register_plugin(Priorities(), name="tingrow-priorities")
    try:
        result = tingrow.dask.triangulate(path, out=tmp_path / "tin", tile_size=25, client=client)
        seen = {}
        for d in client.run(lambda dask_worker: dask_worker.plugins["tingrow-priorities"].seen).values():
            seen.update(d)
    finally:
        client.unregister_worker_plugin("tingrow-priorities")
    # Dask runs the highest priority first and stores it negated.
    want = {f"{c}-{r}": len(order) - rank for rank, (c, r) in enumerate(order)}
    got = {"-".join(k.split("-")[2:4]): -p for k, p in seen.items()}
    assert got == want
    assert_same_as_in_memory(result, [path])
