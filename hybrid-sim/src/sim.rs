//! The simulation loop, the only place that owns time.
//!
//! The plant (eq. 2) is integrated with fixed-step RK4 at `dt` (default 0.1 ms); the
//! controller is sampled every `control_period` (default 1 ms, must be a whole multiple
//! of `dt`) and its torque is held constant in between (zero-order hold). At every
//! controller sample the force sensor is read, the controller updated, and one
//! [`TraceRow`] handed to the [`Observer`]. A diverging run (non-finite state or joint
//! speed above `max_joint_speed`) or a failing controller stops the run with a
//! [`RunStatus`] flag — never a panic.

use nalgebra::Vector2;
use thiserror::Error;

use crate::control::{ControlError, Controller, Measurement, Mode};
use crate::environment::ForceSensor;
use crate::integrator::DEFAULT_DT;
use crate::plant::{Plant, State};

/// Invalid simulation settings.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// `dt` must be positive and finite.
    #[error("integration step dt must be positive and finite, got {0}")]
    BadStep(f64),
    /// The controller period must be a positive whole multiple of `dt`.
    #[error("controller period {period} s is not a positive whole multiple of dt = {dt} s")]
    BadControlPeriod {
        /// Controller period (s).
        period: f64,
        /// Integration step (s).
        dt: f64,
    },
    /// Duration must be non-negative and finite.
    #[error("simulated duration must be non-negative and finite, got {0}")]
    BadDuration(f64),
    /// Initial state not finite.
    #[error("initial state is not finite")]
    BadInitialState,
    /// More samples than an in-memory trace may hold.
    #[error("{samples} controller samples exceed the in-memory trace limit of {limit} (use `hybrid-sim run`, which streams to disk, or a shorter t_end)")]
    TraceTooLong {
        /// Samples of the run.
        samples: usize,
        /// [`MAX_TRACE_SAMPLES`].
        limit: usize,
    },
    /// More RK4 steps than [`MAX_STEPS`].
    #[error("t_end / dt = {0:.3e} RK4 steps, more than the limit of {MAX_STEPS:.0e} per run")]
    TooManySteps(f64),
}

/// Most RK4 steps (`t_end / dt`) one run may take: 10⁸, about 15 s of computation
/// (10⁴ s simulated at the default 0.1 ms).
pub const MAX_STEPS: f64 = 1e8;

/// The energy guard trips when the plant's mechanical energy (arm + wall spring) exceeds
/// its initial value plus the work of the joint torques by more than
/// `ENERGY_GUARD_ABS + ENERGY_GUARD_REL × (|E₀| + Σ|work| + E_max)`: friction, wall damping and
/// the one-sided contact only remove energy, so only a numerically unstable integration can
/// create it.
pub const ENERGY_GUARD_REL: f64 = 0.1;
/// Absolute part of the energy guard (J); see [`ENERGY_GUARD_REL`].
pub const ENERGY_GUARD_ABS: f64 = 1.0;

/// Simulation settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimConfig {
    /// RK4 step (s).
    pub dt: f64,
    /// Controller sampling period (s); a whole multiple of `dt`.
    pub control_period: f64,
    /// Simulated duration (s).
    pub t_end: f64,
    /// Divergence guard: a joint speed above this (rad/s) stops the run.
    pub max_joint_speed: f64,
}

impl Default for SimConfig {
    /// `dt = 0.1 ms`, 1 kHz controller, 6 s, joint-speed guard 1000 rad/s.
    fn default() -> Self {
        Self {
            dt: DEFAULT_DT,
            control_period: 1e-3,
            t_end: 6.0,
            max_joint_speed: 1e3,
        }
    }
}

/// One logged controller sample.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TraceRow {
    /// Time (s).
    pub t: f64,
    /// Joint angle 1 (rad).
    pub q1: f64,
    /// Joint angle 2 (rad).
    pub q2: f64,
    /// Joint velocity 1 (rad/s).
    pub qd1: f64,
    /// Joint velocity 2 (rad/s).
    pub qd2: f64,
    /// True end-effector x = x_N (m).
    pub x: f64,
    /// True end-effector y = x_T (m).
    pub y: f64,
    /// Desired x_Nd (m).
    pub x_d: f64,
    /// Desired x_Td (m).
    pub y_d: f64,
    /// True normal contact force f_N (N).
    pub f: f64,
    /// Sensed normal force (N).
    pub f_meas: f64,
    /// Desired normal force f_Nd (N).
    pub f_d: f64,
    /// Tangent error e_T = y_d − y (m), true position.
    pub e_t: f64,
    /// Force error f_d − f (N), true force.
    pub e_f: f64,
    /// α of the normal loop, if the controller has one.
    pub alpha_n: Option<f64>,
    /// α of the tangent loop, if the controller has one.
    pub alpha_t: Option<f64>,
    /// Control mode.
    pub mode: Mode,
    /// Joint torque 1 (N·m).
    pub tau1: f64,
    /// Joint torque 2 (N·m).
    pub tau2: f64,
    /// Commanded normal acceleration a_N (m/s²).
    pub a_n: f64,
    /// Commanded tangent acceleration a_T (m/s²).
    pub a_t: f64,
}

