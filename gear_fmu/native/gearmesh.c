/*
 * gearmesh.c - physics, integrator, variables and state machine of the native gear-mesh FMU.
 *
 * The integrator is gear_fmu/runtime/kernel.py written in C, operation for operation, and the
 * instance logic is gear_fmu/runtime/slave.py's: the same coefficient interpolation, sub-step rule,
 * static start and messages. tests/test_native.py checks the two runtimes against each other and
 * tests/test_dynamics.py checks the algorithm against an independent solver.
 *
 * Equation (Zheng et al. 2022, Eqs. 3.6-3.8), SI units:
 *
 *     m q'' + c (q' - epsilon') + K_m(x) N(q - epsilon(x)) = W,   W = T / R_bp,   x' = z_g omega_g,
 *     K_m(x) = K0 + sum_n (a_n cos n x + b_n sin n x),    c = 2 zeta sqrt(m_c K0),
 *     epsilon(x) = e_0 + sum_n (e_n cos n x + f_n sin n x)  (integrated on u = q - epsilon: kernel.py),
 *
 * m = m_e (mass_model 0, the paper's) or J_p / R_bp^2 (mass_model 1, the FMU holds the pinion; see
 * slave.py for the port semantics), m_c = m_e of the bodies or m (damping_reference 0 or 1),
 *
 * with N the dead zone of half-width b: q - b (drive flank, contact +1), 0 (apart, 0), q + b (back
 * flank, -1). K0, a_n, b_n are interpolated linearly in |T| on the build's torque grid.
 */
#include "gearmesh.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tables.h"

#define GM_TWO_PI 6.283185307179586
#define GM_MAX_EVENTS_PER_STEP 16
#define GM_MAX_SUBSTEPS_PER_CALL 2000000.0

/* ------------------------------------------------------------------ the kernel (kernel.py) */

/* Portable sine and cosine (kernel.py's cos_sin, which explains them): fdlibm's Cody-Waite
   reduction by pi/2 in three 33-bit parts, always all three steps, and its minimax kernels on
   |y| <= pi/4, in plain IEEE double arithmetic, so every platform and both runtimes give the same
   bits; the C library's sin and cos differ in the last bit from one platform to another. */
#define GM_INVPIO2 0x1.45f306dc9c883p-1
#define GM_PIO2_1 0x1.921fb544p+0
#define GM_PIO2_2 0x1.0b4611a6p-34
#define GM_PIO2_2T 0x1.3198a2e037073p-69
#define GM_PIO2_3 0x1.3198a2ep-69
#define GM_PIO2_3T 0x1.b839a252049c1p-104
#define GM_TO_INTEGER 0x1.8p52
#define GM_REDUCTION_LIMIT 1647099.3291652855 /* 2^20 pi/2 */

static double kernel_sin(double x, double y) {
    const double s1 = -1.66666666666666324348e-01, s2 = 8.33333333332248946124e-03,
                 s3 = -1.98412698298579493134e-04, s4 = 2.75573137070700676789e-06,
                 s5 = -2.50507602534068634195e-08, s6 = 1.58969099521155010221e-10;
    double z = x * x;
    double w = z * z;
    double r = s2 + z * (s3 + z * s4) + z * w * (s5 + z * s6);
    double v = z * x;
    return x - ((z * (0.5 * y - v * r) - y) - v * s1);
}

static double kernel_cos(double x, double y) {
    const double c1 = 4.16666666666666019037e-02, c2 = -1.38888888888741095749e-03,
                 c3 = 2.48015872894767294178e-05, c4 = -2.75573143513906633035e-07,
                 c5 = 2.08757232129817482790e-09, c6 = -1.13596475577881948265e-11;
    double z = x * x;
    double w = z * z;
    double r = z * (c1 + z * (c2 + z * c3)) + w * w * (c4 + z * (c5 + z * c6));
    double hz = 0.5 * z;
    w = 1.0 - hz;
    return w + (((1.0 - w) - hz) + (z * r - x * y));
}

/* *c = cos x, *s = sin x, the same bits on every platform for |x| < 2^20 pi/2. */
static void cos_sin(double x, double *c, double *s) {
    double fn, r, t, w, y0, y1, ks, kc;
    if (!(fabs(x) < GM_REDUCTION_LIMIT)) {
        if (!isfinite(x)) {
            *c = NAN;
            *s = NAN;
        } else { /* past the exact reduction */
            *c = cos(x);
            *s = sin(x);
        }
        return;
    }
    fn = (x * GM_INVPIO2 + GM_TO_INTEGER) - GM_TO_INTEGER;
    r = x - fn * GM_PIO2_1;
    t = r;
    w = fn * GM_PIO2_2;
    r = t - w;
    w = fn * GM_PIO2_2T - ((t - r) - w);
    t = r;
    w = fn * GM_PIO2_3;
    r = t - w;
    w = fn * GM_PIO2_3T - ((t - r) - w);
    y0 = r - w;
    y1 = (r - y0) - w;
    ks = kernel_sin(y0, y1);
    kc = kernel_cos(y0, y1);
    switch ((int)fn & 3) {
    case 0: *c = kc; *s = ks; break;
    case 1: *c = -ks; *s = kc; break;
    case 2: *c = -kc; *s = -ks; break;
    default: *c = ks; *s = -kc; break;
    }
}

/* K_m [N/m] at the phase x whose cosine and sine are c1, s1, by angle addition, with each harmonic's
   term a_n cos n x + b_n sin n x stored in terms[n - 1]. */
static double harmonic_terms(const double *coef, int harmonics, double c1, double s1, double *terms) {
    double k = coef[0];
    double cn = c1;
    double sn = s1;
    int n;
    for (n = 1; n <= harmonics; ++n) {
        double c_next, s_next;
        double term = coef[n] * cn + coef[harmonics + n] * sn;
        terms[n - 1] = term;
        k += term;
        c_next = cn * c1 - sn * s1;
        s_next = sn * c1 + cn * s1;
        cn = c_next;
        sn = s_next;
    }
    return k;
}

/* K_m(x) [N/m], K0 + sum_n (a_n cos n x + b_n sin n x) for n = 1..harmonics (NaN past the tables'). */
static double stiffness(const double *coef, int harmonics, double x) {
    double terms[GM_TABLE_HARMONICS], c, s;
    if (harmonics < 0 || harmonics > GM_TABLE_HARMONICS) return NAN;
    cos_sin(x, &c, &s);
    return harmonic_terms(coef, harmonics, c, s, terms);
}

/* epsilon''(x) [m/rad^2] at the phase whose cosine and sine are c1, s1, each harmonic's term
   -n^2 (e_n cos n x + f_n sin n x) stored in terms[n - 1] (kernel.py's _curvature_terms). */
static double curvature_terms(const double *coef, int harmonics, double c1, double s1, double *terms) {
    int base = 2 * harmonics + 1, n;
    double d = 0.0, cn = c1, sn = s1;
    for (n = 1; n <= harmonics; ++n) {
        double c_next, s_next;
        double term = -(double)(n * n) * (coef[base + n] * cn + coef[base + harmonics + n] * sn);
        terms[n - 1] = term;
        d += term;
        c_next = cn * c1 - sn * s1;
        s_next = sn * c1 + cn * s1;
        cn = c_next;
        sn = s_next;
    }
    return d;
}

/* *e = epsilon [m], *de = d epsilon / dx [m/rad] at the phase whose cosine and sine are c1, s1
   (kernel.py's _unloaded). */
static void unloaded(const double *coef, int harmonics, double c1, double s1, double *e, double *de) {
    int base = 2 * harmonics + 1, n;
    double ev = coef[base], dv = 0.0, cn = c1, sn = s1;
    for (n = 1; n <= harmonics; ++n) {
        double c_next, s_next;
        double a = coef[base + n];
        double b = coef[base + harmonics + n];
        ev += a * cn + b * sn;
        dv += (double)n * (b * cn - a * sn);
        c_next = cn * c1 - sn * s1;
        s_next = sn * c1 + cn * s1;
        cn = c_next;
        sn = s_next;
    }
    *e = ev;
    *de = dv;
}

/* epsilon(x) and d epsilon / dx at the phase x (kernel.py's unloaded_error); NaN past the tables'. */
static void unloaded_error(const double *coef, int harmonics, double x, double *e, double *de) {
    double c, s;
    if (harmonics < 0 || harmonics > GM_TABLE_HARMONICS) {
        *e = NAN;
        *de = NAN;
        return;
    }
    cos_sin(x, &c, &s);
    unloaded(coef, harmonics, c, s, e, de);
}

/* *k = K_m(x) [N/m], *e = epsilon''(x) accel_scale [m/s^2] at one phase (kernel.py's _excitation). */
static void excitation(const double *coef, int harmonics, double x, double accel_scale, double *k, double *e) {
    double scratch[GM_TABLE_HARMONICS], c, s;
    cos_sin(x, &c, &s);
    *k = harmonic_terms(coef, harmonics, c, s, scratch);
    *e = curvature_terms(coef, harmonics, c, s, scratch) * accel_scale;
}

/* out[n - 1] = 2 cos(n delta) for n = 1..harmonics from cos delta = ch, sin delta = sh by angle
   addition: the coefficients of the terms' recurrence (kernel.py's _twice_cosines). */
static void twice_cosines(double ch, double sh, int harmonics, double *out) {
    double cn = ch;
    double sn = sh;
    int n;
    for (n = 0; n < harmonics; ++n) {
        double c_next = cn * ch - sn * sh;
        double s_next = sn * ch + cn * sh;
        out[n] = 2.0 * cn;
        cn = c_next;
        sn = s_next;
    }
}

/* A harmonic sum (constant plus its terms: K_m, or epsilon'' with constant 0) at the middle (*k_mid)
   and the end (*k_end) of a sub-step from its terms at the start and middle, which move on by one
   sub-step in place: on the evenly spaced phase grid each term obeys
   y_n(j + 1) = 2 cos(n delta) y_n(j) - y_n(j - 1) exactly (kernel.py's _substep_terms). */
static void substep_terms(double constant, int harmonics, const double *twice_cos, double *start, double *mid,
                          double *k_mid, double *k_end) {
    double km = constant;
    double ke = constant;
    int n;
    for (n = 0; n < harmonics; ++n) {
        double y_mid = mid[n];
        double y_end = twice_cos[n] * y_mid - start[n];
        km += y_mid;
        ke += y_end;
        start[n] = y_end;
        mid[n] = twice_cos[n] * y_end - y_mid;
    }
    *k_mid = km;
    *k_end = ke;
}

/* Set the harmonic terms at the phase with cosine and sine c, s (start) and half a sub-step later
   (mid); returns K_m at c, s. */
static double anchor(const double *coef, int harmonics, double c, double s, double ch, double sh, double *start,
                     double *mid) {
    double k = harmonic_terms(coef, harmonics, c, s, start);
    harmonic_terms(coef, harmonics, c * ch - s * sh, s * ch + c * sh, mid);
    return k;
}

/* anchor for the curvature terms of epsilon; returns epsilon'' at c, s (kernel.py's _anchor_curvature). */
static double anchor_curvature(const double *coef, int harmonics, double c, double s, double ch, double sh,
                               double *start, double *mid) {
    double d = curvature_terms(coef, harmonics, c, s, start);
    curvature_terms(coef, harmonics, c * ch - s * sh, s * ch + c * sh, mid);
    return d;
}

/* One classical RK4 step of length h in contact state mode, given K_m and the excitation acceleration
   epsilon'' at the start, middle and end of the step, for the mesh deflection u = q - epsilon;
   *square_out is the RK4 quadrature of the integral of u'^2 over it. Per unit mass,
   u'' = (f - kappa u) - gamma u' with kappa = K_m/m, f = (W/m - epsilon'') + kappa s b in the state
   s = +-1 and kappa = 0, f = W/m - epsilon'' apart (kernel.py's _rk4). */
static void rk4(double q, double v, double h, double k_start, double k_mid, double k_end, double e_start,
                double e_mid, double e_end, int mode, double b, double inv_mass, double load_accel, double gamma,
                double *q_out, double *v_out, double *square_out) {
    double scale, offset, k1, k2, k3, f1, f2, f3, hh, h6, a1, v2, a2, v3, a3, v4, a4;
    if (mode == 0) {
        scale = 0.0;
        offset = 0.0;
    } else {
        scale = inv_mass;
        offset = mode == 1 ? b : -b;
    }
    k1 = k_start * scale;
    k2 = k_mid * scale;
    k3 = k_end * scale;
    f1 = (load_accel - e_start) + k1 * offset;
    f2 = (load_accel - e_mid) + k2 * offset;
    f3 = (load_accel - e_end) + k3 * offset;
    hh = 0.5 * h;
    a1 = (f1 - k1 * q) - gamma * v;
    v2 = v + hh * a1;
    a2 = (f2 - k2 * (q + hh * v)) - gamma * v2;
    v3 = v + hh * a2;
    a3 = (f2 - k2 * (q + hh * v2)) - gamma * v3;
    v4 = v + h * a3;
    a4 = (f3 - k3 * (q + h * v3)) - gamma * v4;
    h6 = h / 6.0;
    *square_out = h6 * ((v * v + v4 * v4) + 2.0 * (v2 * v2 + v3 * v3));
    *q_out = q + h6 * ((v + v4) + 2.0 * (v2 + v3));
    *v_out = v + h6 * ((a1 + a4) + 2.0 * (a2 + a3));
}

