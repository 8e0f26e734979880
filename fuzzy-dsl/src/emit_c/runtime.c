/*@ fz_max */
/* The larger, ignoring a NaN operand (Rust's f64::max, IEEE maxNum). */
static fz_real fz_max(fz_real a, fz_real b)
{
    if (a != a) return b;
    if (b != b) return a;
    return a < b ? b : a;
}
/*@ fz_min */
/* The smaller, ignoring a NaN operand (Rust's f64::min). */
static fz_real fz_min(fz_real a, fz_real b)
{
    if (a != a) return b;
    if (b != b) return a;
    return b < a ? b : a;
}
/*@ fz_abs */
static fz_real fz_abs(fz_real x) { return x < FZ_C(0) ? -x : x; }
/*@ fz_finite */
/* Neither NaN nor infinite. */
static int fz_finite(fz_real x) { return x - x == FZ_C(0); }
/*@ fz_tnorm */
/* A T-norm (and, implication), exactly the kernel's TNorm::apply; a formula's code
 * (FZ_N_<i>) its fz_norm_<i> (NormFunction). */
static fz_real fz_tnorm(int t, fz_real a, fz_real b)
{
    switch (t) {
    case FZ_T_MIN: return b < a ? b : a;
    case FZ_T_PRODUCT: return a * b;
    case FZ_T_BOUNDED_DIFFERENCE: return fz_max(FZ_C(0), a + b - FZ_C(1));
    case FZ_T_DRASTIC_PRODUCT: return fz_max(a, b) == FZ_C(1) ? fz_min(a, b) : FZ_C(0);
    case FZ_T_EINSTEIN_PRODUCT: return (a * b) / (FZ_C(2) - (a + b - a * b));
    case FZ_T_HAMACHER_PRODUCT: return a + b != FZ_C(0) ? (a * b) / (a + b - a * b) : FZ_C(0);
    /*= the formula norms' cases =*/
    default: return a + b > FZ_C(1) ? fz_min(a, b) : FZ_C(0); /* nilpotent minimum */
    }
}
/*@ fz_snorm */
/* An S-norm (or, aggregation), exactly the kernel's SNorm::apply; a formula's code
 * (FZ_N_<i>) its fz_norm_<i>. */
