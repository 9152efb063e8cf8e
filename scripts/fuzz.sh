#!/usr/bin/env bash
# `make fuzz`: a long randomized run of the core, outside `make test`: "no panic, and the
# validator passes" (or the right typed error), plus permutation invariance, the brute-force
# oracle on tiny sets and growth = paper-c on small ones (fuzz/fuzz_targets/triangulate.rs,
# which includes the checks of crates/tingrow/tests/common/ by path).
#
#   FUZZ_SECONDS  total time in seconds (default 600)
#   FUZZ_FORK     libFuzzer fork jobs; with it set, crashes are recorded and the run goes on
#                 (default: stop at the first crash)
#   FUZZ_SANITIZER  cargo-fuzz sanitizer (default none: the core is safe Rust, and without
#                 AddressSanitizer a run tries several times as many inputs; "address" to use it)
#   TINGROW_FUZZ_CANONICAL_ZEROS=1  write -0.0 as 0.0 first (to look past the known
#                 signed-zero bugs, see crates/tingrow/tests/regressions.rs)
#
# With a nightly toolchain it runs cargo-fuzz (installed if absent): corpus in
# fuzz/corpus/triangulate, seeds in fuzz/seeds, earlier crash inputs in fuzz/regressions,
# new crashes in fuzz/artifacts/triangulate. Without nightly it runs the same check over
# random byte strings as a long proptest run (crates/tingrow/tests/fuzz_bytes.rs).
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${FUZZ_SECONDS:-600}"

if cargo +nightly --version >/dev/null 2>&1; then
    if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
        echo "fuzz: installing cargo-fuzz" >&2
        cargo install cargo-fuzz --locked
    fi
    mkdir -p fuzz/corpus/triangulate
    extra=()
    if [[ -n "${FUZZ_FORK:-}" ]]; then
        extra=(-fork="$FUZZ_FORK" -ignore_crashes=1)
    fi
    echo "fuzz: cargo-fuzz for ${secs}s" >&2
    exec cargo +nightly fuzz run -s "${FUZZ_SANITIZER:-none}" triangulate fuzz/corpus/triangulate fuzz/seeds fuzz/regressions -- \
        -max_total_time="$secs" -max_len=2048 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 "${extra[@]}"
else
    echo "fuzz: no nightly toolchain, so no cargo-fuzz; running the proptest fallback for ${secs}s" >&2
    TINGROW_FUZZ_SECONDS="$secs" exec cargo test --release -p tingrow --test fuzz_bytes -- --ignored --nocapture
fi
