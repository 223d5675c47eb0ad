/*
 * gm_kernel.h - the integrator kernel (gear_fmu/runtime/kernel.py written in C, operation for
 * operation): the hunting table's knots, K_m and epsilon at a phase, the outputs at a state, the
 * sub-stepped advance of one communication step with its contact events, and the linear
 * interpolation of the coefficient tables in |T|.
 *
 * Static functions on flat double arrays, as gm_kernel_terms.h (which this includes). The tables
 * themselves are gm_tables.c's (gm_torque_grid, gm_coefficient_table); the kernel library
 * (kernel_abi.c) exports these functions with kernel.py's calling convention.
 */
#ifndef GM_KERNEL_H
#define GM_KERNEL_H

#include "gm_kernel_terms.h"
#include "gm_tables.h"

/* ------------------------------------------------------------------ the hunting table (kernel.py) */

/* advance_path is compiled once per path (advance); a compiler without the attribute inlines it or
   not, with the same results. */
#if defined(__GNUC__) || defined(__clang__)
#define GM_ALWAYS_INLINE __inline__ __attribute__((always_inline))
#else
#define GM_ALWAYS_INLINE
#endif

/* The place s in [0, 1) of the phase x in its knot interval of a hunting table, with the interval's
   polynomials, blended between the two torque rows, left in cache (kernel.py's _knot_interval, which
   derives them): cache[0] the interval (-1: none yet), cache[1..4] K_m's cubic, cache[5..10]
   epsilon's quintic, cache[11..14] the cubic of h^2 epsilon''. */
static GM_UNUSED double knot_interval(const double *knots, const double *p, double x, double *cache) {
    double t = x * p[GM_KNOT_RATE];
    double jf = floor(t);
    double s = t - jf;
    double count = p[GM_KNOT_COUNT];
    double j = jf - count * floor(jf / count);
    /* j is in [0, count) for every phase the checks let in (|phase| <= GM_ME_PHASE_LIMIT); where the
       rounding of a far larger one would leave it, interval 0 keeps the index inside the table */
    if (!(j >= 0.0 && j < count)) j = 0.0;
    if (j != cache[0]) {
        int n = (int)count, ji = (int)j, jn, lo, hi, a, b, m;
        double w = p[GM_KNOT_WEIGHT], k0, k1, kb0, kb1;
        cache[0] = j;
        jn = ji + 1 < n ? ji + 1 : 0;
        lo = (int)p[GM_KNOT_ROW] * n * GM_KNOT_VALUES;
        hi = lo + n * GM_KNOT_VALUES;
        a = ji * GM_KNOT_VALUES;
        b = jn * GM_KNOT_VALUES;
        k0 = (1.0 - w) * knots[lo + a] + w * knots[hi + a];
        k1 = (1.0 - w) * knots[lo + a + 1] + w * knots[hi + a + 1];
        kb0 = (1.0 - w) * knots[lo + b] + w * knots[hi + b];
        kb1 = (1.0 - w) * knots[lo + b + 1] + w * knots[hi + b + 1];
        cache[1] = k0;
        cache[2] = k1;
        cache[3] = 3.0 * (kb0 - k0) - 2.0 * k1 - kb1;
        cache[4] = 2.0 * (k0 - kb0) + k1 + kb1;
        if (p[GM_KNOT_EPSILON] != 0.0) {
            double e0 = (1.0 - w) * knots[lo + a + 2] + w * knots[hi + a + 2];
            double v0 = (1.0 - w) * knots[lo + a + 3] + w * knots[hi + a + 3];
            double c0 = (1.0 - w) * knots[lo + a + 4] + w * knots[hi + a + 4];
            double e1 = (1.0 - w) * knots[lo + b + 2] + w * knots[hi + b + 2];
            double v1 = (1.0 - w) * knots[lo + b + 3] + w * knots[hi + b + 3];
            double c1 = (1.0 - w) * knots[lo + b + 4] + w * knots[hi + b + 4];
            double d = e1 - e0;
            double d3 = ((10.0 * d - 6.0 * v0) - 4.0 * v1) - 1.5 * c0 + 0.5 * c1;
            double d4 = ((-15.0 * d + 8.0 * v0) + 7.0 * v1) + 1.5 * c0 - c1;
            double d5 = ((6.0 * d - 3.0 * v0) - 3.0 * v1) - 0.5 * c0 + 0.5 * c1;
            cache[5] = e0;
            cache[6] = v0;
            cache[7] = 0.5 * c0;
            cache[8] = d3;
            cache[9] = d4;
            cache[10] = d5;
            cache[11] = c0;
            cache[12] = 6.0 * d3;
            cache[13] = 12.0 * d4;
            cache[14] = 20.0 * d5;
        } else {
            for (m = 5; m < GM_KNOT_CACHE; ++m) cache[m] = 0.0;
        }
    }
    return s;
}

