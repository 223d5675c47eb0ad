/*
 * coupling.c - the gear mesh as a compliant coupling between two shaft models
 * (gear_fmu/companions/coupling.py in C, operation for operation; that file derives the equations).
 *
 * Inputs are both shaft speeds and the torque the stiffness table is read at; outputs are the
 * torques the mesh puts on both shafts. The states are the DTE q and the gear angle theta_g:
 *
 *     q' = R_bp w_p - R_bg w_g,    theta_g' = w_g,    x = x_0 + z_g theta_g,
 *     F = K_m(x) N(q - epsilon(x)) + c (q' - z_g w_g epsilon'(x)),
 *
 * with the pair's tables (coupling_tables.h, generated per pair by gear_fmu.export.coupling_export)
 * blended linearly in |load_torque|, N the backlash function of half backlash b and
 * c = 2 zeta sqrt(m_e K0). A co-simulation step with the speeds held integrates q and theta_g
 * exactly; with input derivatives companion.c's RK4 of the rates, exact for them too (cubic at most).
 */
#include <math.h>
#include <stdio.h>

#include "companion.h"
#include "coupling_tables.h"

#define CT_TWO_PI 6.283185307179586
#define CT_COEF (4 * CT_HARMONICS + 2)

/* The mesh at the instance's states and inputs. */
typedef struct {
    double stiffness, epsilon, rate, force, phase;
    int contact;
} cp_mesh;

/* K0, K_n cos, K_n sin, e_0, e_n cos, e_n sin at |T|, linear between the table's torques and held
   beyond its ends (the mesh FMU's interpolation). */
static void blend(double torque, double *coef) {
    double t = fabs(torque), w;
    int i = 0, j;
    if (t <= CT_GRID[0]) {
        w = 0.0;
    } else if (t >= CT_GRID[CT_TORQUES - 1]) {
        i = CT_TORQUES - 2;
        w = 1.0;
    } else {
        while (i < CT_TORQUES - 2 && CT_GRID[i + 1] <= t) ++i;
        w = (t - CT_GRID[i]) / (CT_GRID[i + 1] - CT_GRID[i]);
    }
    for (j = 0; j < CT_COEF; ++j) coef[j] = (1.0 - w) * CT_ROWS[i][j] + w * CT_ROWS[i + 1][j];
}

static void mesh_now(const gm_data *d, cp_mesh *out) {
    const double *v = d->value;
    double coef[CT_COEF], x, k, e, de, u, elastic, c, rate;
    int n = (int)v[VR_HARMONICS], h = CT_HARMONICS, i;
    blend(v[VR_LOAD_TORQUE], coef);
    x = v[VR_INITIAL_MESH_PHASE] + CT_TEETH_GEAR * v[VR_GEAR_ANGLE];
    x = x - CT_TWO_PI * floor(x / CT_TWO_PI);
    k = coef[0];
    e = coef[2 * h + 1];
    de = 0.0;
    for (i = 1; i <= n; ++i) {
        double cn = cos(i * x), sn = sin(i * x);
        k += coef[i] * cn + coef[h + i] * sn;
        e += coef[2 * h + 1 + i] * cn + coef[3 * h + 1 + i] * sn;
        de += i * (coef[3 * h + 1 + i] * cn - coef[2 * h + 1 + i] * sn);
    }
    u = v[VR_DTE] - e;
    if (u > v[VR_HALF_BACKLASH]) {
        elastic = u - v[VR_HALF_BACKLASH];
        out->contact = 1;
    } else if (u < -v[VR_HALF_BACKLASH]) {
        elastic = u + v[VR_HALF_BACKLASH];
        out->contact = -1;
    } else {
        elastic = 0.0;
        out->contact = 0;
    }
    c = 2.0 * v[VR_DAMPING_RATIO] * sqrt(CT_EQUIVALENT_MASS * fmax(coef[0], 0.0));
    rate = CT_BASE_PINION * v[VR_PINION_SPEED] - CT_BASE_GEAR * v[VR_GEAR_SPEED];
    out->stiffness = k;
    out->epsilon = e;
    out->rate = rate;
    out->force = k * elastic + c * (rate - de * (CT_TEETH_GEAR * v[VR_GEAR_SPEED]));
    out->phase = x;
}