static fz_real fz_snorm(int s, fz_real a, fz_real b)
{
    switch (s) {
    case FZ_S_MAX: return fz_max(a, b);
    case FZ_S_PROBSUM: return a + b - a * b;
    case FZ_S_BOUNDED_SUM: return fz_min(FZ_C(1), a + b);
    case FZ_S_DRASTIC_SUM: return fz_min(a, b) == FZ_C(0) ? fz_max(a, b) : FZ_C(1);
    case FZ_S_EINSTEIN_SUM: return (a + b) / (FZ_C(1) + a * b);
    case FZ_S_HAMACHER_SUM:
        /* (a + b - 2ab) / (1 - ab) as the kernel computes it, without the cancellation near 1 */
        return a * b != FZ_C(1) ? FZ_C(1) - ((FZ_C(1) - a) * (FZ_C(1) - b)) / (FZ_C(1) - a * b) : FZ_C(1);
    case FZ_S_NILPOTENT_MAX: return a + b < FZ_C(1) ? fz_max(a, b) : FZ_C(1);
    case FZ_S_NORMALIZED_SUM: return (a + b) / fz_max(FZ_C(1), a + b);
    /*= the formula norms' cases =*/
    default: return a + b; /* unbounded sum */
    }
}
/*@ fz_accumulate */
/* One more strength folded into an output term's activation degree (kernel::accumulate). */
static fz_real fz_accumulate(int agg, fz_real acc, fz_real w)
{
    return w > FZ_C(0) ? fz_snorm(agg, acc, w) : acc;
}
/*@ fz_h_very */
static fz_real fz_h_very(fz_real x) { return x * x; }
/*@ fz_h_somewhat */
static fz_real fz_h_somewhat(fz_real x) { return FZ_SQRT(x); }
/*@ fz_h_extremely */
static fz_real fz_h_extremely(fz_real x)
{
    fz_real y;
    if (x <= FZ_C(0.5)) return FZ_C(2) * (x * x);
    y = FZ_C(1) - x;
    return FZ_C(1) - FZ_C(2) * (y * y);
}
/*@ fz_h_seldom */
static fz_real fz_h_seldom(fz_real x)
{
    if (x <= FZ_C(0.5)) return FZ_SQRT(FZ_C(0.5) * x);
    return FZ_C(1) - FZ_SQRT(FZ_C(0.5) * (FZ_C(1) - x));
}
/*@ fz_triangle */
static fz_real fz_triangle(fz_real a, fz_real b, fz_real c, fz_real x)
{
    if (x == b) return FZ_C(1);
    if (a < x && x < b) return (x - a) / (b - a);
    if (b < x && x < c) return (c - x) / (c - b);
    return FZ_C(0);
}
/*@ fz_ramp */
static fz_real fz_ramp(fz_real start, fz_real end, fz_real x)
{
    int rising = start < end;
    if ((rising && x >= end) || (!rising && x <= end)) return FZ_C(1);
    if ((rising && x > start) || (!rising && x < start)) return (x - start) / (end - start);
    return FZ_C(0);
}
/*@ fz_gauss */
static fz_real fz_gauss(fz_real mean, fz_real sigma, fz_real x)
{
    fz_real z = (x - mean) / sigma;
    return FZ_EXP(-FZ_C(0.5) * z * z);
}
/*@ fz_sigmoid */
static fz_real fz_sigmoid(fz_real slope, fz_real center, fz_real x)
{
    return FZ_C(1) / (FZ_C(1) + FZ_EXP(-slope * (x - center)));
}
/*@ fz_middle */
static fz_real fz_middle(fz_real a, fz_real b) { return FZ_C(0.5) * a + FZ_C(0.5) * b; }
/*@ fz_s_shape */
static fz_real fz_s_shape(fz_real a, fz_real b, fz_real x)
{
    fz_real t;
    if (x <= a) return FZ_C(0);
    if (x >= b) return FZ_C(1);
    if (x <= fz_middle(a, b)) {
        t = (x - a) / (b - a);
        return FZ_C(2) * t * t;
    }
    t = (x - b) / (b - a);
    return FZ_C(1) - FZ_C(2) * t * t;
}
/*@ fz_z_shape */
static fz_real fz_z_shape(fz_real a, fz_real b, fz_real x)
{
    fz_real t;
    if (x <= a) return FZ_C(1);
    if (x >= b) return FZ_C(0);
    if (x <= fz_middle(a, b)) {
        t = (x - a) / (b - a);
        return FZ_C(1) - FZ_C(2) * t * t;
    }
    t = (x - b) / (b - a);
    return FZ_C(2) * t * t;
}
/*@ fz_line */
static fz_real fz_line(fz_real x0, fz_real y0, fz_real x1, fz_real y1, fz_real x)
{
    return y0 + (y1 - y0) * ((x - x0) / (x1 - x0));
}
/*@ fz_points_at */
/* `points` membership: pts holds n (x, m) pairs, x non-decreasing. */
static fz_real fz_points_at(const fz_real *pts, int n, fz_real x)
{
    int lo = 0, hi = n, at, i, hit = 0;
    fz_real best = FZ_C(0);
    if (n == 0) return FZ_C(0);
    if (x < pts[0]) return pts[1];
    if (x > pts[2 * (n - 1)]) return pts[2 * (n - 1) + 1];
    while (lo < hi) { /* the first point with x_i >= x */
        int mid = lo + (hi - lo) / 2;
        if (pts[2 * mid] < x) lo = mid + 1; else hi = mid;
    }
    at = lo;
    for (i = at; i < n && pts[2 * i] == x; i++) {
        best = hit ? fz_max(best, pts[2 * i + 1]) : pts[2 * i + 1];
        hit = 1;
    }
    if (hit) return best;
    if (at >= 1 && at < n && pts[2 * (at - 1)] < x && x < pts[2 * at])
        return fz_line(pts[2 * (at - 1)], pts[2 * (at - 1) + 1], pts[2 * at], pts[2 * at + 1], x);
    return FZ_C(0);
}
/*@ fz_points_piece */
static void fz_points_piece(const fz_real *pts, int n, fz_real p, fz_real q, fz_real *f0, fz_real *f1)
{
    fz_real m = FZ_C(0.5) * (p + q);
    int i;
    *f0 = FZ_C(0);
    *f1 = FZ_C(0);
    if (n == 0) return;
    if (m < pts[0]) { *f0 = pts[1]; *f1 = pts[1]; return; }
    if (m >= pts[2 * (n - 1)]) { *f0 = pts[2 * (n - 1) + 1]; *f1 = *f0; return; }
    for (i = 0; i + 1 < n; i++) {
        fz_real xi = pts[2 * i], yi = pts[2 * i + 1], xj = pts[2 * i + 2], yj = pts[2 * i + 3];
        if (xi <= m && m < xj) {
            *f0 = fz_line(xi, yi, xj, yj, p);
            *f1 = fz_line(xi, yi, xj, yj, q);
            return;
        }
    }
}
/*@ fz_clamp01 */
static fz_real fz_clamp01(fz_real v)
{
    if (v > FZ_C(1)) return FZ_C(1);
    if (v > FZ_C(0)) return v;
    return FZ_C(0);
}
/*@ fz_push */
/* Append x to the list v (capacity cap, length *n) if it is finite and there is room. */
static void fz_push(fz_real *v, int cap, int *n, fz_real x)
{
    if (fz_finite(x) && *n < cap) v[(*n)++] = x;
}
/*@ fz_sort_dedup */
/* Sort v[0..*n) ascending and remove duplicates (insertion sort: the lists are short). */
static void fz_sort_dedup(fz_real *v, int *n)
{
    int i, j, k = 0;
    for (i = 1; i < *n; i++) {
        fz_real x = v[i];
        for (j = i; j > 0 && v[j - 1] > x; j--) v[j] = v[j - 1];
        v[j] = x;
    }
    for (i = 0; i < *n; i++) {
        if (k == 0 || v[i] != v[k - 1]) v[k++] = v[i];
    }
    *n = k;
}
/*@ fz_spline_points */
/* The special points of an s-shaped (z = 0) or z-shaped spline on [a, b] (kernel's
 * spline_points). */
static void fz_spline_points(fz_real a, fz_real b, int z, int clip, fz_real w, fz_real *out, int cap, int *n)
{
    fz_push(out, cap, n, a);
    fz_push(out, cap, n, fz_middle(a, b));
    fz_push(out, cap, n, b);
    if (clip) {
        fz_real v = z ? FZ_C(1) - w : w;
        if (v <= FZ_C(0.5)) fz_push(out, cap, n, a + (b - a) * FZ_SQRT(FZ_C(0.5) * v));
        else fz_push(out, cap, n, b - (b - a) * FZ_SQRT(FZ_C(0.5) * (FZ_C(1) - v)));
    }
}
/*@ fz_aggregate_at */
/* The aggregated membership at y of the implied sets (kernel::aggregate_at). */
static fz_real fz_aggregate_at(const fz_mf *terms, int nt, const fz_set *sets, int ns, int imp, int agg, fz_real y)
{
    fz_real acc = FZ_C(0);
    int i;
    for (i = 0; i < ns; i++) {
        if (!(sets[i].strength > FZ_C(0)) || sets[i].term >= nt) continue;
        acc = fz_snorm(agg, acc, fz_tnorm(imp, sets[i].strength, fz_mf_at(&terms[sets[i].term], y)));
    }
    return acc;
}
/*@ fz_special_points */
/* lo, hi and every set's special points within [lo, hi], sorted and distinct (kernel's
 * special_points); returns how many. */
