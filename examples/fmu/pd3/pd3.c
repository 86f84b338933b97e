/* The FMI 3.0 twin of ../pd/pd.c: the same PD with acceleration feed-forward (../pd/pd_law.h)
 * as an FMI 3.0 co-simulation FMU, built by the suite's build script (build.rs) against the
 * standard FMI 3.0 headers (vendor/fmi-sys/fmi-standard3/headers) and zipped with
 * modelDescription.xml into examples/fmu/pd3.fmu.
 *
 * It has no event mode, no clocks and no intermediate update: instantiated, its parameters set,
 * initialised, then one fmi3DoStep per control tick computes the output u from the inputs set
 * before it. Every other function of the standard is defined (importers such as fmpy look all of
 * them up) and refuses with fmi3Error when asked for something this FMU does not have.
 */
#include <stdlib.h>

char *strdup(const char *); /* POSIX; declared here for -std=c99 */

#include "fmi3Functions.h"
#include "pd_law.h"

typedef struct {
    fmi3Float64 r[N_VARS];
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    char *name;
} Pd;

static fmi3Status say(Pd *p, fmi3Status status, const char *msg) {
    if (p && p->log) p->log(p->env, status, "logStatusError", msg);
    return status;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance c, fmi3Boolean on, size_t n, const fmi3String cat[]) {
    (void)c; (void)on; (void)n; (void)cat;
    return fmi3OK;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                         fmi3Boolean logging, fmi3Boolean event_mode, fmi3Boolean early_return,
                                         const fmi3ValueReference required[], size_t n_required,
                                         fmi3InstanceEnvironment env, fmi3LogMessageCallback log,
                                         fmi3IntermediateUpdateCallback intermediate) {
    (void)token; (void)resources; (void)visible; (void)logging; (void)early_return; (void)required;
    (void)intermediate;
    if (event_mode || n_required) {
        if (log) log(env, fmi3Error, "logStatusError", "pd3 has no event mode and no intermediate update");
        return NULL;
    }
    Pd *p = calloc(1, sizeof(Pd));
    if (!p) return NULL;
    p->env = env;
    p->log = log;
    p->name = strdup(name ? name : "pd3");
    pd_defaults(p->r);
    return p;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String name, fmi3String token, fmi3String resources, fmi3Boolean visible,
                                          fmi3Boolean logging, fmi3InstanceEnvironment env, fmi3LogMessageCallback log) {
    (void)name; (void)token; (void)resources; (void)visible; (void)logging; (void)env; (void)log;
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String name, fmi3String token, fmi3String resources,
                                               fmi3Boolean visible, fmi3Boolean logging, fmi3InstanceEnvironment env,
                                               fmi3LogMessageCallback log, fmi3ClockUpdateCallback clock,
                                               fmi3LockPreemptionCallback lock, fmi3UnlockPreemptionCallback unlock) {
    (void)name; (void)token; (void)resources; (void)visible; (void)logging; (void)env; (void)log; (void)clock;
    (void)lock; (void)unlock;
    return NULL;
}

void fmi3FreeInstance(fmi3Instance c) {
    Pd *p = c;
    if (p) free(p->name);
    free(p);
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance c, fmi3Boolean tol_on, fmi3Float64 tol, fmi3Float64 start,
                                       fmi3Boolean stop_on, fmi3Float64 stop) {
    (void)c; (void)tol_on; (void)tol; (void)start; (void)stop_on; (void)stop;
    return fmi3OK;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance c) { (void)c; return fmi3OK; }
fmi3Status fmi3Terminate(fmi3Instance c) { (void)c; return fmi3OK; }

fmi3Status fmi3Reset(fmi3Instance c) {
    pd_defaults(((Pd *)c)->r);
    return fmi3OK;
}

fmi3Status fmi3GetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, fmi3Float64 v[], size_t nv) {
    Pd *p = c;
    if (nv != n) return say(p, fmi3Error, "fmi3GetFloat64: one value per value reference");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS) return say(p, fmi3Error, "fmi3GetFloat64: no such value reference");
        v[i] = p->r[vr[i]];
    }
    return fmi3OK;
}

fmi3Status fmi3SetFloat64(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const fmi3Float64 v[], size_t nv) {
    Pd *p = c;
    if (nv != n) return say(p, fmi3Error, "fmi3SetFloat64: one value per value reference");
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= N_VARS || vr[i] == U) return say(p, fmi3Error, "fmi3SetFloat64: not an input or parameter");
        p->r[vr[i]] = v[i];
    }
    return fmi3OK;
}

