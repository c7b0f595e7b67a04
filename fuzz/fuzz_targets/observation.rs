//! `cargo +nightly fuzz run observation`: see [`pmp_fuzz::observation`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pmp_fuzz::observation(data);
});
