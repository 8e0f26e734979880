//! The paper's self-tuning controller on a Cortex-M4F, under QEMU (`mps2-an386`).
//!
//! Prints over semihosting, one record per line (read by `check.py`):
//!
//! - `point TYPE e de u alpha`: the outputs on a grid of inputs (inside, outside, the
//!   bounds, ±inf, NaN), every value as the hex bits of an `f64`, for the comparison with
//!   the host's interpreter;
//! - `calib TICKS ITERS`: SysTick ticks of a loop of known length (2 instructions per
//!   iteration), which gives instructions per tick under `-icount shift=0`;
//! - `timing TYPE TICKS_INFER TICKS_BASE N`: ticks of `N` inferences and of the same loop
//!   calling a function that does nothing, so the difference is the inference alone.
//!
//! Each number type of the controller (f64, f32, q15) is one `variant!` line in `main`:
//! to add one, add a module compiled with that option, an `#[inline(never)]` wrapper, a
//! baseline and a line.

#![no_std]
#![no_main]

use core::hint::black_box;
use cortex_m::peripheral::{syst::SystClkSource, SYST};
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};

/// The controller in `f64` (the default number type of `fuzzy!`).
#[cfg(feature = "f64")]
mod f64_ctrl {
    fuzzy_macros::fuzzy!("../../rules/self_tuning.fz");
}

/// The f64 inference as one symbol (its size is the controller's code size).
#[cfg(feature = "f64")]
#[inline(never)]
fn infer_f64(e: f64, de: f64) -> f64_ctrl::self_tuning::Output {
    f64_ctrl::self_tuning::infer(e, de)
}

/// The timing baseline: the same call, no work.
#[cfg(feature = "f64")]
#[inline(never)]
fn nothing_f64(e: f64, de: f64) -> f64_ctrl::self_tuning::Output {
    f64_ctrl::self_tuning::Output { u: e, alpha: de }
}

/// The controller in `f32` (`fuzzy!(.., float = f32)`: the M4F's single-precision FPU).
#[cfg(feature = "f32")]
mod f32_ctrl {
    fuzzy_macros::fuzzy!("../../rules/self_tuning.fz", float = f32);
}

/// The f32 inference as one symbol.
#[cfg(feature = "f32")]
#[inline(never)]
fn infer_f32(e: f32, de: f32) -> f32_ctrl::self_tuning::Output {
    f32_ctrl::self_tuning::infer(e, de)
}

/// The timing baseline for f32.
#[cfg(feature = "f32")]
#[inline(never)]
fn nothing_f32(e: f32, de: f32) -> f32_ctrl::self_tuning::Output {
    f32_ctrl::self_tuning::Output { u: e, alpha: de }
}

/// The controller in Q15 fixed point (integer-only, `fuzzy_fixed!`).
#[cfg(feature = "q15")]
mod q15_ctrl {
    fuzzy_macros::fuzzy_fixed!("../../rules/self_tuning.fz", q15);
}

/// The Q15 inference as one symbol.
#[cfg(feature = "q15")]
#[inline(never)]
fn infer_q15(e: i16, de: i16) -> q15_ctrl::self_tuning::Output {
    q15_ctrl::self_tuning::infer(e, de)
}

/// The timing baseline for Q15.
#[cfg(feature = "q15")]
#[inline(never)]
fn nothing_q15(e: i16, de: i16) -> q15_ctrl::self_tuning::Output {
    q15_ctrl::self_tuning::Output { u: e, alpha: de }
}

#[cfg(feature = "q15")]
/// `x` (physical units) as a Q15 integer of a variable scaled by `(mid, hw)`, rounded and
/// saturated (the clipping of the floating-point versions).
fn to_q15(x: f64, (mid, hw): (f64, f64)) -> i16 {
    let v = (x - mid) / hw * 32768.0;
    let v = if v >= 0.0 { v + 0.5 } else { v - 0.5 };
    // `as` saturates; NaN becomes 0 (the middle of the universe).
    (v as i32).clamp(-32768, 32767) as i16
}

#[cfg(feature = "q15")]
/// The physical value of a Q15 integer.
fn from_q15(q: i16, (mid, hw): (f64, f64)) -> f64 {
    mid + hw * q as f64 / 32768.0
}

/// Inferences per timing loop.
const N: u32 = 2000;

/// Ticks elapsed while running `f` (SysTick counts down from its 24-bit reload value).
fn ticks(f: impl FnOnce()) -> u32 {
    let start = SYST::get_current();
    f();
    let end = SYST::get_current();
    start.wrapping_sub(end) & 0x00ff_ffff
}

