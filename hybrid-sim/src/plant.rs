//! The plant: the arm of Appendix A in contact with the wall, eq. (2):
//! `τ = M(q) q̈ + Vm(q, q̇) q̇ + G(q) + F(q̇) + Jᵀ(q) f`,
//! where `f = (f_N, 0)` is the force the end effector exerts on the environment
//! (eq. 17, one-sided), so the wall pushes back on the arm with `−f`.

use nalgebra::{Vector2, Vector4};

use crate::dynamics::{ArmCoeffs, ArmParams, Trig};
use crate::environment::Wall;
use crate::integrator::rk4_step;

/// Plant state `(q, q̇)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Joint angles `q` (rad).
    pub q: Vector2<f64>,
    /// Joint velocities `q̇` (rad/s).
    pub qd: Vector2<f64>,
}

impl State {
    /// Packs into `[q1, q2, q̇1, q̇2]`.
    pub fn to_vector(&self) -> Vector4<f64> {
        Vector4::new(self.q[0], self.q[1], self.qd[0], self.qd[1])
    }

    /// Unpacks from `[q1, q2, q̇1, q̇2]`.
    pub fn from_vector(v: &Vector4<f64>) -> Self {
        Self {
            q: Vector2::new(v[0], v[1]),
            qd: Vector2::new(v[2], v[3]),
        }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.q.iter().chain(self.qd.iter()).all(|v| v.is_finite())
    }
}

/// The true system: arm parameters (possibly with payload/friction the controller does
/// not know about) and the wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plant {
    /// True arm parameters.
    pub arm: ArmParams,
    /// The wall (environment).
    pub wall: Wall,
}

impl Plant {
    /// End-effector position `x = h(q)` (eq. 4).
    pub fn position(&self, s: &State) -> Vector2<f64> {
        self.arm.h(&s.q)
    }

    /// End-effector velocity `ẋ = J(q) q̇` (eq. 5).
    pub fn velocity(&self, s: &State) -> Vector2<f64> {
        self.arm.J(&s.q) * s.qd
    }

    /// Contact force `f = (f_N, 0)` exerted by the end effector on the wall (eq. 17).
    pub fn contact_force(&self, s: &State) -> Vector2<f64> {
        let x = self.position(s);
        let xd = self.velocity(s);
        Vector2::new(self.wall.normal_force(x[0], xd[0]), 0.0)
    }

    /// Joint accelerations from eq. (2), written as printed (the readable reference the
    /// integrator's [`Stepper`] is tested against):
    /// `q̈ = M⁻¹ (τ − Vm q̇ − G − F(q̇) − Jᵀ f)`.
    /// `M` is symmetric positive definite; if it cannot be inverted (only for non-finite
    /// states) the result is NaN and the simulation loop flags divergence.
    pub fn acceleration(&self, s: &State, tau: &Vector2<f64>) -> Vector2<f64> {
        let arm = &self.arm;
        let f = self.contact_force(s);
        let rhs = tau - arm.Vm(&s.q, &s.qd) * s.qd - arm.G(&s.q) - arm.F(&s.qd) - arm.J(&s.q).transpose() * f;
        match arm.M(&s.q).try_inverse() {
            Some(m_inv) => m_inv * rhs,
            None => Vector2::repeat(f64::NAN),
        }
    }

    /// State derivative `d/dt [q, q̇] = [q̇, q̈]` for a given (held) joint torque
    /// ([`Plant::acceleration`]).
    pub fn derivative(&self, x: &Vector4<f64>, tau: &Vector2<f64>) -> Vector4<f64> {
        let s = State::from_vector(x);
        let qdd = self.acceleration(&s, tau);
        Vector4::new(s.qd[0], s.qd[1], qdd[0], qdd[1])
    }

