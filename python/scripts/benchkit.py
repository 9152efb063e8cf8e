"""What the Python benchmark scripts (bench.py, bench_spatial.py) share: the worker-process
memory protocol, the machine and package versions, and writing a marked BENCHMARKS.md
section through a temporary file."""

from __future__ import annotations

import importlib.metadata as md
import os
import pathlib
import platform
import subprocess


def rss_kib(pid, field):
    """A ``/proc/PID/status`` memory field (``VmRSS``, ``VmHWM``) in KiB."""
    for line in pathlib.Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith(field + ":"):
            return int(line.split()[1])
    raise RuntimeError(f"no {field} in /proc/{pid}/status")


def run_worker(argv, env, timeout):
    """Runs a worker that prints ``loaded``, waits for a line, does the measured work, prints
    a line starting with ``done`` and waits for a line again. Returns that ``done`` line and
    the peak memory beyond what was resident after loading, in bytes (the peak counter is
    reset after loading: ``clear_refs``)."""
    child = subprocess.Popen(argv, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert child.stdout.readline().strip() == "loaded"
        before = rss_kib(child.pid, "VmRSS")
        pathlib.Path(f"/proc/{child.pid}/clear_refs").write_text("5")
        child.stdin.write("go\n")
        child.stdin.flush()
        done = child.stdout.readline()
        assert done.startswith("done"), done
        peak = rss_kib(child.pid, "VmHWM")
        child.stdin.write("exit\n")
        child.stdin.flush()
    finally:
        child.wait(timeout=timeout)
    return done, max(0, peak - before) * 1024


def versions(names):
    """Installed versions of the named distributions."""
    return {name: md.version(name) for name in names}


def machine():
    """CPU model, cores, OS and Python, for the report."""
    model = "unknown CPU"
    for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    return f"{model}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def write_section(section, path, start, end):
    """Replaces the part of ``path`` from ``start`` to ``end`` with ``section`` (which has
    both markers), or appends it; written to a temporary file renamed into place."""
    text = path.read_text(encoding="utf-8") if path.exists() else ""
    if start in text and end in text:
        head, rest = text.split(start, 1)
        tail = rest.split(end, 1)[1]
        new = head + section.rstrip("\n") + tail
    else:
        new = (text.rstrip("\n") + "\n\n" if text else "") + section
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(new, encoding="utf-8")
    tmp.replace(path)
