//! The inference kernel of `fuzzy-dsl`: the one implementation of membership functions,
//! their special points, implication, aggregation and every defuzzifier (exact
//! piecewise-linear, adaptive smooth, sampled).
//!
//! Both the interpreter (`fuzzy_dsl::interpret`) and the code that `fuzzy!` generates call
//! it, so they compute the same bits. It is `no_std`, never allocates, and works on scratch
//! space the caller provides, sized for one output by [`Sizes`] (the generator emits those
//! sizes as constants; the interpreter allocates them once when it loads a system). It is
//! generic over the number type ([`Float`]: `f64` and `f32`), every transcendental function
//! coming from [`libm`].
//!
//! ```
//! use fuzzy_kernel::{defuzzify, Agg, Imp, ImpliedSet, Kind, Method, Mf, Sizes};
//! let terms: [Mf<f64>; 3] = [Mf::Tri(0.0, 0.0, 15.0), Mf::Tri(0.0, 15.0, 30.0), Mf::Tri(15.0, 30.0, 30.0)];
//! let sets = [ImpliedSet::new(0, 0.5), ImpliedSet::new(1, 0.5)];
//! const S: Sizes = Sizes::of(6, 3, false, Method::Exact);
//! let mut scratch = ([0.0; S.points], [(0.0, 0.0); S.lines], [0.0; S.splits]);
//! let y = defuzzify::pwl(&terms, &sets, Imp::Min, Agg::Max, 0.0, 30.0, Kind::Centroid,
//!     &mut defuzzify::PwlScratch { points: &mut scratch.0, lines: &mut scratch.1, splits: &mut scratch.2 });
//! assert!((y.unwrap() - 185.0 / 14.0).abs() < 1e-12);
//! ```
#![no_std]
#![warn(missing_docs)]

mod activation;
mod float;
mod mf;
mod ops;
mod pwl;
mod sampled;
mod smooth;

pub use activation::{activate, Activation, Comparator};
pub use float::Float;
pub use mf::{triangle, Formula, Membership, Mf};
pub use ops::{
    accumulate, aggregate_at, finish, imply, inverse_tsukamoto, tsukamoto, Agg, Grid, Hedge, Imp, ImpliedSet, Kind,
    NormFunction, SNorm, SNormOp, TNorm, TNormOp, MAX_TOLERANCE,
};
pub use pwl::Seg;

/// The `libm` crate the kernel computes with: generated code reaches it here
/// (`::fuzzy::kernel::libm`) for the functions of `.fz` formulas, so that it calls exactly
/// the functions the interpreter does.
#[doc(hidden)]
pub use libm;
pub use smooth::{Piece, CROSS_SAMPLES, MAX_SAMPLES, QUADRATURE_SPLITS};

/// The three defuzzification paths of a Mamdani output.
pub mod defuzzify {
    pub use crate::pwl::{defuzzify as pwl, segments, PwlScratch};
    pub use crate::sampled::defuzzify as sampled;
    pub use crate::smooth::{area as smooth_area, defuzzify as smooth, SmoothScratch};
}

/// How a Mamdani output is defuzzified.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// Exact: closed form when every term is piecewise linear and so are the implication
    /// and the aggregation ([`TNorm::is_piecewise_linear`], [`SNorm::is_piecewise_linear`]),
    /// else numeric.
    Exact,
    /// Sampled (no scratch space needed).
    Sampled,
}

/// The scratch space one Mamdani output needs, in elements.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    /// Special points (`F`), for both exact paths.
    pub points: usize,
    /// End values of the implied sets on one interval (`(F, F)`), piecewise-linear path.
    pub lines: usize,
    /// Split points of the upper envelope on one interval (`F`), piecewise-linear path.
    pub splits: usize,
    /// Quadrature subintervals ([`Piece`]), smooth path.
    pub pieces: usize,
}

impl Sizes {
    /// The sizes for an output whose largest [`Mf::special_point_capacity`] is `per_set`,
    /// with at most `sets` implied sets at once, on the smooth (`smooth`) or
    /// piecewise-linear path. Unused buffers get size 0.
    pub const fn of(per_set: usize, sets: usize, smooth: bool, method: Method) -> Sizes {
        if let Method::Sampled = method {
            return Sizes {
                points: 0,
                lines: 0,
                splits: 0,
                pieces: 0,
            };
        }
        let base = 2 + per_set * sets;
        if smooth {
            Sizes {
                // At most `CROSS_SAMPLES` crossings per interval between special points.
                points: base * (CROSS_SAMPLES + 1),
                lines: 0,
                splits: 0,
                pieces: base * (CROSS_SAMPLES + 1) + QUADRATURE_SPLITS,
            }
        } else {
            let k = if sets > 0 { sets } else { 1 };
            Sizes {
                points: base,
                lines: k,
                splits: 2 + k * (k - 1) / 2,
                pieces: 0,
            }
        }
    }
}
