//! Activation methods: which rules fire, and with what strength, once every rule's strength
//! is known (fuzzylite's `Activation`s, applied to a system's whole rule list).

use crate::float::Float;

/// How `activate` compares a strength with a threshold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Comparator {
    /// `<`.
    Less,
    /// `<=`.
    LessEqual,
    /// `==`.
    Equal,
    /// `!=`.
    NotEqual,
    /// `>=`.
    GreaterEqual,
    /// `>`.
    Greater,
}

impl Comparator {
    /// `w OP t`.
    #[inline]
    pub fn holds<F: Float>(self, w: F, t: F) -> bool {
        match self {
            Comparator::Less => w < t,
            Comparator::LessEqual => w <= t,
            Comparator::Equal => w == t,
            Comparator::NotEqual => w != t,
            Comparator::GreaterEqual => w >= t,
            Comparator::Greater => w > t,
        }
    }
}

/// Which rules fire. fuzzylite's names in brackets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Activation {
    /// Every rule, with its strength (`General`).
    General,
    /// The first `n` rules, in rule order, whose strength is positive and `>= threshold`
    /// (`First`).
    First {
        /// How many.
        n: u32,
        /// The least strength.
        threshold: f64,
    },
    /// The same from the last rule backwards (`Last`).
    Last {
        /// How many.
        n: u32,
        /// The least strength.
        threshold: f64,
    },
    /// The `n` rules with the largest positive strengths, ties to the earlier rule
    /// (`Highest`).
    Highest {
        /// How many.
        n: u32,
    },
    /// The `n` rules with the smallest positive strengths, ties to the earlier rule
    /// (`Lowest`).
    Lowest {
        /// How many.
        n: u32,
    },
    /// Every rule with a positive strength, the strengths divided by their sum
    /// (`Proportional`).
    Proportional,
    /// Every rule whose strength `w` satisfies `w OP threshold` (`Threshold`), with its
    /// strength.
    Threshold {
        /// The comparison.
        op: Comparator,
        /// The threshold.
        threshold: f64,
    },
}

/// Apply `act` to the strengths `w` of every rule (weights included), in rule order: `on[i]`
/// tells whether rule `i` fires, and `w[i]` becomes its activated strength (0 for a rule
/// that does not fire; normalised for [`Activation::Proportional`]). `on` has `w`'s length
/// (extra entries are left alone).
pub fn activate<F: Float>(act: Activation, w: &mut [F], on: &mut [bool]) {
    let n = w.len().min(on.len());
    let (w, on) = (&mut w[..n], &mut on[..n]);
    match act {
        Activation::General => on.iter_mut().for_each(|o| *o = true),
        Activation::First { n: k, threshold } | Activation::Last { n: k, threshold } => {
            on.iter_mut().for_each(|o| *o = false);
            let t = F::of(threshold);
            let mut count = 0u32;
            let mut visit = |i: usize| {
                if count < k && w[i] > F::ZERO && w[i] >= t {
                    on[i] = true;
                    count += 1;
                }
            };
            if matches!(act, Activation::First { .. }) {
                (0..n).for_each(&mut visit);
            } else {
                (0..n).rev().for_each(&mut visit);
            }
        }
        Activation::Highest { n: k } | Activation::Lowest { n: k } => {
            on.iter_mut().for_each(|o| *o = false);
            let highest = matches!(act, Activation::Highest { .. });
            for _ in 0..k {
                // The best rule not yet chosen; the earliest among equals.
                let mut best: Option<usize> = None;
                for i in 0..n {
                    if on[i] || !crate::ops::positive(w[i]) {
                        continue;
                    }
                    let better = match best {
                        None => true,
                        Some(b) => {
                            if highest {
                                w[i] > w[b]
                            } else {
                                w[i] < w[b]
                            }
                        }
                    };
                    if better {
                        best = Some(i);
                    }
                }
                match best {
                    Some(b) => on[b] = true,
                    None => break,
                }
            }
        }
        Activation::Proportional => {
            let mut sum = F::ZERO;
            for i in 0..n {
                on[i] = w[i] > F::ZERO;
                if on[i] {
                    sum += w[i];
                }
            }
            for i in 0..n {
                if on[i] {
                    w[i] = w[i] / sum;
                }
            }
        }
        Activation::Threshold { op, threshold } => {
            let t = F::of(threshold);
            for i in 0..n {
                on[i] = op.holds(w[i], t);
            }
        }
    }
    for i in 0..n {
        if !on[i] {
            w[i] = F::ZERO;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(act: Activation, w: &[f64]) -> ([f64; 5], [bool; 5]) {
        let mut ws = [0.0; 5];
        ws[..w.len()].copy_from_slice(w);
        let mut on = [false; 5];
        activate(act, &mut ws[..w.len()], &mut on[..w.len()]);
        (ws, on)
    }

    #[test]
    fn each_method_picks_as_fuzzylite() {
        let w = [0.2, 0.0, 0.7, 0.2, 0.5];
        let (_, on) = run(Activation::First { n: 2, threshold: 0.3 }, &w);
        assert_eq!(on, [false, false, true, false, true]);
        let (_, on) = run(Activation::Last { n: 1, threshold: 0.0 }, &w);
        assert_eq!(on, [false, false, false, false, true]);
        let (_, on) = run(Activation::Highest { n: 2 }, &w);
        assert_eq!(on, [false, false, true, false, true]);
        // Ties go to the earlier rule; zero strengths never count.
        let (_, on) = run(Activation::Lowest { n: 1 }, &w);
        assert_eq!(on, [true, false, false, false, false]);
        let (ws, on) = run(Activation::Proportional, &w);
        assert_eq!(on, [true, false, true, true, true]);
        assert!((ws[2] - 0.7 / 1.6).abs() < 1e-15);
        let (ws, on) = run(
            Activation::Threshold {
                op: Comparator::Less,
                threshold: 0.3,
            },
            &w,
        );
        assert_eq!(on, [true, true, false, true, false]);
        assert_eq!(ws, [0.2, 0.0, 0.0, 0.2, 0.0]);
    }
}
