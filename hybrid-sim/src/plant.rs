//! The plant: the arm of Appendix A in contact with the wall, eq. (2):
//! `τ = M(q) q̈ + Vm(q, q̇) q̇ + G(q) + F(q̇) + Jᵀ(q) f`,
//! where `f = (f_N, 0)` is the force the end effector exerts on the environment
//! (eq. 17, one-sided), so the wall pushes back on the arm with `−f`.

use nalgebra::{Vector2, Vector4};

use crate::dynamics::{ArmCoeffs, ArmParams, Trig};
use crate::environment::Wall;
use crate::integrator::{rk4_step_of, Rhs};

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
        self.contact_force_t(s, &Trig::new(&s.q))
    }

    /// [`Plant::contact_force`] from the trigonometric terms `t` of `s.q`.
    #[inline]
    pub fn contact_force_t(&self, s: &State, t: &Trig) -> Vector2<f64> {
        let x = self.arm.h_t(t);
        let xd = self.arm.J_t(t) * s.qd;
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
            base_q12: 0.0,
        }
    }
}

/// Fixed-step RK4 of eq. (2) for one plant, the simulation's hot path. It owns the
/// parameter products ([`ArmCoeffs`], once per run) and the trigonometric terms of the
/// last step's start ([`Trig`]): [`Stepper::sync`] evaluates them exactly (`sin_cos`, at
/// every controller sample); between syncs each step carries them forward by the
/// addition formulas ([`Trig::rotated`]), and the RK4 stages derive theirs from the step's
/// start the same way, so rounding cannot accumulate. The 2×2 system of eq. (2) is solved
/// in closed form, in scalars; the four stages are inlined into the step
/// ([`crate::integrator::rk4_step_of`]); nothing is allocated. Agreement with the readable
/// [`Plant::acceleration`] is tested.
#[derive(Debug, Clone)]
pub struct Stepper<'a> {
    plant: &'a Plant,
    c: ArmCoeffs,
    base: Trig,
    base_q: Vector2<f64>,
    /// `base_q[0] + base_q[1]`, the angle of link 2 at the step's start.
    base_q12: f64,
}

impl Stepper<'_> {
    /// Evaluates the trigonometric terms of `q` exactly; the next step starts from them.
    #[inline]
    pub fn sync(&mut self, q: &Vector2<f64>) {
        self.base = Trig::new(q);
        self.base_q = *q;
        self.base_q12 = q[0] + q[1];
    }

    /// One RK4 step of length `dt` from `s` with the held torque `tau`.
    #[inline]
    pub fn step(&mut self, s: &State, tau: &Vector2<f64>, dt: f64) -> State {
        if s.q != self.base_q {
            self.base = self.trig_at(s.q[0], s.q[1]);
            self.base_q = s.q;
            self.base_q12 = s.q[0] + s.q[1];
        }
        let mut stage = Stage {
            stepper: self,
            tau: (tau[0], tau[1]),
            next: 0,
        };
        State::from_vector(&rk4_step_of(&mut stage, 0.0, &s.to_vector(), dt))
    }

    /// The trigonometric terms of the last step's start, exact (`sin_cos`) right after
    /// [`Stepper::sync`].
    #[inline]
    pub fn trig(&self) -> &Trig {
        &self.base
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

    /// The trigonometric terms at `(q1, q2)` near the step's start: [`Trig::near`] with
    /// the start's `q1 + q2` cached (the same numbers).
    #[inline(always)]
    fn trig_at(&self, q1: f64, q2: f64) -> Trig {
        let d1 = q1 - self.base_q[0];
        let d12 = (q1 + q2) - self.base_q12;
        if d1.abs() <= Trig::NEAR_LIMIT && d12.abs() <= Trig::NEAR_LIMIT {
            self.base.rotated(d1, d12)
        } else {
            trig_far(q1, q2)
        }
    }

    /// `q̈` of eq. (2) from the trigonometric terms `t` of `q` and the speeds `q̇`.
    #[inline(always)]
    fn acceleration(&self, t: &Trig, qd1: f64, qd2: f64, tau: (f64, f64)) -> (f64, f64) {
        let c = &self.c;
        // J first row (normal direction) and the contact force (eq. 17)
        let j01 = -c.l2 * t.s12;
        let j00 = j01 - c.l1 * t.s1;
        let x_n = c.l1 * t.c1 + c.l2 * t.c12;
        let f_n = self.plant.wall.normal_force(x_n, j00 * qd1 + j01 * qd2);
        // Vm q̇ = h S2 (−q̇2 (2 q̇1 + q̇2), q̇1²)
        let hs = c.h * t.s2;
        let g2 = c.g2 * t.c12;
        let r1 = tau.0 + hs * qd2 * (2.0 * qd1 + qd2) - (c.g1 * t.c1 + g2) - c.friction.joint(0, qd1) - j00 * f_n;
        let r2 = tau.1 - hs * qd1 * qd1 - g2 - c.friction.joint(1, qd2) - j01 * f_n;
        // M = [[m11, m12], [m12, m22]]
        let hc = c.h * t.c2;
        let m11 = c.m11 + 2.0 * hc;
        let m12 = c.m22 + hc;
        let m22 = c.m22;
        let det = m11 * m22 - m12 * m12;
        if det.is_nan() || det <= 0.0 {
            // Only for non-finite states (M is positive definite); the loop flags them.
            return (f64::NAN, f64::NAN);
        }
        let inv = 1.0 / det;
        ((m22 * r1 - m12 * r2) * inv, (m11 * r2 - m12 * r1) * inv)
    }
}

