"""The test FMUs checked by an independent tool (run by .ci/run): fmpy validates
examples/fmu/pd.fmu (FMI 2.0) and examples/fmu/pd3.fmu (FMI 3.0), then simulates each alone
with the very inputs the harness gave it in examples/fmu/pd.toml (reference and measurement
at every tick) and must reproduce the commands the harness read from it. Prints JSON; exits 1
on a difference."""
import json
import os
import sys

import numpy as np
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import gantry_ctrl as g

root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
scenario = os.path.join(root, "examples", "fmu", "pd.toml")
ts = 2e-4
results = []
for name, file in (("PD-FMU", "pd.fmu"), ("PD-FMU3", "pd3.fmu")):
    fmu = os.path.join(root, "examples", "fmu", file)
    problems = validate_fmu(fmu)
    if problems:
        print(json.dumps({"fmu": file, "ok": False, "problems": problems}))
        sys.exit(1)
    r = g.run_scenario(scenario, name)
    tr = r["trace"]
    n = len(tr["t"])
    signals = np.zeros(n, dtype=[("time", "<f8"), ("x_d", "<f8"), ("v_d", "<f8"), ("a_d", "<f8"), ("x", "<f8"), ("v", "<f8")])
    signals["time"] = tr["t"]
    for col_fmu, col in (("x_d", "x_d"), ("v_d", "v_d"), ("a_d", "a_d"), ("x", "x_measured"), ("v", "v_measured")):
        signals[col_fmu] = tr[col]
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
    results.append({"fmu": file, "ok": ok, "validation_problems": 0, "ticks_compared": m, "shift": shift, "max_abs_diff_V": diff})
print(json.dumps(results))
sys.exit(0 if all(r["ok"] for r in results) else 1)