/// Receives every controller sample.
pub trait Observer {
    /// Called once per controller sample, in time order.
    fn observe(&mut self, row: &TraceRow);
}

/// Observer that ignores everything.
#[derive(Debug, Default, Clone, Copy)]
pub struct NullObserver;

impl Observer for NullObserver {
    fn observe(&mut self, _row: &TraceRow) {}
}

/// Hands every sample to both observers, in order.
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn observe(&mut self, row: &TraceRow) {
        self.0.observe(row);
        self.1.observe(row);
    }
}

/// Hands every sample to a closure (e.g. a progress bar).
#[derive(Debug, Clone, Copy)]
pub struct FnObserver<F>(pub F);

impl<F: FnMut(&TraceRow)> Observer for FnObserver<F> {
    fn observe(&mut self, row: &TraceRow) {
        (self.0)(row);
    }
}

impl<O: Observer + ?Sized> Observer for &mut O {
    fn observe(&mut self, row: &TraceRow) {
        (**self).observe(row);
    }
}

/// Most samples an in-memory [`Trace`] is allowed to hold for `compare` (its figures need
/// the whole trace): 10⁶ samples, about 190 MB. `run` streams to disk and `sweep` keeps
/// only running metrics, so neither is limited by it.
pub const MAX_TRACE_SAMPLES: usize = 1_000_000;

/// A recorded time series.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Trace {
    /// Rows, one per controller sample.
    pub rows: Vec<TraceRow>,
}

impl Trace {
    /// An empty trace with room for `n` rows (no reallocation during a run of `n` samples),
    /// at most [`MAX_TRACE_SAMPLES`] reserved.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            rows: Vec::with_capacity(n.min(MAX_TRACE_SAMPLES)),
        }
    }
}

impl SimConfig {
    /// Number of controller samples of a run (`t_end / control_period + 1`), saturating.
    pub fn samples(&self) -> usize {
        let n = (self.t_end / self.control_period).floor();
        if (0.0..1e15).contains(&n) {
            n as usize + 1
        } else {
            usize::MAX
        }
    }
}

impl Observer for Trace {
    fn observe(&mut self, row: &TraceRow) {
        self.rows.push(*row);
    }
}

/// Why a run diverged.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum Divergence {
    /// The state became NaN or infinite.
    #[error("state became non-finite")]
    NonFiniteState,
    /// The plant gained energy that no torque supplied (numerical instability).
    #[error("mechanical energy {energy:.4e} J exceeds the initial energy plus the work of the joint torques, {budget:.4e} J")]
    EnergyGain {
        /// Energy of the arm and the wall's spring (J).
        energy: f64,
        /// Initial energy plus the work done by the torques (J).
        budget: f64,
    },
    /// A joint speed exceeded the guard.
    #[error("joint speed {speed:.3e} rad/s exceeds the limit {limit:.3e} rad/s")]
    JointSpeed {
        /// Largest |q̇_i| (rad/s).
        speed: f64,
        /// The guard (rad/s).
        limit: f64,
    },
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum RunStatus {
    /// Reached `t_end`.
    Completed,
    /// The plant state diverged at time `t`.
    Diverged {
        /// Time of the step that diverged (s).
        t: f64,
        /// Reason.
        reason: Divergence,
    },
    /// The controller returned an error at time `t`.
    ControllerFailed {
        /// Sample time (s).
        t: f64,
        /// The error.
        error: ControlError,
    },
}

impl RunStatus {
    /// True for [`RunStatus::Completed`].
    pub fn is_completed(&self) -> bool {
        matches!(self, Self::Completed)
    }
}

impl std::fmt::Display for RunStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Completed => write!(f, "completed"),
            Self::Diverged { t, reason } => write!(f, "diverged at t = {t:.4} s: {reason}"),
            Self::ControllerFailed { t, error } => {
                write!(f, "controller failed at t = {t:.4} s: {error}")
            }
        }
    }
}

/// Summary of a finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutcome {
    /// How the run ended.
    pub status: RunStatus,
    /// Last valid plant state.
    pub final_state: State,
    /// Time of the last valid state (s).
    pub t_final: f64,
    /// Number of controller samples taken.
    pub samples: usize,
}

