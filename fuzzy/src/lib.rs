//! Fuzzy controllers compiled from `.fz` rule files at build time.
//!
//! This is the crate to depend on: one line in `Cargo.toml`,
//!
//! ```toml
//! [dependencies]
//! fuzzy = { path = "../fuzzy" }
//! ```
//!
//! then
//!
//! ```ignore
//! fuzzy::fuzzy!("rules/self_tuning.fz"); // relative to the crate's Cargo.toml
//!
//! let out = self_tuning::infer(e, de); // one module per system, one argument per input
//! let (u, alpha) = (out.u, out.alpha); // one field per output
//! ```
//!
//! The number type is an option: `fuzzy!("rules/self_tuning.fz", float = f32)` generates
//! the same module (`infer`, `Output`, `infer_<output>`, `INPUTS`, `OUTPUTS`,
//! `INPUT_UNIVERSES`, `OUTPUT_UNIVERSES`, `DEFAULT`) with every `f64` an `f32`, for FPUs
//! without double precision such as the Cortex-M4F; the default is `f64`. NaN and
//! out-of-range inputs behave as in `f64` (NaN gives `DEFAULT`, inputs are clipped to their
//! universe); the results agree with the `f64` interpreter within `256 · 2⁻²⁴` of each
//! output's universe width for continuous defuzzifiers (maximum-based ones can jump where
//! two maxima tie: `tests/codegen_f32.rs` states and checks the bounds).
//!
//! The generated code calls [`kernel`] (the `no_std` inference kernel, re-exported here)
//! by absolute path, `::fuzzy::kernel::...`, so it needs nothing but this crate and `core`.
//!
//! [`fuzzy_fixed!`] generates integer-only (Q15/Q31) code for grid systems, for
//! microcontrollers without an FPU (`docs/codegen.md`, `fuzzy-dsl/src/emit_c/fixed.rs`).
#![no_std]

pub use fuzzy_kernel as kernel;
pub use fuzzy_macros::{fuzzy, fuzzy_fixed};
