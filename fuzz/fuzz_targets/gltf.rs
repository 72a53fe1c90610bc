//! `cargo +nightly fuzz run gltf`: see `exploder_sim::fuzz_targets::gltf`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = exploder_sim::fuzz_targets::gltf(data);
});
