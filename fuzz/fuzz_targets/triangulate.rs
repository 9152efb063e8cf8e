//! Fuzz target of the core: bytes → a small point set with degenerate structure
//! (`tingrow_testkit::bytes::decode`, which picks each of the four algorithms equally often)
//! → "no panic, and the validator passes" (or the right typed error), plus permutation
//! invariance, the brute-force oracle on tiny sets, all four algorithms alike on small ones and
//! the multi-core engine alike on two threads. The check is the test kit's
//! (`crates/tingrow-testkit`); `make test` replays `fuzz/regressions` and `fuzz/corpus-min`
//! through the same `fuzz_case::check_bytes` (`crates/tingrow/tests/fuzz_corpus.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;
use tingrow_testkit::fuzz_case;

fuzz_target!(|data: &[u8]| {
    fuzz_case::check_bytes(data);
});
