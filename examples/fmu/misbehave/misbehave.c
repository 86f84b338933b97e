/* The suite's misbehaving test FMU (FMI 2.0 co-simulation): the PD of ../pd/pd.c, with
 * five more test parameters that make fmi2DoStep misbehave from a time on (s; -1 never), as a
 * vendor's native code might, for tests/contained.rs:
 *   crash_at  dereferences NULL (SIGSEGV);
 *   hang_at   loops forever;
 *   alloc_at  allocates and touches 64 MB per step without bound (fails the step when
 *             malloc returns NULL);
 *   net_at    opens a TCP socket once (fails the step, saying so, if that is refused);
 *   write_at  writes /tmp/gantry-fmu-escape.txt once, outside every folder the suite gives
 *             it (fails the step, saying so, if that is refused).
 * Built by build.rs like pd.fmu, into examples/fmu/misbehave.fmu.
 */
#define _DEFAULT_SOURCE
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "fmi2Functions.h"
#include "pd_law.h"

enum { CRASH_AT = N_VARS, HANG_AT, ALLOC_AT, NET_AT, WRITE_AT, N_ALL };

typedef struct {
    fmi2Real r[N_ALL];
    fmi2CallbackFunctions cb;
    char *name; /* a copy: the importer's string lives only during fmi2Instantiate */
} Pd;

static void defaults(Pd *p) {
    pd_defaults(p->r);
    for (int i = N_VARS; i < N_ALL; i++) p->r[i] = -1.0;
}

static void say(Pd *p, fmi2Status status, const char *msg) {
    if (p->cb.logger) p->cb.logger(p->cb.componentEnvironment, p->name, status, "logStatusError", "%s", msg);
}

static int due(Pd *p, int which, double t) { return p->r[which] >= 0.0 && t >= p->r[which]; }

/* The misbehaviour due at t: 0 to go on, -1 to fail the step (its message said). */
static int misbehave(Pd *p, double t) {
    char msg[256];
    if (due(p, CRASH_AT, t)) {
        volatile int *null = NULL;
        *null = 1;
    }
    if (due(p, HANG_AT, t)) {
        volatile int spin = 1;
        while (spin) {}
    }
    if (due(p, ALLOC_AT, t)) {
        for (;;) {
            size_t n = (size_t)64 << 20;
            char *b = malloc(n);
            if (!b) { say(p, fmi2Error, "fmi2DoStep: malloc returned NULL"); return -1; }
            memset(b, 1, n);
        }
    }
    if (due(p, NET_AT, t)) {
        p->r[NET_AT] = -1.0;
        int s = socket(AF_INET, SOCK_STREAM, 0);
        if (s < 0) {
            snprintf(msg, sizeof msg, "fmi2DoStep: socket(AF_INET) refused: %s", strerror(errno));
            say(p, fmi2Error, msg);
            return -1;
        }
        close(s);
    }
    if (due(p, WRITE_AT, t)) {
        p->r[WRITE_AT] = -1.0;
        FILE *f = fopen("/tmp/gantry-fmu-escape.txt", "w");
        if (!f) {
            snprintf(msg, sizeof msg, "fmi2DoStep: writing /tmp/gantry-fmu-escape.txt refused: %s", strerror(errno));
            say(p, fmi2Error, msg);
            return -1;
        }
        fputs("written by the misbehave test FMU\n", f);
        fclose(f);
    }
    return 0;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi2OK;
}

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid, fmi2String resources,
                              const fmi2CallbackFunctions *cb, fmi2Boolean visible, fmi2Boolean logging) {
    (void)guid; (void)resources; (void)visible; (void)logging;
    if (type != fmi2CoSimulation) return NULL;
    Pd *p = calloc(1, sizeof(Pd));
    if (!p) return NULL;
    if (cb) p->cb = *cb;
    p->name = strdup(name ? name : "misbehave");
    defaults(p);
    return p;
}

void fmi2FreeInstance(fmi2Component c) {
    Pd *p = c;
    if (p) free(p->name);
    free(p);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tol_on, fmi2Real tol, fmi2Real start, fmi2Boolean stop_on, fmi2Real stop) {
    (void)c; (void)tol_on; (void)tol; (void)start; (void)stop_on; (void)stop;
    return fmi2OK;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { (void)c; return fmi2OK; }
fmi2Status fmi2Terminate(fmi2Component c) { (void)c; return fmi2OK; }

fmi2Status fmi2Reset(fmi2Component c) {
    defaults((Pd *)c);
    return fmi2OK;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Real value[]) {
    Pd *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_ALL) { say(p, fmi2Error, "fmi2GetReal: no such value reference"); return fmi2Error; }
        value[i] = p->r[vr[i]];
    }
    return fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Real value[]) {
    Pd *p = c;
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_ALL || vr[i] == U) { say(p, fmi2Error, "fmi2SetReal: not an input or parameter"); return fmi2Error; }
        p->r[vr[i]] = value[i];
    }
    return fmi2OK;
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean no_prior) {
    Pd *p = c;
    (void)h; (void)no_prior;
    if (misbehave(p, t) != 0) return fmi2Error;
    if (pd_step(p->r, t) != 0) { say(p, fmi2Error, "fmi2DoStep: failing on purpose (fail_at)"); return fmi2Error; }
    return fmi2OK;
}

/* The rest of the FMI 2.0 co-simulation interface: this FMU has no integers, booleans,
 * strings, states or derivatives. */
fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Boolean v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2String v[]) { (void)c; (void)vr; (void)v; return n ? fmi2Error : fmi2OK; }
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) { (void)c; (void)s; return fmi2Error; }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *n) { (void)c; (void)s; (void)n; return fmi2Error; }
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t n) { (void)c; (void)s; (void)b; (void)n; return fmi2Error; }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t n, fmi2FMUstate *s) { (void)c; (void)b; (void)n; (void)s; return fmi2Error; }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real dz[]) {
    (void)c; (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)dz;
    return fmi2Error;
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], const fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n, const fmi2Integer order[], fmi2Real v[]) {
    (void)c; (void)vr; (void)n; (void)order; (void)v;
    return fmi2Error;
}
fmi2Status fmi2CancelStep(fmi2Component c) { (void)c; return fmi2Error; }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *v) { (void)c; (void)s; (void)v; return fmi2Discard; }
