//! `cargo +nightly fuzz run obj`: see `exploder_sim::fuzz_targets::obj`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = exploder_sim::fuzz_targets::obj(data);
});