/* K_m(x) [N/m] and epsilon''(x) accel_scale [m/s^2] of a hunting table (kernel.py's _knot_excitation). */
static GM_UNUSED void knot_excitation(const double *knots, const double *p, double *cache, double x, double accel_scale,
                            double *k, double *e) {
    double s = knot_interval(knots, p, x, cache);
    *k = cache[1] + s * (cache[2] + s * (cache[3] + s * cache[4]));
    *e = (cache[11] + s * (cache[12] + s * (cache[13] + s * cache[14]))) * accel_scale;
}

/* epsilon [m] and d epsilon / dx [m/rad] of a hunting table (kernel.py's _knot_unloaded). */
static GM_UNUSED void knot_unloaded(const double *knots, const double *p, double *cache, double x, double *e, double *de) {
    double s = knot_interval(knots, p, x, cache);
    *e = cache[5] + s * (cache[6] + s * (cache[7] + s * (cache[8] + s * (cache[9] + s * cache[10]))));
    *de = (cache[6] + s * (2.0 * cache[7] + s * (3.0 * cache[8] + s * (4.0 * cache[9] + s * 5.0 * cache[10])))) *
          p[GM_KNOT_RATE];
}

static GM_UNUSED void new_cache(double *cache) {
    int m;
    cache[0] = -1.0;
    for (m = 1; m < GM_KNOT_CACHE; ++m) cache[m] = 0.0;
}

/* K_m [N/m], epsilon [m] and d epsilon / dx [m/rad] at the phase x, from the hunting table when
   p[GM_KNOT_COUNT] > 0, else from the Fourier series of coef (kernel.py's mesh_at). */
static GM_UNUSED void mesh_at(const double *coef, int harmonics, const double *p, const double *knots, double x, double *k,
                    double *e, double *de) {
    if (p[GM_KNOT_COUNT] > 0.0) {
        double cache[GM_KNOT_CACHE], unused;
        new_cache(cache);
        knot_unloaded(knots, p, cache, x, e, de);
        knot_excitation(knots, p, cache, x, 0.0, k, &unused);
        return;
    }
    unloaded_error(coef, harmonics, x, e, de);
    *k = stiffness(coef, harmonics, x);
}

/* excitation of either path (kernel.py's _excite). */
static GM_UNUSED void excite(int tabulated, const double *coef, int harmonics, const double *p, const double *knots,
                   double *cache, double x, double accel_scale, double *k, double *e) {
    if (tabulated) {
        knot_excitation(knots, p, cache, x, accel_scale, k, e);
    } else {
        excitation(coef, harmonics, x, accel_scale, k, e);
    }
}

/* The mesh force K_m N(u) + c w [N], the potential energy K_m N(u)^2 / 2 [J] and the quasi-static
   DTE epsilon + s b + W / K_m [m] at K_m = k [N/m], the mesh deflection u and its rate w, in contact
   state mode (c per mode), epsilon = e [m] (kernel.py's _mesh_outputs). */
static GM_UNUSED void mesh_outputs(int mode, double k, double u, double w, double e, const double *p, double *force,
                         double *potential, double *ste) {
    double b = p[GM_HALF_BACKLASH], load = p[GM_LOAD];
    if (mode == 1) {
        *force = k * (u - b) + p[GM_DAMPING] * w;
        *potential = 0.5 * k * (u - b) * (u - b);
    } else if (mode == -1) {
        *force = k * (u + b) + p[GM_DAMPING] * w;
        *potential = 0.5 * k * (u + b) * (u + b);
    } else {
        *force = p[GM_DAMP_APART] > 0.0 ? p[GM_DAMPING] * w : 0.0;
        *potential = 0.0;
    }
    *ste = load != 0.0 ? e + (copysign(b, load) + load / k) : e;
}

/* Store K_m = k, epsilon = e and mesh_outputs' force, potential energy and quasi-static DTE in the
   state, in its contact state (kernel.py's _store_outputs). */
static GM_UNUSED void store_outputs(double *state, double k, double u, double w, double e, const double *p) {
    mesh_outputs((int)state[GM_CONTACT], k, u, w, e, p, &state[GM_FORCE], &state[GM_POTENTIAL], &state[GM_STE]);
    state[GM_STIFFNESS] = k;
    state[GM_UTE] = e;
}

