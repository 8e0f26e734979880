//! The `fuzzy!` macro: compiles a `.fz` rule file into Rust at build time.
//!
//! ```ignore
//! fuzzy_macros::fuzzy!("rules/self_tuning.fz"); // relative to the crate's Cargo.toml
//!
//! let out = self_tuning::infer(e, de); // one module per system, one argument per input
//! let (u, alpha) = (out.u, out.alpha); // one field per output
//! let u = self_tuning::infer_u(e, de); // or one output only
//!
//! fuzzy_macros::fuzzy!("rules/self_tuning.fz", float = f32); // the same API in f32
//! ```
//!
//! The macro is a thin shim: it reads the file and hands it to
//! [`fuzzy_dsl::codegen::expand`], which parses, checks and generates the code (or a
//! `compile_error!` carrying the same located diagnostics as `fz check`). The generated code
//! needs only `core`. See `docs/codegen.md` for the shape of the generated code.

use proc_macro::TokenStream;
use std::path::Path;

/// Compile the `.fz` file at the given path (relative to the invoking crate's
/// `CARGO_MANIFEST_DIR`) into one module per system: `fuzzy!("rules/x.fz")` in `f64`,
/// `fuzzy!("rules/x.fz", float = f32)` in `f32` (the same items, every `f64` an `f32`).
#[proc_macro]
pub fn fuzzy(input: TokenStream) -> TokenStream {
    let (lit, ft) = match syn::parse::Parser::parse(parse_fuzzy_args, input) {
        Ok(v) => v,
        Err(e) => return e.to_compile_error().into(),
    };
    let written = lit.value();
    // Read at expansion time (not `env!`), so the path is the invoking crate's.
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".to_string());
    let full = Path::new(&dir).join(&written);
    let contents = fuzzy_dsl::limits::read_source(&full);
    fuzzy_dsl::codegen::expand_as(&shown_path(&full), &full.to_string_lossy(), contents, lit.span(), ft).into()
}

/// The arguments of `fuzzy!`: the path, then optionally `, float = f64|f32` (and a
/// trailing comma). Each mistake is an error at the token that is wrong.
fn parse_fuzzy_args(s: syn::parse::ParseStream) -> syn::Result<(syn::LitStr, fuzzy_dsl::codegen::FloatType)> {
    let usage = "`fuzzy!` takes one string literal, the path of a .fz file, then optionally the number type: fuzzy!(\"rules/controller.fz\") or fuzzy!(\"rules/controller.fz\", float = f32)";
    let lit: syn::LitStr = s.parse().map_err(|e| syn::Error::new(e.span(), usage))?;
    let mut ft = fuzzy_dsl::codegen::FloatType::F64;
    if s.is_empty() {
        return Ok((lit, ft));
    }
    let _: syn::Token![,] = s.parse().map_err(|e| syn::Error::new(e.span(), usage))?;
    if s.is_empty() {
        return Ok((lit, ft));
    }
    let key: syn::Ident = s.parse().map_err(|e| syn::Error::new(e.span(), usage))?;
    if key != "float" {
        let msg = format!("unknown option `{key}` of `fuzzy!`: the only option is the number type, `float = f64` (the default) or `float = f32`");
        return Err(syn::Error::new(key.span(), msg));
    }
    let _: syn::Token![=] = s
        .parse()
        .map_err(|e| syn::Error::new(e.span(), "expected `=` after `float`, as in `float = f32`"))?;
    let value: syn::Ident = s
        .parse()
        .map_err(|e| syn::Error::new(e.span(), "expected a number type after `float =`: `f64` or `f32`"))?;
    ft = match fuzzy_dsl::codegen::FloatType::from_name(&value.to_string()) {
        Some(ft) => ft,
        None => {
            let hint = if matches!(value.to_string().as_str(), "q15" | "q31") {
                format!("; fixed point is `fuzzy_fixed!(\"{}\", {value})`", lit.value())
            } else {
                String::new()
            };
            let msg =
                format!("`float = {value}` is not a number type of `fuzzy!`: use `f64` (the default) or `f32`{hint}");
            return Err(syn::Error::new(value.span(), msg));
        }
    };
    if !s.is_empty() {
        let _: syn::Token![,] = s.parse().map_err(|e| syn::Error::new(e.span(), usage))?;
    }
    if !s.is_empty() {
        return Err(syn::Error::new(
            s.span(),
            "unexpected argument: `fuzzy!` takes the path and at most one option, `float = ...`",
        ));
    }
    Ok((lit, ft))
}

