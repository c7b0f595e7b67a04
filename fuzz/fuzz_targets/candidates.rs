//! `cargo +nightly fuzz run candidates`: see [`pmp_fuzz::candidates`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pmp_fuzz::candidates(data);
});
