//! `cargo +nightly fuzz run scene`: see `exploder_sim::fuzz_targets::scene`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = exploder_sim::fuzz_targets::scene(data);
});
