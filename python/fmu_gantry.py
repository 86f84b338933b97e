"""The gantry as an FMU, driven from Python through fmpy: the example of the README and the
check .ci/run makes.

    cargo run --release -- export-fmu scenarios/exp1.toml --out gantry.fmu
    python python/fmu_gantry.py gantry.fmu scenarios/exp1.toml

1. fmpy's own validation of the FMU (``fmpy.validation.validate_fmu``: the model
   description against the schema and FMI 2.0's rules, the binary's functions).
2. A closed loop through fmpy's ``FMU2Slave``: each tick reads the encoder (``y.q``,
   ``y.qv``) and the true position (``y.x``), steps C3 of the Python module (the
   scenario's own C3, ``gantry_ctrl.Scenario(...).controller("C3")``), sets ``y.v`` and
   calls ``doStep``. Its ‖e‖₂ and ‖e‖∞ over the last period must equal the native
   harness's (``gantry_ctrl.run_scenario``) exactly.
3. Two instances in one process with different dead-zones (``dead_zone.*`` parameters),
   stepped alternately, each against the native run of the scenario with its dead-zone.
4. Bad calls are refused with fmi2Error and a message through the logger: an unknown
   value reference, a communication step that is not a whole number of physics steps, a
   doStep of the wrong size, and a divergence, reported with its time.

Prints one JSON object; exits 1 when a figure differs or a check fails.
"""
import json
import os
import re
import sys
import tempfile
import time
from ctypes import byref

import gantry_ctrl as g
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, addLoggerProxy, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
from fmpy.validation import validate_fmu

FMU, SCENARIO = sys.argv[1], sys.argv[2]
md = read_model_description(FMU)
vr = {v.name: v.valueReference for v in md.modelVariables}
unzipped = extract(FMU)
messages = []


def _log(_env, name, status, category, message):
    messages.append((name.decode(), status, category.decode(), message.decode()))


# A logger of our own (fmpy's proxy formats the FMU's printf-style message first).
callbacks = fmi2CallbackFunctions()
callbacks.logger = fmi2CallbackLoggerTYPE(_log)
callbacks.allocateMemory = defaultCallbacks.allocateMemory
callbacks.freeMemory = defaultCallbacks.freeMemory
addLoggerProxy(byref(callbacks))


def instance(name, params=None):
    """An instance initialised with ``params`` (name -> value) set in initialisation mode."""
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate(callbacks=callbacks)
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    for k, v in (params or {}).items():
        fmu.setReal([vr[k]], [v])
    fmu.exitInitializationMode()
    return fmu


class ClosedLoop:
    """C3 of the Python module closing the loop through one FMU instance."""

    def __init__(self, fmu, scenario):
        s = g.Scenario(scenario)
        self.fmu, self.ts = fmu, s.ts
        self.c3 = s.controller("C3")
        self.c3.reset()
        self.traj = s.trajectory
        self.k, self.e = 0, []
        self.read = [vr["y.q"], vr["y.qv"], vr["y.x"]]
        self.write = [vr["y.v"]]

    def tick(self):
        t = self.k * self.ts
        q, qv, x = self.fmu.getReal(self.read)
        x_d, v_d, a_d = self.traj.at(t)
        self.e.append(x - x_d)
        v = self.c3.step(t, x_d, v_d, a_d, q, qv)
        self.fmu.setReal(self.write, [v])
        self.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=self.ts)
        self.k += 1

    def figures(self, n):
        rms, mx = g.norms(self.e[-n:])
        return rms * 1e6, mx * 1e6


def with_dead_zone(path, dz, folder):
    """The scenario file with another dead-zone (and its model path made absolute)."""
    text = open(path).read()
    for k, v in dz.items():
        text = re.sub(rf"^{k} = .*$", f"{k} = {v!r}", text, count=1, flags=re.M)
    model = re.search(r'^model = "(.*)"', text, flags=re.M).group(1)
    if model != "default":
        text = text.replace(f'model = "{model}"', f'model = "{os.path.abspath(os.path.join(os.path.dirname(path), model))}"')
    out = os.path.join(folder, "other_dead_zone.toml")
    open(out, "w").write(text)
    return out


