//! libFuzzer target: see `surfcast_core::fuzz_targets::jsurf` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| surfcast_core::fuzz_targets::jsurf(data));