/// Runs one simulation. Resets the controller and the sensor first.
pub fn run(
    plant: &Plant,
    sensor: &mut ForceSensor,
    controller: &mut dyn Controller,
    initial: State,
    cfg: &SimConfig,
    observer: &mut dyn Observer,
) -> Result<RunOutcome, SimError> {
    if !(cfg.dt.is_finite() && cfg.dt > 0.0) {
        return Err(SimError::BadStep(cfg.dt));
    }
    if !(cfg.t_end.is_finite() && cfg.t_end >= 0.0) {
        return Err(SimError::BadDuration(cfg.t_end));
    }
    let ratio = cfg.control_period / cfg.dt;
    let n_sub = ratio.round();
    if !(ratio.is_finite() && n_sub >= 1.0 && (ratio - n_sub).abs() < 1e-6 * n_sub) {
        return Err(SimError::BadControlPeriod {
            period: cfg.control_period,
            dt: cfg.dt,
        });
    }
    if !initial.is_finite() {
        return Err(SimError::BadInitialState);
    }
    let steps = (cfg.t_end / cfg.dt).round();
    if steps > MAX_STEPS {
        return Err(SimError::TooManySteps(steps));
    }
    let n_sub = n_sub as u64;
    let n_total = steps as u64;
    let mut stepper = plant.stepper();
    let e0 = plant.energy(&initial);
    let (mut work, mut work_abs, mut e_max) = (0.0, 0.0, e0.abs());
    let mut sample_q = initial.q;

    controller.reset();
    sensor.reset();

    let mut state = initial;
    let mut tau = Vector2::zeros();
    let mut samples = 0usize;
    let mut status = RunStatus::Completed;
    let mut t_final;

    // A speed limit that also rejects non-finite speeds on the fast path below.
    let fast_speed_limit = if cfg.max_joint_speed.is_finite() {
        cfg.max_joint_speed
    } else {
        f64::MAX
    };
    let mut k = 0u64;
    'run: loop {
        let t = k as f64 * cfg.dt;
        t_final = t;
        if k % n_sub == 0 {
            // Energy guard (see ENERGY_GUARD_REL): the torque held since the last sample
            // did exactly τ·Δq of work.
            let dw = tau.dot(&(state.q - sample_q));
            sample_q = state.q;
            work += dw;
            work_abs += dw.abs();
            stepper.sync(&state.q);
            let e = stepper.energy(&state);
            e_max = e_max.max(e.abs());
            let budget = e0 + work;
            if e - budget > ENERGY_GUARD_ABS + ENERGY_GUARD_REL * (e0.abs() + work_abs + e_max) {
                status = RunStatus::Diverged {
                    t,
                    reason: Divergence::EnergyGain { energy: e, budget },
                };
                break;
            }
            // The plant's and the controller's terms of `q` are those of the sync.
            let trig = *stepper.trig();
            let f_true = plant.contact_force_t(&state, &trig)[0];
            let f_meas = sensor.read(f_true);
            let meas = Measurement {
                q: state.q,
                qd: state.qd,
                force: f_meas,
            };
            let cmd = match controller.update_with_trig(t, &meas, &trig) {
                Ok(c) => c,
                Err(error) => {
                    status = RunStatus::ControllerFailed { t, error };
                    break;
                }
            };
            tau = cmd.tau;
            samples += 1;
            let x = plant.arm.h_t(&trig);
            observer.observe(&TraceRow {
                t,
                q1: state.q[0],
                q2: state.q[1],
                qd1: state.qd[0],
                qd2: state.qd[1],
                x: x[0],
                y: x[1],
                x_d: cmd.x_d[0],
                y_d: cmd.x_d[1],
                f: f_true,
                f_meas,
                f_d: cmd.f_d,
                e_t: cmd.x_d[1] - x[1],
                e_f: cmd.f_d - f_true,
                alpha_n: cmd.alpha.normal,
                alpha_t: cmd.alpha.tangent,
                mode: cmd.mode,
                tau1: tau[0],
                tau2: tau[1],
                a_n: cmd.a[0],
                a_t: cmd.a[1],
            });
        }
        if k == n_total {
            break;
        }
        // The RK4 steps up to the next controller sample (or the end).
        let until = (k + n_sub - k % n_sub).min(n_total);
        while k < until {
            let next = stepper.step(&state, &tau, cfg.dt);
            let [qd1, qd2] = [next.qd[0].abs(), next.qd[1].abs()];
            let plausible =
                qd1 <= fast_speed_limit && qd2 <= fast_speed_limit && next.q[0].is_finite() && next.q[1].is_finite();
            if !plausible {
                if let Some(reason) = divergence(&next, cfg.max_joint_speed) {
                    t_final = k as f64 * cfg.dt;
                    status = RunStatus::Diverged {
                        t: t_final + cfg.dt,
                        reason,
                    };
                    break 'run;
                }
            }
            state = next;
            k += 1;
        }
    }

    Ok(RunOutcome {
        status,
        final_state: state,
        t_final,
        samples,
    })
}

