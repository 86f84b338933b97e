"""The harness driven from Python (run by tests/it/python_bindings.rs): a PD written in Python
gives exactly the figures of rust-ctrl's PD through the same harness, on Experiment I, a
two-axis scenario and a scenario with hardware effects; traces come back as numpy arrays;
estimates are checked against the model's truth by their names; a Python exception, a
non-float and a NaN from `step` stop the run with an error naming the step and the time,
and the run's log is finished, recording the exception's type; a spec checks Python
controllers by their keys, with their `name` as display name; check gates against a baseline
and writes check.html; warnings arrive as Python warnings of their kind; a missing file is a
FileNotFoundError; `kind = "python"` scenario entries run in process; `sweep` gives the
command line's table."""
import json
import math
import os
import sys
import tempfile
import warnings

import numpy as np

import gantry_ctrl as g

root = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
tmp = tempfile.mkdtemp(prefix="gantry-py-")
model = os.path.join(root, "models", "gantry.xml")


class PD:
    """rust-ctrl's PD (rust-ctrl/src/pd.rs), term by term in the same order."""

    name = "PyPD"

    def __init__(self, k_p=1e4, k_d=200.0, k_ff=1.0, e_n=1.55):
        self.k_p, self.k_d, self.k_ff, self.e_n = k_p, k_d, k_ff, e_n
        self.resets = 0

    def step(self, t, x_d, v_d, a_d, x, v):
        e = x - x_d
        edot = v - v_d
        w_d = self.k_ff * a_d - self.k_p * e - self.k_d * edot
        return w_d / self.e_n

    def reset(self):
        self.resets += 1


def scenario(name, text):
    path = os.path.join(tmp, name + ".toml")
    with open(path, "w") as f:
        f.write(text)
    return path


def with_pd(base, name, extra=""):
    """A repository scenario with its controllers replaced by the PD (kind "pd")."""
    with open(os.path.join(root, "scenarios", base)) as f:
        lines = f.read().split("\n")
    keep = []
    for line in lines:
        if line.startswith("[[controllers]]"):
            break
        keep.append(line)
    text = "\n".join(keep).replace('model = "../models/gantry.xml"', f"model = {json.dumps(model)}")
    text = text.replace(f'name = "{base[:-5]}"', f'name = "{name}"', 1)
    return scenario(name, text + extra + '\n[[controllers]]\nkind = "pd"\n')


effects = """
[effects]
delay = 1
noise_std = 0.1e-6
cogging = { amplitude = 2.0, pitch = 0.030, harmonics = [1.0, 0.3] }
f_u = { kind = "sine", constant = 0.0, amplitude = 0.05, omega = 3.141592653589793, phase = 0.0 }
"""
cases = [
    ("exp1", with_pd("exp1.toml", "py_exp1")),
    ("two-axis", with_pd("cross_ideal.toml", "py_cross")),
    ("effects", with_pd("exp1.toml", "py_effects", effects)),
]
compared = {}
for label, path in cases:
    py = PD()
    mine = g.run_scenario(path, controller=py)
    native = g.run_scenario(path)
    assert mine["controller"] == "PyPD" and native["controller"] == "PD", (mine["controller"], native["controller"])
    assert py.resets == 1, py.resets
    for k in ("rms_um", "max_um", "rms_measured_um", "max_measured_um"):
        assert mine[k] == native[k], (label, k, mine[k], native[k])
    for k, v in native["metrics"].items():
        assert mine["metrics"][k] == v, (label, k, mine["metrics"][k], v)
    for k in ("t", "x_d", "x", "x_measured", "e", "v", "w"):
        assert np.array_equal(mine["trace"][k], native["trace"][k]), (label, k)
    tr = mine["trace"]
    assert tr["t"].shape == (round(20.0 / 2e-4),) and tr["t"].dtype == np.float64
    assert np.array_equal(tr["e"], tr["x"] - tr["x_d"])
    if label == "two-axis":
        assert mine["cross_axis"] == native["cross_axis"], label
    compared[label] = {"scenario": path, **{k: mine[k] for k in ("rms_um", "max_um", "rms_measured_um", "max_measured_um")}}