/* The damping coefficient acting in contact state mode [N s/m]. */
static double damping_of(int mode, const double *p) {
    if (mode != 0 || p[GM_DAMP_APART] > 0.0) return p[GM_DAMPING];
    return 0.0;
}

/* Contact state of a DTE q [m] with half backlash b [m]: 1 drive flank, 0 apart, -1 back flank. */
static int contact_state(double q, double b) {
    if (q > b) return 1;
    if (q < -b) return -1;
    return 0;
}

/* Contact state entered when leaving the edge q = level with velocity v. */
static int entered(double level, double v, double b) {
    if (b > 0.0) {
        if (level > 0.0) return v > 0.0 ? 1 : 0;
        return v < 0.0 ? -1 : 0;
    }
    if (v > 0.0) return 1;
    if (v < 0.0) return -1;
    return 0;
}

/* Time in (0, h) where the cubic Hermite interpolant of the step reaches level (60 bisections). */
static double crossing(double q0, double v0, double q1, double v1, double h, double level) {
    double lo = 0.0, hi = 1.0, f_lo = q0 - level;
    int i;
    for (i = 0; i < 60; ++i) {
        double s = 0.5 * (lo + hi);
        double s2 = s * s;
        double s3 = s2 * s;
        double value = (2.0 * s3 - 3.0 * s2 + 1.0) * q0 + (s3 - 2.0 * s2 + s) * h * v0
                       + (-2.0 * s3 + 3.0 * s2) * q1 + (s3 - s2) * h * v1;
        double f = value - level;
        if ((f > 0.0) == (f_lo > 0.0)) {
            lo = s;
            f_lo = f;
        } else {
            hi = s;
        }
    }
    return 0.5 * (lo + hi) * h;
}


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
static double knot_interval(const double *knots, const double *p, double x, double *cache) {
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
static void knot_excitation(const double *knots, const double *p, double *cache, double x, double accel_scale,
                            double *k, double *e) {
    double s = knot_interval(knots, p, x, cache);
    *k = cache[1] + s * (cache[2] + s * (cache[3] + s * cache[4]));
    *e = (cache[11] + s * (cache[12] + s * (cache[13] + s * cache[14]))) * accel_scale;
}

/* epsilon [m] and d epsilon / dx [m/rad] of a hunting table (kernel.py's _knot_unloaded). */
static void knot_unloaded(const double *knots, const double *p, double *cache, double x, double *e, double *de) {
    double s = knot_interval(knots, p, x, cache);
    *e = cache[5] + s * (cache[6] + s * (cache[7] + s * (cache[8] + s * (cache[9] + s * cache[10]))));
    *de = (cache[6] + s * (2.0 * cache[7] + s * (3.0 * cache[8] + s * (4.0 * cache[9] + s * 5.0 * cache[10])))) *
          p[GM_KNOT_RATE];
}

static void new_cache(double *cache) {
    int m;
    cache[0] = -1.0;
    for (m = 1; m < GM_KNOT_CACHE; ++m) cache[m] = 0.0;
}

/* K_m [N/m], epsilon [m] and d epsilon / dx [m/rad] at the phase x, from the hunting table when
   p[GM_KNOT_COUNT] > 0, else from the Fourier series of coef (kernel.py's mesh_at). */
static void mesh_at(const double *coef, int harmonics, const double *p, const double *knots, double x, double *k,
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
static void excite(int tabulated, const double *coef, int harmonics, const double *p, const double *knots,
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
static void mesh_outputs(int mode, double k, double u, double w, double e, const double *p, double *force,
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
static void store_outputs(double *state, double k, double u, double w, double e, const double *p) {
    mesh_outputs((int)state[GM_CONTACT], k, u, w, e, p, &state[GM_FORCE], &state[GM_POTENTIAL], &state[GM_STE]);
    state[GM_STIFFNESS] = k;
    state[GM_UTE] = e;
}

/* Store K_m(x), epsilon(x), the mesh force and the quasi-static DTE at the state's phase, q and q'
   (kernel.py's outputs). */
static void outputs(double *state, const double *coef, int harmonics, const double *p, const double *knots) {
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
static GM_ALWAYS_INLINE int advance_path(double *state, const double *coef, int harmonics, const double *p,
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
static int advance(double *state, const double *coef, int harmonics, const double *p, const double *knots,
                   double duration) {
    if (p[GM_KNOT_COUNT] > 0.0) return advance_path(state, coef, harmonics, p, knots, duration, 1);
    return advance_path(state, coef, harmonics, p, knots, duration, 0);
}

/* (lower row, weight) of the linear interpolation at value on the torque grid: w = 0 on the first row
   below the grid, w = 1 on the last row above it, so row + 1 exists (kernel.py's bracket); inside, interpolate's binary search. */
static void torque_bracket(double value, int *row, double *weight) {
    const double *grid = GM_TORQUE_GRID;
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
static int interpolate(const double (*table)[GM_COEF_SIZE], double value, double *out) {
    const double *grid = GM_TORQUE_GRID;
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

/* The kernel library (kernel_abi.c, GM_KERNEL_LIBRARY) needs the kernel above and nothing below. */
#ifndef GM_KERNEL_LIBRARY

/* ------------------------------------------------------------------ the instance (slave.py) */

static double python_fmax(double a, double b) { return b > a ? b : a; } /* Python's max(a, b) */
static double python_fmin(double a, double b) { return b < a ? b : a; } /* Python's min(a, b) */

/* Python's float modulo: the result takes the sign of the divisor. */
static double python_mod(double x, double y) {
    double r = fmod(x, y);
    if (r != 0.0) {
        if ((y < 0.0) != (r < 0.0)) r += y;
    } else {
        r = copysign(0.0, y);
    }
    return r;
}

/* The mass the kernel integrates [kg]: m_e (paper) or J_p / R_bp^2 (pinion), J_p with the extra inertia. */
static double integrated_mass(const gm_data *d) {
    double jp = GM_PINION_INERTIA + d->extra_pinion_inertia;
    double rp = GM_BASE_RADIUS_PINION, rg = GM_BASE_RADIUS_GEAR, jg = GM_GEAR_INERTIA;
    if (d->mass_model == 1) return jp / (rp * rp);
    if (d->extra_pinion_inertia == 0.0) return GM_EQUIVALENT_MASS; /* the table's m_e, bit for bit */
    return jp * jg / (jg * rp * rp + jp * rg * rg);
}

/* w_p = (R_bg w_g + q') / R_bp [rad/s]; the pinion model uses the gear speed its state was integrated with. */
static double pinion_speed(const gm_data *d) {
    double speed = d->mass_model == 1 ? d->state[GM_GEAR_SPEED] : d->gear_speed;
    return (GM_BASE_RADIUS_GEAR * speed + d->state[GM_DTE_RATE]) / GM_BASE_RADIUS_PINION;
}


/* The hunting table of the instance's ETC setting, or NULL for a one-cycle FMU. */
static const double *knots_of(const gm_data *d) {
#if GM_HUNTING_KNOTS > 0
    return d->etc_enabled ? GM_KNOTS_ETC : GM_KNOTS_NO_ETC;
#else
    (void)d;
    return NULL;
#endif
}

/* A table row (GM_TABLE_HARMONICS harmonics) cut to the instance's n harmonics in coef's layout, epsilon's
   block zeroed without the unloaded error (the paper's Eq. 3.7) (slave.py's _load_coefficients). */
static void select_harmonics(double *buffer, int n, int unloaded_error_enabled, double *coef) {
    int block, j;
    if (!unloaded_error_enabled) {
        for (j = 2 * GM_TABLE_HARMONICS + 1; j < GM_COEF_SIZE; ++j) buffer[j] = 0.0;
    }
    for (block = 0; block < 2; ++block) { /* K_m, then epsilon */
        int src = block * (2 * GM_TABLE_HARMONICS + 1), dst = block * (2 * n + 1);
        coef[dst] = buffer[src];
        for (j = 1; j <= n; ++j) {
            coef[dst + j] = buffer[src + j];
            coef[dst + n + j] = buffer[src + GM_TABLE_HARMONICS + j];
        }
    }
}

/* Interpolate K0, a_n, b_n at |T| and set damping and load; returns the clamp flag. */
static int load_coefficients(gm_data *d, double torque) {
    double buffer[GM_COEF_SIZE];
    int n = d->harmonics;
    int flag = interpolate(d->etc_enabled ? GM_TABLE_ETC : GM_TABLE_NO_ETC, fabs(torque), buffer);
    double *p = d->params;
    select_harmonics(buffer, n, d->unloaded_error_enabled, d->coef);
    {
        double mass = integrated_mass(d);
        double reference = d->damping_reference == 1 ? mass : GM_EQUIVALENT_MASS;
        p[GM_MASS] = mass;
        p[GM_DAMPING] = 2.0 * d->damping_ratio * sqrt(reference * python_fmax(d->coef[0], 0.0));
    }
    p[GM_LOAD] = torque / GM_BASE_RADIUS_PINION;
    p[GM_HALF_BACKLASH] = d->half_backlash;
    p[GM_DAMP_APART] = d->damping_when_apart ? 1.0 : 0.0;
#if GM_HUNTING_KNOTS > 0
    { /* the hunting table of this ETC setting, blended in |T| as coef is (slave.py) */
        int row;
        double weight;
        torque_bracket(fabs(torque), &row, &weight);
        p[GM_KNOT_COUNT] = (double)GM_HUNTING_KNOTS;
        p[GM_KNOT_RATE] = GM_KNOTS_PER_CYCLE / GM_TWO_PI;
        p[GM_PERIOD] = GM_TWO_PI * GM_HUNTING_CYCLES;
        p[GM_KNOT_ROW] = (double)row;
        p[GM_KNOT_WEIGHT] = weight;
        p[GM_KNOT_EPSILON] = d->unloaded_error_enabled ? 1.0 : 0.0;
    }
#else
    p[GM_KNOT_COUNT] = 0.0; /* the Fourier path: every knot entry has its one value */
    p[GM_KNOT_RATE] = 0.0;
    p[GM_PERIOD] = GM_TWO_PI;
    p[GM_KNOT_ROW] = 0.0;
    p[GM_KNOT_WEIGHT] = 0.0;
    p[GM_KNOT_EPSILON] = 0.0;
#endif
    d->last_torque = torque;
    return flag;
}

/* Sub-step limit from the natural frequency, 1 / (steps_per_cycle f_n) [s]. */
static double fn_step_of(const gm_data *d, double k0) {
    double fn = sqrt(python_fmax(k0, 1.0) / d->params[GM_MASS]) / GM_TWO_PI;
    return 1.0 / (d->steps_per_cycle * fn);
}

static double fn_limited_step(const gm_data *d) { return fn_step_of(d, d->coef[0]); }

/* Write the first problem with the parameters into message; returns 0 when they are valid. */
static int parameter_problem(const gm_data *d, char *message, size_t size) {
    const double backlash_max = 0.1 * GM_MODULE;
    if (!(isfinite(d->damping_ratio) && 0.0 <= d->damping_ratio && d->damping_ratio < 1.0)) {
        snprintf(message, size, "damping_ratio must be in [0, 1) (got %.17g)", d->damping_ratio);
    } else if (!(isfinite(d->half_backlash) && 0.0 <= d->half_backlash && d->half_backlash <= backlash_max)) {
        snprintf(message, size, "half_backlash must be in [0, %g] m (got %.17g)", backlash_max, d->half_backlash);
#if GM_LOOSE_WITHOUT_ETC > 0
    } else if (!d->etc_enabled) {
        snprintf(message, size,
                 "etc_enabled = false is not available in this FMU: without extended contact no tooth pair carries "
                 "the load at %d of the hunting period's positions (a spall in single contact); keep it true",
                 GM_LOOSE_WITHOUT_ETC);
#endif
#if GM_HUNTING_KNOTS > 0
    } else if (d->harmonics != GM_TABLE_HARMONICS) {
        snprintf(message, size,
                 "harmonics must be %d in a hunting-period FMU (its tables hold mesh orders up to %d, fixed at build "
                 "time) (got %d)",
                 GM_TABLE_HARMONICS, GM_TABLE_HARMONICS, d->harmonics);
#endif
    } else if (!(1 <= d->harmonics && d->harmonics <= GM_TABLE_HARMONICS)) {
        snprintf(message, size, "harmonics must be in [1, %d] (got %d)", GM_TABLE_HARMONICS, d->harmonics);
    } else if (!(8 <= d->steps_per_cycle && d->steps_per_cycle <= 4096)) {
        snprintf(message, size, "steps_per_cycle must be in [8, 4096] (got %d)", d->steps_per_cycle);
    } else if (!(d->mass_model == 0 || d->mass_model == 1)) {
        snprintf(message, size, "mass_model must be 0 (paper) or 1 (pinion) (got %d)", d->mass_model);
    } else if (!(d->damping_reference == 0 || d->damping_reference == 1)) {
        snprintf(message, size, "damping_reference must be 0 (pair) or 1 (integrated mass) (got %d)", d->damping_reference);
    } else if (!(isfinite(d->extra_pinion_inertia) && 0.0 <= d->extra_pinion_inertia && d->extra_pinion_inertia <= 1000.0)) {
        snprintf(message, size, "extra_pinion_inertia must be in [0, 1000] kg.m2 (got %.17g)", d->extra_pinion_inertia);
    } else if (!isfinite(d->initial_dte)) {
        snprintf(message, size, "initial_dte must be finite (got %g)", d->initial_dte);
    } else if (!isfinite(d->initial_dte_rate)) {
        snprintf(message, size, "initial_dte_rate must be finite (got %g)", d->initial_dte_rate);
    } else if (!isfinite(d->initial_mesh_phase)) {
        snprintf(message, size, "initial_mesh_phase must be finite (got %g)", d->initial_mesh_phase);
    } else if (!isfinite(d->pinion_torque)) {
        snprintf(message, size, "pinion_torque must be finite (got %g)", d->pinion_torque);
    } else if (!isfinite(d->gear_speed)) {
        snprintf(message, size, "gear_speed must be finite (got %g)", d->gear_speed);
    } else {
        return 0;
    }
    return 1;
}

/* The initial state from the current parameters and inputs (valid ones). */
static void initialize_state(gm_data *d) {
    double *s = d->state;
    int n = d->harmonics, j;
    double b = d->half_backlash, rate, k, e, de;
    for (j = 0; j < GM_COEF_SIZE; ++j) d->coef[j] = 0.0;
    d->active_harmonics = n;
    d->clamp = load_coefficients(d, d->pinion_torque);
    for (j = 0; j < GM_STATE_SIZE; ++j) s[j] = 0.0;
    s[GM_PHASE] = python_mod(d->initial_mesh_phase, d->params[GM_PERIOD]);
    rate = GM_TEETH_GEAR * d->gear_speed;
    d->params[GM_PHASE_RATE] = rate;
    mesh_at(d->coef, n, d->params, knots_of(d), s[GM_PHASE], &k, &e, &de);
    if (d->static_start) { /* the quasi-static state: u = s b + W / K_m, u' = 0 */
        double load = d->params[GM_LOAD];
        s[GM_DTE] = load != 0.0 ? e + (copysign(b, load) + load / k) : e;
        s[GM_DTE_RATE] = rate * de;
    } else {
        s[GM_DTE] = d->initial_dte;
        s[GM_DTE_RATE] = d->initial_dte_rate;
    }
    s[GM_CONTACT] = (double)contact_state(s[GM_DTE] - e, b);
    s[GM_GEAR_SPEED] = d->gear_speed;
    outputs(s, d->coef, n, d->params, knots_of(d));
}

/* |T| above the table's last torque: the harmonics of that torque are held, which understates the
   extended contact of a heavier load; a notice with status OK, once per excursion, so a strict
   master runs on (see slave.py's _note_clamp). Below the first torque (a start from rest, a load
   reversal through zero) the first point's coefficients hold quietly. */
static void note_clamp(const gm_model *m, double torque) {
    gm_log(m, GM_OK,
           "pinion_torque |T| = %.17g N.m is above the stiffness table [%.17g, %.17g] N.m: the stiffness harmonics "
           "of %.17g N.m are held (the load itself is applied in full); rebuild with a wider --torque-range",
           fabs(torque), GM_TORQUE_GRID[0], GM_TORQUE_GRID[GM_TORQUE_POINTS - 1], GM_TORQUE_GRID[GM_TORQUE_POINTS - 1]);
}

void gm_instantiate(gm_model *m, gm_logger logger, void *log_context) {
    gm_data *d = &m->d;
    memset(d, 0, sizeof *d);
    m->logger = logger;
    m->log_context = log_context;
    d->phase = GM_INSTANTIATED;
    d->pinion_torque = GM_START_PINION_TORQUE;
    d->gear_speed = GM_START_GEAR_SPEED;
    d->damping_ratio = GM_START_DAMPING_RATIO;
    d->half_backlash = GM_START_HALF_BACKLASH;
    d->etc_enabled = GM_START_ETC_ENABLED;
    d->unloaded_error_enabled = GM_START_UNLOADED_ERROR_ENABLED;
    d->damping_when_apart = GM_START_DAMPING_WHEN_APART;
    d->harmonics = GM_START_HARMONICS;
    d->steps_per_cycle = GM_START_STEPS_PER_CYCLE;
    d->static_start = GM_START_STATIC_START;
    d->initial_dte = GM_START_INITIAL_DTE;
    d->initial_dte_rate = GM_START_INITIAL_DTE_RATE;
    d->initial_mesh_phase = GM_START_INITIAL_MESH_PHASE;
    d->mass_model = GM_START_MASS_MODEL;
    d->damping_reference = GM_START_DAMPING_REFERENCE;
    d->extra_pinion_inertia = GM_START_EXTRA_PINION_INERTIA;
    initialize_state(d);
    d->fn_step = fn_limited_step(d);
}

void gm_reset(gm_model *m) {
    int model_exchange = m->d.model_exchange; /* the interface of the instance outlives a reset */
    gm_instantiate(m, m->logger, m->log_context);
    m->d.model_exchange = model_exchange;
}

gm_status gm_exit_initialization(gm_model *m) {
    gm_data *d = &m->d;
    char problem[512];
    if (d->phase != GM_INITIALIZATION) {
        gm_log(m, GM_ERROR, "exitInitializationMode is only allowed in initialization mode");
        return GM_ERROR;
    }
    if (parameter_problem(d, problem, sizeof problem)) {
        gm_log(m, GM_ERROR, "invalid parameter: %s; the instance stays in initialization mode", problem);
        return GM_ERROR;
    }
    {
        gm_data before = *d;
        int j;
        initialize_state(d);
        for (j = 0; j < GM_STATE_SIZE; ++j) {
            if (!isfinite(d->state[j])) {
                *d = before;
                gm_log(m, GM_ERROR, "the start state is not finite at pinion_torque = %g N.m and gear_speed = %g rad/s "
                       "(the inputs are beyond what the mesh can represent); the instance stays in initialization mode",
                       d->pinion_torque, d->gear_speed);
                return GM_ERROR;
            }
        }
    }
    d->state[GM_TIME] = d->start_time;
    d->fn_step = fn_limited_step(d);
    d->output_torque = d->pinion_torque;
    d->output_speed = d->gear_speed;
    d->phase = GM_STEPPING;
    d->event_mode = d->model_exchange; /* Model Exchange continues in event mode */
    if (d->clamp > 0) note_clamp(m, d->pinion_torque); /* above the table: a notice; below it, quiet */
    return GM_OK;
}

static int advance_ramp(gm_model *m, double duration, gm_status *status);

/* The sub-step limit from the natural frequency at the torque T [s] (fn_limited_step's, with K0 of T). */
static double fn_step_at(const gm_data *d, double torque) {
    double row[GM_COEF_SIZE];
    interpolate(d->etc_enabled ? GM_TABLE_ETC : GM_TABLE_NO_ETC, fabs(torque), row);
    return fn_step_of(d, row[0]);
}

/* The inputs over a step with input derivatives (fmi2SetRealInputDerivatives, orders 1 and 2), at t
   into the step: T(t) = T + T' t + T'' t^2 / 2 [N m], w_g(t) likewise [rad/s], and the gear's angle
   turned since the step's start, int_0^t w_g = w_g t + w_g' t^2 / 2 + w_g'' t^3 / 6 [rad]. */
static double ramp_torque(const gm_data *d, double t) {
    return d->pinion_torque + t * (d->torque_rate + 0.5 * d->torque_accel * t);
}

static double ramp_speed(const gm_data *d, double t) { return d->gear_speed + t * (d->speed_rate + 0.5 * d->speed_accel * t); }

static double ramp_angle(const gm_data *d, double t) {
    return t * (d->gear_speed + t * (0.5 * d->speed_rate + d->speed_accel * t / 6.0));
}

/* 1 and the vertex time in *t_vertex when the parabola with first and second derivative rate and
   accel at 0 has its extremum inside (0, duration), else 0. */
static int vertex_in(double rate, double accel, double duration, double *t_vertex) {
    if (accel == 0.0) return 0;
    *t_vertex = -rate / accel;
    return *t_vertex > 0.0 && *t_vertex < duration;
}

/* The coefficients of torque T, with the clamp notice of take_inputs (once per excursion above the table). */
static gm_status torque_coefficients(gm_model *m, double torque) {
    gm_data *d = &m->d;
    int flag = load_coefficients(d, torque);
    if (flag > 0 && d->clamp <= 0) note_clamp(m, torque); /* once per excursion above the table */
    d->clamp = flag;
    d->fn_step = fn_limited_step(d);
    return GM_OK;
}

/* The inputs of the step ahead (co-simulation) or of the point the solver asks for (Model Exchange):
   Error for one that is not finite (refusal names the consequence), the coefficients of a new
   torque with a Warning once per excursion above the table, a notice for a reversed speed, and the
   phase rate and line speed of the gear speed. */
static gm_status take_inputs(gm_model *m, const char *refusal) {
    gm_data *d = &m->d;
    double *p = d->params;
    double torque = d->pinion_torque, speed = d->gear_speed;
    gm_status status = GM_OK;
    /* Error, not Discard: no smaller step can take a non-finite input, and a master that retries a
       Discarded step (fmpy does) would retry it forever; the state is kept, so a master that sets a
       finite input, or an FMU state, continues */
    if (!isfinite(torque)) {
        gm_log(m, GM_ERROR, "input pinion_torque must be finite (got %g)%s", torque, refusal);
        return GM_ERROR;
    }
    if (!isfinite(speed)) {
        gm_log(m, GM_ERROR, "input gear_speed must be finite (got %g)%s", speed, refusal);
        return GM_ERROR;
    }
    if (torque != d->last_torque) status = torque_coefficients(m, torque);
    if (speed < 0.0 && !d->warned_reverse) { /* a reversal is normal operation: a notice, status OK */
        d->warned_reverse = 1;
        gm_log(m, GM_OK, "gear_speed is negative: the mesh phase runs backwards (reversed rotation)");
    }
    p[GM_PHASE_RATE] = GM_TEETH_GEAR * speed;
    p[GM_LINE_SPEED] = GM_BASE_RADIUS_GEAR * speed;
    return status;
}

/* Hold the set gear speed in the state, the one the kernel integrates with. With the pinion mass
   model w_p is the state, so a new gear speed changes q' = R_bp w_p - R_bg w_g at once
   (slave.py's _hold_gear_speed). */
static void hold_gear_speed(gm_data *d) {
    double speed = d->gear_speed;
    if (d->mass_model == 1 && speed != d->state[GM_GEAR_SPEED]) {
        d->state[GM_DTE_RATE] = d->state[GM_DTE_RATE] - GM_BASE_RADIUS_GEAR * (speed - d->state[GM_GEAR_SPEED]);
    }
    d->state[GM_GEAR_SPEED] = speed;
}

/* take_inputs, then hold_gear_speed: the inputs as a step starts from them (Model Exchange's points,
   co-simulation's outputs read after a new input). */
static gm_status sync_inputs(gm_model *m, const char *refusal) {
    gm_status status = take_inputs(m, refusal);
    if (status <= GM_WARNING) hold_gear_speed(&m->d);
    return status;
}

gm_status gm_do_step(gm_model *m, double current_time, double step_size, double *last_time) {
    gm_data *d = &m->d;
    gm_status status;
    double *p = d->params;
    double rate, fm_step, fn_step;
    int ramp;
    *last_time = d->state[GM_TIME];
    if (d->model_exchange) {
        gm_log(m, GM_ERROR, "doStep is a co-simulation function; this instance was instantiated for Model Exchange");
        return GM_ERROR;
    }
    status = gm_step_problem(m, current_time, step_size);
    if (status != GM_OK) return status;
    status = take_inputs(m, "; step refused, state kept");
    if (status > GM_WARNING) return status;
    ramp = d->torque_rate != 0.0 || d->speed_rate != 0.0 || d->torque_accel != 0.0 || d->speed_accel != 0.0;
    rate = p[GM_PHASE_RATE];
    fn_step = d->fn_step;
    if (ramp) { /* the sub-step limits of the inputs' extremes over the step (ends and vertex) */
        double t_ends[3] = {step_size, 0.0, 0.0};
        int k, n_ends = 1 + vertex_in(d->speed_rate, d->speed_accel, step_size, &t_ends[1]);
        for (k = 0; k < n_ends; ++k) {
            double end = GM_TEETH_GEAR * ramp_speed(d, t_ends[k]);
            if (fabs(end) > fabs(rate)) rate = end;
        }
        n_ends = 1 + vertex_in(d->torque_rate, d->torque_accel, step_size, &t_ends[1]);
        for (k = 0; k < n_ends; ++k) fn_step = python_fmin(fn_step, fn_step_at(d, ramp_torque(d, t_ends[k])));
    }
    fm_step = rate != 0.0 ? GM_TWO_PI / (d->steps_per_cycle * fabs(rate)) : HUGE_VAL;
    p[GM_MAX_STEP] = python_fmin(fm_step, fn_step);
    if (step_size > GM_MAX_SUBSTEPS_PER_CALL * p[GM_MAX_STEP]) { /* no division: the limit may be 0 */
        gm_log(m, GM_DISCARD,
               "communication step %g s needs more than %.0f sub-steps (sub-step %.3g s); use a step below %.3g s",
               step_size, GM_MAX_SUBSTEPS_PER_CALL, p[GM_MAX_STEP], GM_MAX_SUBSTEPS_PER_CALL * p[GM_MAX_STEP]);
        return GM_DISCARD;
    }
    if (ramp) { /* first-order inputs: the Model Exchange right-hand side under RK4 (advance_ramp) */
        gm_status end = GM_OK;
        d->state[GM_TIME] = current_time;
        if (advance_ramp(m, step_size, &end) < 0) {
            d->state[GM_TIME] = *last_time;
            gm_log(m, GM_DISCARD, "the integration diverged in the step at t = %g s; step refused, state kept", current_time);
            return GM_DISCARD;
        }
        d->torque_rate = 0.0; /* FMI 2.0: the derivatives hold for one step */
        d->speed_rate = 0.0;
        d->torque_accel = 0.0;
        d->speed_accel = 0.0;
        d->output_torque = d->pinion_torque; /* the outputs are those of the inputs' trajectory */
        d->output_speed = d->gear_speed;
        *last_time = d->state[GM_TIME];
        return end > status ? end : status;
    }
    {
        /* The kernel writes the state back only when the step ended finite. */
        double saved_time = d->state[GM_TIME], saved_rate = d->state[GM_DTE_RATE], saved_speed = d->state[GM_GEAR_SPEED];
        d->state[GM_TIME] = current_time;
        hold_gear_speed(d);
        if (advance(d->state, d->coef, d->active_harmonics, p, knots_of(d), step_size) < 0) {
            d->state[GM_TIME] = saved_time;
            d->state[GM_DTE_RATE] = saved_rate;
            d->state[GM_GEAR_SPEED] = saved_speed;
            gm_log(m, GM_DISCARD, "the integration diverged in the step at t = %g s; step refused, state kept", current_time);
            return GM_DISCARD;
        }
    }
    d->output_torque = d->pinion_torque;
    d->output_speed = d->gear_speed;
    *last_time = d->state[GM_TIME];
    return status;
}

/* Co-simulation's direct feedthrough, the one Model Exchange has (and the one ModelStructure
   declares for both): an output read after a new pinion_torque or gear_speed, before the next
   doStep, is the output at the current state with the new inputs, as doStep would start from it.
   The inputs are taken as doStep takes them (the coefficients of the new torque; with the pinion
   mass model, the jump q' = R_bp w_p - R_bg w_g of a new gear speed, w_p being the state), and the
   outputs are stored as initialisation stores them. Error, and the last step's outputs kept, for an
   input that is not finite. The next doStep then finds its inputs taken, so its result is the same
   bit for bit whether or not the outputs were read in between (slave.py's _feed_through). */
static gm_status cs_feed_through(gm_model *m) {
    gm_data *d = &m->d;
    gm_status status = sync_inputs(m, "; the outputs are those of the last step");
    if (status > GM_WARNING) return status;
    outputs(d->state, d->coef, d->active_harmonics, d->params, knots_of(d));
    d->output_torque = d->pinion_torque;
    d->output_speed = d->gear_speed;
    return status;
}

/* ------------------------------------------------------------------ Model Exchange */
/*
 * The host's solver integrates the states of gearmesh.h's GM_ME_* layout. The right-hand side is
 * the equation of the file's head in q, not in u as the sub-steps of advance integrate it, because
 * the gear speed, and so x', now varies in time: with V the velocity state,
 *
 *     q' = V (mass_model 0) or V - R_bg w_g (mass_model 1, V = R_bp w_p),      x' = z_g w_g,
 *     V' = (W - F) / m,    F = K_m(x) N(u) + c w,    u = q - epsilon(x),    w = q' - x' epsilon'(x),
 *
 * (for mass_model 1, J_p w_p' = T - R_bp F is V' = R_bp^2 (W - F) / J_p, the same with m = J_p / R_bp^2),
 * and the energy integrals of advance as rates: c w^2 (mesh loss), W (q' + R_bg w_g) = T w_p (input
 * power) and R_bg w_g F (output power). No epsilon'' enters: it came from converting q to u.
 *
 * The contact state N (drive flank, apart, back flank) is a discrete state: it holds between events,
 * so the right-hand side is smooth there, and changes in event mode, where u and w decide it as at an
 * edge of advance (entered). The event indicators u - b and -u - b (the flanks' overlap, > 0 in
 * contact) cross zero at the edges. The phase is not reduced modulo its period while the solver
 * integrates it; a step event re-initialises it by a whole number of periods once |x| passes
 * me_wrap_phase, so it keeps its absolute accuracy.
 *
 * Directional derivatives are the forward-mode derivatives of these expressions (me_evaluate), with the
 * coefficients' slope in |T| on the table's interval: K_m, epsilon and epsilon' move with x by their
 * series' own derivatives and with T by the series of the coefficient slopes (or, over the hunting
 * period, by the difference of the two torque rows times the weight's slope).
 */

/* K_m [N/m], dK_m/dx [N/m/rad], epsilon [m], d epsilon/dx [m/rad], d2 epsilon/dx2 [m/rad^2] at one phase */
typedef struct {
    double k, kx, e, ex, exx;
} mesh_series;

/* mesh_series of the Fourier coefficients coef (K0, a_n, b_n, e_0, e_n, f_n of n = 1..harmonics): the
   values are mesh_at's, bit for bit (the same terms in the same order). */
static void fourier_series(const double *coef, int harmonics, double x, mesh_series *out) {
    int base = 2 * harmonics + 1, n;
    double c1, s1, cn, sn, k = coef[0], kx = 0.0, e = coef[base], ex = 0.0, exx = 0.0;
    cos_sin(x, &c1, &s1);
    cn = c1;
    sn = s1;
    for (n = 1; n <= harmonics; ++n) {
        double a = coef[n], b = coef[harmonics + n], ea = coef[base + n], eb = coef[base + harmonics + n];
        double c_next = cn * c1 - sn * s1, s_next = sn * c1 + cn * s1;
        k += a * cn + b * sn;
        kx += (double)n * (b * cn - a * sn);
        e += ea * cn + eb * sn;
        ex += (double)n * (eb * cn - ea * sn);
        exx += -(double)(n * n) * (ea * cn + eb * sn);
        cn = c_next;
        sn = s_next;
    }
    out->k = k;
    out->kx = kx;
    out->e = e;
    out->ex = ex;
    out->exx = exx;
}

/* mesh_series of a hunting table: the derivatives of knot_interval's polynomials in s, times ds/dx. */
static void knot_series(const double *knots, const double *p, double x, mesh_series *out) {
    double cache[GM_KNOT_CACHE], rate = p[GM_KNOT_RATE], s;
    new_cache(cache);
    s = knot_interval(knots, p, x, cache);
    out->k = cache[1] + s * (cache[2] + s * (cache[3] + s * cache[4]));
    out->kx = (cache[2] + s * (2.0 * cache[3] + 3.0 * s * cache[4])) * rate;
    knot_unloaded(knots, p, cache, x, &out->e, &out->ex);
    out->exx = (cache[11] + s * (cache[12] + s * (cache[13] + s * cache[14]))) * (rate * rate);
}

static void series_at(const gm_data *d, double x, mesh_series *out) {
    if (d->params[GM_KNOT_COUNT] > 0.0) {
        knot_series(knots_of(d), d->params, x, out);
    } else {
        fourier_series(d->coef, d->active_harmonics, x, out);
    }
}

/* d mesh_series / dT [per N m] at the phase x and the torque T of the coefficients: zero where the
   table clamps |T| (below its first or above its last torque). */
static void torque_slope(const gm_data *d, double torque, double x, mesh_series *out) {
    const double *grid = GM_TORQUE_GRID;
    double a = fabs(torque), sign = torque > 0.0 ? 1.0 : (torque < 0.0 ? -1.0 : 0.0), weight, inv;
    int row, j;
    memset(out, 0, sizeof *out);
    if (a < grid[0] || a > grid[GM_TORQUE_POINTS - 1] || sign == 0.0) return;
    torque_bracket(a, &row, &weight);
    inv = sign / (grid[row + 1] - grid[row]);
    if (d->params[GM_KNOT_COUNT] > 0.0) {
        double p[GM_PARAM_SIZE];
        mesh_series lo, hi;
        memcpy(p, d->params, sizeof p);
        p[GM_KNOT_WEIGHT] = 0.0;
        knot_series(knots_of(d), p, x, &lo);
        p[GM_KNOT_WEIGHT] = 1.0;
        knot_series(knots_of(d), p, x, &hi);
        out->k = (hi.k - lo.k) * inv;
        out->kx = (hi.kx - lo.kx) * inv;
        out->e = (hi.e - lo.e) * inv;
        out->ex = (hi.ex - lo.ex) * inv;
        out->exx = (hi.exx - lo.exx) * inv;
    } else {
        const double(*table)[GM_COEF_SIZE] = d->etc_enabled ? GM_TABLE_ETC : GM_TABLE_NO_ETC;
        double buffer[GM_COEF_SIZE], slope[GM_COEF_SIZE];
        for (j = 0; j < GM_COEF_SIZE; ++j) buffer[j] = (table[row + 1][j] - table[row][j]) * inv;
        select_harmonics(buffer, d->active_harmonics, d->unloaded_error_enabled, slope);
        fourier_series(slope, d->active_harmonics, x, out);
    }
}

/* dK0/dT [N/m per N m]: the slope of the table's mean stiffness (the damping's K0). */
static double mean_stiffness_slope(const gm_data *d, double torque) {
    const double *grid = GM_TORQUE_GRID;
    const double(*table)[GM_COEF_SIZE] = d->etc_enabled ? GM_TABLE_ETC : GM_TABLE_NO_ETC;
    double a = fabs(torque), sign = torque > 0.0 ? 1.0 : (torque < 0.0 ? -1.0 : 0.0), weight;
    int row;
    if (a < grid[0] || a > grid[GM_TORQUE_POINTS - 1] || sign == 0.0) return 0.0;
    torque_bracket(a, &row, &weight);
    return (table[row + 1][0] - table[row][0]) * sign / (grid[row + 1] - grid[row]);
}

/* The quantities of me_evaluate. */
enum { MQ_DTE_RATE = 0, MQ_VELOCITY_RATE, MQ_PHASE_RATE, MQ_DISSIPATION, MQ_INPUT_POWER, MQ_OUTPUT_POWER,
       MQ_PINION_SPEED, MQ_GEAR_TORQUE, MQ_FORCE, MQ_STIFFNESS, MQ_POTENTIAL, MQ_KINETIC, MQ_DAMPING, MQ_UTE,
       MQ_STE, MQ_DRIVE_OVERLAP, MQ_BACK_OVERLAP, MQ_DEFLECTION, MQ_DEFLECTION_RATE, MQ_COUNT };
/* The knowns of a directional derivative: the continuous states (GM_ME_*), then the two inputs. */
enum { KN_TORQUE = GM_CONTINUOUS_STATES, KN_SPEED, KN_COUNT };

/* The velocity state V [m/s] of the instance's state (q' and the gear speed its state holds). */
static double velocity_state(const gm_data *d) {
    if (d->mass_model == 1) return GM_BASE_RADIUS_GEAR * d->state[GM_GEAR_SPEED] + d->state[GM_DTE_RATE];
    return d->state[GM_DTE_RATE];
}

/* The right-hand side, the outputs and the event indicators (value[MQ_*]) at the instance's state,
   with the coefficients and parameters of the torque d->last_torque and the gear speed
   d->state[GM_GEAR_SPEED]; with seed (over KN_*), their derivatives along it in tangent[MQ_*]. */
static void me_evaluate(const gm_data *d, const double *seed, double *value, double *tangent) {
    const double *p = d->params;
    const double rp = GM_BASE_RADIUS_PINION, rg = GM_BASE_RADIUS_GEAR;
    double speed = d->state[GM_GEAR_SPEED], rate = GM_TEETH_GEAR * speed, b = p[GM_HALF_BACKLASH];
    double q = d->state[GM_DTE], qd = d->state[GM_DTE_RATE], x = d->state[GM_PHASE], load = p[GM_LOAD];
    double mass = p[GM_MASS], jp = GM_PINION_INERTIA + d->extra_pinion_inertia;
    int mode = (int)d->state[GM_CONTACT];
    double c = damping_of(mode, p), u, w, overlap, force, wp;
    mesh_series s;
    series_at(d, x, &s);
    u = q - s.e;
    w = qd - rate * s.ex;
    overlap = mode == 1 ? u - b : (mode == -1 ? u + b : 0.0);
    force = s.k * overlap + c * w;
    wp = (rg * speed + qd) / rp;
    value[MQ_DTE_RATE] = qd;
    value[MQ_VELOCITY_RATE] = (load - force) / mass;
    value[MQ_PHASE_RATE] = rate;
    value[MQ_DISSIPATION] = c * w * w;
    value[MQ_INPUT_POWER] = load * (qd + rg * speed);
    value[MQ_OUTPUT_POWER] = rg * speed * force;
    value[MQ_PINION_SPEED] = wp;
    value[MQ_GEAR_TORQUE] = rg * force;
    value[MQ_FORCE] = force;
    value[MQ_STIFFNESS] = s.k;
    value[MQ_POTENTIAL] = 0.5 * s.k * overlap * overlap;
    value[MQ_KINETIC] = 0.5 * jp * wp * wp;
    value[MQ_DAMPING] = p[GM_DAMPING];
    value[MQ_UTE] = s.e;
    value[MQ_STE] = load != 0.0 ? s.e + (copysign(b, load) + load / s.k) : s.e;
    value[MQ_DRIVE_OVERLAP] = u - b;
    value[MQ_BACK_OVERLAP] = -u - b;
    value[MQ_DEFLECTION] = u;
    value[MQ_DEFLECTION_RATE] = w;
    if (seed != NULL) {
        double dq = seed[GM_ME_DTE], dv = seed[GM_ME_VELOCITY], dx = seed[GM_ME_PHASE];
        double dt = seed[KN_TORQUE], ds = seed[KN_SPEED];
        double reference = d->damping_reference == 1 ? mass : GM_EQUIVALENT_MASS, k0 = d->coef[0];
        double dc_full = k0 > 0.0 ? d->damping_ratio * reference * mean_stiffness_slope(d, d->last_torque) * dt /
                                        sqrt(reference * k0)
                                  : 0.0;
        double dc = c != 0.0 ? dc_full : 0.0;
        double dk, de, dex, dload = dt / rp, drate = GM_TEETH_GEAR * ds, dqd, du, dw, doverlap, dforce, dwp;
        mesh_series st;
        torque_slope(d, d->last_torque, x, &st);
        dk = s.kx * dx + st.k * dt;
        de = s.ex * dx + st.e * dt;
        dex = s.exx * dx + st.ex * dt;
        dqd = d->mass_model == 1 ? dv - rg * ds : dv;
        du = dq - de;
        dw = (dqd - drate * s.ex) - rate * dex;
        doverlap = mode != 0 ? du : 0.0;
        dforce = (dk * overlap + s.k * doverlap) + (dc * w + c * dw);
        dwp = (rg * ds + dqd) / rp;
        tangent[MQ_DTE_RATE] = dqd;
        tangent[MQ_VELOCITY_RATE] = (dload - dforce) / mass;
        tangent[MQ_PHASE_RATE] = drate;
        tangent[MQ_DISSIPATION] = dc * w * w + 2.0 * c * w * dw;
        tangent[MQ_INPUT_POWER] = dload * (qd + rg * speed) + load * (dqd + rg * ds);
        tangent[MQ_OUTPUT_POWER] = rg * (ds * force + speed * dforce);
        tangent[MQ_PINION_SPEED] = dwp;
        tangent[MQ_GEAR_TORQUE] = rg * dforce;
        tangent[MQ_FORCE] = dforce;
        tangent[MQ_STIFFNESS] = dk;
        tangent[MQ_POTENTIAL] = 0.5 * dk * overlap * overlap + s.k * overlap * doverlap;
        tangent[MQ_KINETIC] = jp * wp * dwp;
        tangent[MQ_DAMPING] = dc_full;
        tangent[MQ_UTE] = de;
        tangent[MQ_STE] = load != 0.0 ? de + (dload / s.k - load * dk / (s.k * s.k)) : de;
        tangent[MQ_DRIVE_OVERLAP] = du;
        tangent[MQ_BACK_OVERLAP] = -du;
        tangent[MQ_DEFLECTION] = du;
        tangent[MQ_DEFLECTION_RATE] = dw;
    }
}

/* The phase past which a step event takes whole periods off it [rad]: the period times the smallest
   count that spans 1024 mesh cycles, so the event comes about once per 1024 cycles. */
static double me_wrap_phase(const gm_data *d) {
    double period = d->params[GM_PERIOD];
    double cycles = period / GM_TWO_PI;
    return period * ceil(1024.0 / cycles - 1e-9);
}

/* The largest |mesh phase| [rad] a Model Exchange state may hold: 1e12 rad, where the spacing of
   doubles (1.2e-4 rad) approaches the excitation's detail. A step event takes the whole periods off
   the phase at the first wrap, but a solver's trial stages may go far beyond before it rejects the
   step (scipy's RK45 tried 4.9e6 rad in the drivetrain's run-up), so the limit is not a few wraps;
   knot_interval keeps its index in the table for any finite phase. */
#define GM_ME_PHASE_LIMIT 1e12

/* Bring the coefficients and the held gear speed to the current inputs (as gm_do_step does at the
   start of a step): Error for an input that is not finite, Warning once per excursion above the
   torque table, else OK. */
static gm_status me_sync(gm_model *m) { return sync_inputs(m, ""); }

/* me_sync, then me_evaluate without a seed, the outputs stored in the state as advance stores them. */
static gm_status me_refresh(gm_model *m, double *value) {
    gm_data *d = &m->d;
    gm_status status = me_sync(m);
    if (status > GM_WARNING) return status;
    me_evaluate(d, NULL, value, NULL);
    d->state[GM_STIFFNESS] = value[MQ_STIFFNESS];
    d->state[GM_FORCE] = value[MQ_FORCE];
    d->state[GM_POTENTIAL] = value[MQ_POTENTIAL];
    d->state[GM_UTE] = value[MQ_UTE];
    d->state[GM_STE] = value[MQ_STE];
    return status;
}

gm_status gm_update_discrete_states(gm_model *m, int *values_changed, double *next_event_time) {
    gm_data *d = &m->d;
    double value[MQ_COUNT], wrap, b = d->half_backlash, u, w;
    mesh_series s;
    int mode;
    gm_status status = gm_me_allowed(m, "the discrete-state update (newDiscreteStates, updateDiscreteStates)", 1, 0);
    *values_changed = 0;
    *next_event_time = NAN; /* the mesh has no time events */
    if (status != GM_OK) return status;
    wrap = me_wrap_phase(d);
    if (fabs(d->state[GM_PHASE]) >= wrap) { /* whole periods off the phase: the excitation is unchanged */
        d->state[GM_PHASE] = d->state[GM_PHASE] - wrap * floor(d->state[GM_PHASE] / wrap);
        *values_changed = 1;
    }
    status = me_sync(m);
    if (status > GM_WARNING) return status;
    /* the contact state u and w give, on an edge the one entered (advance's rule) */
    series_at(d, d->state[GM_PHASE], &s);
    u = d->state[GM_DTE] - s.e;
    w = d->state[GM_DTE_RATE] - GM_TEETH_GEAR * d->state[GM_GEAR_SPEED] * s.ex;
    mode = contact_state(u, b);
    if (u == b || u == -b) mode = entered(u, w, b);
    d->state[GM_CONTACT] = (double)mode;
    me_refresh(m, value); /* the outputs of the new contact state (the inputs are already synchronised) */
    return status;
}

gm_status gm_completed_integrator_step(gm_model *m, int *enter_event_mode) {
    gm_status status = gm_me_allowed(m, "completedIntegratorStep", 0, 1);
    *enter_event_mode = 0;
    if (status != GM_OK) return status;
    *enter_event_mode = fabs(m->d.state[GM_PHASE]) >= me_wrap_phase(&m->d);
    return GM_OK;
}

/* Before exitInitializationMode the states are those the current parameters give (refresh_calculated). */
static gm_status refresh_calculated(gm_model *m);

static gm_status me_readable(gm_model *m, const char *name, size_t n, size_t expected) {
    gm_status status = gm_me_readable(m, name, n, expected);
    if (status != GM_OK) return status;
    return refresh_calculated(m);
}

gm_status gm_get_continuous_states(gm_model *m, double *x, size_t nx) {
    const gm_data *d = &m->d;
    gm_status status = me_readable(m, "getContinuousStates (number of states)", nx, GM_CONTINUOUS_STATES);
    if (status != GM_OK) return status;
    x[GM_ME_DTE] = d->state[GM_DTE];
    x[GM_ME_VELOCITY] = velocity_state(d);
    x[GM_ME_PHASE] = d->state[GM_PHASE];
    x[GM_ME_DISSIPATED] = d->state[GM_DISSIPATED];
    x[GM_ME_INPUT_WORK] = d->state[GM_INPUT_WORK];
    x[GM_ME_OUTPUT_WORK] = d->state[GM_OUTPUT_WORK];
    {
        int j;
        for (j = 0; j < GM_CONTINUOUS_STATES; ++j) {
            if (!isfinite(x[j])) { /* the velocity state R_bp w_p of a gear speed past the range of a double */
                gm_log(m, GM_ERROR, "getContinuousStates: state %d is not finite (%g) at gear_speed = %g rad/s", j, x[j],
                       d->gear_speed);
                return GM_ERROR;
            }
        }
    }
    return GM_OK;
}

gm_status gm_set_continuous_states(gm_model *m, const double *x, size_t nx) {
    static const char *names[GM_CONTINUOUS_STATES] = {"dte", "velocity_state", "mesh_phase", "mesh_dissipated_energy",
                                                      "input_work", "output_work"};
    gm_data *d = &m->d;
    gm_status status = gm_me_allowed(m, "setContinuousStates", 0, 1);
    int j;
    if (status != GM_OK) return status;
    status = gm_me_readable(m, "setContinuousStates (number of states)", nx, GM_CONTINUOUS_STATES);
    if (status != GM_OK) return status;
    for (j = 0; j < GM_CONTINUOUS_STATES; ++j) {
        if (!isfinite(x[j])) {
            gm_log(m, GM_DISCARD, "setContinuousStates: state %s must be finite (got %g); the states are kept", names[j],
                   x[j]);
            return GM_DISCARD;
        }
    }
    if (!(fabs(x[GM_ME_PHASE]) <= GM_ME_PHASE_LIMIT)) {
        gm_log(m, GM_DISCARD, "setContinuousStates: state mesh_phase must be in [-%.17g, %.17g] rad (got %g); the "
               "states are kept", GM_ME_PHASE_LIMIT, GM_ME_PHASE_LIMIT, x[GM_ME_PHASE]);
        return GM_DISCARD;
    }
    {
        double rate = d->mass_model == 1 ? x[GM_ME_VELOCITY] - GM_BASE_RADIUS_GEAR * d->gear_speed : x[GM_ME_VELOCITY];
        if (!isfinite(rate)) {
            gm_log(m, GM_DISCARD, "setContinuousStates: velocity_state %g at gear_speed %g rad/s gives a non-finite dte "
                   "rate; the states are kept", x[GM_ME_VELOCITY], d->gear_speed);
            return GM_DISCARD;
        }
        d->state[GM_DTE_RATE] = rate;
    }
    d->state[GM_DTE] = x[GM_ME_DTE];
    d->state[GM_GEAR_SPEED] = d->gear_speed;
    d->state[GM_PHASE] = x[GM_ME_PHASE];
    d->state[GM_DISSIPATED] = x[GM_ME_DISSIPATED];
    d->state[GM_INPUT_WORK] = x[GM_ME_INPUT_WORK];
    d->state[GM_OUTPUT_WORK] = x[GM_ME_OUTPUT_WORK];
    return GM_OK;
}

/* The value and the ME evaluation of the current point, for a function that reads them. */
static gm_status me_point(gm_model *m, const char *name, size_t n, size_t expected, double *value) {
    gm_status status = me_readable(m, name, n, expected);
    if (status != GM_OK) return status;
    status = me_refresh(m, value);
    if (status > GM_WARNING) return status;
    {
        int j;
        for (j = 0; j < MQ_COUNT; ++j) {
            if (!isfinite(value[j])) {
                gm_log(m, GM_DISCARD, "%.*s: the right-hand side is not finite at t = %g s (the states diverged)",
                       (int)strcspn(name, " ("), name, m->d.state[GM_TIME]);
                return GM_DISCARD;
            }
        }
    }
    return status;
}

gm_status gm_get_derivatives(gm_model *m, double *dx, size_t nx) {
    double value[MQ_COUNT];
    gm_status status = me_point(m, "getDerivatives (number of states)", nx, GM_CONTINUOUS_STATES, value);
    if (status > GM_WARNING) return status;
    dx[GM_ME_DTE] = value[MQ_DTE_RATE];
    dx[GM_ME_VELOCITY] = value[MQ_VELOCITY_RATE];
    dx[GM_ME_PHASE] = value[MQ_PHASE_RATE];
    dx[GM_ME_DISSIPATED] = value[MQ_DISSIPATION];
    dx[GM_ME_INPUT_WORK] = value[MQ_INPUT_POWER];
    dx[GM_ME_OUTPUT_WORK] = value[MQ_OUTPUT_POWER];
    return status;
}

gm_status gm_get_event_indicators(gm_model *m, double *z, size_t nz) {
    double value[MQ_COUNT];
    gm_status status = me_point(m, "getEventIndicators (number of indicators)", nz, GM_EVENT_INDICATORS, value);
    if (status > GM_WARNING) return status;
    z[0] = value[MQ_DRIVE_OVERLAP];
    z[1] = value[MQ_BACK_OVERLAP];
    return status;
}

/* Nominal magnitudes of the states: q the static deflection plus the backlash (at least 1 um), V its
   rate at the natural frequency, 1 rad, 1 J. The solver's absolute tolerances scale with them. */
gm_status gm_get_nominals(gm_model *m, double *nominal, size_t nx) {
    const gm_data *d = &m->d;
    gm_status status = me_readable(m, "getNominalsOfContinuousStates (number of states)", nx, GM_CONTINUOUS_STATES);
    double k0, q_nominal, omega_n;
    if (status != GM_OK) return status;
    k0 = python_fmax(d->coef[0], 1.0);
    q_nominal = python_fmax(1e-6, d->half_backlash + fabs(d->params[GM_LOAD]) / k0);
    omega_n = sqrt(k0 / d->params[GM_MASS]);
    /* a scale: inputs past the range of a double (a torque of 1e308 N.m) leave 1 */
    nominal[GM_ME_DTE] = isfinite(q_nominal) ? q_nominal : 1.0;
    nominal[GM_ME_VELOCITY] = isfinite(omega_n * q_nominal) && omega_n * q_nominal > 0.0 ? omega_n * q_nominal : 1.0;
    nominal[GM_ME_PHASE] = 1.0;
    nominal[GM_ME_DISSIPATED] = 1.0;
    nominal[GM_ME_INPUT_WORK] = 1.0;
    nominal[GM_ME_OUTPUT_WORK] = 1.0;
    return GM_OK;
}

/* The known index of a value reference (KN_*), or -1. */
static int known_index(unsigned int vr) {
    switch (vr) {
    case VR_DTE: return GM_ME_DTE;
    case VR_VELOCITY_STATE: return GM_ME_VELOCITY;
    case VR_MESH_PHASE: return GM_ME_PHASE;
    case VR_MESH_DISSIPATED_ENERGY: return GM_ME_DISSIPATED;
    case VR_INPUT_WORK: return GM_ME_INPUT_WORK;
    case VR_OUTPUT_WORK: return GM_ME_OUTPUT_WORK;
    case VR_PINION_TORQUE: return KN_TORQUE;
    case VR_GEAR_SPEED: return KN_SPEED;
    default: return -1;
    }
}

/* d unknown along seed from me_evaluate's tangent, or 0 with *ok = 0 for a variable that is no unknown. */
static double unknown_tangent(unsigned int vr, const double *seed, const double *tangent, int *ok) {
    *ok = 1;
    switch (vr) {
    case VR_DTE: return seed[GM_ME_DTE];
    case VR_VELOCITY_STATE: return seed[GM_ME_VELOCITY];
    case VR_MESH_PHASE: return seed[GM_ME_PHASE];
    case VR_MESH_DISSIPATED_ENERGY: return seed[GM_ME_DISSIPATED];
    case VR_INPUT_WORK: return seed[GM_ME_INPUT_WORK];
    case VR_OUTPUT_WORK: return seed[GM_ME_OUTPUT_WORK];
    case VR_DTE_RATE: return tangent[MQ_DTE_RATE];
    case VR_DER_VELOCITY_STATE: return tangent[MQ_VELOCITY_RATE];
    case VR_DER_MESH_PHASE: return tangent[MQ_PHASE_RATE];
    case VR_DER_MESH_DISSIPATED_ENERGY: return tangent[MQ_DISSIPATION];
    case VR_DER_INPUT_WORK: return tangent[MQ_INPUT_POWER];
    case VR_DER_OUTPUT_WORK: return tangent[MQ_OUTPUT_POWER];
    case VR_PINION_SPEED: return tangent[MQ_PINION_SPEED];
    case VR_GEAR_TORQUE: return tangent[MQ_GEAR_TORQUE];
    case VR_MESH_FORCE: return tangent[MQ_FORCE];
    case VR_MESH_STIFFNESS: return tangent[MQ_STIFFNESS];
    case VR_MESH_POTENTIAL_ENERGY: return tangent[MQ_POTENTIAL];
    case VR_PINION_KINETIC_ENERGY: return tangent[MQ_KINETIC];
    case VR_MESH_DAMPING: return tangent[MQ_DAMPING];
    case VR_UNLOADED_TRANSMISSION_ERROR: return tangent[MQ_UTE];
    case VR_STATIC_TRANSMISSION_ERROR: return tangent[MQ_STE];
    case VR_DRIVE_FLANK_OVERLAP: return tangent[MQ_DRIVE_OVERLAP];
    case VR_BACK_FLANK_OVERLAP: return tangent[MQ_BACK_OVERLAP];
    case VR_MESH_FREQUENCY: return GM_TEETH_GEAR * seed[KN_SPEED] / GM_TWO_PI;
    default: *ok = 0; return 0.0;
    }
}

gm_status gm_directional_derivative(gm_model *m, const unsigned int *unknowns, size_t n_unknowns,
                                    const unsigned int *knowns, size_t n_knowns, const double *seed, double *out) {
    double value[MQ_COUNT], tangent[MQ_COUNT], direction[KN_COUNT] = {0.0};
    gm_status status;
    size_t i;
    if (!m->d.model_exchange) {
        gm_log(m, GM_ERROR, "directional derivatives are offered in Model Exchange; this instance was instantiated for "
               "co-simulation");
        return GM_ERROR;
    }
    for (i = 0; i < n_knowns; ++i) {
        int k = known_index(knowns[i]);
        if (k < 0) {
            gm_log(m, GM_ERROR, "getDirectionalDerivative: value reference %u is not a known (a continuous state, "
                   "pinion_torque or gear_speed)", knowns[i]);
            return GM_ERROR;
        }
        if (!isfinite(seed[i])) {
            gm_log(m, GM_ERROR, "getDirectionalDerivative: the seed of value reference %u must be finite (got %g)",
                   knowns[i], seed[i]);
            return GM_ERROR;
        }
        direction[k] += seed[i];
    }
    status = me_point(m, "getDirectionalDerivative", 0, 0, value);
    if (status > GM_WARNING) return status;
    me_evaluate(&m->d, direction, value, tangent);
    for (i = 0; i < n_unknowns; ++i) {
        int ok;
        out[i] = unknown_tangent(unknowns[i], direction, tangent, &ok);
        if (!ok) {
            gm_log(m, GM_ERROR, "getDirectionalDerivative: value reference %u is not an unknown (a derivative, an "
                   "output or a state) with a derivative", unknowns[i]);
            return GM_ERROR;
        }
    }
    return status;
}

/* ------------------------------------------------------------------ input derivatives (co-simulation) */
/*
 * With input derivatives (fmi2SetRealInputDerivatives, orders 1 and 2) a step sees
 * T(t) = T + T' t + T'' t^2 / 2 and w_g(t) = w_g + w_g' t + w_g'' t^2 / 2, so the phase
 * x(t) = x0 + z_g (w_g t + w_g' t^2 / 2 + w_g'' t^3 / 6) (ramp_angle) is no longer evenly spaced on
 * the sub-step grid and the harmonic recurrence of advance does not apply; neither does
 * its u-form, whose epsilon'' x'^2 assumed x' constant. advance_ramp integrates the Model Exchange
 * right-hand side (me_evaluate, at the stage's T, w_g and x, the coefficients interpolated at T(t))
 * with classical RK4 on advance's sub-step grid (its limits at the inputs' extremes over the
 * step), the energy integrals as three more components, and each contact edge located on the cubic
 * Hermite interpolant of u = q - epsilon and its rate, as advance does. The Python runtime cannot receive
 * input derivatives (PythonFMU offers none), so this path is the native runtime's own.
 */

/* The scratch instance w at t into the step from the instance d, for the states y (q, V, D, W_in,
   W_out) in contact state mode; the rates in f and every quantity of me_evaluate in value. */
static void ramp_point(gm_data *w, const gm_data *d, double t, const double *y, int mode, double *f, double *value) {
    double torque = ramp_torque(d, t);
    double speed = ramp_speed(d, t);
    if (torque != w->last_torque) load_coefficients(w, torque);
    w->state[GM_GEAR_SPEED] = speed;
    w->state[GM_DTE] = y[0];
    w->state[GM_DTE_RATE] = d->mass_model == 1 ? y[1] - GM_BASE_RADIUS_GEAR * speed : y[1];
    w->state[GM_PHASE] = d->state[GM_PHASE] + GM_TEETH_GEAR * ramp_angle(d, t);
    w->state[GM_CONTACT] = (double)mode;
    me_evaluate(w, NULL, value, NULL);
    f[0] = value[MQ_DTE_RATE];
    f[1] = value[MQ_VELOCITY_RATE];
    f[2] = value[MQ_DISSIPATION];
    f[3] = value[MQ_INPUT_POWER];
    f[4] = value[MQ_OUTPUT_POWER];
}

#define GM_RAMP_STATES 5

/* One classical RK4 step of length h from t, with f0 the rates at (t, y); the result in out, and the
   rates and quantities at its end in f1 and value. */
static void ramp_rk4(gm_data *w, const gm_data *d, double t, double h, const double *y, const double *f0, int mode,
                     double *out, double *f1, double *value) {
    double k2[GM_RAMP_STATES], k3[GM_RAMP_STATES], k4[GM_RAMP_STATES], z[GM_RAMP_STATES];
    int j;
    for (j = 0; j < GM_RAMP_STATES; ++j) z[j] = y[j] + 0.5 * h * f0[j];
    ramp_point(w, d, t + 0.5 * h, z, mode, k2, value);
    for (j = 0; j < GM_RAMP_STATES; ++j) z[j] = y[j] + 0.5 * h * k2[j];
    ramp_point(w, d, t + 0.5 * h, z, mode, k3, value);
    for (j = 0; j < GM_RAMP_STATES; ++j) z[j] = y[j] + h * k3[j];
    ramp_point(w, d, t + h, z, mode, k4, value);
    for (j = 0; j < GM_RAMP_STATES; ++j) out[j] = y[j] + (h / 6.0) * ((f0[j] + k4[j]) + 2.0 * (k2[j] + k3[j]));
    ramp_point(w, d, t + h, out, mode, f1, value);
}

/* Integrate the step of duration [s] with the instance's input derivatives; returns the number of
   contact events, or -1 (the state untouched) when it does not end finite. On success the state,
   the outputs and the coefficients are those of the step's end; *status is Warning when the torque
   ended above the table (once per excursion). */
static int advance_ramp(gm_model *m, double duration, gm_status *status) {
    gm_data *d = &m->d;
    gm_data w = *d; /* the scratch instance of each stage */
    double y[GM_RAMP_STATES], yn[GM_RAMP_STATES], f0[GM_RAMP_STATES], f1[GM_RAMP_STATES];
    double v0[MQ_COUNT], v1[MQ_COUNT], b = d->half_backlash, h, x, period = d->params[GM_PERIOD], speed;
    int mode = (int)d->state[GM_CONTACT], steps, i, j, events = 0;
    double ratio = duration / d->params[GM_MAX_STEP];
    if (!(ratio < 2.0e9)) return -1;
    steps = (int)ceil(ratio - 1e-9);
    if (steps < 1) steps = 1;
    h = duration / steps;
    y[0] = d->state[GM_DTE];
    y[1] = velocity_state(d); /* with mass_model 1, w_p is continuous across a new gear speed */
    y[2] = d->state[GM_DISSIPATED];
    y[3] = d->state[GM_INPUT_WORK];
    y[4] = d->state[GM_OUTPUT_WORK];
    w.last_torque = NAN; /* the first stage loads the coefficients of its torque */
    ramp_point(&w, d, 0.0, y, mode, f0, v0);
    for (i = 0; i < steps; ++i) {
        double ta = i * h, t_in = 0.0;
        int new_mode, guard = 0;
        ramp_rk4(&w, d, ta, h, y, f0, mode, yn, f1, v1);
        new_mode = contact_state(v1[MQ_DEFLECTION], b);
        while (new_mode != mode && guard < GM_MAX_EVENTS_PER_STEP) {
            /* the edge on the Hermite interpolant of u, then the rest of the sub-step in the new state */
            double level = mode == 1 ? b : (mode == -1 ? -b : (v1[MQ_DEFLECTION] > b ? b : -b));
            double rest = h - t_in;
            double tau = crossing(v0[MQ_DEFLECTION], v0[MQ_DEFLECTION_RATE], v1[MQ_DEFLECTION], v1[MQ_DEFLECTION_RATE],
                                  rest, level);
            ramp_rk4(&w, d, ta + t_in, tau, y, f0, mode, yn, f1, v1);
            for (j = 0; j < GM_RAMP_STATES; ++j) y[j] = yn[j];
            mode = entered(level, v1[MQ_DEFLECTION_RATE], b);
            t_in += tau;
            events += 1;
            guard += 1;
            ramp_point(&w, d, ta + t_in, y, mode, f0, v0); /* the rates in the state entered */
            rest = h - t_in;
            if (rest <= 1e-12 * h) {
                for (j = 0; j < GM_RAMP_STATES; ++j) yn[j] = y[j];
                for (j = 0; j < GM_RAMP_STATES; ++j) f1[j] = f0[j];
                for (j = 0; j < MQ_COUNT; ++j) v1[j] = v0[j];
                new_mode = mode;
                break;
            }
            ramp_rk4(&w, d, ta + t_in, rest, y, f0, mode, yn, f1, v1);
            new_mode = contact_state(v1[MQ_DEFLECTION], b);
        }
        if (new_mode != mode) { /* more edges than a sub-step can hold: enter the state u shows */
            mode = new_mode;
            ramp_point(&w, d, ta + h, yn, mode, f1, v1);
        }
        for (j = 0; j < GM_RAMP_STATES; ++j) {
            y[j] = yn[j];
            f0[j] = f1[j];
            if (!isfinite(y[j])) return -1;
        }
        for (j = 0; j < MQ_COUNT; ++j) v0[j] = v1[j];
    }
    speed = ramp_speed(d, duration);
    x = d->state[GM_PHASE] + GM_TEETH_GEAR * ramp_angle(d, duration);
    if (!(isfinite(x) && isfinite(speed) && isfinite(v0[MQ_FORCE]) && isfinite(v0[MQ_STE]) &&
          isfinite(v0[MQ_STIFFNESS]) && isfinite(v0[MQ_POTENTIAL]) && isfinite(v0[MQ_UTE]))) {
        return -1;
    }
    d->state[GM_TIME] += duration;
    d->state[GM_DTE] = y[0];
    d->state[GM_GEAR_SPEED] = speed;
    d->state[GM_DTE_RATE] = d->mass_model == 1 ? y[1] - GM_BASE_RADIUS_GEAR * speed : y[1];
    d->state[GM_PHASE] = x - period * floor(x / period);
    d->state[GM_CONTACT] = (double)mode;
    d->state[GM_DISSIPATED] = y[2];
    d->state[GM_INPUT_WORK] = y[3];
    d->state[GM_OUTPUT_WORK] = y[4];
    d->state[GM_STIFFNESS] = v0[MQ_STIFFNESS];
    d->state[GM_FORCE] = v0[MQ_FORCE];
    d->state[GM_POTENTIAL] = v0[MQ_POTENTIAL];
    d->state[GM_UTE] = v0[MQ_UTE];
    d->state[GM_STE] = v0[MQ_STE];
    *status = torque_coefficients(m, ramp_torque(d, duration));
    d->params[GM_PHASE_RATE] = GM_TEETH_GEAR * speed;
    d->params[GM_LINE_SPEED] = GM_BASE_RADIUS_GEAR * speed;
    return events;
}

static gm_status settable(const gm_model *m, const char *name, int is_parameter);

gm_status gm_set_input_derivative(gm_model *m, unsigned int vr, int order, double value) {
    gm_status status = settable(m, vr == VR_PINION_TORQUE ? "pinion_torque's derivative" : "an input derivative", 0);
    if (status != GM_OK) return status;
    if (vr != VR_PINION_TORQUE && vr != VR_GEAR_SPEED) {
        gm_log(m, GM_ERROR, "value reference %u has no input derivative: only pinion_torque and gear_speed are inputs", vr);
        return GM_ERROR;
    }
    status = gm_input_derivative_allowed(m, vr == VR_PINION_TORQUE ? "pinion_torque" : "gear_speed", order, value);
    if (status != GM_OK) return status;
    if (vr == VR_PINION_TORQUE) {
        *(order == 1 ? &m->d.torque_rate : &m->d.torque_accel) = value;
    } else {
        *(order == 1 ? &m->d.speed_rate : &m->d.speed_accel) = value;
    }
    return GM_OK;
}

/* ------------------------------------------------------------------ variables */

/* Outputs before the first step are calculated from the current parameters and inputs. */
static gm_status refresh_calculated(gm_model *m) {
    char problem[512];
    if (m->d.phase >= GM_STEPPING) return GM_OK;
    if (parameter_problem(&m->d, problem, sizeof problem)) {
        gm_log(m, GM_ERROR, "outputs cannot be calculated: invalid parameter: %s", problem);
        return GM_ERROR;
    }
    initialize_state(&m->d);
    m->d.state[GM_TIME] = m->d.start_time;
    return GM_OK;
}

static gm_status unknown(const gm_model *m, const char *type, unsigned int vr) {
    gm_log(m, GM_ERROR, "value reference %u is not %s variable of this FMU", vr, type);
    return GM_ERROR;
}

static gm_status get_real(gm_model *m, unsigned int vr, double *value);

/* An output is returned only when finite: a value the inputs drove past the range of a double (a
   kinetic energy at gear_speed 1e160 rad/s) is an Error that says so. */
gm_status gm_get_real(gm_model *m, unsigned int vr, double *value) {
    gm_status status = get_real(m, vr, value);
    if (status <= GM_WARNING && !isfinite(*value)) {
        gm_log(m, GM_ERROR,
               "value reference %u is not finite (%g) at pinion_torque = %g N.m and gear_speed = %g rad/s: the inputs "
               "are beyond what the mesh can represent",
               vr, *value, m->d.pinion_torque, m->d.gear_speed);
        return GM_ERROR;
    }
    return status;
}

static gm_status get_real(gm_model *m, unsigned int vr, double *value) {
    const gm_data *d = &m->d;
    switch (vr) {
    case VR_PINION_TORQUE: *value = d->pinion_torque; return GM_OK;
    case VR_GEAR_SPEED: *value = d->gear_speed; return GM_OK;
    case VR_DAMPING_RATIO: *value = d->damping_ratio; return GM_OK;
    case VR_HALF_BACKLASH: *value = d->half_backlash; return GM_OK;
    case VR_INITIAL_DTE: *value = d->initial_dte; return GM_OK;
    case VR_INITIAL_DTE_RATE: *value = d->initial_dte_rate; return GM_OK;
    case VR_INITIAL_MESH_PHASE: *value = d->initial_mesh_phase; return GM_OK;
    case VR_EQUIVALENT_MASS: *value = GM_EQUIVALENT_MASS; return GM_OK;
    case VR_TORQUE_TABLE_MIN: *value = GM_TORQUE_GRID[0]; return GM_OK;
    case VR_TORQUE_TABLE_MAX: *value = GM_TORQUE_GRID[GM_TORQUE_POINTS - 1]; return GM_OK;
    case VR_MESH_FREQUENCY: *value = GM_TEETH_GEAR * d->gear_speed / GM_TWO_PI; return GM_OK;
    case VR_EXTRA_PINION_INERTIA: *value = d->extra_pinion_inertia; return GM_OK;
    case VR_PINION_INERTIA: *value = GM_PINION_INERTIA; return GM_OK;
    case VR_GEAR_INERTIA: *value = GM_GEAR_INERTIA; return GM_OK;
#ifdef VR_TIME
    case VR_TIME: *value = d->phase >= GM_STEPPING ? d->state[GM_TIME] : d->start_time; return GM_OK;
#endif
    case VR_PINION_SPEED:
    case VR_GEAR_TORQUE:
    case VR_DTE:
    case VR_DTE_RATE:
    case VR_MESH_FORCE:
    case VR_MESH_STIFFNESS:
    case VR_MESH_DISSIPATED_ENERGY:
    case VR_MESH_POTENTIAL_ENERGY:
    case VR_INPUT_WORK:
    case VR_OUTPUT_WORK:
    case VR_PINION_KINETIC_ENERGY:
    case VR_MESH_DAMPING:
    case VR_UNLOADED_TRANSMISSION_ERROR:
    case VR_STATIC_TRANSMISSION_ERROR:
    case VR_MESH_PHASE:
    case VR_VELOCITY_STATE:
    case VR_DER_VELOCITY_STATE:
    case VR_DER_MESH_PHASE:
    case VR_DER_MESH_DISSIPATED_ENERGY:
    case VR_DER_INPUT_WORK:
    case VR_DER_OUTPUT_WORK:
    case VR_DRIVE_FLANK_OVERLAP:
    case VR_BACK_FLANK_OVERLAP: {
        double point[MQ_COUNT];
        gm_status status = refresh_calculated(m);
        if (status != GM_OK) return status;
        if (d->model_exchange && d->phase == GM_STEPPING) { /* the host moved the states or the inputs */
            status = me_refresh(m, point);
            if (status > GM_WARNING) return status;
        } else {
            if (d->phase == GM_STEPPING && (d->pinion_torque != d->output_torque || d->gear_speed != d->output_speed)) {
                status = cs_feed_through(m); /* new inputs since the outputs were computed */
                if (status > GM_WARNING) return status;
            }
            if (vr == VR_DER_VELOCITY_STATE || vr == VR_DER_MESH_PHASE || vr == VR_DER_MESH_DISSIPATED_ENERGY ||
                vr == VR_DER_INPUT_WORK || vr == VR_DER_OUTPUT_WORK || vr == VR_DRIVE_FLANK_OVERLAP ||
                vr == VR_BACK_FLANK_OVERLAP) {
                /* co-simulation: at the state, with the torque and gear speed of its outputs */
                me_evaluate(d, NULL, point, NULL);
            }
        }
        switch (vr) {
        case VR_MESH_PHASE: *value = d->state[GM_PHASE]; return status;
        case VR_VELOCITY_STATE: *value = velocity_state(d); return status;
        case VR_DER_VELOCITY_STATE: *value = point[MQ_VELOCITY_RATE]; return status;
        case VR_DER_MESH_PHASE: *value = point[MQ_PHASE_RATE]; return status;
        case VR_DER_MESH_DISSIPATED_ENERGY: *value = point[MQ_DISSIPATION]; return status;
        case VR_DER_INPUT_WORK: *value = point[MQ_INPUT_POWER]; return status;
        case VR_DER_OUTPUT_WORK: *value = point[MQ_OUTPUT_POWER]; return status;
        case VR_DRIVE_FLANK_OVERLAP: *value = point[MQ_DRIVE_OVERLAP]; return status;
        case VR_BACK_FLANK_OVERLAP: *value = point[MQ_BACK_OVERLAP]; return status;
        default: break;
        }
        switch (vr) {
        case VR_PINION_SPEED: *value = pinion_speed(d); break;
        case VR_MESH_DISSIPATED_ENERGY: *value = d->state[GM_DISSIPATED]; break;
        case VR_MESH_POTENTIAL_ENERGY: *value = d->state[GM_POTENTIAL]; break;
        case VR_INPUT_WORK: *value = d->state[GM_INPUT_WORK]; break;
        case VR_OUTPUT_WORK: *value = d->state[GM_OUTPUT_WORK]; break;
        case VR_PINION_KINETIC_ENERGY: {
            double w = pinion_speed(d);
            *value = 0.5 * (GM_PINION_INERTIA + d->extra_pinion_inertia) * w * w;
            break;
        }
        case VR_MESH_DAMPING: *value = d->params[GM_DAMPING]; break;
        case VR_GEAR_TORQUE: *value = GM_BASE_RADIUS_GEAR * d->state[GM_FORCE]; break;
        case VR_DTE: *value = d->state[GM_DTE]; break;
        case VR_DTE_RATE: *value = d->state[GM_DTE_RATE]; break;
        case VR_MESH_FORCE: *value = d->state[GM_FORCE]; break;
        case VR_UNLOADED_TRANSMISSION_ERROR: *value = d->state[GM_UTE]; break;
        case VR_STATIC_TRANSMISSION_ERROR: *value = d->state[GM_STE]; break;
        default: *value = d->state[GM_STIFFNESS]; break;
        }
        return status;
    }
    default: return unknown(m, "a Real", vr);
    }
}

gm_status gm_get_integer(gm_model *m, unsigned int vr, int *value) {
    switch (vr) {
    case VR_HARMONICS: *value = m->d.harmonics; return GM_OK;
    case VR_STEPS_PER_CYCLE: *value = m->d.steps_per_cycle; return GM_OK;
    case VR_MASS_MODEL: *value = m->d.mass_model; return GM_OK;
    case VR_DAMPING_REFERENCE: *value = m->d.damping_reference; return GM_OK;
    case VR_CONTACT_STATE: {
        gm_status status = refresh_calculated(m);
        if (status != GM_OK) return status;
        *value = (int)m->d.state[GM_CONTACT];
        return GM_OK;
    }
    default: return unknown(m, "an Integer", vr);
    }
}

gm_status gm_get_boolean(gm_model *m, unsigned int vr, int *value) {
    switch (vr) {
    case VR_ETC_ENABLED: *value = m->d.etc_enabled; return GM_OK;
    case VR_UNLOADED_ERROR_ENABLED: *value = m->d.unloaded_error_enabled; return GM_OK;
    case VR_DAMPING_WHEN_APART: *value = m->d.damping_when_apart; return GM_OK;
    case VR_STATIC_START: *value = m->d.static_start; return GM_OK;
    default: return unknown(m, "a Boolean", vr);
    }
}

/* May a variable of this kind be set now? Logs and returns GM_ERROR when not. */
static gm_status settable(const gm_model *m, const char *name, int is_parameter) {
    if (m->d.phase == GM_TERMINATED) {
        gm_log(m, GM_ERROR, "%s cannot be set after terminate", name);
        return GM_ERROR;
    }
    if (is_parameter && m->d.phase == GM_STEPPING) {
        gm_log(m, GM_ERROR, "parameter %s is fixed after initialization; the value is kept", name);
        return GM_ERROR;
    }
    return GM_OK;
}

static gm_status not_settable(const gm_model *m, const char *name, const char *kind) {
    gm_log(m, GM_ERROR, "%s is %s and cannot be set", name, kind);
    return GM_ERROR;
}

#define GM_SET(field, name, is_parameter)                          \
    do {                                                           \
        gm_status status_ = settable(m, name, is_parameter);       \
        if (status_ != GM_OK) return status_;                      \
        m->d.field = value;                                        \
        return GM_OK;                                              \
    } while (0)

gm_status gm_set_real(gm_model *m, unsigned int vr, double value) {
    switch (vr) {
    case VR_PINION_TORQUE: GM_SET(pinion_torque, "pinion_torque", 0);
    case VR_GEAR_SPEED: GM_SET(gear_speed, "gear_speed", 0);
    case VR_DAMPING_RATIO: GM_SET(damping_ratio, "damping_ratio", 1);
    case VR_HALF_BACKLASH: GM_SET(half_backlash, "half_backlash", 1);
    case VR_INITIAL_DTE: GM_SET(initial_dte, "initial_dte", 1);
    case VR_INITIAL_DTE_RATE: GM_SET(initial_dte_rate, "initial_dte_rate", 1);
    case VR_INITIAL_MESH_PHASE: GM_SET(initial_mesh_phase, "initial_mesh_phase", 1);
    case VR_EXTRA_PINION_INERTIA: GM_SET(extra_pinion_inertia, "extra_pinion_inertia", 1);
    case VR_PINION_SPEED: return not_settable(m, "pinion_speed", "an output");
    case VR_MESH_DISSIPATED_ENERGY: return not_settable(m, "mesh_dissipated_energy", "an output");
    case VR_MESH_POTENTIAL_ENERGY: return not_settable(m, "mesh_potential_energy", "an output");
    case VR_INPUT_WORK: return not_settable(m, "input_work", "an output");
    case VR_OUTPUT_WORK: return not_settable(m, "output_work", "an output");
    case VR_PINION_KINETIC_ENERGY: return not_settable(m, "pinion_kinetic_energy", "an output");
    case VR_MESH_DAMPING: return not_settable(m, "mesh_damping", "an output");
    case VR_MESH_PHASE: return not_settable(m, "mesh_phase", "a state (Model Exchange sets it with setContinuousStates)");
    case VR_VELOCITY_STATE:
        return not_settable(m, "velocity_state", "a state (Model Exchange sets it with setContinuousStates)");
    case VR_DER_VELOCITY_STATE: return not_settable(m, "der(velocity_state)", "a derivative");
    case VR_DER_MESH_PHASE: return not_settable(m, "der(mesh_phase)", "a derivative");
    case VR_DER_MESH_DISSIPATED_ENERGY: return not_settable(m, "der(mesh_dissipated_energy)", "a derivative");
    case VR_DER_INPUT_WORK: return not_settable(m, "der(input_work)", "a derivative");
    case VR_DER_OUTPUT_WORK: return not_settable(m, "der(output_work)", "a derivative");
    case VR_DRIVE_FLANK_OVERLAP: return not_settable(m, "drive_flank_overlap", "an event indicator");
    case VR_BACK_FLANK_OVERLAP: return not_settable(m, "back_flank_overlap", "an event indicator");
    case VR_UNLOADED_TRANSMISSION_ERROR: return not_settable(m, "unloaded_transmission_error", "an output");
    case VR_STATIC_TRANSMISSION_ERROR: return not_settable(m, "static_transmission_error", "an output");
    case VR_PINION_INERTIA: return not_settable(m, "pinion_inertia", "a constant");
    case VR_GEAR_INERTIA: return not_settable(m, "gear_inertia", "a constant");
    case VR_GEAR_TORQUE: return not_settable(m, "gear_torque", "an output");
    case VR_DTE: return not_settable(m, "dte", "an output");
    case VR_DTE_RATE: return not_settable(m, "dte_rate", "an output");
    case VR_MESH_FORCE: return not_settable(m, "mesh_force", "an output");
    case VR_MESH_STIFFNESS: return not_settable(m, "mesh_stiffness", "an output");
    case VR_MESH_FREQUENCY: return not_settable(m, "mesh_frequency", "an output");
    case VR_EQUIVALENT_MASS: return not_settable(m, "equivalent_mass", "a constant");
    case VR_TORQUE_TABLE_MIN: return not_settable(m, "torque_table_min", "a constant");
    case VR_TORQUE_TABLE_MAX: return not_settable(m, "torque_table_max", "a constant");
#ifdef VR_TIME
    case VR_TIME: return not_settable(m, "time", "the independent variable");
#endif
    default: return unknown(m, "a Real", vr);
    }
}

gm_status gm_set_integer(gm_model *m, unsigned int vr, int value) {
    switch (vr) {
    case VR_HARMONICS: GM_SET(harmonics, "harmonics", 1);
    case VR_STEPS_PER_CYCLE: GM_SET(steps_per_cycle, "steps_per_cycle", 1);
    case VR_MASS_MODEL: GM_SET(mass_model, "mass_model", 1);
    case VR_DAMPING_REFERENCE: GM_SET(damping_reference, "damping_reference", 1);
    case VR_CONTACT_STATE: return not_settable(m, "contact_state", "an output");
    default: return unknown(m, "an Integer", vr);
    }
}

gm_status gm_set_boolean(gm_model *m, unsigned int vr, int value) {
    value = value != 0;
    switch (vr) {
    case VR_ETC_ENABLED: GM_SET(etc_enabled, "etc_enabled", 1);
    case VR_UNLOADED_ERROR_ENABLED: GM_SET(unloaded_error_enabled, "unloaded_error_enabled", 1);
    case VR_DAMPING_WHEN_APART: GM_SET(damping_when_apart, "damping_when_apart", 1);
    case VR_STATIC_START: GM_SET(static_start, "static_start", 1);
    default: return unknown(m, "a Boolean", vr);
    }
}

/* ------------------------------------------------------------------ FMU state serialisation */

static int is_flag(int value) { return value == 0 || value == 1; }

static int all_finite(const double *values, int n) {
    int j;
    for (j = 0; j < n; ++j) {
        if (!isfinite(values[j])) return 0;
    }
    return 1;
}

/* Write the first problem with a deserialised instance into message; returns 0 when it is one this
   FMU could have saved (the model's hook for gm_state.c). Every field is checked: the parameters and
   inputs as at initialisation (parameter_problem), the flags, the integrator state and parameters for
   finiteness and range, and, once the instance steps, the coefficients, mass, damping, load and
   sub-step limit against what the tables give at the saved torque, bit for bit (derived values that
   a state cannot change). */
int gm_data_problem(const gm_data *d, char *message, size_t size) {
    static const char *state_names[GM_STATE_SIZE] = {
        "time", "dte", "dte_rate", "mesh phase", "contact state", "mesh_stiffness", "mesh_force",
        "mesh_dissipated_energy", "input_work", "output_work", "mesh_potential_energy", "held gear_speed",
        "unloaded_transmission_error", "static_transmission_error"};
    static const char *param_names[GM_PARAM_SIZE] = {
        "integrated mass", "mesh_damping", "mesh load", "phase rate", "half backlash (kernel)",
        "damping-when-apart flag (kernel)", "sub-step limit", "line speed", "knot count", "knot rate", "phase period",
        "knot row", "knot weight", "knot epsilon flag"};
    const double *p = d->params;
    int j;
    if (!(d->phase >= GM_INSTANTIATED && d->phase <= GM_TERMINATED)) {
        snprintf(message, size, "instance phase must be 0..3 (got %d)", (int)d->phase);
        return 1;
    }
    if (d->phase >= GM_STEPPING) {
        if (parameter_problem(d, message, size)) return 1;
    } else {
        /* before initialisation a parameter may still be out of range (exitInitializationMode refuses
           it), but no field may be NaN or infinite */
        const double values[] = {d->pinion_torque, d->gear_speed, d->damping_ratio, d->half_backlash,
                                 d->initial_dte, d->initial_dte_rate, d->initial_mesh_phase, d->extra_pinion_inertia};
        static const char *names[] = {"pinion_torque", "gear_speed", "damping_ratio", "half_backlash", "initial_dte",
                                      "initial_dte_rate", "initial_mesh_phase", "extra_pinion_inertia"};
        for (j = 0; j < 8; ++j) {
            if (!isfinite(values[j])) {
                snprintf(message, size, "%s must be finite (got %g)", names[j], values[j]);
                return 1;
            }
        }
    }
    if (!(is_flag(d->model_exchange) && is_flag(d->event_mode) && (d->model_exchange || !d->event_mode))) {
        snprintf(message, size, "the interface flag and the event-mode flag must be 0 or 1, event mode only in Model "
                 "Exchange");
        return 1;
    }
    if (!(is_flag(d->etc_enabled) && is_flag(d->damping_when_apart) && is_flag(d->static_start) &&
          is_flag(d->warned_reverse) && is_flag(d->unloaded_error_enabled))) {
        snprintf(message, size, "etc_enabled, damping_when_apart, static_start, unloaded_error_enabled and the reversal "
                 "flag must be 0 or 1");
        return 1;
    }
    if (!(d->active_harmonics >= 1 && d->active_harmonics <= GM_TABLE_HARMONICS)) {
        snprintf(message, size, "active harmonics must be in [1, %d] (got %d)", GM_TABLE_HARMONICS, d->active_harmonics);
        return 1;
    }
    if (!(d->clamp >= -1 && d->clamp <= 1)) {
        snprintf(message, size, "table clamp flag must be -1, 0 or 1 (got %d)", d->clamp);
        return 1;
    }
    if (!isfinite(d->start_time)) {
        snprintf(message, size, "start time must be finite (got %g)", d->start_time);
        return 1;
    }
    if (!(isfinite(d->torque_rate) && isfinite(d->speed_rate) && isfinite(d->torque_accel) && isfinite(d->speed_accel))) {
        snprintf(message, size, "the input derivatives must be finite (got %g N.m/s, %g rad/s2, %g N.m/s2, %g rad/s3)",
                 d->torque_rate, d->speed_rate, d->torque_accel, d->speed_accel);
        return 1;
    }
    if (!(isfinite(d->output_torque) && isfinite(d->output_speed))) {
        snprintf(message, size, "the inputs of the outputs must be finite (got %g N.m, %g rad/s)", d->output_torque,
                 d->output_speed);
        return 1;
    }
    if (!isfinite(d->last_torque)) {
        snprintf(message, size, "torque of the coefficients must be finite (got %g)", d->last_torque);
        return 1;
    }
    if (!(isfinite(d->fn_step) && d->fn_step > 0.0)) {
        snprintf(message, size, "sub-step limit from f_n must be finite and > 0 s (got %g)", d->fn_step);
        return 1;
    }
    for (j = 0; j < GM_STATE_SIZE; ++j) {
        if (!isfinite(d->state[j])) {
            snprintf(message, size, "%s must be finite (got %g)", state_names[j], d->state[j]);
            return 1;
        }
    }
    for (j = 0; j < GM_PARAM_SIZE; ++j) {
        if (!isfinite(p[j])) {
            snprintf(message, size, "%s must be finite (got %g)", param_names[j], p[j]);
            return 1;
        }
    }
    if (!all_finite(d->coef, GM_COEF_SIZE)) {
        snprintf(message, size, "mesh stiffness coefficients must be finite");
        return 1;
    }
    if (!(d->state[GM_CONTACT] == -1.0 || d->state[GM_CONTACT] == 0.0 || d->state[GM_CONTACT] == 1.0)) {
        snprintf(message, size, "contact state must be -1, 0 or 1 (got %g)", d->state[GM_CONTACT]);
        return 1;
    }
    if (!d->model_exchange && !(d->state[GM_PHASE] >= 0.0 && d->state[GM_PHASE] <= GM_TWO_PI * GM_HUNTING_CYCLES)) {
        /* (a Model Exchange phase runs on; a step event takes whole periods off it) */
        snprintf(message, size, "mesh phase must be in [0, %g] rad (2 pi per mesh cycle, %d cycle(s)) (got %g)",
                 GM_TWO_PI * GM_HUNTING_CYCLES, GM_HUNTING_CYCLES, d->state[GM_PHASE]);
        return 1;
    }
    if (d->model_exchange && !(fabs(d->state[GM_PHASE]) <= GM_ME_PHASE_LIMIT)) {
        /* a Model Exchange phase runs on between step events, but not without bound (GM_ME_PHASE_LIMIT) */
        snprintf(message, size, "Model Exchange mesh phase must be in [-%.17g, %.17g] rad (got %g)", GM_ME_PHASE_LIMIT,
                 GM_ME_PHASE_LIMIT, d->state[GM_PHASE]);
        return 1;
    }
    if (!(p[GM_MASS] > 0.0)) {
        snprintf(message, size, "integrated mass must be > 0 kg (got %g)", p[GM_MASS]);
        return 1;
    }
    if (!(p[GM_MAX_STEP] >= 0.0)) { /* 0 until the first step sets it */
        snprintf(message, size, "sub-step limit must be >= 0 s (got %g)", p[GM_MAX_STEP]);
        return 1;
    }
    if (d->phase >= GM_STEPPING) {
        gm_data check = *d;
        int flag;
        if (d->active_harmonics != d->harmonics) {
            snprintf(message, size, "active harmonics (%d) must equal harmonics (%d) once initialised",
                     d->active_harmonics, d->harmonics);
            return 1;
        }
        flag = load_coefficients(&check, d->last_torque);
        if (memcmp(check.coef, d->coef, sizeof d->coef) != 0) {
            snprintf(message, size, "mesh stiffness coefficients differ from the table's at |T| = %g N.m",
                     fabs(d->last_torque));
            return 1;
        }
        for (j = 0; j < GM_PARAM_SIZE; ++j) {
            if (j == GM_MAX_STEP || j == GM_LINE_SPEED) continue; /* set by each step */
            if (j != GM_PHASE_RATE && memcmp(&check.params[j], &p[j], sizeof p[j]) != 0) {
                snprintf(message, size, "%s differs from the value the parameters give (%.17g, saved %.17g)",
                         param_names[j], check.params[j], p[j]);
                return 1;
            }
        }
        if (flag != d->clamp) {
            snprintf(message, size, "table clamp flag %d differs from the saved torque's (%d)", d->clamp, flag);
            return 1;
        }
        if (fn_limited_step(&check) != d->fn_step) {
            snprintf(message, size, "sub-step limit from f_n differs from the value the parameters give");
            return 1;
        }
    }
    if (d->phase >= GM_STEPPING && !d->model_exchange) {
        /* (in Model Exchange the contact state holds between events, whatever u does)
           u = q - epsilon decides the contact state (after the knot parameters are known to be the
           tables': mesh_at indexes the knots with them); on an edge (within the rounding of the
           conversion q = u + epsilon) the state entered is kept */
        double e, de, u;
        double k;
        mesh_at(d->coef, d->active_harmonics, p, knots_of(d), d->state[GM_PHASE], &k, &e, &de);
        u = d->state[GM_DTE] - e;
        if (!(d->state[GM_CONTACT] == (double)contact_state(u, d->half_backlash) ||
              fabs(fabs(u) - d->half_backlash) <= 1e-12 * (fabs(d->state[GM_DTE]) + fabs(e) + d->half_backlash))) {
            snprintf(message, size, "contact state %g does not fit dte - epsilon = %g m with half_backlash %g m",
                     d->state[GM_CONTACT], u, d->half_backlash);
            return 1;
        }
    }
    return 0;
}

#endif /* GM_KERNEL_LIBRARY */