static int fz_special_points(const fz_mf *terms, int nt, const fz_set *sets, int ns, int imp, fz_real lo,
                             fz_real hi, fz_real *out, int cap)
{
    int n = 0, i, k = 0;
    fz_push(out, cap, &n, lo);
    fz_push(out, cap, &n, hi);
    for (i = 0; i < ns; i++) {
        if (!(sets[i].strength > FZ_C(0)) || sets[i].term >= nt) continue;
        fz_mf_special(&terms[sets[i].term], imp, sets[i].strength, out, cap, &n);
    }
    for (i = 0; i < n; i++) {
        if (out[i] >= lo && out[i] <= hi) out[k++] = out[i];
    }
    n = k;
    fz_sort_dedup(out, &n);
    return n;
}
/*@ fz_pick */
static fz_real fz_pick(int kind, fz_real som, fz_real lom)
{
    if (kind == FZ_K_SMALLEST) return som;
    if (kind == FZ_K_LARGEST) return lom;
    return FZ_C(0.5) * (som + lom);
}
/* MOM over plateaus of total length len > 0 and first moment moment, kept inside [som, lom]
 * (kernel's plateau_mean). */
static fz_real fz_plateau_mean(fz_real moment, fz_real len, fz_real som, fz_real lom)
{
    fz_real y = moment / len;
    return y < som ? som : (y > lom ? lom : y);
}
/*@ fz_pwl */
/* The visitor of the aggregate's straight segments. */
typedef struct {
    int kind, found, has_last;
    fz_real area, moment, m, target, cum, x, last, thr, som, lom, plen, pmoment;
} fz_acc;

static void fz_visit(fz_acc *a, int pass, fz_real x0, fz_real x1, fz_real f0, fz_real f1);

/* The upper envelope of the lines vals on [p, q], split at their crossings (kernel's envelope). */
static void fz_envelope(const fz_real *vals, int nv, fz_real p, fz_real q, fz_real *splits, int cap, fz_acc *acc,
                        int pass)
{
    int n = 0, a, b, i;
    fz_real x0, f0;
    if (cap > 0) splits[n++] = p;
    if (n < cap) splits[n++] = q;
    for (a = 0; a < nv; a++) {
        for (b = a + 1; b < nv; b++) {
            fz_real d0 = vals[2 * a] - vals[2 * b], d1 = vals[2 * a + 1] - vals[2 * b + 1];
            if ((d0 < FZ_C(0) && d1 > FZ_C(0)) || (d0 > FZ_C(0) && d1 < FZ_C(0))) {
                fz_real x = p + (q - p) * (d0 / (d0 - d1));
                if (x > p && x < q && n < cap) splits[n++] = x;
            }
        }
    }
    if (n > 3) {
        fz_sort_dedup(splits, &n);
    } else if (n == 3) {
        fz_real t = splits[1];
        splits[1] = splits[2];
        splits[2] = t;
    }
    x0 = p;
    f0 = FZ_C(0);
    for (i = 0; i < n; i++) {
        fz_real x1 = splits[i], t = (x1 - p) / (q - p), f1 = FZ_C(0);
        int j;
        for (j = 0; j < nv; j++) f1 = fz_max(f1, (FZ_C(1) - t) * vals[2 * j] + t * vals[2 * j + 1]);
        if (i == 0) {
            f0 = f1;
            continue;
        }
        if (x1 > x0) fz_visit(acc, pass, x0, x1, f0, f1);
        x0 = x1;
        f0 = f1;
    }
}

/* Every straight segment of the aggregate over [lo, hi], left to right (kernel's segments). */
static void fz_segments(const fz_mf *terms, int nt, const fz_set *sets, int ns, int imp, int agg, const fz_real *bps,
                        int nb, fz_real *lines, int lcap, fz_real *splits, int scap, fz_acc *acc, int pass)
{
    int i, s;
    for (i = 1; i < nb; i++) {
        fz_real p = bps[i - 1], q = bps[i];
        int nv = 0;
        if (q <= p) continue;
        for (s = 0; s < ns; s++) {
            fz_real f0, f1, g0, g1;
            if (!(sets[s].strength > FZ_C(0)) || sets[s].term >= nt) continue;
            fz_mf_piece(&terms[sets[s].term], p, q, &f0, &f1);
            g0 = fz_tnorm(imp, sets[s].strength, f0);
            g1 = fz_tnorm(imp, sets[s].strength, f1);
            if ((g0 > FZ_C(0) || g1 > FZ_C(0)) && nv < lcap) {
                lines[2 * nv] = g0;
                lines[2 * nv + 1] = g1;
                nv++;
            }
        }
        if (nv == 0) continue;
        if (nv == 1) {
            fz_real g0 = lines[0], g1 = lines[1];
            if (agg == FZ_S_BOUNDED_SUM || agg == FZ_S_NORMALIZED_SUM)
                fz_visit(acc, pass, p, q, fz_min(g0, FZ_C(1)), fz_min(g1, FZ_C(1)));
            else if (agg == FZ_S_MAX || agg == FZ_S_SUM)
                fz_visit(acc, pass, p, q, g0, g1);
            continue;
        }
        if (agg == FZ_S_SUM || agg == FZ_S_BOUNDED_SUM || agg == FZ_S_NORMALIZED_SUM) {
            fz_real s0 = FZ_C(0), s1 = FZ_C(0), one = FZ_C(1);
            int j;
            for (j = 0; j < nv; j++) {
                s0 += lines[2 * j];
                s1 += lines[2 * j + 1];
            }
            if (agg == FZ_S_SUM) {
                fz_visit(acc, pass, p, q, s0, s1);
            } else if ((s0 < one && s1 > one) || (s0 > one && s1 < one)) {
                fz_real x = p + (q - p) * ((one - s0) / (s1 - s0));
                if (x > p && x < q) {
                    fz_visit(acc, pass, p, x, fz_min(s0, one), one);
                    fz_visit(acc, pass, x, q, one, fz_min(s1, one));
                } else {
                    fz_visit(acc, pass, p, q, fz_min(s0, one), fz_min(s1, one));
                }
            } else {
                fz_visit(acc, pass, p, q, fz_min(s0, one), fz_min(s1, one));
            }
        } else if (agg == FZ_S_MAX) {
            fz_envelope(lines, nv, p, q, splits, scap, acc, pass);
        }
    }
}

