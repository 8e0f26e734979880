// The broken file fails the build with one located error; the skeleton module keeps the
// use below from adding errors of its own.
fuzzy_macros::fuzzy!("ui/unknown_term.fz");

fn main() {
    let out = ctl::infer(0.1, -0.2);
    let _ = (out.u, ctl::infer_u(0.1, -0.2));
}
