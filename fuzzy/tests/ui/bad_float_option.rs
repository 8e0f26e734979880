// A wrong number type, fixed point asked of `fuzzy!`, and an unknown option: each an
// error at the token that is wrong (the file is not read).
fuzzy_macros::fuzzy!("ui/unknown_term.fz", float = f16);
fuzzy_macros::fuzzy!("ui/unknown_term.fz", float = q15);
fuzzy_macros::fuzzy!("ui/unknown_term.fz", number = f32);
fuzzy_macros::fuzzy!("ui/unknown_term.fz", float = f32, float = f64);

fn main() {}