fmi3Status fmi3DoStep(fmi3Instance c, fmi3Float64 t, fmi3Float64 h, fmi3Boolean no_prior, fmi3Boolean *event_needed,
                      fmi3Boolean *terminate, fmi3Boolean *early_return, fmi3Float64 *last_time) {
    Pd *p = c;
    (void)no_prior;
    *event_needed = fmi3False;
    *terminate = fmi3False;
    *early_return = fmi3False;
    if (pd_step(p->r, t) != 0) {
        *last_time = t;
        return say(p, fmi3Error, "fmi3DoStep: failing on purpose (fail_at)");
    }
    *last_time = t + h;
    return fmi3OK;
}

fmi3Status fmi3EnterStepMode(fmi3Instance c) { (void)c; return fmi3OK; }

/* The rest of the FMI 3.0 interface: this FMU has one type of variable (Float64), no states,
 * no clocks, no event mode. Asked for nothing, these succeed; asked for something, they fail. */
#define NO_VALUES(FN, T)                                                                          \
    fmi3Status FN(fmi3Instance c, const fmi3ValueReference vr[], size_t n, T v[], size_t nv) {    \
        (void)vr; (void)v; (void)nv;                                                              \
        return n ? say(c, fmi3Error, #FN ": this FMU has no variables of that type") : fmi3OK;    \
    }
NO_VALUES(fmi3GetFloat32, fmi3Float32)
NO_VALUES(fmi3GetInt8, fmi3Int8)
NO_VALUES(fmi3GetUInt8, fmi3UInt8)
NO_VALUES(fmi3GetInt16, fmi3Int16)
NO_VALUES(fmi3GetUInt16, fmi3UInt16)
NO_VALUES(fmi3GetInt32, fmi3Int32)
NO_VALUES(fmi3GetUInt32, fmi3UInt32)
NO_VALUES(fmi3GetInt64, fmi3Int64)
NO_VALUES(fmi3GetUInt64, fmi3UInt64)
NO_VALUES(fmi3GetBoolean, fmi3Boolean)
NO_VALUES(fmi3GetString, fmi3String)
NO_VALUES(fmi3SetFloat32, const fmi3Float32)
NO_VALUES(fmi3SetInt8, const fmi3Int8)
NO_VALUES(fmi3SetUInt8, const fmi3UInt8)
NO_VALUES(fmi3SetInt16, const fmi3Int16)
NO_VALUES(fmi3SetUInt16, const fmi3UInt16)
NO_VALUES(fmi3SetInt32, const fmi3Int32)
NO_VALUES(fmi3SetUInt32, const fmi3UInt32)
NO_VALUES(fmi3SetInt64, const fmi3Int64)
NO_VALUES(fmi3SetUInt64, const fmi3UInt64)
NO_VALUES(fmi3SetBoolean, const fmi3Boolean)
NO_VALUES(fmi3SetString, const fmi3String)

fmi3Status fmi3GetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, size_t sizes[], fmi3Binary v[],
                         size_t nv) {
    (void)vr; (void)sizes; (void)v; (void)nv;
    return n ? say(c, fmi3Error, "fmi3GetBinary: this FMU has no binaries") : fmi3OK;
}
fmi3Status fmi3SetBinary(fmi3Instance c, const fmi3ValueReference vr[], size_t n, const size_t sizes[],
                         const fmi3Binary v[], size_t nv) {
    (void)vr; (void)sizes; (void)v; (void)nv;
    return n ? say(c, fmi3Error, "fmi3SetBinary: this FMU has no binaries") : fmi3OK;
}