/* Store K_m(x), epsilon(x), the mesh force and the quasi-static DTE at the state's phase, q and q'
   (kernel.py's outputs). */
static GM_UNUSED void outputs(double *state, const double *coef, int harmonics, const double *p, const double *knots) {
    double terms[GM_TABLE_HARMONICS], c, s, k, e, de;
    if (harmonics < 0 || harmonics > GM_TABLE_HARMONICS) return;
    if (p[GM_KNOT_COUNT] > 0.0) {
        mesh_at(coef, harmonics, p, knots, state[GM_PHASE], &k, &e, &de);
        store_outputs(state, k, state[GM_DTE] - e, state[GM_DTE_RATE] - p[GM_PHASE_RATE] * de, e, p);
        return;
    }
    cos_sin(state[GM_PHASE], &c, &s);
    k = harmonic_terms(coef, harmonics, c, s, terms);
    unloaded(coef, harmonics, c, s, &e, &de);
    store_outputs(state, k, state[GM_DTE] - e, state[GM_DTE_RATE] - p[GM_PHASE_RATE] * de, e, p);
}

/* Integrate duration [s] in place; returns the number of contact events, -1 if not finite (or if
   harmonics exceeds the tables'). The state is written back only when the step ends finite. The
   state holds q and q'; the sub-steps integrate u = q - epsilon and u' = q' - x' epsilon', converted at
   the call's two ends. K_m and epsilon'' at the sub-step ends and midpoints come from their harmonic
   terms moved on by their recurrence, anchored on the exact phase at the start and every 64
   sub-steps; without a harmonic in epsilon its terms are skipped (kernel.py's advance). With
   p[GM_KNOT_COUNT] > 0 they come from the hunting table knots instead, and the phase wraps at
   p[GM_PERIOD]. */
