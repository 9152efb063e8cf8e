//! Fuzz target of the core: bytes → a small point set with degenerate structure
//! (`tingrow_gen::bytes::decode`, which picks each of the four algorithms equally often) →
//! "no panic, and the validator passes" (or the right typed error), plus permutation
//! invariance, the brute-force oracle on tiny sets and all four algorithms alike on small ones.
//! The checks are the test suite's own files, included by path; `make test` replays
//! `fuzz/regressions` and `fuzz/corpus-min` through the same `fuzz_case::check_bytes`
//! (`crates/tingrow/tests/fuzz_corpus.rs`).
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../../crates/tingrow/tests/common/fuzz_case.rs"]
mod fuzz_case;
#[path = "../../crates/tingrow/tests/common/oracle.rs"]
mod oracle;
#[path = "../../crates/tingrow/tests/common/props.rs"]
mod props;

fuzz_target!(|data: &[u8]| {
    fuzz_case::check_bytes(data);
});