report, failures = {}, []

# 1. fmpy's validation.
problems = validate_fmu(FMU)
report["fmpy_validation_problems"] = problems
if problems:
    failures.append(f"fmpy.validate_fmu: {problems}")

s = g.Scenario(SCENARIO)
steps = round(s.duration / s.ts)
window = round(s.metric_period / s.ts)

# 2. C3 through FMU2Slave against the native harness.
native = g.run_scenario(SCENARIO, "C3")
fmu = instance("c3")
loop = ClosedLoop(fmu, SCENARIO)
t0 = time.perf_counter()
for _ in range(steps):
    loop.tick()
wall = time.perf_counter() - t0
fmu.terminate()
fmu.freeInstance()
ours = loop.figures(window)
report["closed_loop"] = {
    "fmu_um": ours,
    "native_um": [native["rms_um"], native["max_um"]],
    "difference_um": [ours[0] - native["rms_um"], ours[1] - native["max_um"]],
    "ticks": steps,
    "python_us_per_tick": wall / steps * 1e6,
}
if ours != (native["rms_um"], native["max_um"]):
    failures.append(f"closed loop {ours} != native {native['rms_um']}, {native['max_um']}")

# 3. Two instances, two dead-zones, stepped alternately.
other = {"m_r": 1.1, "b_r": 0.8, "m_l": 0.9, "b_l": -1.3}
with tempfile.TemporaryDirectory() as tmp:
    other_scenario = with_dead_zone(SCENARIO, other, tmp)
    native_b = g.run_scenario(other_scenario, "C3")
    a = instance("a")
    b = instance("b", {f"dead_zone.{k}": v for k, v in other.items()})
    la, lb = ClosedLoop(a, SCENARIO), ClosedLoop(b, other_scenario)
    for _ in range(steps):
        la.tick()
        lb.tick()
    for f in (a, b):
        f.terminate()
        f.freeInstance()
fa, fb = la.figures(window), lb.figures(window)
report["two_instances"] = {
    "a_dead_zone_36": {"fmu_um": fa, "native_um": [native["rms_um"], native["max_um"]]},
    "b_dead_zone": {"dead_zone": other, "fmu_um": fb, "native_um": [native_b["rms_um"], native_b["max_um"]]},
}
if fa != (native["rms_um"], native["max_um"]) or fb != (native_b["rms_um"], native_b["max_um"]):
    failures.append(f"two instances: a {fa}, b {fb}")

# 4. Refusals, each with its message through the logger.
refusals = {}


def refused(label, call):
    before = len(messages)
    try:
        call()
        failures.append(f"{label}: not refused")
    except Exception as e:  # fmpy raises FMICallException with the status
        said = [m[3] for m in messages[before:]]
        refusals[label] = {"exception": str(e), "logged": said}
        if not said:
            failures.append(f"{label}: refused without a message")


def bad_step_size():
    f = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bad-step")
    f.instantiate(callbacks=callbacks)
    f.setupExperiment(startTime=0.0)
    f.enterInitializationMode()
    f.setReal([vr["communication_step"]], [3e-4])
    try:
        f.exitInitializationMode()
    finally:
        f.freeInstance()


refused("communication_step 3e-4 at initialisation", bad_step_size)
f = instance("refusals")
refused("unknown value reference", lambda: f.getReal([9999]))
refused("doStep of 1.5 Ts", lambda: f.doStep(currentCommunicationPoint=0.0, communicationStepSize=1.5 * s.ts))
f.setReal([vr["y.v"]], [1e4])


def diverge():
    for k in range(100_000):
        f.doStep(currentCommunicationPoint=k * s.ts, communicationStepSize=s.ts)


refused("divergence", diverge)
f.freeInstance()
report["refusals"] = refusals
# A carriage thrown at 10 km/s leaves the travel first: the end of travel has its own message.
stopped = ("diverged", "end of its travel")
if not any(any(w in m for w in stopped) and "t = " in m for m in refusals.get("divergence", {}).get("logged", [])):
    failures.append("the divergence's message does not give its time")

report["failures"] = failures
print(json.dumps(report, indent=1))
sys.exit(1 if failures else 0)
