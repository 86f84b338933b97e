/* A PD with acceleration feed-forward as an FMI 2.0 co-simulation FMU: the test FMU of the
 * gantry suite, built from this file by the suite's build script (build.rs) against the
 * standard FMI 2.0 headers (vendor/fmi-sys/fmi-standard2/headers) and zipped with
 * modelDescription.xml into examples/fmu/pd.fmu.
 *
 * The law (pd_law.h, shared with the FMI 3.0 twin ../pd3/pd3.c) is rust-ctrl's PD, computed
 * at each fmi2DoStep from the inputs set before it; the output u is the command. fail_at makes
 * fmi2DoStep return fmi2Error, nan_at makes the output NaN (see pd_law.h). The FMI 2.0
 * interface around it is fmi2_wrapper.h, shared with the suite's misbehaving test FMUs; this
 * FMU adds nothing to it.
 */
#define _DEFAULT_SOURCE /* strdup (POSIX) under -std=c99 */
#include "pd_law.h"

enum { N_ALL = N_VARS };
#define MODEL_NAME "pd"
#include "fmi2_wrapper.h"

/* The PD misbehaves only as pd_law.h's fail_at and nan_at say. */
static int misbehave(Pd *p, double t) {
    (void)p;
    (void)t;
    return 0;
}