static GM_UNUSED GM_ALWAYS_INLINE int advance_path(double *state, const double *coef, int harmonics, const double *p,
                                          const double *knots, double duration, const int tabulated) {
    double b = p[GM_HALF_BACKLASH];
    double rate = p[GM_PHASE_RATE];
    double ratio = duration / p[GM_MAX_STEP];
    int steps, base = 2 * harmonics + 1, curved = 0;
    double h_nominal, inv_mass, load_accel, gamma, q, v, x0, ch, sh, c0, s0, k0, x, q_start, v_start;
    double dissipated = 0.0, load, line, time, input_work, output_work, accel_scale, e0 = 0.0, em = 0.0, e1 = 0.0;
    double eps, deps, dte, dte_rate, force, potential, ste;
    double twice_cos[GM_TABLE_HARMONICS], start[GM_TABLE_HARMONICS], mid[GM_TABLE_HARMONICS];
    double e_start[GM_TABLE_HARMONICS], e_mid[GM_TABLE_HARMONICS];
    double cache[GM_KNOT_CACHE];
    int mode, events = 0, i, n;
    if (harmonics < 0 || harmonics > GM_TABLE_HARMONICS) return -1;
    if (!(ratio < 2.0e9)) return -1; /* NaN, inf or past an int: not a step this kernel can take */
    steps = (int)ceil(ratio - 1e-9);
    if (steps < 1) steps = 1;
    h_nominal = duration / steps;
    inv_mass = 1.0 / p[GM_MASS];
    load_accel = p[GM_LOAD] * inv_mass;
    accel_scale = rate * rate; /* epsilon'' [m/rad^2] to the excitation [m/s^2] */
    if (tabulated) {
        new_cache(cache);
        double scale = rate * p[GM_KNOT_RATE];
        curved = p[GM_KNOT_EPSILON] != 0.0;
        accel_scale = scale * scale; /* E''(s) = h^2 epsilon'' to the excitation [m/s^2] */
    } else {
        for (n = 1; n <= 2 * harmonics; ++n) {
            if (coef[base + n] != 0.0) curved = 1;
        }
    }
    q_start = state[GM_DTE];
    v_start = state[GM_DTE_RATE];
    x0 = state[GM_PHASE];
    mode = (int)state[GM_CONTACT];
    gamma = damping_of(mode, p) * inv_mass;
    cos_sin(0.5 * rate * h_nominal, &ch, &sh);
    eps = coef[base];
    deps = 0.0;
    if (tabulated) {
        knot_excitation(knots, p, cache, x0, accel_scale, &k0, &e0);
        knot_unloaded(knots, p, cache, x0, &eps, &deps);
    } else {
        twice_cosines(ch, sh, harmonics, twice_cos);
        cos_sin(x0, &c0, &s0);
        k0 = anchor(coef, harmonics, c0, s0, ch, sh, start, mid);
        if (curved) {
            e0 = anchor_curvature(coef, harmonics, c0, s0, ch, sh, e_start, e_mid) * accel_scale;
            unloaded(coef, harmonics, c0, s0, &eps, &deps);
        }
    }
    q = q_start - eps;       /* u */
    v = v_start - rate * deps; /* u' */
    for (i = 0; i < steps; ++i) {
        double km, k1, qn, vn, sq;
        int new_mode;
        if ((i & 63) == 63 && !tabulated) { /* re-anchor the terms on the exact phase against round-off growth */
            double x1 = x0 + (i + 1) * rate * h_nominal, c1, s1;
            km = coef[0];
            for (n = 0; n < harmonics; ++n) km += mid[n];
            cos_sin(x1, &c1, &s1);
            k1 = anchor(coef, harmonics, c1, s1, ch, sh, start, mid);
            if (curved) {
                double dm = 0.0;
                for (n = 0; n < harmonics; ++n) dm += e_mid[n];
                em = dm * accel_scale;
                e1 = anchor_curvature(coef, harmonics, c1, s1, ch, sh, e_start, e_mid) * accel_scale;
            }
        } else if (!tabulated) {
            substep_terms(coef[0], harmonics, twice_cos, start, mid, &km, &k1);
            if (curved) {
                double dm, d1;
                substep_terms(0.0, harmonics, twice_cos, e_start, e_mid, &dm, &d1);
                em = dm * accel_scale;
                e1 = d1 * accel_scale;
            }
        } else {
            knot_excitation(knots, p, cache, x0 + (i + 0.5) * rate * h_nominal, accel_scale, &km, &em);
            knot_excitation(knots, p, cache, x0 + (i + 1) * rate * h_nominal, accel_scale, &k1, &e1);
        }
        rk4(q, v, h_nominal, k0, km, k1, e0, em, e1, mode, b, inv_mass, load_accel, gamma, &qn, &vn, &sq);
        new_mode = contact_state(qn, b);
        if (new_mode != mode) {
            /* Locate the edge crossings inside this sub-step, each on a smooth right-hand side. */
            double xs = x0 + i * rate * h_nominal;
            double t_in = 0.0;
            int guard = 0;
            while (new_mode != mode && guard < GM_MAX_EVENTS_PER_STEP) {
                double level, h, tau, xa, ka, kb, kc, ea, eb, ec, qe, ve, sq_e;
                if (mode == 1) {
                    level = b;
                } else if (mode == -1) {
                    level = -b;
                } else {
                    level = qn > b ? b : -b;
                }
                h = h_nominal - t_in;
                tau = crossing(q, v, qn, vn, h, level);
                xa = xs + rate * t_in;
                excite(tabulated, coef, harmonics, p, knots, cache, xa, accel_scale, &ka, &ea);
                excite(tabulated, coef, harmonics, p, knots, cache, xa + 0.5 * rate * tau, accel_scale, &kb, &eb);
                excite(tabulated, coef, harmonics, p, knots, cache, xa + rate * tau, accel_scale, &kc, &ec);
                rk4(q, v, tau, ka, kb, kc, ea, eb, ec, mode, b, inv_mass, load_accel, gamma, &qe, &ve, &sq_e);
                dissipated += damping_of(mode, p) * sq_e;
                q = level;
                v = ve;
                mode = entered(level, ve, b);
                gamma = damping_of(mode, p) * inv_mass;
                t_in += tau;
                events += 1;
                guard += 1;
                h = h_nominal - t_in;
                if (h <= 1e-12 * h_nominal) {
                    qn = q;
                    vn = v;
                    sq = 0.0;
                    break;
                }
                xa = xs + rate * t_in;
                excite(tabulated, coef, harmonics, p, knots, cache, xa, accel_scale, &ka, &ea);
                excite(tabulated, coef, harmonics, p, knots, cache, xa + 0.5 * rate * h, accel_scale, &kb, &eb);
                rk4(q, v, h, ka, kb, k1, ea, eb, e1, mode, b, inv_mass, load_accel, gamma, &qn, &vn, &sq);
                new_mode = contact_state(qn, b);
            }
            dissipated += damping_of(mode, p) * sq; /* the last piece, integrated in this state */
            mode = new_mode;
            gamma = damping_of(mode, p) * inv_mass;
        } else {
            dissipated += damping_of(mode, p) * sq;
        }
        q = qn;
        v = vn;
        k0 = k1;
        e0 = e1;
        if (!(isfinite(q) && isfinite(v))) return -1;
    }
    x = x0 + rate * duration;
    eps = coef[base];
    deps = 0.0;
    if (tabulated) {
        knot_unloaded(knots, p, cache, x, &eps, &deps);
    } else if (curved) {
        double c1, s1;
        cos_sin(x, &c1, &s1);
        unloaded(coef, harmonics, c1, s1, &eps, &deps);
    }
    dte = q + eps;
    dte_rate = v + rate * deps;
    load = p[GM_LOAD];
    line = p[GM_LINE_SPEED];
    time = state[GM_TIME] + duration;
    dissipated = state[GM_DISSIPATED] + dissipated;
    input_work = state[GM_INPUT_WORK] + load * ((dte - q_start) + line * duration);
    output_work = state[GM_OUTPUT_WORK] + line * (load * duration - p[GM_MASS] * (dte_rate - v_start));
    /* k0: K_m at the step's end, from the sub-steps' own terms */
    mesh_outputs(mode, k0, q, v, eps, p, &force, &potential, &ste);
    if (!(isfinite(time) && isfinite(dissipated) && isfinite(input_work) && isfinite(output_work) && isfinite(x) &&
          isfinite(dte) && isfinite(dte_rate) && isfinite(k0) && isfinite(force) && isfinite(potential) &&
          isfinite(ste))) {
        return -1; /* an energy, an output (the potential overflows before q does) or the phase: the state is kept */
    }
    state[GM_TIME] = time;
    state[GM_DISSIPATED] = dissipated;
    state[GM_INPUT_WORK] = input_work;
    state[GM_OUTPUT_WORK] = output_work;
    state[GM_DTE] = dte;
    state[GM_DTE_RATE] = dte_rate;
    if (tabulated) {
        double period = p[GM_PERIOD];
        state[GM_PHASE] = x - period * floor(x / period);
    } else {
        state[GM_PHASE] = x - GM_TWO_PI * floor(x / GM_TWO_PI);
    }
    state[GM_CONTACT] = (double)mode;
    state[GM_STIFFNESS] = k0;
    state[GM_FORCE] = force;
    state[GM_POTENTIAL] = potential;
    state[GM_UTE] = eps;
    state[GM_STE] = ste;
    return events;
}

