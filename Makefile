# tingrow task runner. `make help` lists the targets. CI runs `make test` (see .ci/run).
SHELL := /bin/bash
CARGO ?= cargo
PYTHON ?= python3

.DEFAULT_GOAL := help

help: ## list the targets
	@grep -hE '^[a-zA-Z_-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  %-16s %s\n", $$1, $$2}'

build: ## build the CLI and libraries (release)
	$(CARGO) build --release --workspace

demo: ## triangulate the bundled real LiDAR sample, validate it, render it (writes demo-out/)
	$(CARGO) run --release -q -p tingrow-cli -- demo --out demo-out

test: test-rust test-python ## run every test (Rust unit, property, CLI end-to-end; Python)

test-rust: ## Rust tests only
	$(CARGO) test --workspace --release

test-python: ## Python package tests (builds the extension into .venv)
	bash python/scripts/test.sh

fuzz: ## long randomized run of the core ("no panic, validator passes"); FUZZ_SECONDS=600 by default
	bash scripts/fuzz.sh

bench: ## peer comparison (CGAL, spade, delaunator); writes BENCHMARKS.md
	bash bench/run.sh

bench-shapes: ## every shape family (contours, scan lines, circle, ...) at 250k against CGAL, spade, delaunator; writes BENCHMARKS.md section
	bash bench/run.sh --shapes 250000

bench-python: ## Python peer comparison (scipy, triangle, startinpy); writes BENCHMARKS.md section
	bash python/scripts/bench.sh

bench-spatial: ## tingrow.Voronoi / ConvexHull vs scipy's at 1M points (time, memory); writes BENCHMARKS.md section
	bash python/scripts/install.sh >/dev/null && .venv/bin/python python/scripts/bench_spatial.py run

bench-scale: ## multi-core speed-up on 4M points and 100M-point runs (memory, ns/point); writes BENCHMARKS.md section
	bash bench/scale.sh

bench-dem: ## DEM/interpolation vs triangulate, gdal_grid, startinpy, scipy (installs gdal-bin); writes BENCHMARKS.md section
	$(CARGO) build --release -p tingrow-cli
	command -v gdal_grid >/dev/null || (apt-get update && apt-get install -y gdal-bin)
	"$$(bash python/scripts/install.sh | tail -n 1)" python/scripts/bench_dem.py --write

bench-stream: ## streaming, tiled output and Dask at 50M and 500M points (generated LAZ tiles; hours at 500M, ~60 GB of disk); writes BENCHMARKS.md section
	bash python/scripts/install.sh >/dev/null && .venv/bin/python python/scripts/bench_stream.py run

bench-cdt: ## constrained Delaunay (breaklines) vs CGAL, spade, Triangle at 1M points + 0-200k segments (installs libcgal-dev); writes BENCHMARKS.md section
	bash bench/cdt.sh

lint: ## rustfmt check and clippy with warnings as errors
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

fmt: ## format the code
	$(CARGO) fmt --all

.PHONY: help build demo test test-rust test-python fuzz bench bench-shapes bench-python bench-spatial bench-scale bench-dem bench-stream bench-cdt lint fmt