/// [`Trig::new`] for a stage farther than [`Trig::NEAR_LIMIT`] from the step's start
/// (joint speeds above 40 rad/s at 0.1 ms), kept out of the inlined stages.
#[cold]
#[inline(never)]
fn trig_far(q1: f64, q2: f64) -> Trig {
    Trig::new(&Vector2::new(q1, q2))
}

/// One step's right-hand side for [`rk4_step_of`]: eq. (2) with the held torque, the
/// stages' trigonometric terms from the step's start.
struct Stage<'s, 'a> {
    stepper: &'s Stepper<'a>,
    tau: (f64, f64),
    /// Index of the next evaluation, 0 (`k1`, at the step's start, whose terms are the
    /// start's) to 3 (`k4`): a constant at each of the inlined stages, so the test costs
    /// nothing.
    next: u8,
}

impl Stage<'_, '_> {
    /// `d/dt [q, q̇]` at `x`, eq. (2).
    #[inline(always)]
    fn derivative(&mut self, x: &Vector4<f64>) -> Vector4<f64> {
        let (q1, q2, qd1, qd2) = (x[0], x[1], x[2], x[3]);
        let st = self.stepper;
        let t = if self.next == 0 { st.base } else { st.trig_at(q1, q2) };
        self.next += 1;
        let (qdd1, qdd2) = st.acceleration(&t, qd1, qd2, self.tau);
        Vector4::new(qd1, qd2, qdd1, qdd2)
    }
}

impl Rhs<4> for Stage<'_, '_> {
    #[inline(always)]
    fn eval(&mut self, _t: f64, x: &Vector4<f64>) -> Vector4<f64> {
        self.derivative(x)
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
            let slow = plant.derivative(&s.to_vector(), &tau);
            // As a stage after the first (terms from the step's start).
            let mut stage = Stage {
                stepper: &stepper,
                tau: (tau[0], tau[1]),
                next: 1,
            };
            let fast = stage.derivative(&s.to_vector());
            assert!((fast - slow).abs().max() < 1e-12, "{fast} vs {slow}");
        }
        // A whole step, and the cached energy, against the readable versions.
        for qd in [Vector2::new(0.1, -0.2), Vector2::new(-1.5, 2.0)] {
            let s = State { q: base_q, qd };
            stepper.sync(&s.q);
            assert!((stepper.energy(&s) - plant.energy(&s)).abs() < 1e-12);
            let fast = stepper.step(&s, &tau, 1e-4);
            let slow = State::from_vector(&crate::integrator::rk4_step(
                |_t, x| plant.derivative(x, &tau),
                0.0,
                &s.to_vector(),
                1e-4,
            ));
            assert!(
                (fast.to_vector() - slow.to_vector()).abs().max() < 1e-14,
                "{fast:?} vs {slow:?}"
            );
        }
    }

    /// Ten steps (one controller period) with the terms carried from step to step stay
    /// within a few ulps of `sin_cos`, and each step agrees with the readable RK4 of
    /// eq. (2) from the same state.
    #[test]
    fn carried_terms_stay_exact_over_a_controller_period() {
        let plant = Plant {
            arm: ArmParams::paper().with_payload(1.0),
            wall: Wall::default(),
        };
        let q = plant
            .arm
            .inverse_kinematics(&Vector2::new(1.2005, 0.6), crate::dynamics::Elbow::Down)
            .unwrap();
        let tau = Vector2::new(40.0, -25.0);
        for qd in [
            Vector2::new(0.3, -0.5),
            Vector2::new(-3.0, 4.0),
            Vector2::new(12.0, -9.0),
        ] {
            let mut s = State { q, qd };
            let mut stepper = plant.stepper();
            stepper.sync(&s.q);
            for _ in 0..10 {
                let slow = rk4_step_of(
                    &mut |_t, x: &Vector4<f64>| plant.derivative(x, &tau),
                    0.0,
                    &s.to_vector(),
                    1e-4,
                );
                s = stepper.step(&s, &tau, 1e-4);
                assert!((s.to_vector() - slow).abs().max() < 1e-13, "{s:?} vs {slow}");
                // the terms the next step starts from, carried from this step's start
                let (a, b) = (stepper.trig_at(s.q[0], s.q[1]), Trig::new(&s.q));
                for (x, y) in a.fields().into_iter().zip(b.fields()) {
                    assert!((x - y).abs() < 1e-15, "{qd}: {x} vs {y}");
                }
            }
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