#define NOT_HERE(FN, ...)                                          \
    fmi3Status FN(fmi3Instance c, __VA_ARGS__) {                   \
        return say(c, fmi3Error, #FN ": not supported by this FMU"); \
    }
NOT_HERE(fmi3GetClock, const fmi3ValueReference vr[], size_t n, fmi3Clock v[])
NOT_HERE(fmi3SetClock, const fmi3ValueReference vr[], size_t n, const fmi3Clock v[])
NOT_HERE(fmi3GetNumberOfVariableDependencies, fmi3ValueReference vr, size_t *n)
NOT_HERE(fmi3GetVariableDependencies, fmi3ValueReference dep, size_t ed[], fmi3ValueReference ind[], size_t ei[],
         fmi3DependencyKind k[], size_t n)
NOT_HERE(fmi3GetFMUState, fmi3FMUState *s)
NOT_HERE(fmi3SetFMUState, fmi3FMUState s)
NOT_HERE(fmi3FreeFMUState, fmi3FMUState *s)
NOT_HERE(fmi3SerializedFMUStateSize, fmi3FMUState s, size_t *n)
NOT_HERE(fmi3SerializeFMUState, fmi3FMUState s, fmi3Byte b[], size_t n)
NOT_HERE(fmi3DeserializeFMUState, const fmi3Byte b[], size_t n, fmi3FMUState *s)
NOT_HERE(fmi3GetDirectionalDerivative, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
         size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 sens[], size_t nsens)
NOT_HERE(fmi3GetAdjointDerivative, const fmi3ValueReference u[], size_t nu, const fmi3ValueReference k[],
         size_t nk, const fmi3Float64 seed[], size_t ns, fmi3Float64 sens[], size_t nsens)
NOT_HERE(fmi3GetIntervalDecimal, const fmi3ValueReference vr[], size_t n, fmi3Float64 iv[],
         fmi3IntervalQualifier q[])
NOT_HERE(fmi3GetIntervalFraction, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c_[], fmi3UInt64 r[],
         fmi3IntervalQualifier q[])
NOT_HERE(fmi3GetShiftDecimal, const fmi3ValueReference vr[], size_t n, fmi3Float64 s[])
NOT_HERE(fmi3GetShiftFraction, const fmi3ValueReference vr[], size_t n, fmi3UInt64 c_[], fmi3UInt64 r[])
NOT_HERE(fmi3SetIntervalDecimal, const fmi3ValueReference vr[], size_t n, const fmi3Float64 iv[])
NOT_HERE(fmi3SetIntervalFraction, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c_[],
         const fmi3UInt64 r[])
NOT_HERE(fmi3SetShiftDecimal, const fmi3ValueReference vr[], size_t n, const fmi3Float64 s[])
NOT_HERE(fmi3SetShiftFraction, const fmi3ValueReference vr[], size_t n, const fmi3UInt64 c_[], const fmi3UInt64 r[])
NOT_HERE(fmi3UpdateDiscreteStates, fmi3Boolean *a, fmi3Boolean *b, fmi3Boolean *c_, fmi3Boolean *d, fmi3Boolean *e,
         fmi3Float64 *f)
NOT_HERE(fmi3CompletedIntegratorStep, fmi3Boolean no_prior, fmi3Boolean *enter, fmi3Boolean *term)
NOT_HERE(fmi3SetTime, fmi3Float64 t)
NOT_HERE(fmi3SetContinuousStates, const fmi3Float64 x[], size_t n)
NOT_HERE(fmi3GetContinuousStateDerivatives, fmi3Float64 d[], size_t n)
NOT_HERE(fmi3GetEventIndicators, fmi3Float64 z[], size_t n)
NOT_HERE(fmi3GetContinuousStates, fmi3Float64 x[], size_t n)
NOT_HERE(fmi3GetNominalsOfContinuousStates, fmi3Float64 x[], size_t n)
NOT_HERE(fmi3GetNumberOfEventIndicators, size_t *n)
NOT_HERE(fmi3GetNumberOfContinuousStates, size_t *n)
NOT_HERE(fmi3GetOutputDerivatives, const fmi3ValueReference vr[], size_t n, const fmi3Int32 o[], fmi3Float64 v[],
         size_t nv)
NOT_HERE(fmi3ActivateModelPartition, fmi3ValueReference clock, fmi3Float64 t)

fmi3Status fmi3EnterEventMode(fmi3Instance c) { return say(c, fmi3Error, "fmi3EnterEventMode: no event mode"); }
fmi3Status fmi3EnterConfigurationMode(fmi3Instance c) { return say(c, fmi3Error, "fmi3EnterConfigurationMode: no structural parameters"); }
fmi3Status fmi3ExitConfigurationMode(fmi3Instance c) { return say(c, fmi3Error, "fmi3ExitConfigurationMode: no structural parameters"); }
fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance c) { return say(c, fmi3Error, "fmi3EvaluateDiscreteStates: no discrete states"); }
fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance c) { return say(c, fmi3Error, "fmi3EnterContinuousTimeMode: not model exchange"); }