/// Compile the grid systems of a `.fz` file into integer-only fixed-point Rust:
/// `fuzzy_fixed!("rules/controller.fz", q15)` (or `q31`). One module per system with
/// `Output` (`i16` / `i32` fields), `infer`, `DEFAULT`, the scaling and the error bounds
/// (see `fuzzy_dsl::codegen::fixed` and `fuzzy_dsl::emit_c::fixed`).
#[proc_macro]
pub fn fuzzy_fixed(input: TokenStream) -> TokenStream {
    use syn::parse::Parser;
    let usage = "`fuzzy_fixed!` takes a path and a number type: fuzzy_fixed!(\"rules/controller.fz\", q15) (or q31)";
    let parser = |s: syn::parse::ParseStream| {
        let lit: syn::LitStr = s.parse()?;
        let _: syn::Token![,] = s.parse()?;
        let ty: syn::Ident = s.parse()?;
        Ok((lit, ty))
    };
    let (lit, ty) = match parser.parse(input) {
        Ok(v) => v,
        Err(e) => return syn::Error::new(e.span(), usage).to_compile_error().into(),
    };
    let number = match ty.to_string().as_str() {
        "q15" => fuzzy_dsl::emit_c::Number::Q15,
        "q31" => fuzzy_dsl::emit_c::Number::Q31,
        _ => return syn::Error::new(ty.span(), usage).to_compile_error().into(),
    };
    let written = lit.value();
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".to_string());
    let full = Path::new(&dir).join(&written);
    let contents = fuzzy_dsl::limits::read_source(&full);
    fuzzy_dsl::codegen::fixed::expand(
        &shown_path(&full),
        &full.to_string_lossy(),
        contents,
        lit.span(),
        number,
    )
    .into()
}

/// The path as the macro's messages show it: relative to the directory cargo runs `rustc`
/// in (the workspace root, to which cargo's own messages are relative) when the file lies
/// below it, else absolute. So `path:line:col` resolves from where `cargo build` was run.
fn shown_path(full: &Path) -> String {
    let file = std::fs::canonicalize(full).unwrap_or_else(|_| full.to_path_buf());
    let cwd = std::env::current_dir().and_then(std::fs::canonicalize);
    let shown = match &cwd {
        Ok(cwd) => file.strip_prefix(cwd).unwrap_or(&file),
        Err(_) => &file,
    };
    shown.to_string_lossy().into_owned()
}

#[cfg(test)]
mod tests {
    use super::shown_path;

    /// Below rustc's working directory a path is shown relative to it (as cargo shows the
    /// crate's own files); elsewhere absolute. The only test here that uses the working
    /// directory, so reading it is safe.
    #[test]
    fn paths_resolve_from_where_cargo_runs_rustc() {
        let cwd = std::fs::canonicalize(std::env::current_dir().unwrap()).unwrap();
        let manifest = cwd.join("src/lib.rs");
        assert_eq!(shown_path(&manifest), "src/lib.rs");
        let outside = std::env::temp_dir().join("fuzzy-macros-shown-path.fz");
        std::fs::write(&outside, "").unwrap();
        let shown = shown_path(&outside);
        assert!(std::path::Path::new(&shown).is_absolute(), "{shown}");
        assert!(shown.ends_with("fuzzy-macros-shown-path.fz"), "{shown}");
        let missing = cwd.join("no/such/file.fz");
        assert_eq!(shown_path(&missing), "no/such/file.fz");
        std::fs::remove_file(&outside).ok();
    }
}
