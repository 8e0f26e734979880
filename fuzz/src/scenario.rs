//! What the `scenario` fuzz target does with its bytes (shared with the stable replay test).

/// `data` as a hybrid-sim scenario: parsed and validated, or an error that says why.
pub fn scenario_pipeline(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Err(e) = hybrid_sim::scenario::Scenario::from_toml_str(text) {
        assert!(!e.to_string().is_empty());
    }
}
