//! libFuzzer target: see `surfcast_core::fuzz_targets::png_scene` for what it checks.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| surfcast_core::fuzz_targets::png_scene(data));
