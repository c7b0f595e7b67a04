//! `cargo +nightly fuzz run babble`: see [`pmp_fuzz::babble`].
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let _ = pmp_fuzz::babble(data);
});