/* Pass 0 sums area and moment and finds the maximum; pass 1 finds the bisector; pass 2
 * the smallest and largest maximising points (kernel's pwl::defuzzify). */
static void fz_visit(fz_acc *a, int pass, fz_real x0, fz_real x1, fz_real f0, fz_real f1)
{
    fz_real h = x1 - x0;
    fz_real ar = h * (f0 + f1) * FZ_C(0.5);
    if (pass == 0) {
        a->area += ar;
        a->moment += h / FZ_C(6) * (f0 * (FZ_C(2) * x0 + x1) + f1 * (x0 + FZ_C(2) * x1));
        a->m = fz_max(fz_max(a->m, f0), f1);
    } else if (pass == 1) {
        a->last = x1;
        a->has_last = 1;
        if (a->found) return;
        if (a->cum + ar >= a->target) {
            fz_real t = a->target - a->cum, k, disc, den, d;
            a->found = 1;
            if (t <= FZ_C(0)) {
                a->x = x0;
                return;
            }
            k = (f1 - f0) / h;
            disc = fz_max(f0 * f0 + FZ_C(2) * k * t, FZ_C(0));
            den = f0 + FZ_SQRT(disc);
            d = den > FZ_C(0) ? FZ_C(2) * t / den : h;
            d = d < FZ_C(0) ? FZ_C(0) : (d > h ? h : d);
            a->x = x0 + d;
            return;
        }
        a->cum += ar;
    } else {
        if (f0 >= a->thr) {
            a->som = fz_min(a->som, x0);
            a->lom = fz_max(a->lom, x0);
        }
        if (f1 >= a->thr) {
            a->som = fz_min(a->som, x1);
            a->lom = fz_max(a->lom, x1);
        }
        if (f0 >= a->thr && f1 >= a->thr) {
            a->plen += h;
            a->pmoment += h * FZ_C(0.5) * (x0 + x1);
        }
    }
}

