//! Bytes as a hybrid-sim scenario TOML → parse and validate.
#![no_main]

#[path = "../src/scenario.rs"]
mod scenario;

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    scenario::scenario_pipeline(data);
});
