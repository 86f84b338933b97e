"""Checks of the Python API itself (run by tests/it/python_bindings.rs): the dead-zone and its
inverse, controllers from parameters and from a scenario, step/reset/breakdown, and errors
that name the bad parameter."""
import json
import math
import os
import sys

import gantry_ctrl as g

root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

dz = g.DeadZone.exp1()
for w in (-3.0, -0.2, 0.0, 0.4, 2.5):
    assert abs(dz.apply(dz.inverse(w, 0.0)) - w) < 1e-12, w
assert [round(p, 12) for p in dz.products(1.55)] == [1.395, 1.674, 1.55, -1.55]

c3 = g.controller("c3", k_s=150.0, ls={"tau_f": 0.02})
assert c3.name == "C3" and c3.theta_names == ["B", "A", "m_r", "m_r*b_r", "m_l", "m_l*b_l"]
x_d, v_d, a_d = g.Trajectory.paper().at(0.5)
v = c3.step(0.5, x_d, v_d, a_d, x_d + 1e-6, v_d)
b = c3.breakdown()
assert math.isclose(b["w_d"], b["w_da1"] + b["w_da2"] + b["w_ds"], rel_tol=1e-12)
assert b["v"] == v and set(b["theta"]) == set(c3.theta_names)
c3.reset()
assert c3.estimates() == []

for kind in ("c1", "c2", "c4", "c5", "pd"):
    c = g.controller(kind)
    c.step(0.0, 0.0, 0.0, 2.0, 0.0, 0.0)

try:
    g.controller("c3", lambda_=1.0)
    raise SystemExit("an unknown parameter must be an error")
except ValueError as e:
    assert "lambda_" in str(e), e
try:
    g.controller("c3", theta0=[0.8, 0.23, 2.6, 1.8, 1.8, -1.4])
    raise SystemExit("θ(0) outside Ω must be an error")
except ValueError as e:
    assert "theta0[m_r]" in str(e), e
try:
    g.controller("c9")
    raise SystemExit("an unknown kind must be an error")
except ValueError as e:
    assert "c9" in str(e), e

sc = g.Scenario(os.path.join(root, "scenarios", "exp1.toml"))
c4 = sc.controller("C4")
assert c4.theta_names == ["B", "A", "E", "f_N"]
sc.require_ideal_plant()
# Scenarios the official-mujoco helpers cannot run faithfully are refused there (not run as
# the ideal plant); the harness runs them.
for name, key in (("cross_yaw.toml", "mechanisms"), ("load_y_5kg.toml", "payloads"), ("cross_ideal.toml", "x_axis")):
    try:
        g.Scenario(os.path.join(root, "scenarios", name)).require_ideal_plant()
        raise SystemExit(f"{name} must be refused")
    except ValueError as e:
        assert key in str(e) and "harness" in str(e), e
# The namespace is what __all__ says, and no more of the module's imports.
assert set(g.__all__) <= set(dir(g)) and not {"json", "os", "tomllib"} & set(dir(g))
print(json.dumps({"ok": True}))