/* Exact defuzzification of a piecewise-linear aggregate; 0 when it has no value. */
static int fz_pwl(const fz_mf *terms, int nt, const fz_set *sets, int ns, int imp, int agg, fz_real lo, fz_real hi,
                  int kind, fz_real *points, int pcap, fz_real *lines, int lcap, fz_real *splits, int scap,
                  fz_real *out)
{
    fz_acc a;
    int nb = fz_special_points(terms, nt, sets, ns, imp, lo, hi, points, pcap);
    a.kind = kind;
    a.found = 0;
    a.has_last = 0;
    a.area = a.moment = a.m = a.cum = a.x = a.last = a.target = a.thr = a.plen = a.pmoment = FZ_C(0);
    a.som = FZ_C(1) / FZ_C(0);
    a.lom = -a.som;
    fz_segments(terms, nt, sets, ns, imp, agg, points, nb, lines, lcap, splits, scap, &a, 0);
    if (kind == FZ_K_CENTROID) {
        if (!(a.area > FZ_C(0))) return 0;
        *out = a.moment / a.area;
        return 1;
    }
    if (kind == FZ_K_BISECTOR) {
        if (!(a.area > FZ_C(0))) return 0;
        a.target = FZ_C(0.5) * a.area;
        fz_segments(terms, nt, sets, ns, imp, agg, points, nb, lines, lcap, splits, scap, &a, 1);
        if (a.found) {
            *out = a.x;
            return 1;
        }
        *out = a.last;
        return a.has_last;
    }
    if (!(a.m > FZ_C(0))) return 0;
    a.thr = a.m - FZ_C(1e-12) * fz_max(a.m, FZ_C(1));
    fz_segments(terms, nt, sets, ns, imp, agg, points, nb, lines, lcap, splits, scap, &a, 2);
    if (!(a.som <= a.lom)) return 0;
    if (kind == FZ_K_MEAN && a.plen > FZ_C(0))
        *out = fz_plateau_mean(a.pmoment, a.plen, a.som, a.lom);
    else
        *out = fz_pick(kind, a.som, a.lom);
    return 1;
}
/*@ fz_grid_point */
/* The i-th of n sample points of [lo, hi] (kernel's Grid::point). */
static fz_real fz_grid_point(int grid, fz_real lo, fz_real hi, unsigned n, unsigned i)
{
    if (grid == FZ_G_MIDPOINT) return lo + ((fz_real)i + FZ_C(0.5)) * ((hi - lo) / (fz_real)n);
    if (i == 0) return lo;
    if (i + 1 >= n) return hi;
    return lo + (fz_real)i * (hi - lo) / (fz_real)(n - 1);
}
/*@ fz_sampled */
/* Defuzzification on n samples (kernel's sampled::defuzzify); 0 when it has no value. */
static int fz_sampled(const fz_mf *terms, int nt, const fz_set *sets, int ns, int imp, int agg, fz_real lo,
                      fz_real hi, unsigned n, int grid, int kind, fz_real *out)
{
    unsigned i;
    if (n == 0 || (grid == FZ_G_LINSPACE && n < 2)) return 0;
    if (kind == FZ_K_CENTROID) {
        fz_real s = FZ_C(0), sy = FZ_C(0);
        for (i = 0; i < n; i++) {
            fz_real y = fz_grid_point(grid, lo, hi, n, i);
            fz_real v = fz_aggregate_at(terms, nt, sets, ns, imp, agg, y);
            s += v;
            sy += y * v;
        }
        if (!(s > FZ_C(0))) return 0;
        *out = sy / s;
        return 1;
    }
    if (kind == FZ_K_BISECTOR) {
        fz_real total = FZ_C(0), half, cum = FZ_C(0);
        for (i = 0; i < n; i++) total += fz_aggregate_at(terms, nt, sets, ns, imp, agg, fz_grid_point(grid, lo, hi, n, i));
        if (!(total > FZ_C(0))) return 0;
        half = FZ_C(0.5) * total;
        for (i = 0; i < n; i++) {
            fz_real y = fz_grid_point(grid, lo, hi, n, i);
            cum += fz_aggregate_at(terms, nt, sets, ns, imp, agg, y);
            if (cum >= half) {
                *out = y;
                return 1;
            }
        }
        *out = fz_grid_point(grid, lo, hi, n, n - 1);
        return 1;
    }
    {
        fz_real m = FZ_C(0), thr, som = FZ_C(0), lom = FZ_C(0), count = FZ_C(0), sum = FZ_C(0);
        int any = 0;
        for (i = 0; i < n; i++) m = fz_max(m, fz_aggregate_at(terms, nt, sets, ns, imp, agg, fz_grid_point(grid, lo, hi, n, i)));
        if (!(m > FZ_C(0))) return 0;
        thr = m - FZ_C(1e-12) * fz_max(m, FZ_C(1));
        for (i = 0; i < n; i++) {
            fz_real y = fz_grid_point(grid, lo, hi, n, i);
            if (fz_aggregate_at(terms, nt, sets, ns, imp, agg, y) >= thr) {
                if (!any) som = y;
                any = 1;
                lom = y;
                count += FZ_C(1);
                sum += y;
            }
        }
        if (!any) return 0;
        *out = kind == FZ_K_MEAN ? fz_plateau_mean(sum, count, som, lom) : fz_pick(kind, som, lom);
        return 1;
    }
}
/*@ fz_finish */
/* The last step of a Mamdani output: clamp into [lo, hi], the default for no value or a
 * value that is not finite (kernel::finish). */
static fz_real fz_finish(int has, fz_real v, fz_real lo, fz_real hi, fz_real def)
{
    if (!has) return def;
    v = v < lo ? lo : (v > hi ? hi : v);
    return fz_finite(v) ? v : def;
}
/*@ fz_activate */
/* The activation method over every rule's strength (kernel::activate). */
static void fz_activate(int method, unsigned k, int cmp, fz_real t, fz_real *w, unsigned char *on, int n)
{
    int i;
    switch (method) {
    case FZ_A_FIRST:
    case FZ_A_LAST: {
        unsigned count = 0;
        int j;
        for (i = 0; i < n; i++) on[i] = 0;
        for (j = 0; j < n; j++) {
            i = method == FZ_A_FIRST ? j : n - 1 - j;
            if (count < k && w[i] > FZ_C(0) && w[i] >= t) {
                on[i] = 1;
                count++;
            }
        }
        break;
    }
    case FZ_A_HIGHEST:
    case FZ_A_LOWEST: {
        unsigned r;
        for (i = 0; i < n; i++) on[i] = 0;
        for (r = 0; r < k; r++) {
            int best = -1;
            for (i = 0; i < n; i++) {
                if (on[i] || !(w[i] > FZ_C(0))) continue;
                if (best < 0 || (method == FZ_A_HIGHEST ? w[i] > w[best] : w[i] < w[best])) best = i;
            }
            if (best < 0) break;
            on[best] = 1;
        }
        break;
    }
    case FZ_A_PROPORTIONAL: {
        fz_real sum = FZ_C(0);
        for (i = 0; i < n; i++) {
            on[i] = w[i] > FZ_C(0);
            if (on[i]) sum += w[i];
        }
        for (i = 0; i < n; i++) {
            if (on[i]) w[i] = w[i] / sum;
        }
        break;
    }
    default: /* threshold */
        for (i = 0; i < n; i++) {
            switch (cmp) {
            case 0: on[i] = w[i] < t; break;
            case 1: on[i] = w[i] <= t; break;
            case 2: on[i] = w[i] == t; break;
            case 3: on[i] = w[i] != t; break;
            case 4: on[i] = w[i] >= t; break;
            default: on[i] = w[i] > t; break;
            }
        }
        break;
    }
    for (i = 0; i < n; i++) {
        if (!on[i]) w[i] = FZ_C(0);
    }
}
/*@ fz_smooth */
/* The aggregate of an output's implied sets, for the smooth path. */
typedef struct {
    const fz_mf *terms;
    const fz_set *sets;
    int nt, ns, imp, agg;
    int label, set; /* what fz_label asks: 0 the aggregate's, 1 or 2 of set `set` (a function term) */
} fz_aggr;

