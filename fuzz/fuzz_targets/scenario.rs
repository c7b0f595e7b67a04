//! `cargo +nightly fuzz run scenario`: see [`pmp_fuzz::scenario`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pmp_fuzz::scenario(data);
});