void cp_initialize(gm_data *d) {
    cp_mesh mesh;
    double load = d->value[VR_LOAD_TORQUE] / CT_BASE_PINION;
    d->value[VR_GEAR_ANGLE] = 0.0;
    d->value[VR_DTE] = 0.0;
    mesh_now(d, &mesh);
    d->value[VR_DTE] = load != 0.0 ? mesh.epsilon + (copysign(d->value[VR_HALF_BACKLASH], load) + load / mesh.stiffness)
                                   : mesh.epsilon;
}

int cp_parameter_problem(const gm_data *d, char *message, size_t size) {
    const double *v = d->value;
    if (!(isfinite(v[VR_DAMPING_RATIO]) && v[VR_DAMPING_RATIO] >= 0.0 && v[VR_DAMPING_RATIO] < 1.0)) {
        snprintf(message, size, "damping_ratio must be in [0, 1) (got %g)", v[VR_DAMPING_RATIO]);
    } else if (!(isfinite(v[VR_HALF_BACKLASH]) && v[VR_HALF_BACKLASH] >= 0.0 && v[VR_HALF_BACKLASH] <= CT_BACKLASH_MAX)) {
        snprintf(message, size, "half_backlash must be in [0, %g] m (got %g)", CT_BACKLASH_MAX, v[VR_HALF_BACKLASH]);
    } else if (!(v[VR_HARMONICS] >= 1.0 && v[VR_HARMONICS] <= CT_HARMONICS && v[VR_HARMONICS] == floor(v[VR_HARMONICS]))) {
        snprintf(message, size, "harmonics must be a whole number in [1, %d] (got %g)", CT_HARMONICS, v[VR_HARMONICS]);
    } else if (!isfinite(v[VR_INITIAL_MESH_PHASE])) {
        snprintf(message, size, "initial_mesh_phase must be finite (got %g rad)", v[VR_INITIAL_MESH_PHASE]);
    } else if (!isfinite(v[VR_LOAD_TORQUE])) {
        snprintf(message, size, "input load_torque must be finite at initialization (got %g N.m)", v[VR_LOAD_TORQUE]);
    } else {
        return 0;
    }
    return 1;
}

int cp_step(gm_data *d, double t, double h) {
    double *v = d->value;
    double dte = v[VR_DTE] + h * (CT_BASE_PINION * v[VR_PINION_SPEED] - CT_BASE_GEAR * v[VR_GEAR_SPEED]);
    double angle = v[VR_GEAR_ANGLE] + h * v[VR_GEAR_SPEED];
    (void)t;
    if (!(isfinite(dte) && isfinite(angle))) return -1;
    v[VR_DTE] = dte;
    v[VR_GEAR_ANGLE] = angle;
    return 0;
}

double cp_output(const gm_data *d, unsigned int vr) {
    cp_mesh mesh;
    if (vr == VR_DTE || vr == VR_GEAR_ANGLE) return d->value[vr];
    mesh_now(d, &mesh);
    switch (vr) {
    case VR_PINION_TORQUE: return -(CT_BASE_PINION * mesh.force);
    case VR_GEAR_TORQUE: return CT_BASE_GEAR * mesh.force;
    case VR_MESH_FORCE: return mesh.force;
    case VR_DTE_RATE: return mesh.rate;
    case VR_MESH_STIFFNESS: return mesh.stiffness;
    case VR_MESH_PHASE: return mesh.phase;
    case VR_CONTACT_STATE: return (double)mesh.contact;
    case VR_UNLOADED_TRANSMISSION_ERROR: return mesh.epsilon;
    default: return d->value[vr];
    }
}

/* ------------------------------------------------------------------ Model Exchange */
/* States q and theta_g, with the rates of the co-simulation step. */
void cp_get_states(const gm_data *d, double *x) {
    x[0] = d->value[VR_DTE];
    x[1] = d->value[VR_GEAR_ANGLE];
}

void cp_set_states(gm_data *d, const double *x) {
    d->value[VR_DTE] = x[0];
    d->value[VR_GEAR_ANGLE] = x[1];
}

void cp_rates(const gm_data *d, double t, double *dx) {
    (void)t;
    dx[0] = CT_BASE_PINION * d->value[VR_PINION_SPEED] - CT_BASE_GEAR * d->value[VR_GEAR_SPEED];
    dx[1] = d->value[VR_GEAR_SPEED];
}

double cp_event(gm_data *d, double t) {
    (void)d, (void)t;
    return NAN;
}
