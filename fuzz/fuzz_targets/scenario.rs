//! Bytes as a hybrid-sim scenario TOML → parse and validate.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fuzzy_fuzz::scenario_pipeline(data);
});
