// A property that does not hold fails the build with one error located at the property's
// line; the generated module is still emitted, so the use below adds no error of its own.
fuzzy_macros::fuzzy!("ui/property_bounds.fz");

fn main() {
    let _ = s::infer_y(0.5);
}
