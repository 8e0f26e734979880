//! Controllers: the [`Controller`] trait, the shared hybrid machinery ([`HybridCore`]:
//! contact detection, desired values, task errors, and the feedback-linearising law of
//! eq. (10)/(22)), and the conventional PD hybrid force/position controller
//! ([`PdHybrid`], eqs. 14–16 and 20–21).
//!
//! Task frame: index 0 is the normal direction `N` (= x, wall normal +x), index 1 the
//! tangent direction `T` (= y), so `a = [a_N, a_T]` as in the paper (`x = [x_N, x_T]`).
//!
//! A later controller (e.g. the self-tuning fuzzy controller of eqs. 22–25) only needs to
//! hold a [`HybridCore`], call [`HybridCore::context`] to get the errors `e`, `ė` of
//! eq. (13)/(20), compute `ast = [a_NZ, a_TZ]` and call [`HybridCore::command`], reporting
//! its two output scaling factors in [`Alphas`].

pub mod fuzzy;

use nalgebra::Vector2;
use thiserror::Error;

use crate::dynamics::{ArmParams, KinematicsError, Trig};
use crate::trajectory::{Sample, TaskReference};

/// Errors raised while computing a control command.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// The controller's model Jacobian is singular, so eq. (10) cannot be applied.
    #[error("feedback linearisation (eq. 10) failed: {0}")]
    Kinematics(#[from] KinematicsError),
    /// A measurement was NaN or infinite.
    #[error("non-finite measurement: {0}")]
    NonFiniteMeasurement(&'static str),
    /// The controller produced a non-finite command.
    #[error("controller produced a non-finite torque")]
    NonFiniteTorque,
}

/// What the controller sees at a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Joint angles `q` (rad).
    pub q: Vector2<f64>,
    /// Joint velocities `q̇` (rad/s).
    pub qd: Vector2<f64>,
    /// Sensed normal force `f_N` (N), the force the end effector exerts on the wall
    /// (positive pushing into it), possibly noisy.
    pub force: f64,
}

/// Control mode of the hybrid controller.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mode {
    /// `t < t_sw`: position control in both directions (eqs. 15–16).
    Free,
    /// `t ≥ t_sw`: force control in the normal direction (eq. 21), position in the tangent.
    Contact,
}

/// Output scaling factors `α` of a self-tuning controller (eqs. 24–25), for logging.
/// `None` for controllers that have none (PD).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Alphas {
    /// `α` of the normal-direction loop (force after contact, position before).
    pub normal: Option<f64>,
    /// `α` of the tangent-direction position loop.
    pub tangent: Option<f64>,
}

/// A controller's output at a sample: the joint torque plus logged quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Joint torque `τ` (N·m), held constant until the next sample (ZOH).
    pub tau: Vector2<f64>,
    /// Commanded task acceleration `a = [a_N, a_T]` (m/s²) fed to eq. (10)/(22).
    pub a: Vector2<f64>,
    /// Control mode.
    pub mode: Mode,
    /// Detected contact time `t_sw` (s), if any.
    pub t_sw: Option<f64>,
    /// Desired position `[x_Nd, x_Td]` (m).
    pub x_d: Vector2<f64>,
    /// Desired normal force `f_Nd` (N).
    pub f_d: f64,
    /// Output scaling factors (self-tuning controllers only).
    pub alpha: Alphas,
}

/// A sampled controller. `update` is called once per controller sample by the simulation
/// loop ([`crate::sim`]); its torque is held (zero-order hold) until the next sample.
pub trait Controller {
    /// Short identifier (e.g. `"pd"`).
    fn name(&self) -> &str;
    /// Clears internal state (contact latch, filters, …) before a new run.
    fn reset(&mut self);
    /// Computes the command at time `t` from the measurement.
    fn update(&mut self, t: f64, meas: &Measurement) -> Result<Command, ControlError>;

