//! Two-link planar arm of the paper's Appendix A: rigid-body dynamics (eq. 1/2 terms
//! `M`, `Vm`, `G`, `F`) and kinematics (`h`, eq. 4; `J`, eq. 6; `J̇q̇`, eq. 7).
//!
//! Conventions (Fig. 2 of the paper, made explicit here):
//! * both joints rotate about +z, gravity `g = 9.81 m/s²` acts along −y;
//! * `q1` is the angle of link 1 measured from +x, `q2` is the angle of link 2 *relative
//!   to link 1*;
//! * `h(q) = (L1 c1 + L2 c12, L1 s1 + L2 s12)`.
//!
//! Everything uses nalgebra's fixed-size [`Vector2`]/[`Matrix2`]: no heap allocation.
//! Function names `M`, `Vm`, `G`, `F`, `J` follow the paper, hence `non_snake_case`.
#![allow(non_snake_case)]

use nalgebra::{Matrix2, Vector2};
use thiserror::Error;

/// Standard gravity used by the paper's model (m/s²), acting along −y.
pub const GRAVITY: f64 = 9.81;

/// Errors raised by kinematic computations.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KinematicsError {
    /// The Jacobian is (numerically) singular, so eq. (8)/(10) cannot be evaluated.
    #[error("Jacobian J(q) is singular at q = ({q1:.6}, {q2:.6}) rad (det J = {det:.3e}); eq. (10) needs J⁻¹")]
    SingularJacobian {
        /// Joint angle 1 (rad).
        q1: f64,
        /// Joint angle 2 (rad).
        q2: f64,
        /// Determinant of J.
        det: f64,
    },
    /// The Cartesian target lies outside the annulus `|L1 − L2| ≤ r ≤ L1 + L2`.
    #[error("target ({x:.6}, {y:.6}) m is out of reach: distance {r:.6} m not in [{r_min:.6}, {r_max:.6}] m")]
    OutOfReach {
        /// Target x (m).
        x: f64,
        /// Target y (m).
        y: f64,
        /// Distance of the target from the base (m).
        r: f64,
        /// Inner reach radius |L1 − L2| (m).
        r_min: f64,
        /// Outer reach radius L1 + L2 (m).
        r_max: f64,
    },
    /// A non-finite input was given.
    #[error("non-finite input to kinematics: ({x}, {y})")]
    NonFinite {
        /// First component.
        x: f64,
        /// Second component.
        y: f64,
    },
}

/// Elbow branch selected by the inverse kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Elbow {
    /// `q2 ∈ [0, π]` (positive relative elbow angle). For a target to the right of the
    /// base (x > 0) the elbow lies clockwise of the base→target line, i.e. *below* it.
    /// This is the default branch.
    #[default]
    Down,
    /// `q2 ∈ [−π, 0]`: elbow counter-clockwise of the base→target line (above it for x > 0).
    Up,
}

/// Per-joint friction `F(q̇)` of eq. (1)/(2): `F_i = b_i q̇_i + c_i sign(q̇_i)`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointFriction {
    /// Viscous coefficients `b_i` (N·m·s/rad).
    pub viscous: Vector2<f64>,
    /// Coulomb levels `c_i` (N·m); `sign(0) = 0`.
    pub coulomb: Vector2<f64>,
}

impl JointFriction {
    /// No friction (the paper's model).
    pub fn none() -> Self {
        Self::default()
    }

    /// Friction torque `F(q̇)`.
    pub fn torque(&self, qd: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(self.joint(0, qd[0]), self.joint(1, qd[1]))
    }

    /// Friction torque `b_i q̇_i + c_i sign(q̇_i)` of joint `i` (0 or 1) at speed `v`
    /// (`sign(0) = sign(NaN) = 0`). The integrator's stages evaluate it eight times per
    /// step: the Coulomb term is skipped when `c_i = 0` (the same for a whole run, so the
    /// branch is predicted) and its sign is taken without a branch on `v`.
    #[inline(always)]
    pub fn joint(&self, i: usize, v: f64) -> f64 {
        let viscous = self.viscous[i] * v;
        if self.coulomb[i] == 0.0 {
            return viscous;
        }
        let sgn = if v.abs() > 0.0 { 1f64.copysign(v) } else { 0.0 };
        viscous + self.coulomb[i] * sgn
    }
}

