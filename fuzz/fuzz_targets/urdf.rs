//! `cargo +nightly fuzz run urdf`: see [`pmp_fuzz::urdf`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pmp_fuzz::urdf(data);
});