    /// Mechanical energy of the arm and the wall's spring (J): `½ q̇ᵀ M q̇ + U(q)` plus
    /// `½ k_e (x_N − x_e)²` in contact.
    pub fn energy(&self, s: &State) -> f64 {
        self.arm.total_energy(&s.q, &s.qd) + self.wall.potential_energy(self.position(s)[0])
    }

    /// The integrator's view of the plant: RK4 steps of eq. (2) with caches it owns.
    pub fn stepper(&self) -> Stepper<'_> {
        Stepper {
            plant: self,
            c: ArmCoeffs::new(&self.arm),
            base: Trig::new(&Vector2::zeros()),
            base_q: Vector2::zeros(),
        }
    }
}

/// Fixed-step RK4 of eq. (2) for one plant, the simulation's hot path. It owns the
/// parameter products ([`ArmCoeffs`], once per run) and the trigonometric terms of the
/// last step's start ([`Trig`]): [`Stepper::sync`] evaluates them exactly (`sin_cos`, at
/// every controller sample); between syncs each step carries them forward by the
/// addition formulas ([`Trig::near`]), and the RK4 stages derive theirs from the step's
/// start the same way, so rounding cannot accumulate. The 2×2 system of eq. (2) is solved
/// in closed form, in scalars; nothing is allocated. Agreement with the readable
/// [`Plant::acceleration`] is tested.
#[derive(Debug, Clone)]
pub struct Stepper<'a> {
    plant: &'a Plant,
    c: ArmCoeffs,
    base: Trig,
    base_q: Vector2<f64>,
}

