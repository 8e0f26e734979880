//! The `fuzzy!` macro: compiles a `.fz` rule file into Rust at build time.
//!
//! ```ignore
//! fuzzy_macros::fuzzy!("rules/self_tuning.fz"); // relative to the crate's Cargo.toml
//!
//! let out = self_tuning::infer(e, de); // one module per system, one argument per input
//! let (u, alpha) = (out.u, out.alpha); // one field per output
//! let u = self_tuning::infer_u(e, de); // or one output only
//! ```
//!
//! The macro is a thin shim: it reads the file and hands it to
//! [`fuzzy_dsl::codegen::expand`], which parses, checks and generates the code (or a
//! `compile_error!` carrying the same located diagnostics as `fz check`). The generated code
//! needs only `core`. See `docs/codegen.md` for the shape of the generated code.

use proc_macro::TokenStream;
use std::path::Path;

/// Compile the `.fz` file at the given path (relative to the invoking crate's
/// `CARGO_MANIFEST_DIR`) into one module per system.
#[proc_macro]
pub fn fuzzy(input: TokenStream) -> TokenStream {
    let lit = match syn::parse::<syn::LitStr>(input) {
        Ok(l) => l,
        Err(e) => {
            let msg = "`fuzzy!` takes one string literal: the path of a .fz file, e.g. fuzzy!(\"rules/controller.fz\")";
            return syn::Error::new(e.span(), msg).to_compile_error().into();
        }
    };
    let written = lit.value();
    // Read at expansion time (not `env!`), so the path is the invoking crate's.
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".to_string());
    let full = Path::new(&dir).join(&written);
    let contents = fuzzy_dsl::limits::read_source(&full);
    fuzzy_dsl::codegen::expand(&written, &full.to_string_lossy(), contents, lit.span()).into()
}