    /// [`Controller::update`] given the sines and cosines of `meas.q`, which the
    /// simulation loop has already evaluated for the plant: the same command, without
    /// evaluating them again. The default ignores `trig`.
    fn update_with_trig(&mut self, t: f64, meas: &Measurement, trig: &Trig) -> Result<Command, ControlError> {
        let _ = trig;
        self.update(t, meas)
    }
}

/// Contact detection from the force sensor: latches `t_sw` at the first sample where the
/// sensed force exceeds `threshold` (N). Once latched it stays latched (no return to free
/// motion), as in the paper's single switch at `t_sw`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactDetector {
    /// Detection threshold on the sensed normal force (N).
    pub threshold: f64,
    t_sw: Option<f64>,
}

/// Default contact-detection threshold: 0.05 N (50 µm of penetration at `k_e = 1000`).
pub const DEFAULT_CONTACT_THRESHOLD: f64 = 0.05;

impl ContactDetector {
    /// New detector with the given threshold (N).
    pub fn new(threshold: f64) -> Self {
        Self { threshold, t_sw: None }
    }

    /// Feeds one sample; returns the latched `t_sw`.
    pub fn observe(&mut self, t: f64, force: f64) -> Option<f64> {
        if self.t_sw.is_none() && force > self.threshold {
            self.t_sw = Some(t);
        }
        self.t_sw
    }

    /// Latched switching time.
    pub fn t_sw(&self) -> Option<f64> {
        self.t_sw
    }

    /// Clears the latch.
    pub fn reset(&mut self) {
        self.t_sw = None;
    }
}

/// Task-space quantities at one controller sample, computed with the controller's model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaskContext {
    /// Sample time (s).
    pub t: f64,
    /// Sines and cosines of the measured `q`, shared with the torque of eq. (10)
    /// ([`HybridCore::command`]).
    pub trig: Trig,
    /// Measured task position `x = ĥ(q) = [x_N, x_T]` (m).
    pub x: Vector2<f64>,
    /// Task velocity `ẋ = Ĵ(q) q̇` (m/s).
    pub xd: Vector2<f64>,
    /// Desired `[x_Nd, x_Td]` samples (position, velocity, acceleration).
    pub desired: [Sample; 2],
    /// Desired normal force `f_Nd`, `ḟ_Nd`, `f̈_Nd` (zero before `t_sw`).
    pub force_d: Sample,
    /// Sensed normal force `f_N` (N).
    pub f_meas: f64,
    /// Mode at this sample.
    pub mode: Mode,
    /// Latched contact time.
    pub t_sw: Option<f64>,
    /// Position errors `e = x_d − x` (eq. 13), `[e_N, e_T]`.
    pub e_pos: Vector2<f64>,
    /// Position error rates `ė = ẋ_d − ẋ` (eq. 13).
    pub e_pos_dot: Vector2<f64>,
    /// Force error `e_N = f_Nd − f_N` (eq. 20).
    pub e_force: f64,
    /// Force error rate `ė_N = ḟ_Nd − ḟ_N`, with `ḟ_N` estimated as `k̂_e ẋ_N` (eq. 17
    /// differentiated with the controller's stiffness estimate; avoids differentiating the
    /// noisy force signal).
    pub e_force_dot: f64,
}

/// Parts shared by every hybrid controller: the controller's arm model, the reference,
/// the stiffness estimate `k̂_e` and the contact detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HybridCore {
    /// The controller's model of the arm (`M̂`, `V̂m`, `Ĝ`, `F̂`, `Ĵ`); may differ from
    /// the plant.
    pub model: ArmParams,
    /// Desired trajectories.
    pub reference: TaskReference,
    /// Controller's estimate `k̂_e` of the wall stiffness (N/m).
    pub ke_hat: f64,
    /// Contact detector (latches `t_sw`).
    pub detector: ContactDetector,
}

impl HybridCore {
    /// New core with a fresh detector.
    pub fn new(model: ArmParams, reference: TaskReference, ke_hat: f64, threshold: f64) -> Self {
        Self {
            model,
            reference,
            ke_hat,
            detector: ContactDetector::new(threshold),
        }
    }

