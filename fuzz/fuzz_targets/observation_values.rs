//! `cargo +nightly fuzz run observation_values`: arbitrary samples through
//! [`pmp_fuzz::observation_values`] (validation, then the CSV round trip).
#![no_main]

use arbitrary::Arbitrary;

/// Times and positions as `arbitrary` makes them: any f64 bit patterns, any lengths.
#[derive(Debug, Arbitrary)]
struct Samples {
    t: Vec<f64>,
    x: Vec<[f64; 3]>,
}

libfuzzer_sys::fuzz_target!(|s: Samples| {
    let _ = pmp_fuzz::observation_values(&s.t, &s.x);
});
