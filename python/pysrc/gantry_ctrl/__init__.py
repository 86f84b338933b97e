"""The gantry suite's controllers for Python.

The controllers are rust-ctrl's (the paper's DIARC C3 with adaptive dead-zone inverse and
the comparison laws C1, C2, C4, C5, and a PD), compiled with pyo3. With the official
``mujoco`` package the helpers below drive a MuJoCo model exactly as the native harness
does: each control tick the encoder reads the true position (0.5 µm rounding,
backward-difference velocity), the controller steps, the simulated dead-zone maps its
output to the motor voltage, and MuJoCo steps ``substeps`` times.

    import gantry_ctrl as g
    run = g.run_scenario("scenarios/exp1.toml", "C3")     # official mujoco underneath
    print(run["rms_um"], run["max_um"], run["final_estimates"])
"""
from __future__ import annotations

import json
import os
import tomllib
from typing import Any

from ._native import Controller, DeadZone, Encoder, Loop, Trajectory, norms, s_f

__all__ = [
    "Controller", "DeadZone", "Encoder", "Loop", "Trajectory", "norms", "s_f",
    "controller", "Scenario", "load_model", "run_loop", "install_callback", "run_scenario",
]


def controller(kind: str, name: str | None = None, ts: float = 2e-4, dead_zone: DeadZone | None = None, **params: Any) -> Controller:
    """A controller of kind 'c1'…'c5' or 'pd'; keyword arguments override Section IV's
    parameters (nested tables as dicts, e.g. ``ls={"tau_f": 0.02}``)."""
    return Controller(kind, json.dumps(params), name, ts, dead_zone)


class Scenario:
    """A scenario file of the suite (the same TOML the native ``run`` takes)."""

    def __init__(self, path: str):
        self.path = os.path.abspath(path)
        with open(self.path, "rb") as f:
            self.data = tomllib.load(f)
        d = self.data
        self.name = d["name"]
        self.duration = float(d.get("duration", 20.0))
        self.metric_period = float(d.get("metric_period", 10.0))
        self.ts = float(d.get("control", {}).get("ts", 2e-4))
        phys = d.get("physics", {})
        self.substeps = phys.get("substeps")
        self.timestep = phys.get("timestep")
        sensor = d.get("sensor", {})
        if float(sensor.get("noise_std", 0.0)) != 0.0:
            raise ValueError(f"{path}: sensor.noise_std: the Python helpers run noise-free scenarios only")
        self.resolution = float(sensor.get("resolution", 0.5e-6))
        dz = d.get("dead_zone", {"m_r": 0.9, "b_r": 1.2, "m_l": 1.0, "b_l": -1.0})
        self.dead_zone = DeadZone(dz["m_r"], dz["b_r"], dz["m_l"], dz["b_l"])
        tr = d.get("trajectory")
        if tr is None:
            self.trajectory = Trajectory.paper()
        elif tr.get("kind") == "sinusoids":
            self.trajectory = Trajectory.sinusoids(tr["offset"], [(t["amplitude"], t["omega"], t["phase"]) for t in tr.get("terms", [])])
        else:
            raise ValueError(f"{path}: trajectory.kind = {tr.get('kind')!r}: the Python helpers take sinusoids")
        dist = d.get("disturbance", {})
        if float(dist.get("constant", 0.0)) != 0.0 or float(dist.get("amplitude", 0.0)) != 0.0:
            raise ValueError(f"{path}: disturbance: the Python helpers run f_u = 0 only")
        for key in ("payloads", "mechanisms", "effects", "x_axis"):
            if d.get(key):
                raise ValueError(f"{path}: {key}: model variants, hardware effects and two-axis runs are native only (cargo run --release -- run)")
        model = d.get("model", "default")
        here = os.path.dirname(self.path)
        self.model_path = os.path.join(here, "..", "models", "gantry.xml") if model == "default" else os.path.join(here, model)
        self.controllers = d["controllers"]

    def controller(self, name: str) -> Controller:
        """The scenario's controller of that display name, with its params."""
        for c in self.controllers:
            if c.get("name", c["kind"].upper() if c["kind"] != "pd" else "PD") == name:
                return Controller(c["kind"], json.dumps(c.get("params", {})), name, self.ts, self.dead_zone)
        raise KeyError(f"{self.path}: no controller named {name!r}")