/* advance with the path chosen once: each call of advance_path is inlined with its path constant,
   so the Fourier path's inner loop carries no test of it (as a runtime flag it cost that loop 2 %,
   measured in the C host); kernel.py's advance is the one function. */
static GM_UNUSED int advance(double *state, const double *coef, int harmonics, const double *p, const double *knots,
                   double duration) {
    if (p[GM_KNOT_COUNT] > 0.0) return advance_path(state, coef, harmonics, p, knots, duration, 1);
    return advance_path(state, coef, harmonics, p, knots, duration, 0);
}

/* (lower row, weight) of the linear interpolation at value on the torque grid: w = 0 on the first row
   below the grid, w = 1 on the last row above it, so row + 1 exists (kernel.py's bracket); inside, interpolate's binary search. */
static GM_UNUSED void torque_bracket(double value, int *row, double *weight) {
    const double *grid = gm_torque_grid();
    int n = GM_TORQUE_POINTS, lo = 0, hi = n - 1;
    if (value <= grid[0]) {
        *row = 0;
        *weight = 0.0;
        return;
    }
    if (value >= grid[n - 1]) {
        *row = n - 2;
        *weight = 1.0;
        return;
    }
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (grid[mid] <= value) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    *row = lo;
    *weight = (value - grid[lo]) / (grid[hi] - grid[lo]);
}

/* Linear interpolation of the table rows at value on the torque grid, clamped at the ends.
   Returns -1 or +1 when value lies below or above the grid (clamped), else 0. */
static GM_UNUSED int interpolate(const double (*table)[GM_COEF_SIZE], double value, double *out) {
    const double *grid = gm_torque_grid();
    int n = GM_TORQUE_POINTS, lo, j;
    double w;
    if (value <= grid[0]) {
        for (j = 0; j < GM_COEF_SIZE; ++j) out[j] = table[0][j];
        return value < grid[0] ? -1 : 0;
    }
    if (value >= grid[n - 1]) {
        for (j = 0; j < GM_COEF_SIZE; ++j) out[j] = table[n - 1][j];
        return value > grid[n - 1] ? 1 : 0;
    }
    torque_bracket(value, &lo, &w);
    for (j = 0; j < GM_COEF_SIZE; ++j) out[j] = (1.0 - w) * table[lo][j] + w * table[lo + 1][j];
    return 0;
}

#endif
