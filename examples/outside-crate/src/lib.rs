//! A `no_std` library whose fuzzy controllers are compiled from `rules/controller.fz` (a
//! rule table: the grid strategy) and `rules/tipper.fz` (smooth terms: the general
//! strategy, which calls the kernel).
#![no_std]

fuzzy::fuzzy!("rules/controller.fz");
fuzzy::fuzzy!("rules/tipper.fz");

/// The controller's action and gain for error `e` and change of error `de`.
pub fn control(e: f64, de: f64) -> (f64, f64) {
    let out = self_tuning::infer(e, de);
    (out.u, out.alpha)
}

/// The tip for a service rating in `[0, 10]`.
pub fn tip(service: f64) -> f64 {
    tipper::infer_tip(service)
}