/// The sines and cosines of a configuration `q`, computed once (two `sin_cos` calls) and
/// shared by `h`, `J`, `J̇q̇`, `M`, `Vm` and `G` (the `*_t` methods of [`ArmParams`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trig {
    /// `sin q1`.
    pub s1: f64,
    /// `cos q1`.
    pub c1: f64,
    /// `sin(q1 + q2)`.
    pub s12: f64,
    /// `cos(q1 + q2)`.
    pub c12: f64,
    /// `sin q2` (from the angle-difference identity).
    pub s2: f64,
    /// `cos q2`.
    pub c2: f64,
}

impl Trig {
    /// Trigonometric terms of `q`.
    #[inline]
    pub fn new(q: &Vector2<f64>) -> Self {
        let (s1, c1) = q[0].sin_cos();
        let (s12, c12) = (q[0] + q[1]).sin_cos();
        // q2 = (q1 + q2) − q1
        let s2 = s12 * c1 - c12 * s1;
        let c2 = c12 * c1 + s12 * s1;
        Self {
            s1,
            c1,
            s12,
            c12,
            s2,
            c2,
        }
    }
}

impl Trig {
    /// The six terms `[s1, c1, s12, c12, s2, c2]`, for tests that compare two sets term by
    /// term (the exhaustive pattern makes a new field a compile error here).
    #[cfg(test)]
    pub(crate) fn fields(&self) -> [f64; 6] {
        let Self {
            s1,
            c1,
            s12,
            c12,
            s2,
            c2,
        } = *self;
        [s1, c1, s12, c12, s2, c2]
    }

    /// Largest angle increment (rad) for which [`Trig::near`] uses the addition formulas;
    /// beyond it, it falls back to [`Trig::new`].
    pub const NEAR_LIMIT: f64 = 2e-3;

    /// Trigonometric terms of `q` from those of a nearby configuration `base` (with
    /// angles `base_q`), by the angle-addition formulas with Taylor polynomials for the
    /// small increments (degree 5/6: truncation error below 3e-23 for increments up to
    /// [`Trig::NEAR_LIMIT`], i.e. joint speeds up to 40 rad/s at dt = 0.1 ms; the result agrees with [`Trig::new`] to a few ulps). Used by
    /// the integrator for the RK4 stages, whose angles differ from the step's start by
    /// `O(q̇ dt)`; for `q == base_q` it returns `base` exactly.
    #[inline]
    pub fn near(base: &Trig, base_q: &Vector2<f64>, q: &Vector2<f64>) -> Self {
        if q == base_q {
            // The first RK4 stage: the same numbers the formulas below would give.
            return *base;
        }
        let d1 = q[0] - base_q[0];
        let d12 = (q[0] + q[1]) - (base_q[0] + base_q[1]);
        if !(d1.abs() <= Self::NEAR_LIMIT && d12.abs() <= Self::NEAR_LIMIT) {
            return Self::new(q);
        }
        base.rotated(d1, d12)
    }

    /// The terms of the configuration whose `q1` is `d1` and whose `q1 + q2` is `d12` away
    /// from this one's, by the angle-addition formulas with Taylor polynomials of the
    /// increments (valid for increments up to [`Trig::NEAR_LIMIT`], not checked; see
    /// [`Trig::near`]). Zero increments give back exactly these terms.
    #[inline(always)]
    pub fn rotated(&self, d1: f64, d12: f64) -> Self {
        self.rotated_by(small_sin_cos(d1), small_sin_cos(d12))
    }

    /// The angle-addition formulas for increments of `q1` and `q1 + q2` with the given
    /// `(sin, cos)`.
    #[inline(always)]
    fn rotated_by(&self, (sd1, cd1): (f64, f64), (sd12, cd12): (f64, f64)) -> Self {
        let s1 = self.s1 * cd1 + self.c1 * sd1;
        let c1 = self.c1 * cd1 - self.s1 * sd1;
        let s12 = self.s12 * cd12 + self.c12 * sd12;
        let c12 = self.c12 * cd12 - self.s12 * sd12;
        Self {
            s1,
            c1,
            s12,
            c12,
            s2: s12 * c1 - c12 * s1,
            c2: c12 * c1 + s12 * s1,
        }
    }
}

