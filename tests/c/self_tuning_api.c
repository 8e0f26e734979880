/* A program written against the documented API of `fz emit c` (see fuzzy-dsl/src/emit_c),
 * not against the generated files: the paper's controller in double, float and Q15.
 * Built and run by tests/emit_c.rs after `fz emit c rules/self_tuning.fz --number f64
 * --number f32 --number q15`; exits non-zero on the first failed check. */
#include <stdio.h>
#include "self_tuning.h"
#include "self_tuning_f32.h"
#include "self_tuning_q15.h"

static int failures = 0;

static void check(int ok, const char *what)
{
    if (!ok) {
        printf("FAILED: %s\n", what);
        failures++;
    }
}

static double absd(double x) { return x < 0 ? -x : x; }

int main(void)
{
    self_tuning_output o, p;
    self_tuning_output_f32 of;
    self_tuning_output_q15 oq;
    double nan = 0.0;
    nan = nan / nan;

    /* A point of the reference grid (tests/data/self_tuning_grid.csv): e = 0.5, de = -0.5. */
    self_tuning_infer(0.5, -0.5, &o);
    check(absd(o.u - 0.14583333333104156) < 1e-9, "u(0.5, -0.5) as in the reference grid");
    check(absd(o.alpha - 0.4062500000011247) < 1e-9, "alpha(0.5, -0.5) as in the reference grid");

    /* Odd symmetry of Table 1. */
    self_tuning_infer(0.37, -0.61, &o);
    self_tuning_infer(-0.37, 0.61, &p);
    check(absd(o.u + p.u) < 1e-15, "u(-e, -de) = -u(e, de)");

    /* Out of range is clipped; NaN gives the defaults (0, 0). */
    self_tuning_infer(5.0, -7.0, &o);
    self_tuning_infer(1.0, -1.0, &p);
    check(o.u == p.u && o.alpha == p.alpha, "inputs are clipped to the universe");
    self_tuning_infer(nan, 0.2, &o);
    check(o.u == 0.0 && o.alpha == 0.0, "NaN gives the defaults");

    /* float: the same controller to single precision. */
    self_tuning_infer_f32(0.5f, -0.5f, &of);
    check(absd(of.u - 0.14583333333104156) < 1e-6, "f32 u(0.5, -0.5)");
    check(absd(of.alpha - 0.4062500000011247) < 1e-6, "f32 alpha(0.5, -0.5)");

    /* Q15: e = 0.5 is 16384, de = -0.5 is -16384; alpha in [0, 1] has mid 0.5, hw 0.5. */
    self_tuning_infer_q15(16384, -16384, &oq);
    check(absd(oq.u / 32768.0 - 0.14583333333104156) < 2.1e-3, "q15 u within its stated bound");
    check(absd(0.5 + 0.5 * oq.alpha / 32768.0 - 0.4062500000011247) < 1.1e-3, "q15 alpha within its stated bound");

    if (failures == 0) {
        printf("self_tuning_api: all checks passed\n");
    }
    return failures == 0 ? 0 : 1;
}
