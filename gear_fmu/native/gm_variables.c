/*
 * gm_variables.c - the gear-mesh FMU's variables by value reference (gear_fmu.export.variables):
 * reading them (outputs calculated before the first step, co-simulation's direct feedthrough, finite
 * values only) and setting them (causality, variability and the life cycle checked, each refusal
 * logged with its reason).
 */
#include "gm_internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

gm_status gm_unknown(const gm_model *m, const char *type, unsigned int vr) {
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
    case VR_TORQUE_TABLE_MIN: *value = gm_torque_grid()[0]; return GM_OK;
    case VR_TORQUE_TABLE_MAX: *value = gm_torque_grid()[GM_TORQUE_POINTS - 1]; return GM_OK;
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
    case VR_GEAR_ANGLE:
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
        gm_status status = gm_refresh_calculated(m);
        if (status != GM_OK) return status;
        if (d->model_exchange && d->phase == GM_STEPPING) { /* the host moved the states or the inputs */
            status = gm_me_refresh(m, point);
            if (status > GM_WARNING) return status;
        } else {
            if (d->phase == GM_STEPPING && (d->pinion_torque != d->output_torque || d->gear_speed != d->output_speed)) {
                status = gm_cs_feed_through(m); /* new inputs since the outputs were computed */
                if (status > GM_WARNING) return status;
            }
            if (vr == VR_DER_VELOCITY_STATE || vr == VR_DER_MESH_PHASE || vr == VR_DER_MESH_DISSIPATED_ENERGY ||
                vr == VR_DER_INPUT_WORK || vr == VR_DER_OUTPUT_WORK || vr == VR_DRIVE_FLANK_OVERLAP ||
                vr == VR_BACK_FLANK_OVERLAP) {
                /* co-simulation: at the state, with the torque and gear speed of its outputs */
                gm_me_evaluate(d, NULL, point, NULL);
            }
        }
        switch (vr) {
        case VR_MESH_PHASE: *value = d->state[GM_PHASE]; return status;
        case VR_GEAR_ANGLE: /* in Model Exchange from the phase state, which the host integrates */
            *value = d->model_exchange ? (d->state[GM_PHASE] + d->phase_offset) / GM_TEETH_GEAR : d->gear_angle;
            return status;
        case VR_VELOCITY_STATE: *value = gm_velocity_state(d); return status;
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
        case VR_PINION_SPEED: *value = gm_pinion_speed(d); break;
        case VR_MESH_DISSIPATED_ENERGY: *value = d->state[GM_DISSIPATED]; break;
        case VR_MESH_POTENTIAL_ENERGY: *value = d->state[GM_POTENTIAL]; break;
        case VR_INPUT_WORK: *value = d->state[GM_INPUT_WORK]; break;
        case VR_OUTPUT_WORK: *value = d->state[GM_OUTPUT_WORK]; break;
        case VR_PINION_KINETIC_ENERGY: {
            double w = gm_pinion_speed(d);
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
    default: return gm_unknown(m, "a Real", vr);
    }
}

gm_status gm_get_integer(gm_model *m, unsigned int vr, int *value) {
    switch (vr) {
    case VR_HARMONICS: *value = m->d.harmonics; return GM_OK;
    case VR_STEPS_PER_CYCLE: *value = m->d.steps_per_cycle; return GM_OK;
    case VR_MASS_MODEL: *value = m->d.mass_model; return GM_OK;
    case VR_DAMPING_REFERENCE: *value = m->d.damping_reference; return GM_OK;
    case VR_CONTACT_STATE: {
        gm_status status = gm_refresh_calculated(m);
        if (status != GM_OK) return status;
        *value = (int)m->d.state[GM_CONTACT];
        return GM_OK;
    }
    default: return gm_unknown(m, "an Integer", vr);
    }
}

gm_status gm_get_boolean(gm_model *m, unsigned int vr, int *value) {
    switch (vr) {
    case VR_ETC_ENABLED: *value = m->d.etc_enabled; return GM_OK;
    case VR_UNLOADED_ERROR_ENABLED: *value = m->d.unloaded_error_enabled; return GM_OK;
    case VR_DAMPING_WHEN_APART: *value = m->d.damping_when_apart; return GM_OK;
    case VR_STATIC_START: *value = m->d.static_start; return GM_OK;
    default: return gm_unknown(m, "a Boolean", vr);
    }
}

/* May a variable of this kind be set now? Logs and returns GM_ERROR when not. */
gm_status gm_settable(const gm_model *m, const char *name, int is_parameter) {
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
        gm_status status_ = gm_settable(m, name, is_parameter);       \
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
    case VR_GEAR_ANGLE: return not_settable(m, "gear_angle", "an output");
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
    default: return gm_unknown(m, "a Real", vr);
    }
}

gm_status gm_set_integer(gm_model *m, unsigned int vr, int value) {
    switch (vr) {
    case VR_HARMONICS: GM_SET(harmonics, "harmonics", 1);
    case VR_STEPS_PER_CYCLE: GM_SET(steps_per_cycle, "steps_per_cycle", 1);
    case VR_MASS_MODEL: GM_SET(mass_model, "mass_model", 1);
    case VR_DAMPING_REFERENCE: GM_SET(damping_reference, "damping_reference", 1);
    case VR_CONTACT_STATE: return not_settable(m, "contact_state", "an output");
    default: return gm_unknown(m, "an Integer", vr);
    }
}

gm_status gm_set_boolean(gm_model *m, unsigned int vr, int value) {
    value = value != 0;
    switch (vr) {
    case VR_ETC_ENABLED: GM_SET(etc_enabled, "etc_enabled", 1);
    case VR_UNLOADED_ERROR_ENABLED: GM_SET(unloaded_error_enabled, "unloaded_error_enabled", 1);
    case VR_DAMPING_WHEN_APART: GM_SET(damping_when_apart, "damping_when_apart", 1);
    case VR_STATIC_START: GM_SET(static_start, "static_start", 1);
    default: return gm_unknown(m, "a Boolean", vr);
    }
}

/* fmi2SetRealInputDerivatives (orders 1 and 2): they hold for the next communication step only
   (gm_step.c integrates them). */
gm_status gm_set_input_derivative(gm_model *m, unsigned int vr, int order, double value) {
    gm_status status = gm_settable(m, vr == VR_PINION_TORQUE ? "pinion_torque's derivative" : "an input derivative", 0);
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