impl Stepper<'_> {
    /// Evaluates the trigonometric terms of `q` exactly; the next step starts from them.
    #[inline]
    pub fn sync(&mut self, q: &Vector2<f64>) {
        self.base = Trig::new(q);
        self.base_q = *q;
    }

    /// One RK4 step of length `dt` from `s` with the held torque `tau`.
    #[inline]
    pub fn step(&mut self, s: &State, tau: &Vector2<f64>, dt: f64) -> State {
        if s.q != self.base_q {
            self.base = Trig::near(&self.base, &self.base_q, &s.q);
            self.base_q = s.q;
        }
        let next = rk4_step(|_t, x| self.derivative(x, tau), 0.0, &s.to_vector(), dt);
        State::from_vector(&next)
    }

    /// [`Plant::energy`] of `s`, from the cached terms (valid right after
    /// [`Stepper::sync`] at `s.q`).
    #[inline]
    pub fn energy(&self, s: &State) -> f64 {
        let (c, t) = (&self.c, &self.base);
        let (qd1, qd2) = (s.qd[0], s.qd[1]);
        let hc = c.h * t.c2;
        let (m11, m12, m22) = (c.m11 + 2.0 * hc, c.m22 + hc, c.m22);
        let kinetic = 0.5 * (m11 * qd1 * qd1 + 2.0 * m12 * qd1 * qd2 + m22 * qd2 * qd2);
        let gravity = c.g1 * t.s1 + c.g2 * t.s12;
        kinetic + gravity + self.plant.wall.potential_energy(c.l1 * t.c1 + c.l2 * t.c12)
    }

    /// `d/dt [q, q̇]` at `x` (near the step's start), eq. (2).
    #[inline]
    fn derivative(&self, x: &Vector4<f64>, tau: &Vector2<f64>) -> Vector4<f64> {
        let c = &self.c;
        let (qd1, qd2) = (x[2], x[3]);
        let t = Trig::near(&self.base, &self.base_q, &Vector2::new(x[0], x[1]));
        // J first row (normal direction) and the contact force (eq. 17)
        let j00 = -c.l1 * t.s1 - c.l2 * t.s12;
        let j01 = -c.l2 * t.s12;
        let x_n = c.l1 * t.c1 + c.l2 * t.c12;
        let f_n = self.plant.wall.normal_force(x_n, j00 * qd1 + j01 * qd2);
        // Vm q̇ = h S2 (−q̇2 (2 q̇1 + q̇2), q̇1²)
        let hs = c.h * t.s2;
        let fr = c.friction.torque(&Vector2::new(qd1, qd2));
        let g2 = c.g2 * t.c12;
        let r1 = tau[0] + hs * qd2 * (2.0 * qd1 + qd2) - (c.g1 * t.c1 + g2) - fr[0] - j00 * f_n;
        let r2 = tau[1] - hs * qd1 * qd1 - g2 - fr[1] - j01 * f_n;
        let hc = c.h * t.c2;
        let m11 = c.m11 + 2.0 * hc;
        let m12 = c.m22 + hc;
        let m22 = c.m22;
        let det = m11 * m22 - m12 * m12;
        if !(det > 0.0 && det.is_finite()) {
            return Vector4::new(qd1, qd2, f64::NAN, f64::NAN);
        }
        let inv = 1.0 / det;
        Vector4::new(qd1, qd2, (m22 * r1 - m12 * r2) * inv, (m11 * r2 - m12 * r1) * inv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_derivative_agrees_with_reference() {
        let plant = Plant {
            arm: ArmParams::paper()
                .with_payload(1.0)
                .with_friction(crate::dynamics::JointFriction {
                    viscous: Vector2::new(2.0, 1.5),
                    coulomb: Vector2::new(0.3, 0.2),
                }),
            wall: Wall::default(),
        };
        let tau = Vector2::new(3.0, -1.0);
        let base_q = plant
            .arm
            .inverse_kinematics(&Vector2::new(1.203, 0.4), crate::dynamics::Elbow::Down)
            .unwrap();
        let mut stepper = plant.stepper();
        stepper.sync(&base_q);
        for (dq, qd) in [
            (Vector2::zeros(), Vector2::new(0.1, -0.2)),
            (Vector2::new(1e-4, -2e-4), Vector2::new(-0.5, 0.7)),
            (Vector2::new(0.2, 0.1), Vector2::new(1.0, 2.0)),
        ] {
            let s = State { q: base_q + dq, qd };
            let fast = stepper.derivative(&s.to_vector(), &tau);
            let slow = plant.derivative(&s.to_vector(), &tau);
            assert!((fast - slow).abs().max() < 1e-12, "{fast} vs {slow}");
        }
        // A whole step, and the cached energy, against the readable versions.
        for qd in [Vector2::new(0.1, -0.2), Vector2::new(-1.5, 2.0)] {
            let s = State { q: base_q, qd };
            stepper.sync(&s.q);
            assert!((stepper.energy(&s) - plant.energy(&s)).abs() < 1e-12);
            let fast = stepper.step(&s, &tau, 1e-4);
            let slow = State::from_vector(&rk4_step(|_t, x| plant.derivative(x, &tau), 0.0, &s.to_vector(), 1e-4));
            assert!(
                (fast.to_vector() - slow.to_vector()).abs().max() < 1e-14,
                "{fast:?} vs {slow:?}"
            );
        }
    }

    #[test]
    fn inverse_dynamics_round_trip_with_contact() {
        let plant = Plant {
            arm: ArmParams::paper().with_payload(1.0),
            wall: Wall::default(),
        };
        // a pose touching the wall
        let q = plant
            .arm
            .inverse_kinematics(&Vector2::new(1.205, 0.5), crate::dynamics::Elbow::Down)
            .unwrap();
        let s = State {
            q,
            qd: Vector2::new(0.1, -0.2),
        };
        let f = plant.contact_force(&s);
        assert!(f[0] > 4.0 && f[1] == 0.0);
        let qdd = Vector2::new(0.7, -1.3);
        let arm = plant.arm;
        let tau = arm.M(&q) * qdd + arm.Vm(&q, &s.qd) * s.qd + arm.G(&q) + arm.F(&s.qd) + arm.J(&q).transpose() * f;
        let back = plant.acceleration(&s, &tau);
        assert!((back - qdd).norm() < 1e-12);
    }
}
