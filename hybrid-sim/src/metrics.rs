//! Performance metrics of a run, computed from a recorded [`Trace`].
//!
//! Tangent metrics use every sample; force metrics use the samples with `t ≥ t_sw`
//! (the latched contact-detection time), and are NaN when no contact was detected.
//! Errors use the *true* position and force (not the noisy sensor reading).

use crate::control::Mode;
use crate::sim::{Observer, Trace, TraceRow};

/// Width of the settling band, relative to `F`.
pub const SETTLING_BAND: f64 = 0.02;

/// Metrics of one run.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    /// RMS of the tangent error `y_d − y` over the whole run (m).
    pub rms_tangent_error_m: f64,
    /// Maximum |y_d − y| over the whole run (m).
    pub max_tangent_error_m: f64,
    /// RMS of `f_Nd − f_N` over `t ≥ t_sw` (N).
    pub rms_force_error_n: f64,
    /// Maximum |f_Nd − f_N| over `t ≥ t_sw` (N).
    pub max_force_error_n: f64,
    /// `max(0, max f_N − F)` over `t ≥ t_sw` (N).
    pub force_overshoot_n: f64,
    /// Time after `t_sw` from which `|f_N − F| ≤ 2 % F` holds until the end (s);
    /// `None` if the force is outside the band at the end (or no contact).
    pub settling_time_s: Option<f64>,
    /// True if, after `t_sw`, the true force returns to zero at some sample.
    pub contact_lost: bool,
    /// Contact-detection time `t_sw` (s), if contact was detected.
    pub t_sw: Option<f64>,
}

impl Metrics {
    /// Computes the metrics; `f_final` is the desired force level `F` (N).
    pub fn from_trace(trace: &Trace, f_final: f64) -> Self {
        let mut acc = MetricsObserver::new(f_final);
        for r in &trace.rows {
            acc.observe(r);
        }
        acc.metrics()
    }

    /// `(name, value)` pairs for printing; `None` is shown as "none".
    pub fn entries(&self) -> Vec<(&'static str, String)> {
        let opt = |v: Option<f64>| v.map_or_else(|| "none".to_string(), |x| format!("{x:.6}"));
        vec![
            ("rms_tangent_error_m", format!("{:.6e}", self.rms_tangent_error_m)),
            ("max_tangent_error_m", format!("{:.6e}", self.max_tangent_error_m)),
            ("rms_force_error_n", format!("{:.6e}", self.rms_force_error_n)),
            ("max_force_error_n", format!("{:.6e}", self.max_force_error_n)),
            ("force_overshoot_n", format!("{:.6e}", self.force_overshoot_n)),
            ("settling_time_s", opt(self.settling_time_s)),
            ("contact_lost", self.contact_lost.to_string()),
            ("t_sw", opt(self.t_sw)),
        ]
    }
}

/// Computes [`Metrics`] while a run goes, in constant memory (an [`Observer`]); gives
/// exactly what [`Metrics::from_trace`] gives on the recorded trace (same sums in the
/// same order).
#[derive(Debug, Clone, PartialEq)]
pub struct MetricsObserver {
    f_final: f64,
    n: usize,
    sum_t2: f64,
    max_t: f64,
    /// Contact part: `t_sw`, samples, Σ e_f², max |e_f|, max (f − F), lost, settling.
    t_sw: Option<f64>,
    m: usize,
    sum_f2: f64,
    max_f: f64,
    over: f64,
    lost: bool,
    /// Time of the first sample back in the band after the last one outside it.
    settle_at: Option<f64>,
    /// The last sample was outside the band.
    outside: bool,
}

impl MetricsObserver {
    /// An empty accumulator; `f_final` is the desired force level `F` (N).
    pub fn new(f_final: f64) -> Self {
        Self {
            f_final,
            n: 0,
            sum_t2: 0.0,
            max_t: 0.0,
            t_sw: None,
            m: 0,
            sum_f2: 0.0,
            max_f: 0.0,
            over: 0.0,
            lost: false,
            settle_at: None,
            outside: false,
        }
    }

