"""Per-tick cost of a Python controller (run by harness/benches/python_loop.rs): a trivial
`step` (returning a constant) in the harness's own loop, against a native controller that
returns the same constant (rust-ctrl's PD with all gains 0) in the same loop, and against a
pure-Python loop with the official mujoco package doing the same work (encoder, constant
controller, dead-zone, mj_step). The same class as `kind = "python"` in a scenario file, run
by the command line in its worker process (`gantry-suite run`), and by the Python API in
this process. The harness figures are per tick of the loop alone: two durations, the
difference divided by the difference in ticks (model compilation, the worker's start, result
arrays and such fixed costs cancel). Prints JSON; medians of 5 rounds."""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import gantry_ctrl as g

root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
model = os.path.join(root, "models", "gantry.xml")
tmp = tempfile.mkdtemp(prefix="gantry-bench-")


class Const:
    name = "Const"

    def step(self, t, x_d, v_d, a_d, x, v):
        return 0.0


def scenario(duration):
    path = os.path.join(tmp, f"const_{duration:g}.toml")
    with open(path, "w") as f:
        f.write(
            f'name = "const"\nmodel = {json.dumps(model)}\nduration = {duration}\nmetric_period = 1.0\n'
            '[[controllers]]\nkind = "pd"\nparams = { k_p = 0.0, k_d = 0.0, k_ff = 0.0 }\n'
        )
    return path


CONST_PY = os.path.join(tmp, "const_ctrl.py")
with open(CONST_PY, "w") as f:
    f.write("class Const:\n    def step(self, t, x_d, v_d, a_d, x, v):\n        return 0.0\n")


def kind_scenario(duration):
    """The same class (in a file of its own) as `kind = "python"`."""
    path = os.path.join(tmp, f"kind_{duration:g}.toml")
    with open(path, "w") as f:
        f.write(
            f'name = "const_py"\nmodel = {json.dumps(model)}\nduration = {duration}\nmetric_period = 1.0\n'
            f'[[controllers]]\nkind = "python"\nname = "Const"\npath = {json.dumps(CONST_PY)}\n'
            'class = "Const"\n'
        )
    return path


def cli_run(path):
    out = os.path.join(tmp, "cli_out")
    r = subprocess.run(
        [sys.executable, "-m", "gantry_ctrl.cli", "run", path, "--out", out, "--no-mcap"],
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        raise RuntimeError(r.stderr)


short, long_ = scenario(2.0), scenario(20.0)
kind_short, kind_long = kind_scenario(2.0), kind_scenario(20.0)
ticks = round(18.0 / 2e-4)


def per_tick(run, paths=None):
    def once(path):
        t0 = time.perf_counter()
        run(path)
        return time.perf_counter() - t0

    s, l = paths or (short, long_)
    return (once(l) - once(s)) / ticks


rounds = {"native": [], "python": [], "pure_python": [], "kind_in_process": [], "kind_worker": []}
for _ in range(5):
    rounds["native"].append(per_tick(lambda p: g.run_scenario(p)))
    rounds["python"].append(per_tick(lambda p: g.run_scenario(p, controller=Const())))
    rounds["kind_in_process"].append(per_tick(lambda p: g.run_scenario(p), (kind_short, kind_long)))
    rounds["kind_worker"].append(per_tick(cli_run, (kind_short, kind_long)))

    # The pure-Python loop: the same work with the official package, for 2 s.
    import mujoco

    m, substeps = g.load_model(model)
    d = mujoco.MjData(m)
    q = int(m.jnt_qposadr[m.joint("y").id])
    a = int(m.actuator("y_motor").id)
    dz = g.DeadZone.exp1()
    c = Const()
    traj = g.Trajectory.paper()
    res, ts, n = 0.5e-6, 2e-4, 10_000
    prev = None
    t0 = time.perf_counter()
    for k in range(n):
        t = k * ts
        x_d, v_d, a_d = traj.at(t)
        xq = round(d.qpos[q] / res) * res
        vq = 0.0 if prev is None else (xq - prev) / ts
        prev = xq
        d.ctrl[a] = dz.apply(c.step(t, x_d, v_d, a_d, xq, vq))
        for _ in range(substeps):
            mujoco.mj_step(m, d)
    rounds["pure_python"].append((time.perf_counter() - t0) / n)

print(json.dumps({k: statistics.median(v) for k, v in rounds.items()} | {"rounds": rounds}))
