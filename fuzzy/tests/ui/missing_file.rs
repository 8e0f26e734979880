// A path that does not exist, relative to the crate's Cargo.toml.
fuzzy_macros::fuzzy!("ui/no_such_file.fz");

fn main() {}