def load_model(path: str, ts: float = 2e-4, substeps: int | None = None):
    """The MJCF model configured as the harness does: timestep = Ts/substeps (default: the
    model's own, which must divide Ts), MuJoCo's automatic reset disabled. Returns
    (model, substeps)."""
    import mujoco

    model = mujoco.MjModel.from_xml_path(path)
    if substeps is None:
        n = round(ts / model.opt.timestep)
        if n < 1 or abs(n * model.opt.timestep - ts) > 1e-9 * ts:
            raise ValueError(f"{path}: timestep {model.opt.timestep} does not divide Ts = {ts}")
        substeps = n
    model.opt.timestep = ts / substeps
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_AUTORESET)
    return model, substeps


_BAD = ("mjWARN_BADQPOS", "mjWARN_BADQVEL", "mjWARN_BADQACC", "mjWARN_BADCTRL")


def _check(mujoco, data, k):
    for w in _BAD:
        if data.warning[int(getattr(mujoco.mjtWarning, w))].number > 0:
            raise RuntimeError(f"simulation diverged at step {k} (t = {data.time:.6f} s): MuJoCo reported {w}")


def run_loop(model, data, loop: Loop, steps: int, substeps: int, joint: str = "y", actuator: str = "y_motor") -> None:
    """Drives the model with ``loop`` for ``steps`` control periods: a Python stepping loop."""
    import mujoco

    qadr = int(model.jnt_qposadr[model.joint(joint).id])
    act = int(model.actuator(actuator).id)
    qpos, ctrl, step = data.qpos, data.ctrl, mujoco.mj_step
    for k in range(steps):
        ctrl[act] = loop.tick(float(qpos[qadr]))
        for _ in range(substeps):
            step(model, data)
        _check(mujoco, data, k)


def install_callback(model, loop: Loop, substeps: int, joint: str = "y", actuator: str = "y_motor"):
    """Installs ``loop`` as MuJoCo's control callback (``mujoco.set_mjcb_control``): every
    ``substeps``-th physics step computes a new motor voltage from the state at its start.
    Step the model with ``mujoco.mj_step``; call the returned function to uninstall."""
    import mujoco

    qadr = int(model.jnt_qposadr[model.joint(joint).id])
    act = int(model.actuator(actuator).id)
    calls = [0]

    def callback(m, d):
        if calls[0] % substeps == 0:
            d.ctrl[act] = loop.tick(float(d.qpos[qadr]))
        calls[0] += 1

    mujoco.set_mjcb_control(callback)
    return lambda: mujoco.set_mjcb_control(None)


def run_scenario(path: str, controller_name: str = "C3", mode: str = "loop", substeps: int | None = None) -> dict:
    """Runs one controller of a scenario file with the official ``mujoco`` package and
    returns the paper's indexes over the last period and the final estimates."""
    import mujoco

    sc = Scenario(path)
    n_sub = substeps if substeps is not None else sc.substeps
    if n_sub is None and sc.timestep is not None:
        n_sub = round(sc.ts / sc.timestep)
    model, n_sub = load_model(sc.model_path, sc.ts, n_sub)
    data = mujoco.MjData(model)
    ctrl = sc.controller(controller_name)
    lp = Loop(ctrl, sc.dead_zone, sc.trajectory, sc.ts, sc.resolution)
    steps = round(sc.duration / sc.ts)
    if mode == "loop":
        run_loop(model, data, lp, steps, n_sub)
    elif mode == "callback":
        uninstall = install_callback(model, lp, n_sub)
        try:
            for k in range(steps * n_sub):
                mujoco.mj_step(model, data)
                if k % n_sub == n_sub - 1:
                    _check(mujoco, data, k // n_sub)
        finally:
            uninstall()
    else:
        raise ValueError(f"mode = {mode!r}: 'loop' or 'callback'")
    n_metric = min(round(sc.metric_period / sc.ts), steps)
    rms, mx = lp.norms(n_metric)
    mrms, mmx = lp.measured_norms(n_metric)
    return {
        "experiment": sc.name,
        "controller": ctrl.name,
        "mode": mode,
        "substeps": n_sub,
        "rms_um": rms * 1e6,
        "max_um": mx * 1e6,
        "rms_measured_um": mrms * 1e6,
        "max_measured_um": mmx * 1e6,
        "theta_names": ctrl.theta_names,
        "final_estimates": ctrl.estimates(),
        "mujoco_version": mujoco.__version__,
    }
