//! Hybrid force/position control of a two-link planar arm against a spring-like wall,
//! following "A Fuzzy Self-Tuning Hybrid Force/Position Controller for Robotic
//! Manipulator" (see `shared/paper.md`; equation numbers below refer to it).
//!
//! Modules, physics → control → I/O:
//! * [`dynamics`]: the arm of Appendix A (`M`, `Vm`, `G`, `F`, `h`, `J`, `J̇q̇`, IK);
//! * [`environment`]: the wall (eq. 17) and the force sensor;
//! * [`trajectory`]: the quintic of eq. (26) and the desired force profiles;
//! * [`plant`]: arm + wall, eq. (2);
//! * [`integrator`]: fixed-step RK4;
//! * [`control`]: the [`control::Controller`] trait, feedback linearisation (eq. 10/22)
//!   the PD hybrid controller (eqs. 14–16, 20–21) and the self-tuning fuzzy hybrid
//!   controller ([`control::fuzzy`], eqs. 22–25);
//! * [`sim`]: the loop (ZOH controller at its own rate, RK4 plant, observers);
//! * [`scenario`]: TOML scenario files;
//! * [`metrics`]: tracking/force metrics from a trace;
//! * [`compare`]: the PD-vs-fuzzy comparison (runs and the metrics table);
//! * [`output`]: CSV writing;
//! * [`plot`]: the figures of Figs. 6–9 (PNG/SVG) from finished traces;
//! * [`sweep`]: the Monte-Carlo robustness sweep (draws, parallel runs, summary);
//! * [`tune`]: tuning the fuzzy scaling factors on sweep draws (Nelder–Mead), held-out report;
//! * [`sweep_plot`]: the sweep's figures (ECDFs, error against wall stiffness);
//! * [`rules`]: the paper's Tables 1–2, compiled from `rules/self_tuning.fz` by `fuzzy!`.

#[cfg(feature = "cli")]
pub mod cli;
pub mod compare;
pub mod control;
pub mod draws;
pub mod dynamics;
pub mod environment;
pub mod integrator;
pub mod metrics;
pub mod output;
pub mod plant;
pub mod plot;
pub mod report;
pub mod rules;
pub mod scenario;
pub mod sim;
pub mod sweep;
pub mod sweep_plot;
pub mod trajectory;
pub mod tune;
