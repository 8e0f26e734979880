//! Bytes as the CSV input of `fz eval rules/self_tuning.fz`.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fuzzy_fuzz::csv_pipeline(data);
});