/// Configuration-independent products of the Appendix A parameters, computed once per
/// run so that the integrator's hot path ([`crate::plant::Stepper`]) only multiplies them
/// by the trigonometric terms.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmCoeffs {
    /// `m1 lc1² + m2 (l1² + lc2²) + I1 + I2` (constant part of `M11`).
    pub m11: f64,
    /// `m2 l1 lc2` (the `C2`/`S2` coefficient of `M11/2`, `M12`, `Vm`).
    pub h: f64,
    /// `m2 lc2² + I2` (`M22`, constant part of `M12`).
    pub m22: f64,
    /// `g (m1 lc1 + m2 l1)`.
    pub g1: f64,
    /// `g m2 lc2`.
    pub g2: f64,
    /// `L1`.
    pub l1: f64,
    /// `L2`.
    pub l2: f64,
    /// Joint friction.
    pub friction: JointFriction,
}

impl ArmCoeffs {
    /// Coefficients of `arm`.
    pub fn new(arm: &ArmParams) -> Self {
        Self {
            m11: arm.m1 * arm.lc1 * arm.lc1 + arm.m2 * (arm.l1 * arm.l1 + arm.lc2 * arm.lc2) + arm.i1 + arm.i2,
            h: arm.m2 * arm.l1 * arm.lc2,
            m22: arm.m2 * arm.lc2 * arm.lc2 + arm.i2,
            g1: arm.g * (arm.m1 * arm.lc1 + arm.m2 * arm.l1),
            g2: arm.g * arm.m2 * arm.lc2,
            l1: arm.l1,
            l2: arm.l2,
            friction: arm.friction,
        }
    }
}

/// `(sin d, cos d)` for small `|d|` (≤ [`Trig::NEAR_LIMIT`]) by Taylor polynomials.
#[inline(always)]
fn small_sin_cos(d: f64) -> (f64, f64) {
    // Taylor coefficients (−1)^k/(2k+1)! and (−1)^k/(2k)!, folded at compile time.
    // For |d| ≤ 2e-3 the first omitted terms are d⁷/7! < 3e-23 and d⁸/8! < 7e-27.
    const S3: f64 = -1.0 / 6.0;
    const S5: f64 = 1.0 / 120.0;
    const C2: f64 = -1.0 / 2.0;
    const C4: f64 = 1.0 / 24.0;
    const C6: f64 = -1.0 / 720.0;
    let d2 = d * d;
    let s = d + d * d2 * (S3 + d2 * S5);
    let c = 1.0 + d2 * (C2 + d2 * (C4 + d2 * C6));
    (s, c)
}

/// Physical parameters of the two-link arm (Appendix A).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmParams {
    /// Mass of link 1, `m1` (kg).
    pub m1: f64,
    /// Mass of link 2, `m2` (kg).
    pub m2: f64,
    /// Length of link 1, `L1` (m).
    pub l1: f64,
    /// Length of link 2, `L2` (m).
    pub l2: f64,
    /// Distance from joint 1 to the centre of mass of link 1, `lc1` (m).
    pub lc1: f64,
    /// Distance from joint 2 to the centre of mass of link 2, `lc2` (m).
    pub lc2: f64,
    /// Moment of inertia of link 1 about its centre of mass, `I1` (kg·m²).
    pub i1: f64,
    /// Moment of inertia of link 2 about its centre of mass, `I2` (kg·m²).
    pub i2: f64,
    /// Gravitational acceleration magnitude (m/s²), acting along −y.
    pub g: f64,
    /// Joint friction `F(q̇)`; zero by default.
    pub friction: JointFriction,
}

impl Default for ArmParams {
    fn default() -> Self {
        Self::paper()
    }
}

impl ArmParams {
    /// The arm of Appendix A: `m1=10, m2=5, L1=L2=1, lc1=lc2=0.5, I1=10/12, I2=5/12`.
    pub fn paper() -> Self {
        Self {
            m1: 10.0,
            m2: 5.0,
            l1: 1.0,
            l2: 1.0,
            lc1: 0.5,
            lc2: 0.5,
            i1: 10.0 / 12.0,
            i2: 5.0 / 12.0,
            g: GRAVITY,
            friction: JointFriction::none(),
        }
    }

    /// Adds a point payload `mp` (kg) at the tip of link 2 (distance `L2` from joint 2):
    /// `m2' = m2 + mp`, `lc2' = (m2 lc2 + mp L2)/m2'`,
    /// `I2' = I2 + m2 (lc2 − lc2')² + mp (L2 − lc2')²` (parallel-axis theorem).
    pub fn with_payload(mut self, mp: f64) -> Self {
        let m2p = self.m2 + mp;
        if m2p <= 0.0 {
            return self;
        }
        let lc2p = (self.m2 * self.lc2 + mp * self.l2) / m2p;
        let i2p = self.i2 + self.m2 * (self.lc2 - lc2p).powi(2) + mp * (self.l2 - lc2p).powi(2);
        self.m2 = m2p;
        self.lc2 = lc2p;
        self.i2 = i2p;
        self
    }