class Estimating(PD):
    """A PD that reports a (constant) estimate named B: it is checked against the model."""

    def estimates(self):
        return {"B": 0.8, "gain": 42.0}


r = g.run_scenario(cases[0][1], controller=Estimating())
assert r["theta_names"] == ["B", "gain"] and r["final_estimates"] == [0.8, 42.0], r["final_estimates"]
assert math.isclose(r["true_theta"][0], 0.8, rel_tol=1e-12) and r["true_theta"][1] is None, r["true_theta"]
assert np.all(r["trace"]["gain"] == 42.0)


def stopped(ctrl, needle):
    """The run stops with a RuntimeError naming the step and time, caused by the controller's
    own error, and its log is finished with the error."""
    out = os.path.join(tmp, "out-" + needle.replace(" ", "_"))
    try:
        g.run_scenario(cases[0][1], controller=ctrl, out=out, mcap=True)
    except RuntimeError as e:
        text = str(e)
        assert "step 4999" in text and "t = 0.999800 s" in text, text
        assert needle in str(e.__cause__) + text, (needle, text, e.__cause__)
        log = os.path.join(out, "py_exp1_" + ctrl.name + ".mcap")
        assert os.path.isfile(log), os.listdir(out)
        assert not os.path.exists(os.path.join(out, "summary.json"))
        try:
            from mcap.reader import make_reader

            with open(log, "rb") as f:
                ends = [m for m in make_reader(f).iter_metadata() if m.name == "gantry-suite/run_end"]
            assert ends and ends[0].metadata["status"] == "error", ends
            if isinstance(ctrl, Raising):
                msg = str(ends[0].metadata)
                assert "ZeroDivisionError: the law divided by zero" in msg, msg
        except ImportError:
            pass
        return text
    raise SystemExit(f"{needle}: the run did not stop")


class Raising(PD):
    name = "Raising"

    def step(self, t, *args):
        if t >= 0.9998:
            raise ZeroDivisionError("the law divided by zero")
        return super().step(t, *args)


class Text(PD):
    name = "Text"

    def step(self, t, *args):
        return "fast" if t >= 0.9998 else super().step(t, *args)


class NotANumber(PD):
    name = "NaN"

    def step(self, t, *args):
        return float("nan") if t >= 0.9998 else super().step(t, *args)


text = stopped(Raising(), "divided by zero")
assert "ZeroDivisionError" in text and "Traceback" in text, text
stopped(Text(), "not a float")
stopped(NotANumber(), "not a finite number")

# A spec names the Python controllers by their keys.
scenario(
    "spec_scenario",
    f'name = "py_spec"\nmodel = {json.dumps(model)}\nduration = 4.0\nmetric_period = 2.0\n'
    '[[controllers]]\nkind = "mine"\nname = "Mine"\n[[controllers]]\nkind = "pd"\n',
)
spec = scenario(
    "spec",
    'name = "py"\n[[scenarios]]\nfile = "spec_scenario.toml"\n'
    '[[bars]]\nname = "Mine tracks like PD"\nscenario = "py_spec"\ncontroller = "Mine"\nmetric = "rms_ratio"\nover = "PD"\nmin = 0.999\nmax = 1.001\n'
    '[[bars]]\nname = "Mine under 1 µm"\nscenario = "py_spec"\ncontroller = "Mine"\nmetric = "rms_um"\nmax = 1.0\n',
)
res = g.check(spec, controllers={"mine": PD()}, out=os.path.join(tmp, "check"))
assert [b["pass"] for b in res["bars"]] == [True, False], res["text"]
assert res["pass"] is False and "Mine under 1 µm" in res["text"]
assert os.path.isfile(os.path.join(tmp, "check", "junit.xml"))
assert os.path.isfile(os.path.join(tmp, "check", "check.html"))

