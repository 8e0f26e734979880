//! Bytes as a .fz file → load → show → read back → evaluate → generate → export.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    fuzzy_fuzz::load_pipeline(fuzzy_dsl::interop::Format::Fz, data);
});