    /// Replaces the joint friction model.
    pub fn with_friction(mut self, friction: JointFriction) -> Self {
        self.friction = friction;
        self
    }

    /// Inertia matrix `M(q)` (Appendix A).
    pub fn M(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        self.M_t(&Trig::new(q))
    }

    /// `M` from precomputed trigonometric terms.
    #[inline]
    pub fn M_t(&self, t: &Trig) -> Matrix2<f64> {
        let c2 = t.c2;
        let m22 = self.m2 * self.lc2 * self.lc2 + self.i2;
        let m12 = self.m2 * self.l1 * self.lc2 * c2 + m22;
        let m11 = self.m1 * self.lc1 * self.lc1
            + 2.0 * self.m2 * self.l1 * self.lc2 * c2
            + self.m2 * (self.l1 * self.l1 + self.lc2 * self.lc2)
            + self.i1
            + self.i2;
        Matrix2::new(m11, m12, m12, m22)
    }

    /// Coriolis/centripetal matrix `Vm(q, q̇)` (Appendix A), such that `Ṁ − 2Vm` is
    /// skew-symmetric:
    /// `Vm11 = −m2 l1 lc2 S2 q̇2`, `Vm12 = −m2 l1 lc2 S2 (q̇1 + q̇2)`,
    /// `Vm21 = m2 l1 lc2 S2 q̇1`, `Vm22 = 0`.
    pub fn Vm(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Matrix2<f64> {
        self.Vm_t(&Trig::new(q), qd)
    }

    /// `Vm` from precomputed trigonometric terms.
    #[inline]
    pub fn Vm_t(&self, t: &Trig, qd: &Vector2<f64>) -> Matrix2<f64> {
        let h = self.m2 * self.l1 * self.lc2 * t.s2;
        Matrix2::new(-h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], 0.0)
    }

    /// Gravity vector `G(q)` (Appendix A "G11, G12"):
    /// `G1 = g(m1 lc1 + m2 l1) C1 + g m2 lc2 C12`, `G2 = g m2 lc2 C12`.
    pub fn G(&self, q: &Vector2<f64>) -> Vector2<f64> {
        self.G_t(&Trig::new(q))
    }

    /// `G` from precomputed trigonometric terms.
    #[inline]
    pub fn G_t(&self, t: &Trig) -> Vector2<f64> {
        let g2 = self.g * self.m2 * self.lc2 * t.c12;
        Vector2::new(self.g * (self.m1 * self.lc1 + self.m2 * self.l1) * t.c1 + g2, g2)
    }

    /// Friction vector `F(q̇)` of eq. (1)/(2).
    #[inline]
    pub fn F(&self, qd: &Vector2<f64>) -> Vector2<f64> {
        self.friction.torque(qd)
    }

    /// Forward kinematics `x = h(q)` (eq. 4): `(L1 c1 + L2 c12, L1 s1 + L2 s12)`.
    pub fn h(&self, q: &Vector2<f64>) -> Vector2<f64> {
        self.h_t(&Trig::new(q))
    }

    /// `h` from precomputed trigonometric terms.
    #[inline]
    pub fn h_t(&self, t: &Trig) -> Vector2<f64> {
        Vector2::new(self.l1 * t.c1 + self.l2 * t.c12, self.l1 * t.s1 + self.l2 * t.s12)
    }

    /// Task-space Jacobian `J(q) = ∂h/∂q` (eq. 6).
    pub fn J(&self, q: &Vector2<f64>) -> Matrix2<f64> {
        self.J_t(&Trig::new(q))
    }

    /// `J` from precomputed trigonometric terms.
    #[inline]
    pub fn J_t(&self, t: &Trig) -> Matrix2<f64> {
        Matrix2::new(
            -self.l1 * t.s1 - self.l2 * t.s12,
            -self.l2 * t.s12,
            self.l1 * t.c1 + self.l2 * t.c12,
            self.l2 * t.c12,
        )
    }

