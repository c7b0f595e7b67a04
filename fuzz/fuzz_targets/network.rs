//! `cargo +nightly fuzz run network`: see [`pmp_fuzz::network`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pmp_fuzz::network(data);
});