/* One subinterval of the adaptive quadrature with its Kronrod estimates and errors. */
typedef struct {
    fz_real a, b, i0, i1, e0, e1;
} fz_piece;

static fz_real fz_at(const fz_aggr *g, fz_real y)
{
    return fz_aggregate_at(g->terms, g->nt, g->sets, g->ns, g->imp, g->agg, y);
}

/* The label whose changes are the aggregate's kinks (kernel's top_term, or whether a
 * saturating aggregation reached 1); for a function term's set (label 1, 2) whether the
 * term is positive, or reaches the set's strength. */
static int fz_label(const fz_aggr *g, fz_real y)
{
    if (g->label == 1) return fz_mf_at(&g->terms[g->sets[g->set].term], y) > FZ_C(0);
    if (g->label == 2) return fz_mf_at(&g->terms[g->sets[g->set].term], y) >= g->sets[g->set].strength;
    if (g->agg == FZ_S_MAX) {
        fz_real best = FZ_C(0);
        int arg = -1, i;
        for (i = 0; i < g->ns; i++) {
            fz_real v;
            if (!(g->sets[i].strength > FZ_C(0)) || g->sets[i].term >= g->nt) continue;
            v = fz_tnorm(g->imp, g->sets[i].strength, fz_mf_at(&g->terms[g->sets[i].term], y));
            if (v > best) {
                best = v;
                arg = g->sets[i].term;
            }
        }
        return arg;
    }
    return fz_at(g, y) >= FZ_C(1);
}

/* Bisection for the end of the region from lo where the label is l0 (kernel's crossing). */
static fz_real fz_crossing(const fz_aggr *g, fz_real lo, int l0, fz_real hi)
{
    int k;
    for (k = 0; k < 100; k++) {
        fz_real mid = FZ_C(0.5) * (lo + hi);
        if (!(mid > lo && mid < hi)) break;
        if (fz_label(g, mid) == l0) lo = mid; else hi = mid;
    }
    return hi;
}

/* Add the kinks where the label changes, CROSS_SAMPLES = 8 samples per interval
 * (kernel's add_crossings). */
static void fz_add_crossings(const fz_aggr *g, fz_real *pts, int cap, int *np)
{
    int n = *np, i, k;
    for (i = 1; i < n; i++) {
        fz_real a = pts[i - 1], b = pts[i], step = (b - a) / FZ_C(8), y0 = a;
        int l0 = fz_label(g, a);
        for (k = 1; k <= 8; k++) {
            fz_real y1 = k == 8 ? b : a + (fz_real)k * step;
            int l1 = fz_label(g, y1);
            if (l1 != l0 && *np < cap) pts[(*np)++] = fz_crossing(g, y0, l0, y1);
            y0 = y1;
            l0 = l1;
        }
    }
    if (*np > n) fz_sort_dedup(pts, np);
}

static const fz_real FZ_XGK[8] = {0.9914553711208126, 0.9491079123427585, 0.8648644233597691, 0.7415311855993944,
                                  0.5860872354676911, 0.4058451513773972, 0.2077849550078985, 0.0};
static const fz_real FZ_WGK[8] = {0.02293532201052922, 0.06309209262997855, 0.10479001032225018, 0.14065325971552592,
                                  0.1690047266392679, 0.1903505780647854, 0.2044329400752989, 0.20948214108472783};
static const fz_real FZ_WG[4] = {0.1294849661688697, 0.2797053914892767, 0.3818300505051189, 0.4179591836734694};

/* Gauss-Kronrod 7-15 on [a, b] for the integrals of f and y f at once (kernel's gk15). */
static fz_piece fz_gk15(const fz_aggr *g, fz_real a, fz_real b)
{
    fz_real c = FZ_C(0.5) * (a + b), h = FZ_C(0.5) * (b - a), fc = fz_at(g, c);
    fz_real k0 = FZ_WGK[7] * fc, k1 = FZ_WGK[7] * fc * c, g0 = FZ_WG[3] * fc, g1 = FZ_WG[3] * fc * c;
    fz_piece p;
    int j;
    for (j = 0; j < 7; j++) {
        fz_real dx = h * FZ_XGK[j], yl = c - dx, yr = c + dx, fl = fz_at(g, yl), fr = fz_at(g, yr);
        fz_real s0 = fl + fr, s1 = fl * yl + fr * yr;
        k0 += FZ_WGK[j] * s0;
        k1 += FZ_WGK[j] * s1;
        if (j % 2 == 1) {
            g0 += FZ_WG[j / 2] * s0;
            g1 += FZ_WG[j / 2] * s1;
        }
    }
    p.a = a;
    p.b = b;
    p.i0 = k0 * h;
    p.i1 = k1 * h;
    p.e0 = fz_abs((k0 - g0) * h);
    p.e1 = fz_abs((k1 - g1) * h);
    return p;
}

/* Globally adaptive quadrature over [pts[0], pts[n - 1]] (kernel's integrate): returns the
 * number of subintervals, left in pieces sorted. */