    /// Clears the contact latch.
    pub fn reset(&mut self) {
        self.detector.reset();
    }

    /// Updates contact detection and computes the task errors of eqs. (13) and (20).
    pub fn context(&mut self, t: f64, meas: &Measurement) -> Result<TaskContext, ControlError> {
        self.context_with_trig(t, meas, &Trig::new(&meas.q))
    }

    /// [`HybridCore::context`] with the trigonometric terms `trig` of `meas.q` already
    /// evaluated.
    pub fn context_with_trig(&mut self, t: f64, meas: &Measurement, trig: &Trig) -> Result<TaskContext, ControlError> {
        if !(meas.q.iter().all(|v| v.is_finite())) {
            return Err(ControlError::NonFiniteMeasurement("q"));
        }
        if !(meas.qd.iter().all(|v| v.is_finite())) {
            return Err(ControlError::NonFiniteMeasurement("q̇"));
        }
        if !meas.force.is_finite() {
            return Err(ControlError::NonFiniteMeasurement("force"));
        }
        let t_sw = self.detector.observe(t, meas.force);
        let mode = if t_sw.is_some() { Mode::Contact } else { Mode::Free };
        let trig = *trig;
        let x = self.model.h_t(&trig);
        let xd = self.model.J_t(&trig) * meas.qd;
        let desired = self.reference.position(t);
        let force_d = self.reference.force.eval(t, t_sw);
        let e_pos = Vector2::new(desired[0].pos - x[0], desired[1].pos - x[1]);
        let e_pos_dot = Vector2::new(desired[0].vel - xd[0], desired[1].vel - xd[1]);
        let e_force = force_d.pos - meas.force;
        let e_force_dot = force_d.vel - self.ke_hat * xd[0];
        Ok(TaskContext {
            t,
            trig,
            x,
            xd,
            desired,
            force_d,
            f_meas: meas.force,
            mode,
            t_sw,
            e_pos,
            e_pos_dot,
            e_force,
            e_force_dot,
        })
    }

    /// Feedback-linearising torque of eq. (10)/(22) with the controller's model:
    /// `τ = M̂ Ĵ⁻¹ (a − Ĵ̇q̇) + V̂m q̇ + Ĝ + F̂(q̇) + Ĵᵀ f_meas`, `f_meas = (f_N, 0)`.
    pub fn torque(&self, meas: &Measurement, a: &Vector2<f64>) -> Result<Vector2<f64>, ControlError> {
        feedback_linearisation(&self.model, meas, a)
    }

    /// Builds the full [`Command`] for a task acceleration `a = [a_N, a_T]`; `ctx` is
    /// [`HybridCore::context`] of the same `meas` (its trigonometric terms are reused).
    pub fn command(
        &self,
        ctx: &TaskContext,
        meas: &Measurement,
        a: Vector2<f64>,
        alpha: Alphas,
    ) -> Result<Command, ControlError> {
        let tau = feedback_linearisation_t(&self.model, meas, &ctx.trig, &a)?;
        Ok(Command {
            tau,
            a,
            mode: ctx.mode,
            t_sw: ctx.t_sw,
            x_d: Vector2::new(ctx.desired[0].pos, ctx.desired[1].pos),
            f_d: ctx.force_d.pos,
            alpha,
        })
    }
}

/// Eq. (10)/(22): `τ = M̂ Ĵ⁻¹ (a − Ĵ̇q̇) + V̂m q̇ + Ĝ + F̂(q̇) + Ĵᵀ f` with `f = (f_N, 0)`
/// the measured contact force. A singular `Ĵ` gives [`ControlError::Kinematics`].
pub fn feedback_linearisation(
    model: &ArmParams,
    meas: &Measurement,
    a: &Vector2<f64>,
) -> Result<Vector2<f64>, ControlError> {
    feedback_linearisation_t(model, meas, &Trig::new(&meas.q), a)
}

