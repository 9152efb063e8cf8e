#!/usr/bin/env bash
# `make fuzz`: a long randomized run of the core, outside `make test`: "no panic, and the
# validator passes" (or the right typed error), plus permutation invariance, the brute-force
# oracle on tiny sets, all four algorithms alike on small ones and two threads alike on growth
# (fuzz/fuzz_targets/triangulate.rs: the check of the test kit, crates/tingrow-testkit,
# which the test suite uses too). Every crash found so far is fixed and replayed by `make test`.
#
#   FUZZ_SECONDS  total time in seconds (default 600)
#   FUZZ_FORK     libFuzzer fork jobs; with it set, crashes are recorded and the run goes on
#                 (default: stop at the first crash)
#   FUZZ_SANITIZER  cargo-fuzz sanitizer (default none: the core is safe Rust, and without
#                 AddressSanitizer a run tries several times as many inputs; "address" to use it).
#                 Each sanitizer other than none builds in its own fuzz/target/SANITIZER, so
#                 runs with both can go at the same time without rebuilding each other's binary.
#
# With a nightly toolchain it runs cargo-fuzz (installed if absent): working corpus in
# fuzz/corpus/triangulate (not committed), read-only inputs from fuzz/corpus-min (the committed
# minimised corpus), fuzz/seeds and fuzz/regressions (every earlier crash, named after its
# bug, all fixed); new crashes go to fuzz/artifacts/triangulate. Without nightly it runs the same check
# over random byte strings as a long proptest run (crates/tingrow/tests/fuzz_bytes.rs).
#
# `make test` replays fuzz/regressions and fuzz/corpus-min through the same check
# (crates/tingrow/tests/fuzz_corpus.rs). To refresh the minimised corpus after a long run:
#   FUZZ_CMIN=1 bash scripts/fuzz.sh
# merges fuzz/corpus/triangulate and fuzz/corpus-min into a fresh fuzz/corpus-min that keeps
# their coverage (libFuzzer -set_cover_merge=1: a greedy set cover of the features, small
# inputs preferred); commit it.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${FUZZ_SECONDS:-600}"
sanitizer="${FUZZ_SANITIZER:-none}"
target_dir=()
if [[ "$sanitizer" != none ]]; then
    target_dir=(--target-dir "fuzz/target/$sanitizer")
fi

if cargo +nightly --version >/dev/null 2>&1; then
    if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
        echo "fuzz: installing cargo-fuzz" >&2
        cargo install cargo-fuzz --locked
    fi
    mkdir -p fuzz/corpus/triangulate fuzz/corpus-min
    if [[ -n "${FUZZ_CMIN:-}" ]]; then
        rm -rf fuzz/corpus-min.new && mkdir fuzz/corpus-min.new
        cargo +nightly fuzz run -s "$sanitizer" "${target_dir[@]}" triangulate fuzz/corpus-min.new \
            fuzz/corpus-min fuzz/corpus/triangulate -- -set_cover_merge=1 -timeout=30
        rm -rf fuzz/corpus-min && mv fuzz/corpus-min.new fuzz/corpus-min
        echo "fuzz: fuzz/corpus-min has $(ls fuzz/corpus-min | wc -l) files" >&2
        exit 0
    fi
    extra=()
    if [[ -n "${FUZZ_FORK:-}" ]]; then
        extra=(-fork="$FUZZ_FORK" -ignore_crashes=1)
    fi
    echo "fuzz: cargo-fuzz for ${secs}s" >&2
    exec cargo +nightly fuzz run -s "$sanitizer" "${target_dir[@]}" triangulate fuzz/corpus/triangulate fuzz/corpus-min fuzz/seeds fuzz/regressions -- \
        -max_total_time="$secs" -max_len=2048 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${extra[@]}"
else
    echo "fuzz: no nightly toolchain, so no cargo-fuzz; running the proptest fallback for ${secs}s" >&2
    TINGROW_FUZZ_SECONDS="$secs" exec cargo test --release -p tingrow --test fuzz_bytes -- --ignored --nocapture
fi