/// Inputs on a grid over 1.25 times the universe, then the special values.
fn points(mut each: impl FnMut(f64, f64)) {
    for i in 0..=20 {
        for j in 0..=20 {
            each(-1.25 + 0.125 * i as f64, -1.25 + 0.125 * j as f64);
        }
    }
    let special = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1.0, -1.0, 0.0, 1.0 / 3.0];
    for &a in &special {
        for &b in &special {
            each(a, b);
        }
    }
}

/// Pseudo-random inputs in [-1.25, 1.25] for the timing loops (an LCG: reproducible).
fn inputs() -> [(f64, f64); 64] {
    let mut s: u32 = 0x1234_5678;
    let mut next = || {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as f64 / (1u32 << 24) as f64 * 2.5 - 1.25
    };
    let mut v = [(0.0, 0.0); 64];
    for p in v.iter_mut() {
        *p = (next(), next());
    }
    v
}

/// Print the outputs on the grid and time the inference of one number type: `$to` maps an
/// `(e, de)` pair of f64 to the type's inputs, `$back` maps inputs and outputs back to f64
/// (physical units), so every type is compared with the same host interpreter.
macro_rules! variant {
    ($name:literal, $t:ty, $to:expr, $back:expr, $infer:path, $nothing:path) => {{
        let to = $to;
        let back = $back;
        points(|e, de| {
            let (a, b): ($t, $t) = to(e, de);
            let o = $infer(a, b);
            let (e, de, u, alpha) = back(a, b, o);
            hprintln!(
                "point {} {:016x} {:016x} {:016x} {:016x}",
                $name,
                f64::to_bits(e),
                f64::to_bits(de),
                f64::to_bits(u),
                f64::to_bits(alpha)
            );
        });
        let xs = inputs();
        let xs: [($t, $t); 64] = core::array::from_fn(|i| to(xs[i].0, xs[i].1));
        let run = |f: fn($t, $t) -> _| {
            ticks(|| {
                for k in 0..N {
                    let (e, de) = xs[(k & 63) as usize];
                    black_box(f(black_box(e), black_box(de)));
                }
            })
        };
        let t_infer = run($infer);
        let t_base = run($nothing);
        hprintln!("timing {} {} {} {}", $name, t_infer, t_base, N);
    }};
}

#[entry]
fn main() -> ! {
    let mut p = cortex_m::Peripherals::take().unwrap_or_else(|| fail());
    let syst = &mut p.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00ff_ffff);
    syst.clear_current();
    syst.enable_counter();

    // Calibration: a loop of exactly 2 instructions per iteration.
    let iters: u32 = 200_000;
    let t = ticks(|| unsafe {
        core::arch::asm!("1:", "subs {0}, #1", "bne 1b", inout(reg) iters => _, options(nomem, nostack));
    });
    hprintln!("calib {} {}", t, iters);

    #[cfg(feature = "f64")]
    variant!(
        "f64",
        f64,
        |e, de| (e, de),
        |e, de, o: f64_ctrl::self_tuning::Output| (e, de, o.u, o.alpha),
        infer_f64,
        nothing_f64
    );
    #[cfg(feature = "f32")]
    variant!(
        "f32",
        f32,
        |e: f64, de: f64| (e as f32, de as f32),
        |e: f32, de: f32, o: f32_ctrl::self_tuning::Output| (e as f64, de as f64, o.u as f64, o.alpha as f64),
        infer_f32,
        nothing_f32
    );
    #[cfg(feature = "q15")]
    {
        use q15_ctrl::self_tuning as q;
        for (o, b) in ["u", "alpha"].iter().zip(q::ERROR_BOUNDS) {
            hprintln!("bound q15 {} {:016x}", o, f64::to_bits(b.unwrap_or(f64::NAN)));
        }
        variant!(
            "q15",
            i16,
            |e, de| (to_q15(e, q::INPUT_SCALING[0]), to_q15(de, q::INPUT_SCALING[1])),
            |e, de, o: q::Output| (
                from_q15(e, q::INPUT_SCALING[0]),
                from_q15(de, q::INPUT_SCALING[1]),
                from_q15(o.u, q::OUTPUT_SCALING[0]),
                from_q15(o.alpha, q::OUTPUT_SCALING[1])
            ),
            infer_q15,
            nothing_q15
        );
    }

    hprintln!("done");
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}

fn fail() -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    fail()
}