/// [`feedback_linearisation`] with the trigonometric terms `t` of `meas.q` already computed.
fn feedback_linearisation_t(
    model: &ArmParams,
    meas: &Measurement,
    t: &Trig,
    a: &Vector2<f64>,
) -> Result<Vector2<f64>, ControlError> {
    let q = &meas.q;
    let qd = &meas.qd;
    let t = *t;
    let j = model.J_t(&t);
    let j_inv = model.invert_jacobian(&j, q)?;
    let f = Vector2::new(meas.force, 0.0);
    let qdd = j_inv * (a - model.Jdot_qdot_t(&t, qd));
    let tau = model.M_t(&t) * qdd + model.Vm_t(&t, qd) * qd + model.G_t(&t) + model.F(qd) + j.transpose() * f;
    if tau.iter().all(|v| v.is_finite()) {
        Ok(tau)
    } else {
        Err(ControlError::NonFiniteTorque)
    }
}

/// A proportional/derivative gain pair.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdPair {
    /// Proportional gain `K_p`.
    pub kp: f64,
    /// Derivative gain `K_v`.
    pub kv: f64,
}

impl Default for PdPair {
    /// Section 4: `k_p = 100`, `k_v = 20`.
    fn default() -> Self {
        Self { kp: 100.0, kv: 20.0 }
    }
}

/// Gains of the PD hybrid controller; the paper uses `k_p = 100`, `k_v = 20` in every loop.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PdGains {
    /// `K_Tp`, `K_Tv` of eq. (15).
    pub tangent: PdPair,
    /// `K_Np`, `K_Nv` of eq. (16) (normal position, free motion).
    pub normal_position: PdPair,
    /// `K_Np`, `K_Nv` of eq. (21) (normal force, after contact).
    pub normal_force: PdPair,
}

/// Conventional PD hybrid force/position controller (Section 2):
/// * tangent, always: `a_T = ẍ_Td + K_Tv ė_T + K_Tp e_T` (eq. 15);
/// * normal, `t < t_sw`: `a_N = ẍ_Nd + K_Nv ė_N + K_Np e_N` (eq. 16);
/// * normal, `t ≥ t_sw`: `a_N = (1/k̂_e)(f̈_Nd + K_Nv ė_N + K_Np e_N)` with
///   `e_N = f_Nd − f_N` (eqs. 20–21) and `ė_N = ḟ_Nd − k̂_e ẋ_N`;
///
/// then `τ` from eq. (10).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdHybrid {
    /// Shared hybrid machinery.
    pub core: HybridCore,
    /// Loop gains.
    pub gains: PdGains,
}

impl PdHybrid {
    /// New PD hybrid controller.
    pub fn new(core: HybridCore, gains: PdGains) -> Self {
        Self { core, gains }
    }

    /// Task acceleration `a = [a_N, a_T]` for a context (eqs. 15, 16, 21).
    pub fn task_acceleration(&self, ctx: &TaskContext) -> Vector2<f64> {
        let g = &self.gains;
        let a_t = ctx.desired[1].acc + g.tangent.kv * ctx.e_pos_dot[1] + g.tangent.kp * ctx.e_pos[1];
        let a_n = match ctx.mode {
            Mode::Free => {
                ctx.desired[0].acc + g.normal_position.kv * ctx.e_pos_dot[0] + g.normal_position.kp * ctx.e_pos[0]
            }
            Mode::Contact => {
                (ctx.force_d.acc + g.normal_force.kv * ctx.e_force_dot + g.normal_force.kp * ctx.e_force)
                    / self.core.ke_hat
            }
        };
        Vector2::new(a_n, a_t)
    }
}

impl Controller for PdHybrid {
    fn name(&self) -> &str {
        "pd"
    }

    fn reset(&mut self) {
        self.core.reset();
    }

    fn update(&mut self, t: f64, meas: &Measurement) -> Result<Command, ControlError> {
        self.update_with_trig(t, meas, &Trig::new(&meas.q))
    }

