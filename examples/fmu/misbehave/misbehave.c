/* The suite's misbehaving test FMU (FMI 2.0 co-simulation): the PD of ../pd/pd.c, with
 * five more test parameters that make fmi2DoStep misbehave from a time on (s; -1 never), as a
 * vendor's native code might, for tests/it/contained.rs:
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
#include <sys/socket.h>
#include <unistd.h>

#include "pd_law.h"

enum { CRASH_AT = N_VARS, HANG_AT, ALLOC_AT, NET_AT, WRITE_AT, N_ALL };
#define MODEL_NAME "misbehave"
#include "fmi2_wrapper.h"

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