static int fz_integrate(const fz_aggr *g, const fz_real *pts, int np, fz_piece *pieces, int cap, fz_real *area,
                        fz_real *moment)
{
    int n = 0, i;
    fz_real abs_tol = FZ_C(1e-10), rel_tol = fz_max(FZ_C(1e-13), FZ_C(16) * FZ_EPS);
    for (i = 1; i < np; i++) {
        if (pts[i] > pts[i - 1] && n < cap) pieces[n++] = fz_gk15(g, pts[i - 1], pts[i]);
    }
    for (;;) {
        fz_real t0 = FZ_C(0), t1 = FZ_C(0), e0 = FZ_C(0), e1 = FZ_C(0), tol0, tol1, worst_err = FZ_C(0), mid;
        int worst = -1;
        fz_piece p;
        for (i = 0; i < n; i++) {
            t0 += pieces[i].i0;
            t1 += pieces[i].i1;
            e0 += pieces[i].e0;
            e1 += pieces[i].e1;
        }
        tol0 = fz_max(abs_tol, rel_tol * fz_abs(t0));
        tol1 = fz_max(abs_tol, rel_tol * fz_abs(t1));
        if ((e0 <= tol0 && e1 <= tol1) || n >= cap) break;
        for (i = 0; i < n; i++) {
            fz_real m = FZ_C(0.5) * (pieces[i].a + pieces[i].b), err;
            if (!(m > pieces[i].a && m < pieces[i].b)) continue;
            err = fz_max(pieces[i].e0 / tol0, pieces[i].e1 / tol1);
            if (err > worst_err) {
                worst_err = err;
                worst = i;
            }
        }
        if (worst < 0) break;
        p = pieces[worst];
        mid = FZ_C(0.5) * (p.a + p.b);
        pieces[worst] = fz_gk15(g, p.a, mid);
        pieces[n++] = fz_gk15(g, mid, p.b);
    }
    for (i = 1; i < n; i++) { /* sort by a */
        fz_piece x = pieces[i];
        int j;
        for (j = i; j > 0 && pieces[j - 1].a > x.a; j--) pieces[j] = pieces[j - 1];
        pieces[j] = x;
    }
    *area = FZ_C(0);
    *moment = FZ_C(0);
    for (i = 0; i < n; i++) {
        *area += pieces[i].i0;
        *moment += pieces[i].i1;
    }
    return n;
}