    fn update_with_trig(&mut self, t: f64, meas: &Measurement, trig: &Trig) -> Result<Command, ControlError> {
        let ctx = self.core.context_with_trig(t, meas, trig)?;
        let a = self.task_acceleration(&ctx);
        self.core.command(&ctx, meas, a, Alphas::default())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::Elbow;
    use crate::trajectory::{ForceProfile, ForceShape, Quintic};

    fn reference() -> TaskReference {
        TaskReference {
            normal: Quintic::new(1.0, 0.0, 1.201, 2.0).unwrap(),
            tangent: Quintic::new(0.2, 0.0, 1.0, 5.0).unwrap(),
            force: ForceProfile::new(ForceShape::Exponential, 10.0, 0.5).unwrap(),
        }
    }

    #[test]
    fn feedback_linearisation_gives_commanded_acceleration() {
        let arm = ArmParams::paper();
        let q = arm.inverse_kinematics(&Vector2::new(1.1, 0.4), Elbow::Down).unwrap();
        let meas = Measurement {
            q,
            qd: Vector2::new(0.3, -0.4),
            force: 3.0,
        };
        let a = Vector2::new(0.5, -0.25);
        let tau = feedback_linearisation(&arm, &meas, &a).unwrap();
        // Apply to the same arm with the same contact force: ẍ must equal a (eq. 11).
        let f = Vector2::new(3.0, 0.0);
        let rhs = tau - arm.Vm(&q, &meas.qd) * meas.qd - arm.G(&q) - arm.J(&q).transpose() * f;
        let qdd = arm.M(&q).try_inverse().unwrap() * rhs;
        let xdd = arm.J(&q) * qdd + arm.Jdot_qdot(&q, &meas.qd);
        assert!((xdd - a).norm() < 1e-12);
    }

    #[test]
    fn singular_jacobian_gives_typed_error() {
        let mut c = PdHybrid::new(
            HybridCore::new(ArmParams::paper(), reference(), 1000.0, 0.05),
            PdGains::default(),
        );
        let meas = Measurement {
            q: Vector2::new(0.1, 0.0),
            qd: Vector2::zeros(),
            force: 0.0,
        };
        let err = c.update(0.0, &meas).unwrap_err();
        assert!(matches!(
            err,
            ControlError::Kinematics(KinematicsError::SingularJacobian { .. })
        ));
        assert!(err.to_string().contains("singular"));
    }

    #[test]
    fn contact_latches_and_switches_law() {
        let arm = ArmParams::paper();
        let mut c = PdHybrid::new(HybridCore::new(arm, reference(), 800.0, 0.05), PdGains::default());
        let q = arm.inverse_kinematics(&Vector2::new(1.2, 0.5), Elbow::Down).unwrap();
        let mut meas = Measurement {
            q,
            qd: Vector2::zeros(),
            force: 0.01,
        };
        let c0 = c.update(1.0, &meas).unwrap();
        assert_eq!(c0.mode, Mode::Free);
        meas.force = 0.2;
        let c1 = c.update(1.001, &meas).unwrap();
        assert_eq!(c1.mode, Mode::Contact);
        assert_eq!(c1.t_sw, Some(1.001));
        // at t_sw: f_d = 0, ḟ_d = 20, f̈_d = −40 → a_N = (−40 + 20·20 + 100·(0 − 0.2))/800
        assert!((c1.a[0] - (-40.0 + 400.0 - 20.0) / 800.0).abs() < 1e-12);
        meas.force = 0.0;
        let c2 = c.update(1.002, &meas).unwrap();
        assert_eq!(c2.mode, Mode::Contact, "latched");
        c.reset();
        assert_eq!(c.update(1.003, &meas).unwrap().mode, Mode::Free);
    }

    #[test]
    fn non_finite_measurement_rejected() {
        let mut c = PdHybrid::new(
            HybridCore::new(ArmParams::paper(), reference(), 1000.0, 0.05),
            PdGains::default(),
        );
        let meas = Measurement {
            q: Vector2::new(0.1, 1.0),
            qd: Vector2::new(f64::NAN, 0.0),
            force: 0.0,
        };
        assert!(matches!(
            c.update(0.0, &meas),
            Err(ControlError::NonFiniteMeasurement(_))
        ));
    }
}
