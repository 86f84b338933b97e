"""Experiment I's C3 through the Python bindings with the official mujoco==3.17.0 package,
in a stepping loop and as MuJoCo's control callback; prints JSON (one object per mode).
Used by tests/it/python_bindings.rs, which compares it with the native harness."""
import json
import os
import sys
import time

import gantry_ctrl as g

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
scenario = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "scenarios", "exp1.toml")
out = []
for mode in ("loop", "callback"):
    t0 = time.perf_counter()
    r = g.run_scenario(scenario, "C3", mode=mode)
    r["wall_s"] = time.perf_counter() - t0
    out.append(r)
print(json.dumps(out))