/* Golden-section search for a maximum on [a, b]; ties keep the left part. */
static fz_real fz_golden(const fz_aggr *g, fz_real a, fz_real b, fz_real *fy)
{
    fz_real gr = FZ_C(0.6180339887498948), c = b - gr * (b - a), d = a + gr * (b - a), fc = fz_at(g, c),
            fd = fz_at(g, d);
    int k;
    for (k = 0; k < 100; k++) {
        if (!(c > a && d > c && b > d)) break;
        if (fc >= fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - gr * (b - a);
            fc = fz_at(g, c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + gr * (b - a);
            fd = fz_at(g, d);
        }
    }
    if (fc >= fd) {
        *fy = fc;
        return c;
    }
    *fy = fd;
    return d;
}

/* From y towards limit, the farthest point found by bisection where f stays >= f(y). */
static fz_real fz_extend(const fz_aggr *g, fz_real y, fz_real limit)
{
    fz_real v = fz_at(g, y), inside = y, outside = limit;
    int k;
    if (limit == y || fz_at(g, limit) >= v) return y;
    for (k = 0; k < 100; k++) {
        fz_real mid = FZ_C(0.5) * (inside + outside);
        if (mid == inside || mid == outside) break;
        if (fz_at(g, mid) >= v) inside = mid; else outside = mid;
    }
    return inside;
}

/* One pass over the maximum search's candidates (kernel's maxima): pass 0 the maximum
 * into *m; pass 1 the smallest and largest candidate >= thr. */
static void fz_candidates(const fz_aggr *g, const fz_real *pts, int np, fz_real lo, fz_real hi, int pass, fz_real *m,
                          fz_real thr, fz_real *som, fz_real *lom)
{
    const int samples = 10000;
    fz_real step = (hi - lo) / (fz_real)samples, l = FZ_C(0), v, y;
    int i, refined = 0;
#define FZ_Y_AT(i) ((i) == samples ? hi : lo + (fz_real)(i) * step)
#define FZ_TAKE(yy, vv)                                                                                              \
    do {                                                                                                             \
        fz_real ty = (yy), tv = (vv);                                                                                \
        if (pass == 0) {                                                                                             \
            *m = fz_max(*m, tv);                                                                                     \
        } else if (tv >= thr) {                                                                                      \
            *som = fz_min(*som, ty);                                                                                 \
            *lom = fz_max(*lom, ty);                                                                                 \
        }                                                                                                            \
    } while (0)
    for (i = 0; i < np; i++) FZ_TAKE(pts[i], fz_at(g, pts[i]));
    y = FZ_Y_AT(0);
    v = fz_at(g, y);
    FZ_TAKE(y, v);
    for (i = 1; i <= samples; i++) {
        fz_real r;
        y = FZ_Y_AT(i);
        r = fz_at(g, y);
        FZ_TAKE(y, r);
        if (i >= 2 && v > FZ_C(0) && v >= l && v >= r && (v > l || v > r) && refined < 256) {
            fz_real fy, gy;
            refined++;
            gy = fz_golden(g, FZ_Y_AT(i - 2), FZ_Y_AT(i), &fy);
            FZ_TAKE(gy, fy);
        }
        l = v;
        v = r;
    }
#undef FZ_Y_AT
#undef FZ_TAKE
}

/* MOM of a smooth aggregate given its smallest and largest maximisers (kernel's
 * smooth::mean_of_maximum): the mean by length of the runs of samples at the maximum, each
 * run's ends moved outwards by bisection; the midpoint when no run has length. */
static fz_real fz_mean_of_maximum(const fz_aggr *g, fz_real lo, fz_real hi, fz_real som, fz_real lom)
{
    const int samples = 10000;
    fz_real m = fz_max(fz_at(g, som), fz_at(g, lom));
    fz_real thr = m - FZ_C(1e-12) * fz_max(m, FZ_C(1));
    fz_real step = (hi - lo) / (fz_real)samples, len = FZ_C(0), moment = FZ_C(0), first = FZ_C(0);
    int i, in_run = 0;
    for (i = 0; i <= samples + 1; i++) {
        fz_real y = i == samples ? hi : lo + (fz_real)i * step;
        int at_max = i <= samples && fz_at(g, y) >= thr;
        if (!in_run && at_max) {
            in_run = 1;
            first = y;
        } else if (in_run && !at_max) {
            fz_real last = (i - 1) == samples ? hi : lo + (fz_real)(i - 1) * step;
            fz_real a = fz_extend(g, first, fz_max(first - step, lo));
            fz_real b = fz_extend(g, last, fz_min(last + step, hi));
            if (b > a) {
                len += b - a;
                moment += (b - a) * FZ_C(0.5) * (a + b);
            }
            in_run = 0;
        }
    }
    return len > FZ_C(0) ? fz_plateau_mean(moment, len, som, lom) : FZ_C(0.5) * (som + lom);
}

/* Numeric defuzzification of the aggregate (kernel's smooth::defuzzify); 0 when it has no
 * value. */
static int fz_smooth(const fz_mf *terms, int nt, const fz_set *sets, int ns, int imp, int agg, fz_real lo,
                     fz_real hi, int kind, fz_real *pts, int pcap, fz_piece *pieces, int qcap, fz_real *out)
{
    fz_aggr g;
    int np, n, i;
    fz_real area, moment, width;
    g.terms = terms;
    g.nt = nt;
    g.sets = sets;
    g.ns = ns;
    g.imp = imp;
    g.agg = agg;
    g.label = 0;
    g.set = 0;
    np = fz_special_points(terms, nt, sets, ns, imp, lo, hi, pts, pcap);
    /* A function term has no special points: the universe cut into FN_SPLITS = 32 equal
     * parts, then where each such set becomes positive and (min implication) crosses its
     * strength (kernel's smooth::defuzzify). */
    for (i = 0; i < ns; i++) {
        if (sets[i].strength > FZ_C(0) && sets[i].term < nt && terms[sets[i].term].kind == FZ_MF_FN) break;
    }
    if (i < ns) {
        int k;
        for (k = 1; k < 32; k++) {
            if (np < pcap) pts[np++] = lo + (hi - lo) * ((fz_real)k / FZ_C(32));
        }
        fz_sort_dedup(pts, &np);
        for (i = 0; i < ns; i++) {
            if (!(sets[i].strength > FZ_C(0)) || sets[i].term >= nt || terms[sets[i].term].kind != FZ_MF_FN) continue;
            g.set = i;
            g.label = 1;
            fz_add_crossings(&g, pts, pcap, &np);
            if (imp == FZ_T_MIN) {
                g.label = 2;
                fz_add_crossings(&g, pts, pcap, &np);
            }
        }
        g.label = 0;
    }
    if (agg == FZ_S_MAX || agg == FZ_S_BOUNDED_SUM || agg == FZ_S_NORMALIZED_SUM || agg == FZ_S_NILPOTENT_MAX ||
        agg == FZ_S_DRASTIC_SUM)
        fz_add_crossings(&g, pts, pcap, &np);
    if (kind == FZ_K_CENTROID || kind == FZ_K_BISECTOR) {
        n = fz_integrate(&g, pts, np, pieces, qcap, &area, &moment);
        width = np > 0 ? pts[np - 1] - pts[0] : FZ_C(0);
        if (!(area > FZ_C(0) && area > FZ_C(1e-13) * width)) return 0;
        if (kind == FZ_K_CENTROID) {
            *out = moment / area;
            return 1;
        }
        {
            fz_real target = FZ_C(0.5) * area, cum = FZ_C(0);
            for (i = 0; i < n; i++) {
                if (cum + pieces[i].i0 >= target) {
                    fz_real a = pieces[i].a, b = pieces[i].b;
                    int k;
                    for (k = 0; k < 200; k++) {
                        fz_real mid = FZ_C(0.5) * (a + b);
                        if (!(mid > a && mid < b)) break;
                        if (cum + fz_gk15(&g, pieces[i].a, mid).i0 >= target) b = mid; else a = mid;
                    }
                    *out = b;
                    return 1;
                }
                cum += pieces[i].i0;
            }
            if (n == 0) return 0;
            *out = pieces[n - 1].b;
            return 1;
        }
    }
    {
        fz_real m = FZ_C(0), thr, som = FZ_C(1) / FZ_C(0), lom = -som, step = (hi - lo) / FZ_C(10000);
        (void)pieces;
        (void)qcap;
        fz_candidates(&g, pts, np, lo, hi, 0, &m, FZ_C(0), &som, &lom);
        if (!(m > FZ_C(0))) return 0;
        thr = m - FZ_C(1e-12) * fz_max(m, FZ_C(1));
        fz_candidates(&g, pts, np, lo, hi, 1, &m, thr, &som, &lom);
        if (som > lom || som != som || lom != lom) return 0;
        som = fz_extend(&g, som, fz_max(som - step, lo));
        lom = fz_extend(&g, lom, fz_min(lom + step, hi));
        {
            fz_real s0 = fz_min(som, lom), l0 = fz_max(lom, som);
            *out = kind == FZ_K_MEAN ? fz_mean_of_maximum(&g, lo, hi, s0, l0) : fz_pick(kind, s0, l0);
        }
        return 1;
    }
}
