//! The reserved words, once: the `.fz` language's (which `fz.pest` reserves in its
//! `keyword` rule; a test keeps the two equal) and Rust's (names become identifiers in the
//! generated code).

/// The keywords of the `.fz` language: not usable as names.
pub const FZ: &[&str] = &[
    "system",
    "input",
    "output",
    "in",
    "default",
    "triangles",
    "table",
    "if",
    "then",
    "is",
    "not",
    "and",
    "or",
    "with",
];

/// Words a Rust identifier may not be (the generated code names modules, arguments and
/// fields after systems and variables).
pub const RUST: &[&str] = &[
    "as", "async", "await", "break", "const", "continue", "crate", "dyn", "else", "enum", "extern", "false", "fn",
    "for", "if", "impl", "in", "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self",
    "static", "struct", "super", "trait", "true", "type", "unsafe", "use", "where", "while", "abstract", "become",
    "box", "do", "final", "gen", "macro", "override", "priv", "try", "typeof", "unsized", "virtual", "yield", "_",
];

/// Whether `name` is a `.fz` keyword.
pub fn is_fz(name: &str) -> bool {
    FZ.contains(&name)
}

/// Whether `name` is a Rust keyword (strict, reserved or `_`).
pub fn is_rust(name: &str) -> bool {
    RUST.contains(&name)
}

#[cfg(test)]
mod tests {
    /// The grammar's `keyword` rule lists exactly [`super::FZ`].
    #[test]
    fn grammar_reserves_exactly_these() {
        let pest = include_str!("fz.pest");
        let start = pest.find("keyword    = _{").expect("the keyword rule");
        let body = &pest[start..];
        let body = &body[..body.find('}').expect("end of the keyword rule")];
        let mut words: Vec<&str> = body.split('"').skip(1).step_by(2).collect();
        let mut want = super::FZ.to_vec();
        words.sort_unstable();
        want.sort_unstable();
        assert_eq!(words, want);
    }
}
