//! `cargo +nightly fuzz run subdivision`: see `exploder_sim::fuzz_targets::subdivision`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = exploder_sim::fuzz_targets::subdivision(data);
});