# A baseline gates a Python controller: the same PD passes against its own results, a halved
# gain fails, naming the metric.
base = os.path.join(tmp, "base")
g.check(spec, controllers={"mine": PD()}, out=base)
same = g.check(spec, controllers={"mine": PD()}, baseline=base, out=os.path.join(tmp, "same"))
assert all(c["pass"] for c in same["changes"]) and same["changes"], same["text"]
assert os.path.isfile(os.path.join(tmp, "same", "baseline.txt"))
halved = g.check(spec, controllers={"mine": PD(k_p=5e3)}, baseline=base)
assert halved["pass"] is False and not all(c["pass"] for c in halved["changes"]), halved["text"]
assert "rms_um" in halved["text"] and "Mine" in halved["text"], halved["text"]

# The object's `name` is its display name: a spec's bar names "PID", the kind is "pid-ff".
scenario(
    "named_scenario",
    f'name = "py_named"\nmodel = {json.dumps(model)}\nduration = 2.0\nmetric_period = 1.0\n'
    '[[controllers]]\nkind = "pid-ff"\n',
)
named = scenario(
    "named_spec",
    'name = "named"\n[[scenarios]]\nfile = "named_scenario.toml"\n'
    '[[bars]]\nname = "PID tracks"\nscenario = "py_named"\ncontroller = "PID"\nmetric = "rms_um"\nmax = 1000.0\n',
)


class Pid(PD):
    name = "PID"


res = g.check(named, controllers={"pid-ff": Pid()})
assert res["pass"] is True and res["runs"][0]["controller"] == "PID", res["text"]

# Warnings as Python warnings, a category per kind; the result says how often a limit clipped.
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    r = g.run_scenario(os.path.join(root, "scenarios", "outside_omega.toml"), controller="C3")
kinds = {type(w.message).__name__ for w in caught}
assert "Assumption2Warning" in kinds, kinds
assert all(issubclass(w.category, g.GantryWarning) for w in caught if "gantry" in w.category.__module__)
assert "saturation" in r and r["saturation"] is None, r.get("saturation")

# A missing file is a FileNotFoundError, naming it.
for call in (lambda: g.run_scenario(os.path.join(tmp, "nowhere.toml")), lambda: g.check(os.path.join(tmp, "nowhere.toml"))):
    try:
        call()
    except FileNotFoundError as e:
        assert "nowhere.toml" in str(e), e
    else:
        raise SystemExit("a missing file did not raise FileNotFoundError")

# `kind = "python"` in a scenario file runs here, in process: examples/python's PD is
# rust-ctrl's PD written out, tick for tick.
ex = os.path.join(root, "examples", "python")
r = g.run_scenario(os.path.join(ex, "scenario.toml"))
assert r["PD-Py"]["rms_um"] == r["PD"]["rms_um"] and r["PD-Py"]["kind"] == "python", r["PD-Py"]["rms_um"]
assert np.array_equal(r["PD-Py"]["trace"]["v"], r["PD"]["trace"]["v"])

# A sweep from Python: the command line's table, the same rows and figures; a controller
# object of the dict under its key, as check has it.
sw_out = os.path.join(tmp, "sweep")
table = g.sweep(os.path.join(ex, "sweep.toml"), out=sw_out)
assert [row["status"] for row in table["rows"]] == ["ok"] * 3, table["text"]
assert table["rows"][0]["metrics"]["rms_um"] == r["PD-Py"]["rms_um"]
assert os.path.exists(os.path.join(sw_out, "sweep.json")) and os.path.exists(os.path.join(sw_out, "sweep.html"))
own = scenario(
    "own_sweep_base",
    f'name = "own"\nmodel = {json.dumps(model)}\nduration = 2.0\nmetric_period = 1.0\n[[controllers]]\nkind = "mine"\n',
)
own_sweep = scenario(
    "own_sweep",
    'name = "own_sweep"\nbase = "own_sweep_base.toml"\nmetric = "rms_um"\n[grid]\n"duration" = [1.5, 2.0]\n',
)
t2 = g.sweep(own_sweep, controllers={"mine": PD()})
assert [row["controller"] for row in t2["rows"]] == ["PyPD", "PyPD"], t2["text"]
assert all(row["status"] == "ok" for row in t2["rows"]), t2["text"]
try:
    g.sweep(os.path.join(tmp, "nowhere.toml"))
except FileNotFoundError:
    pass
else:
    raise SystemExit("sweep of a missing file did not raise FileNotFoundError")

print(json.dumps({"ok": True, "compared": compared}))
