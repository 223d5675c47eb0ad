/*
 * gm_tables.h - the pair's tables, compiled into the FMU (gm_tables.c over the build's tables.h):
 * the |T| grid, the Fourier coefficient rows with and without extended tooth contact, and a
 * hunting-period FMU's knots. One file holds the data, so the binary has one copy of it.
 */
#ifndef GM_TABLES_H
#define GM_TABLES_H

#include "gearmesh.h"

GM_HIDDEN_BEGIN
/* The |T| grid [N m], GM_TORQUE_POINTS values, ascending. */
const double *gm_torque_grid(void);
/* The coefficient rows (gearmesh.h's coef layout at GM_TABLE_HARMONICS), one per grid torque:
   with extended tooth contact (etc != 0) or without. */
const double (*gm_coefficient_table(int etc))[GM_COEF_SIZE];
/* A hunting-period FMU's knots with (etc != 0) or without extended tooth contact (kernel.py's
   KNOT_VALUES layout, flat per torque row); NULL in a one-cycle FMU and in the kernel library,
   whose caller passes its own copy. */
const double *gm_hunting_knots(int etc);
GM_HIDDEN_END

#endif
