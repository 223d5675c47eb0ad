/*
 * gm_names.h - every function a model file shares with the other files of its FMU, under the FMU's
 * own name: MODEL_IDENTIFIER (config.h) prefixed, and hidden where the compiler knows visibility.
 *
 * An importer compiles a source FMU with its own flags, and may link several into one program or
 * load them into one process: without this, two pairs' FMUs would define the same gm_* functions
 * (multiple definitions when linked; the first one's tables for both when loaded RTLD_GLOBAL). Only
 * the FMI functions are the FMU's interface. gm_model.h includes this first; the kernel library
 * (kernel_abi.c, no MODEL_IDENTIFIER) keeps the plain names, which it does not export.
 */
#ifndef GM_NAMES_H
#define GM_NAMES_H

#ifdef MODEL_IDENTIFIER
#define GM_NAME_PASTE(prefix, name) prefix##_##name
#define GM_NAME_JOIN(prefix, name) GM_NAME_PASTE(prefix, name)
#define GM_LOCAL(name) GM_NAME_JOIN(MODEL_IDENTIFIER, name)

#define gm_completed_integrator_step GM_LOCAL(gm_completed_integrator_step)
#define gm_data_problem GM_LOCAL(gm_data_problem)
#define gm_directional_derivative GM_LOCAL(gm_directional_derivative)
#define gm_do_step GM_LOCAL(gm_do_step)
#define gm_enter_continuous_time_mode GM_LOCAL(gm_enter_continuous_time_mode)
#define gm_enter_event_mode GM_LOCAL(gm_enter_event_mode)
#define gm_enter_initialization GM_LOCAL(gm_enter_initialization)
#define gm_exit_initialization GM_LOCAL(gm_exit_initialization)
#define gm_get_boolean GM_LOCAL(gm_get_boolean)
#define gm_get_continuous_states GM_LOCAL(gm_get_continuous_states)
#define gm_get_derivatives GM_LOCAL(gm_get_derivatives)
#define gm_get_event_indicators GM_LOCAL(gm_get_event_indicators)
#define gm_get_integer GM_LOCAL(gm_get_integer)
#define gm_get_nominals GM_LOCAL(gm_get_nominals)
#define gm_get_real GM_LOCAL(gm_get_real)
#define gm_input_derivative_allowed GM_LOCAL(gm_input_derivative_allowed)
#define gm_instantiate GM_LOCAL(gm_instantiate)
#define gm_log GM_LOCAL(gm_log)
#define gm_me_allowed GM_LOCAL(gm_me_allowed)
#define gm_me_readable GM_LOCAL(gm_me_readable)
#define gm_reset GM_LOCAL(gm_reset)
#define gm_serialized_size GM_LOCAL(gm_serialized_size)
#define gm_set_boolean GM_LOCAL(gm_set_boolean)
#define gm_set_continuous_states GM_LOCAL(gm_set_continuous_states)
#define gm_set_input_derivative GM_LOCAL(gm_set_input_derivative)
#define gm_set_integer GM_LOCAL(gm_set_integer)
#define gm_set_real GM_LOCAL(gm_set_real)
#define gm_set_time GM_LOCAL(gm_set_time)
#define gm_state_deserialize GM_LOCAL(gm_state_deserialize)
#define gm_state_free GM_LOCAL(gm_state_free)
#define gm_state_restore GM_LOCAL(gm_state_restore)
#define gm_state_save GM_LOCAL(gm_state_save)
#define gm_state_serialize GM_LOCAL(gm_state_serialize)
#define gm_step_problem GM_LOCAL(gm_step_problem)
#define gm_terminate GM_LOCAL(gm_terminate)
#define gm_update_discrete_states GM_LOCAL(gm_update_discrete_states)
#define gm_use_model_exchange GM_LOCAL(gm_use_model_exchange)
/* the model files' own (gm_internal.h, gm_tables.h) */
#define gm_coefficient_table GM_LOCAL(gm_coefficient_table)
#define gm_cs_feed_through GM_LOCAL(gm_cs_feed_through)
#define gm_fn_limited_step GM_LOCAL(gm_fn_limited_step)
#define gm_fn_step_of GM_LOCAL(gm_fn_step_of)
#define gm_hunting_knots GM_LOCAL(gm_hunting_knots)
#define gm_initialize_state GM_LOCAL(gm_initialize_state)
#define gm_knots_of GM_LOCAL(gm_knots_of)
#define gm_load_coefficients GM_LOCAL(gm_load_coefficients)
#define gm_me_evaluate GM_LOCAL(gm_me_evaluate)
#define gm_me_refresh GM_LOCAL(gm_me_refresh)
#define gm_parameter_problem GM_LOCAL(gm_parameter_problem)
#define gm_pinion_speed GM_LOCAL(gm_pinion_speed)
#define gm_take_inputs GM_LOCAL(gm_take_inputs)
#define gm_hold_gear_speed GM_LOCAL(gm_hold_gear_speed)
#define gm_refresh_calculated GM_LOCAL(gm_refresh_calculated)
#define gm_select_harmonics GM_LOCAL(gm_select_harmonics)
#define gm_settable GM_LOCAL(gm_settable)
#define gm_sync_inputs GM_LOCAL(gm_sync_inputs)
#define gm_torque_coefficients GM_LOCAL(gm_torque_coefficients)
#define gm_torque_grid GM_LOCAL(gm_torque_grid)
#define gm_unknown GM_LOCAL(gm_unknown)
#define gm_velocity_state GM_LOCAL(gm_velocity_state)
/* the companions' */
#define cp_event GM_LOCAL(cp_event)
#define cp_get_states GM_LOCAL(cp_get_states)
#define cp_initialize GM_LOCAL(cp_initialize)
#define cp_output GM_LOCAL(cp_output)
#define cp_parameter_problem GM_LOCAL(cp_parameter_problem)
#define cp_rates GM_LOCAL(cp_rates)
#define cp_set_states GM_LOCAL(cp_set_states)
#define cp_step GM_LOCAL(cp_step)
#endif

/* Declarations between GM_HIDDEN_BEGIN and GM_HIDDEN_END are not exported from a shared library. */
#if defined(__GNUC__) || defined(__clang__)
#define GM_HIDDEN_BEGIN _Pragma("GCC visibility push(hidden)")
#define GM_HIDDEN_END _Pragma("GCC visibility pop")
#else
#define GM_HIDDEN_BEGIN
#define GM_HIDDEN_END
#endif

#endif