/// Why the state `next` of an RK4 step stops the run, if it does: non-finite, or a joint
/// speed above `limit`. Off the hot path: the loop calls it only when a cheaper test
/// has failed.
#[cold]
#[inline(never)]
fn divergence(next: &State, limit: f64) -> Option<Divergence> {
    if !next.is_finite() {
        return Some(Divergence::NonFiniteState);
    }
    let speed = next.qd.amax();
    (speed > limit).then_some(Divergence::JointSpeed { speed, limit })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Alphas, Command};
    use crate::dynamics::ArmParams;
    use crate::environment::Wall;

    /// Applies a constant, absurd torque: the arm spins up until the guard trips.
    struct Crazy;
    impl Controller for Crazy {
        fn name(&self) -> &str {
            "crazy"
        }
        fn reset(&mut self) {}
        fn update(&mut self, _t: f64, _m: &Measurement) -> Result<Command, ControlError> {
            Ok(Command {
                tau: Vector2::new(1e6, -1e6),
                a: Vector2::zeros(),
                mode: Mode::Free,
                t_sw: None,
                x_d: Vector2::zeros(),
                f_d: 0.0,
                alpha: Alphas::default(),
            })
        }
    }

    /// Zero torque (passive arm).
    struct Passive;
    impl Controller for Passive {
        fn name(&self) -> &str {
            "passive"
        }
        fn reset(&mut self) {}
        fn update(&mut self, t: f64, m: &Measurement) -> Result<Command, ControlError> {
            let mut c = Crazy.update(t, m)?;
            c.tau = Vector2::zeros();
            Ok(c)
        }
    }

    /// Produces NaN torque.
    struct NanTorque;
    impl Controller for NanTorque {
        fn name(&self) -> &str {
            "nan"
        }
        fn reset(&mut self) {}
        fn update(&mut self, t: f64, m: &Measurement) -> Result<Command, ControlError> {
            let mut c = Crazy.update(t, m)?;
            c.tau = Vector2::new(f64::NAN, 0.0);
            Ok(c)
        }
    }

    fn plant() -> Plant {
        Plant {
            arm: ArmParams::paper(),
            wall: Wall {
                x_e: 10.0,
                ..Wall::default()
            },
        }
    }

    fn init() -> State {
        State {
            q: Vector2::new(0.2, 1.0),
            qd: Vector2::zeros(),
        }
    }

    #[test]
    fn divergence_is_flagged_not_panicking() {
        let mut trace = Trace::default();
        let out = run(
            &plant(),
            &mut ForceSensor::ideal(),
            &mut Crazy,
            init(),
            &SimConfig::default(),
            &mut trace,
        )
        .unwrap();
        assert!(matches!(
            out.status,
            RunStatus::Diverged {
                reason: Divergence::JointSpeed { .. },
                ..
            }
        ));
        assert!(out.final_state.is_finite());
        let out = run(
            &plant(),
            &mut ForceSensor::ideal(),
            &mut NanTorque,
            init(),
            &SimConfig::default(),
            &mut NullObserver,
        )
        .unwrap();
        assert!(matches!(
            out.status,
            RunStatus::Diverged {
                reason: Divergence::NonFiniteState,
                ..
            }
        ));
        assert!(out.status.to_string().contains("diverged"));
    }

    #[test]
    fn sampling_and_config_checks() {
        let cfg = SimConfig {
            t_end: 0.01,
            ..SimConfig::default()
        };
        let mut trace = Trace::default();
        let out = run(
            &plant(),
            &mut ForceSensor::ideal(),
            &mut Passive,
            init(),
            &cfg,
            &mut trace,
        )
        .unwrap();
        assert!(out.status.is_completed());
        assert_eq!(trace.rows.len(), 11);
        assert!((trace.rows[10].t - 0.01).abs() < 1e-12);
        let bad = SimConfig {
            control_period: 1.5e-4,
            ..SimConfig::default()
        };
        assert!(matches!(
            run(
                &plant(),
                &mut ForceSensor::ideal(),
                &mut Crazy,
                init(),
                &bad,
                &mut NullObserver
            ),
            Err(SimError::BadControlPeriod { .. })
        ));
        let bad = SimConfig {
            dt: 0.0,
            ..SimConfig::default()
        };
        assert!(run(
            &plant(),
            &mut ForceSensor::ideal(),
            &mut Crazy,
            init(),
            &bad,
            &mut NullObserver
        )
        .is_err());
    }
}
