"""The test FMU checked by an independent tool (run by .ci/run): fmpy validates
examples/fmu/pd.fmu, then simulates it alone with the very inputs the harness gave it in
examples/fmu/pd.toml (reference and measurement at every tick) and must reproduce the
commands the harness read from it. Prints JSON; exits 1 on a difference."""
import json
import os
import sys

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import gantry_ctrl as g

root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
fmu = os.path.join(root, "examples", "fmu", "pd.fmu")
problems = validate_fmu(fmu)
if problems:
    print(json.dumps({"ok": False, "problems": problems}))
    sys.exit(1)

scenario = os.path.join(root, "examples", "fmu", "pd.toml")
r = g.run_scenario(scenario, "PD-FMU")
tr = r["trace"]
ts = 2e-4
n = len(tr["t"])
signals = np.zeros(n, dtype=[("time", "<f8"), ("x_d", "<f8"), ("v_d", "<f8"), ("a_d", "<f8"), ("x", "<f8"), ("v", "<f8")])
signals["time"] = tr["t"]
for name, col in (("x_d", "x_d"), ("v_d", "v_d"), ("a_d", "a_d"), ("x", "x_measured"), ("v", "v_measured")):
    signals[name] = tr[col]
res = simulate_fmu(
    fmu,
    start_time=0.0,
    stop_time=(n - 1) * ts,
    step_size=ts,
    output_interval=ts,
    input=signals,
    output=["u"],
    start_values={"k_p": 1.0e4, "k_d": 200.0, "k_ff": 1.0, "e_n": 1.55},
)
u = res["u"]
harness = tr["v"]
# fmpy records a step's output at the step's end: its sample k+1 is the harness's tick k.
best = None
for shift in (0, 1):
    m = min(len(u) - shift, n)
    d = float(np.max(np.abs(u[shift : shift + m] - harness[:m])))
    if best is None or d < best[1]:
        best = (shift, d, m)
shift, diff, m = best
ok = diff <= 1e-9 and m >= n - 1
print(json.dumps({"ok": ok, "validation_problems": 0, "ticks_compared": m, "shift": shift, "max_abs_diff_V": diff}))
sys.exit(0 if ok else 1)
