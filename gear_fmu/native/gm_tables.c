/*
 * gm_tables.c - the only file that includes the build's tables.h (gear_fmu.export.native_export's
 * tables_header): the rest of the model reads the tables through gm_tables.h.
 */
#include "gm_tables.h"

#include "tables.h"

const double *gm_torque_grid(void) { return GM_TORQUE_GRID; }

const double (*gm_coefficient_table(int etc))[GM_COEF_SIZE] { return etc ? GM_TABLE_ETC : GM_TABLE_NO_ETC; }

const double *gm_hunting_knots(int etc) {
#if GM_HUNTING_KNOTS > 0
    return etc ? GM_KNOTS_ETC : GM_KNOTS_NO_ETC;
#else
    (void)etc;
    return 0;
#endif
}
