/*
 * gm_kernel_terms.h - the integrator kernel's arithmetic (gear_fmu/runtime/kernel.py written in C,
 * operation for operation): the portable sine and cosine, the Fourier series of K_m and epsilon and
 * their recurrences over a sub-step, the RK4 sub-step, and the contact edges.
 *
 * Static functions on flat double arrays (the layouts of gearmesh.h), included by every file of the
 * model that needs them (gm_kernel.h includes this first) and by the kernel library (kernel_abi.c):
 * the same code, compiled with -ffp-contract=off, in each, so the same bits. The equation they
 * integrate is in gearmesh.c's head.
 */
#ifndef GM_KERNEL_TERMS_H
#define GM_KERNEL_TERMS_H

#include <math.h>

#include "gearmesh.h"

/* A kernel function a file of the model may not call: no unused-function warning for it. */
#if defined(__GNUC__) || defined(__clang__)
#define GM_UNUSED __attribute__((unused))
#else
#define GM_UNUSED
#endif

#define GM_TWO_PI 6.283185307179586
#define GM_MAX_EVENTS_PER_STEP 16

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

static GM_UNUSED double kernel_sin(double x, double y) {
    const double s1 = -1.66666666666666324348e-01, s2 = 8.33333333332248946124e-03,
                 s3 = -1.98412698298579493134e-04, s4 = 2.75573137070700676789e-06,
                 s5 = -2.50507602534068634195e-08, s6 = 1.58969099521155010221e-10;
    double z = x * x;
    double w = z * z;
    double r = s2 + z * (s3 + z * s4) + z * w * (s5 + z * s6);
    double v = z * x;
    return x - ((z * (0.5 * y - v * r) - y) - v * s1);
}

static GM_UNUSED double kernel_cos(double x, double y) {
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
static GM_UNUSED void cos_sin(double x, double *c, double *s) {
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
static GM_UNUSED double harmonic_terms(const double *coef, int harmonics, double c1, double s1, double *terms) {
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
static GM_UNUSED double stiffness(const double *coef, int harmonics, double x) {
    double terms[GM_TABLE_HARMONICS], c, s;
    if (harmonics < 0 || harmonics > GM_TABLE_HARMONICS) return NAN;
    cos_sin(x, &c, &s);
    return harmonic_terms(coef, harmonics, c, s, terms);
}

/* epsilon''(x) [m/rad^2] at the phase whose cosine and sine are c1, s1, each harmonic's term
   -n^2 (e_n cos n x + f_n sin n x) stored in terms[n - 1] (kernel.py's _curvature_terms). */
static GM_UNUSED double curvature_terms(const double *coef, int harmonics, double c1, double s1, double *terms) {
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
static GM_UNUSED void unloaded(const double *coef, int harmonics, double c1, double s1, double *e, double *de) {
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
static GM_UNUSED void unloaded_error(const double *coef, int harmonics, double x, double *e, double *de) {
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
static GM_UNUSED void excitation(const double *coef, int harmonics, double x, double accel_scale, double *k, double *e) {
    double scratch[GM_TABLE_HARMONICS], c, s;
    cos_sin(x, &c, &s);
    *k = harmonic_terms(coef, harmonics, c, s, scratch);
    *e = curvature_terms(coef, harmonics, c, s, scratch) * accel_scale;
}

/* out[n - 1] = 2 cos(n delta) for n = 1..harmonics from cos delta = ch, sin delta = sh by angle
   addition: the coefficients of the terms' recurrence (kernel.py's _twice_cosines). */
static GM_UNUSED void twice_cosines(double ch, double sh, int harmonics, double *out) {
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
static GM_UNUSED void substep_terms(double constant, int harmonics, const double *twice_cos, double *start, double *mid,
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
static GM_UNUSED double anchor(const double *coef, int harmonics, double c, double s, double ch, double sh, double *start,
                     double *mid) {
    double k = harmonic_terms(coef, harmonics, c, s, start);
    harmonic_terms(coef, harmonics, c * ch - s * sh, s * ch + c * sh, mid);
    return k;
}

/* anchor for the curvature terms of epsilon; returns epsilon'' at c, s (kernel.py's _anchor_curvature). */
static GM_UNUSED double anchor_curvature(const double *coef, int harmonics, double c, double s, double ch, double sh,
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
static GM_UNUSED void rk4(double q, double v, double h, double k_start, double k_mid, double k_end, double e_start,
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
static GM_UNUSED double damping_of(int mode, const double *p) {
    if (mode != 0 || p[GM_DAMP_APART] > 0.0) return p[GM_DAMPING];
    return 0.0;
}

/* Contact state of a DTE q [m] with half backlash b [m]: 1 drive flank, 0 apart, -1 back flank. */
static GM_UNUSED int contact_state(double q, double b) {
    if (q > b) return 1;
    if (q < -b) return -1;
    return 0;
}

/* Contact state entered when leaving the edge q = level with velocity v. */
static GM_UNUSED int entered(double level, double v, double b) {
    if (b > 0.0) {
        if (level > 0.0) return v > 0.0 ? 1 : 0;
        return v < 0.0 ? -1 : 0;
    }
    if (v > 0.0) return 1;
    if (v < 0.0) return -1;
    return 0;
}

/* Time in (0, h) where the cubic Hermite interpolant of the step reaches level (60 bisections). */
static GM_UNUSED double crossing(double q0, double v0, double q1, double v1, double h, double level) {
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

#endif