    /// The velocity-product term `J̇(q, q̇) q̇` of eq. (7).
    pub fn Jdot_qdot(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> Vector2<f64> {
        self.Jdot_qdot_t(&Trig::new(q), qd)
    }

    /// `J̇q̇` from precomputed trigonometric terms.
    #[inline]
    pub fn Jdot_qdot_t(&self, t: &Trig, qd: &Vector2<f64>) -> Vector2<f64> {
        let w1 = qd[0] * qd[0];
        let w12 = (qd[0] + qd[1]) * (qd[0] + qd[1]);
        Vector2::new(
            -self.l1 * t.c1 * w1 - self.l2 * t.c12 * w12,
            -self.l1 * t.s1 * w1 - self.l2 * t.s12 * w12,
        )
    }

    /// Smallest |det J| accepted by [`ArmParams::J_inv`]: `1e-9 · L1 · L2`.
    pub fn singular_det_threshold(&self) -> f64 {
        1e-9 * self.l1 * self.l2
    }

    /// `J(q)⁻¹` (the `J#` of eq. 8 for the square 2×2 case). Returns
    /// [`KinematicsError::SingularJacobian`] when `|det J| = L1 L2 |sin q2|` is below
    /// [`ArmParams::singular_det_threshold`] (arm stretched or folded), never NaN.
    pub fn J_inv(&self, q: &Vector2<f64>) -> Result<Matrix2<f64>, KinematicsError> {
        self.invert_jacobian(&self.J(q), q)
    }

    /// Inverse of an already computed Jacobian `j = J(q)`, with the same singularity check
    /// as [`ArmParams::J_inv`] (`q` only labels the error).
    #[inline]
    pub fn invert_jacobian(&self, j: &Matrix2<f64>, q: &Vector2<f64>) -> Result<Matrix2<f64>, KinematicsError> {
        let det = j[(0, 0)] * j[(1, 1)] - j[(0, 1)] * j[(1, 0)];
        if !det.is_finite() || det.abs() < self.singular_det_threshold() {
            return Err(KinematicsError::SingularJacobian {
                q1: q[0],
                q2: q[1],
                det,
            });
        }
        Ok(Matrix2::new(j[(1, 1)], -j[(0, 1)], -j[(1, 0)], j[(0, 0)]) / det)
    }

    /// Inverse kinematics: joint angles reaching the Cartesian point `x` on the given
    /// [`Elbow`] branch. `q2 = ±acos((r² − L1² − L2²)/(2 L1 L2))` (`+` for
    /// [`Elbow::Down`]), `q1 = atan2(y, x) − atan2(L2 s2, L1 + L2 c2)`.
    /// Out-of-reach targets give [`KinematicsError::OutOfReach`].
    pub fn inverse_kinematics(&self, x: &Vector2<f64>, elbow: Elbow) -> Result<Vector2<f64>, KinematicsError> {
        if !x[0].is_finite() || !x[1].is_finite() {
            return Err(KinematicsError::NonFinite { x: x[0], y: x[1] });
        }
        let r2 = x.norm_squared();
        let r = r2.sqrt();
        let r_min = (self.l1 - self.l2).abs();
        let r_max = self.l1 + self.l2;
        let tol = 1e-12 * r_max;
        if r > r_max + tol || r < r_min - tol {
            return Err(KinematicsError::OutOfReach {
                x: x[0],
                y: x[1],
                r,
                r_min,
                r_max,
            });
        }
        let c2 = ((r2 - self.l1 * self.l1 - self.l2 * self.l2) / (2.0 * self.l1 * self.l2)).clamp(-1.0, 1.0);
        let q2_abs = c2.acos();
        let q2 = match elbow {
            Elbow::Down => q2_abs,
            Elbow::Up => -q2_abs,
        };
        let q1 = x[1].atan2(x[0]) - (self.l2 * q2.sin()).atan2(self.l1 + self.l2 * q2.cos());
        Ok(Vector2::new(q1, q2))
    }

    /// Kinetic energy `½ q̇ᵀ M(q) q̇` (J).
    pub fn kinetic_energy(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> f64 {
        0.5 * qd.dot(&(self.M(q) * qd))
    }

    /// Potential energy (J), zero when both links are horizontal; `∇U = G(q)`.
    pub fn potential_energy(&self, q: &Vector2<f64>) -> f64 {
        let s1 = q[0].sin();
        let s12 = (q[0] + q[1]).sin();
        self.g * ((self.m1 * self.lc1 + self.m2 * self.l1) * s1 + self.m2 * self.lc2 * s12)
    }

    /// Total mechanical energy (J).
    pub fn total_energy(&self, q: &Vector2<f64>, qd: &Vector2<f64>) -> f64 {
        self.kinetic_energy(q, qd) + self.potential_energy(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const CSV: &str = include_str!("../tests/data/arm2_dynamics.csv");

    fn rows() -> Vec<Vec<f64>> {
        CSV.lines()
            .skip(1)
            .filter(|l| !l.trim().is_empty())
            .map(|l| l.split(',').map(|v| v.trim().parse::<f64>().unwrap()).collect())
            .collect()
    }

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol * (1.0 + b.abs())
    }

    #[test]
    fn matches_pinocchio_reference() {
        let arm = ArmParams::paper();
        let rows = rows();
        assert_eq!(rows.len(), 60);
        for r in rows {
            let q = Vector2::new(r[0], r[1]);
            let qd = Vector2::new(r[2], r[3]);
            let qdd = Vector2::new(r[4], r[5]);
            let m = arm.M(&q);
            let c = arm.Vm(&q, &qd) * qd;
            let g = arm.G(&q);
            let tau = m * qdd + c + g;
            let x = arm.h(&q);
            let j = arm.J(&q);
            let jd = arm.Jdot_qdot(&q, &qd);
            let tol = 1e-10;
            let pairs = [
                (m[(0, 0)], r[6]),
                (m[(0, 1)], r[7]),
                (m[(1, 0)], r[7]),
                (m[(1, 1)], r[8]),
                (c[0], r[9]),
                (c[1], r[10]),
                (g[0], r[11]),
                (g[1], r[12]),
                (tau[0], r[13]),
                (tau[1], r[14]),
                (x[0], r[15]),
                (x[1], r[16]),
                (j[(0, 0)], r[17]),
                (j[(0, 1)], r[18]),
                (j[(1, 0)], r[19]),
                (j[(1, 1)], r[20]),
                (jd[0], r[21]),
                (jd[1], r[22]),
            ];
            for (k, (a, b)) in pairs.iter().enumerate() {
                assert!(close(*a, *b, tol), "column {k}: {a} vs {b} at q={q:?}");
            }
        }
    }

    #[test]
    fn mass_matrix_spd_and_skew_property() {
        let arms = [ArmParams::paper(), ArmParams::paper().with_payload(1.0)];
        for arm in arms {
            for r in rows() {
                let q = Vector2::new(r[0], r[1]);
                let qd = Vector2::new(r[2], r[3]);
                let m = arm.M(&q);
                assert_eq!(m[(0, 1)], m[(1, 0)]);
                assert!(m[(0, 0)] > 0.0 && m.determinant() > 0.0);
                // Ṁ by central differences along q̇.
                let eps = 1e-6;
                let mdot = (arm.M(&(q + qd * eps)) - arm.M(&(q - qd * eps))) / (2.0 * eps);
                let n = mdot - 2.0 * arm.Vm(&q, &qd);
                let s = n + n.transpose();
                assert!(s.abs().max() < 1e-7, "Ṁ − 2Vm not skew: {s}");
                // xᵀ(Ṁ − 2Vm)x = 0 for any x
                let v = Vector2::new(0.3, -1.7);
                assert!(v.dot(&(n * v)).abs() < 1e-7);
            }
        }
    }

    #[test]
    fn jacobian_and_jdot_against_finite_differences() {
        let arm = ArmParams::paper();
        for r in rows() {
            let q = Vector2::new(r[0], r[1]);
            let qd = Vector2::new(r[2], r[3]);
            let eps = 1e-6;
            let mut jfd = Matrix2::zeros();
            for k in 0..2 {
                let mut dq = Vector2::zeros();
                dq[k] = eps;
                let col = (arm.h(&(q + dq)) - arm.h(&(q - dq))) / (2.0 * eps);
                jfd.set_column(k, &col);
            }
            assert!((jfd - arm.J(&q)).abs().max() < 1e-8);
            let jdot = (arm.J(&(q + qd * eps)) - arm.J(&(q - qd * eps))) / (2.0 * eps);
            assert!((jdot * qd - arm.Jdot_qdot(&q, &qd)).abs().max() < 1e-7);
        }
    }

    #[test]
    fn gravity_is_gradient_of_potential() {
        let arm = ArmParams::paper().with_payload(0.7);
        for r in rows() {
            let q = Vector2::new(r[0], r[1]);
            let eps = 1e-6;
            for k in 0..2 {
                let mut dq = Vector2::zeros();
                dq[k] = eps;
                let d = (arm.potential_energy(&(q + dq)) - arm.potential_energy(&(q - dq))) / (2.0 * eps);
                assert!((d - arm.G(&q)[k]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn trig_near_matches_direct() {
        let base_q = Vector2::new(0.7, 1.9);
        let base = Trig::new(&base_q);
        assert_eq!(Trig::near(&base, &base_q, &base_q), base);
        for k in -20..=20 {
            for m in [-1.0, 0.3, 1.0] {
                let d = k as f64 * 1e-4;
                let q = base_q + Vector2::new(d, m * d);
                let a = Trig::near(&base, &base_q, &q);
                let b = Trig::new(&q);
                for (x, y) in a.fields().into_iter().zip(b.fields()) {
                    assert!((x - y).abs() < 4e-16, "{d}: {x} vs {y}");
                }
            }
        }
        // far away: falls back to the direct evaluation
        let q = base_q + Vector2::new(0.3, 0.0);
        assert_eq!(Trig::near(&base, &base_q, &q), Trig::new(&q));
    }

    #[test]
    fn payload_preserves_mass_moments() {
        let base = ArmParams::paper();
        let mp = 1.0;
        let arm = base.with_payload(mp);
        assert!((arm.m2 - 6.0).abs() < 1e-15);
        assert!((arm.lc2 - (5.0 * 0.5 + 1.0) / 6.0).abs() < 1e-15);
        // Inertia about joint 2 equals that of link + point mass.
        let about_joint = arm.i2 + arm.m2 * arm.lc2 * arm.lc2;
        let expected = base.i2 + base.m2 * base.lc2 * base.lc2 + mp * base.l2 * base.l2;
        assert!((about_joint - expected).abs() < 1e-12);
        assert_eq!(base.with_payload(0.0), base);
    }

    #[test]
    fn inverse_kinematics_round_trip_both_branches() {
        let arm = ArmParams::paper();
        for &(x, y) in &[(1.0, 0.2), (1.2, 1.0), (0.3, -1.1), (-1.5, 0.4), (1.9, 0.05)] {
            let p = Vector2::new(x, y);
            for elbow in [Elbow::Down, Elbow::Up] {
                let q = arm.inverse_kinematics(&p, elbow).unwrap();
                assert!((arm.h(&q) - p).norm() < 1e-12, "{p:?} {elbow:?}");
                match elbow {
                    Elbow::Down => assert!(q[1] >= 0.0),
                    Elbow::Up => assert!(q[1] <= 0.0),
                }
            }
        }
    }

    #[test]
    fn inverse_kinematics_out_of_reach() {
        let arm = ArmParams::paper();
        let e = arm
            .inverse_kinematics(&Vector2::new(2.5, 0.0), Elbow::Down)
            .unwrap_err();
        assert!(matches!(e, KinematicsError::OutOfReach { .. }));
        assert!(e.to_string().contains("out of reach"));
        let e = arm
            .inverse_kinematics(&Vector2::new(f64::NAN, 0.0), Elbow::Down)
            .unwrap_err();
        assert!(matches!(e, KinematicsError::NonFinite { .. }));
    }

    #[test]
    fn singular_jacobian_is_a_typed_error() {
        let arm = ArmParams::paper();
        for q2 in [0.0, std::f64::consts::PI, 1e-12] {
            let e = arm.J_inv(&Vector2::new(0.4, q2)).unwrap_err();
            assert!(matches!(e, KinematicsError::SingularJacobian { .. }));
        }
        let q = Vector2::new(0.4, 1.1);
        let ji = arm.J_inv(&q).unwrap();
        assert!((ji * arm.J(&q) - Matrix2::identity()).abs().max() < 1e-12);
    }

    #[test]
    fn friction_viscous_and_coulomb() {
        let f = JointFriction {
            viscous: Vector2::new(2.0, 3.0),
            coulomb: Vector2::new(0.5, 0.25),
        };
        let t = f.torque(&Vector2::new(1.0, -2.0));
        assert_eq!(t, Vector2::new(2.5, -6.25));
        assert_eq!(f.torque(&Vector2::zeros()), Vector2::zeros());
        assert_eq!(ArmParams::paper().F(&Vector2::new(3.0, 4.0)), Vector2::zeros());
    }
}