    /// The metrics of the samples seen so far.
    pub fn metrics(&self) -> Metrics {
        let n = self.n.max(1) as f64;
        let rms_t = (self.sum_t2 / n).sqrt();
        let (rms_f, max_f, over, settle) = match self.t_sw {
            None => (f64::NAN, f64::NAN, f64::NAN, None),
            Some(t_sw) => {
                let settle = if self.outside {
                    None
                } else {
                    Some(self.settle_at.map_or(0.0, |t| t - t_sw))
                };
                ((self.sum_f2 / self.m as f64).sqrt(), self.max_f, self.over, settle)
            }
        };
        Metrics {
            rms_tangent_error_m: rms_t,
            max_tangent_error_m: self.max_t,
            rms_force_error_n: rms_f,
            max_force_error_n: max_f,
            force_overshoot_n: over,
            settling_time_s: settle,
            contact_lost: self.lost,
            t_sw: self.t_sw,
        }
    }
}

impl Observer for MetricsObserver {
    fn observe(&mut self, r: &TraceRow) {
        self.n += 1;
        self.sum_t2 += r.e_t * r.e_t;
        self.max_t = f64::max(self.max_t, r.e_t.abs());
        if self.t_sw.is_none() && r.mode == Mode::Contact {
            self.t_sw = Some(r.t);
        }
        if self.t_sw.is_none() {
            return;
        }
        self.m += 1;
        self.sum_f2 += r.e_f * r.e_f;
        self.max_f = f64::max(self.max_f, r.e_f.abs());
        self.over = f64::max(self.over, r.f - self.f_final);
        self.lost |= r.f <= 0.0;
        if (r.f - self.f_final).abs() > SETTLING_BAND * self.f_final.abs() {
            self.outside = true;
        } else if self.outside {
            self.outside = false;
            self.settle_at = Some(r.t);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::TraceRow;

    fn row(t: f64, e_t: f64, f: f64, f_d: f64, mode: Mode) -> TraceRow {
        TraceRow {
            t,
            q1: 0.0,
            q2: 0.0,
            qd1: 0.0,
            qd2: 0.0,
            x: 0.0,
            y: 0.0,
            x_d: 0.0,
            y_d: 0.0,
            f,
            f_meas: f,
            f_d,
            e_t,
            e_f: f_d - f,
            alpha_n: None,
            alpha_t: None,
            mode,
            tau1: 0.0,
            tau2: 0.0,
            a_n: 0.0,
            a_t: 0.0,
        }
    }

    #[test]
    fn hand_computed() {
        let tr = Trace {
            rows: vec![
                row(0.0, 0.1, 0.0, 0.0, Mode::Free),
                row(1.0, -0.1, 0.1, 0.0, Mode::Contact),
                row(2.0, 0.0, 11.0, 10.0, Mode::Contact),
                row(3.0, 0.0, 10.1, 10.0, Mode::Contact),
                row(4.0, 0.0, 9.9, 10.0, Mode::Contact),
            ],
        };
        let m = Metrics::from_trace(&tr, 10.0);
        assert!((m.rms_tangent_error_m - (0.02f64 / 5.0).sqrt()).abs() < 1e-15);
        assert_eq!(m.max_tangent_error_m, 0.1);
        assert_eq!(m.t_sw, Some(1.0));
        assert!((m.max_force_error_n - 1.0).abs() < 1e-12);
        assert!((m.force_overshoot_n - 1.0).abs() < 1e-12);
        assert_eq!(m.settling_time_s, Some(2.0));
        assert!(!m.contact_lost);
        let e = (0.01 + 1.0 + 0.01 + 0.01) / 4.0;
        assert!((m.rms_force_error_n - f64::sqrt(e)).abs() < 1e-12);
    }

    #[test]
    fn lost_contact_and_unsettled() {
        let tr = Trace {
            rows: vec![
                row(1.0, 0.0, 0.1, 0.0, Mode::Contact),
                row(2.0, 0.0, 0.0, 10.0, Mode::Contact),
            ],
        };
        let m = Metrics::from_trace(&tr, 10.0);
        assert!(m.contact_lost);
        assert_eq!(m.settling_time_s, None);
        let none = Metrics::from_trace(
            &Trace {
                rows: vec![row(0.0, 0.0, 0.0, 0.0, Mode::Free)],
            },
            10.0,
        );
        assert!(none.rms_force_error_n.is_nan() && none.t_sw.is_none());
    }
}
