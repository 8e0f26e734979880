// The macro takes a string literal.
fuzzy_macros::fuzzy!(rules / self_tuning);

fn main() {}
