"""The gantry suite for Python: its harness, its controllers, and your own.

Run a scenario file through the suite's Rust harness (MuJoCo, every scenario feature: two
axes, payloads, mechanisms, hardware effects, noise, point-to-point moves, MCAP logs,
figures, summary.json), with its own controllers or with a Python object of yours::

    import gantry_ctrl as g

    class MyPD:
        def step(self, t, x_d, v_d, a_d, x, v):          # -> the command v (V)
            return (a_d - 1e4 * (x - x_d) - 200.0 * (v - v_d)) / 1.55
        def reset(self):                                  # optional: at the start of every run
            pass

    r = g.run_scenario("scenarios/exp1.toml", controller=MyPD())
    print(r["rms_um"], r["max_um"], r["trace"]["e"][-5:])  # numpy arrays over every tick
    result = g.check("my_spec.toml", controllers={"mine": MyPD()})   # kind = "mine" in its scenarios

The built-in controllers (rust-ctrl's C1-C5 and PD) are available by name (``controller``),
and the helpers ``load_model``, ``run_loop`` and ``install_callback`` drive a model of the
official ``mujoco`` package with them exactly as the native harness does.
"""
from __future__ import annotations

import json as _json
from typing import Any, Dict, Optional

try:  # The official package ships the MuJoCo library the harness links: load it first.
    import mujoco as _mujoco  # noqa: F401
except ImportError:  # pragma: no cover - the extension's own rpath then finds it
    _mujoco = None

from . import _native
from ._native import Controller, DeadZone, Encoder, Loop, Trajectory, norms, s_f

__all__ = [
    "Controller",
    "DeadZone",
    "Encoder",
    "Loop",
    "Trajectory",
    "norms",
    "s_f",
    "controller",
    "Scenario",
    "load_model",
    "run_loop",
    "install_callback",
    "run_scenario",
    "check",
    "sweep",
    "GantryWarning",
    "ModelWarning",
    "Assumption2Warning",
    "OmegaWarning",
    "GravityWarning",
    "Lemma2Warning",
    "SaturationWarning",
    "LearningWarning",
    "FitWarning",
    "RunWarning",
]


class GantryWarning(UserWarning):
    """A warning of the suite: what the command line prints on stderr as ``warning: ...``.
    ``run_scenario`` issues each under the category of its kind; catch them with
    ``warnings.catch_warnings()`` or filter them by category."""


class ModelWarning(GantryWarning):
    """The model: an actuator without a ctrlrange, a joint that couples, ..."""


class Assumption2Warning(GantryWarning):
    """A truth lies outside the set Ω its estimate is projected into (Assumption 2)."""


class OmegaWarning(GantryWarning):
    """The controller reports another Ω than the scenario's, or none."""


class GravityWarning(GantryWarning):
    """Gravity acts along the driven axis."""


class Lemma2Warning(GantryWarning):
    """Lemma 2's condition on the dead-zone threshold H does not hold."""


class SaturationWarning(GantryWarning):
    """An actuator limit clipped the command (the result's ``saturation`` says how often)."""


class LearningWarning(GantryWarning):
    """An estimator updated on too few ticks to learn."""


class FitWarning(GantryWarning):
    """A fit's result: parameters that cannot be told apart, an interval or a start correction on its bound, a model the steps stopped approaching."""


class RunWarning(GantryWarning):
    """A run that did not finish, which the command went on without (an ablation's row)."""


def controller(kind: str, name: Optional[str] = None, ts: float = 2e-4, dead_zone: Optional[DeadZone] = None, **params: Any) -> Controller:
    """A built-in controller of kind 'c1'…'c5' or 'pd'; keyword arguments override its
    defaults (Section IV's values; nested tables as dicts, e.g. ``ls={"tau_f": 0.02}``)."""
    import json

    return Controller(kind, json.dumps(params), name, ts, dead_zone)


class Scenario:
    """A scenario file as the harness reads it (defaults filled in, every key checked), for
    the official-``mujoco`` helpers below."""

    def __init__(self, path: str):
        info = _native.scenario_info(str(path))
        self.path = info["path"]
        self.name = info["name"]
        self.duration = info["duration"]
        self.metric_period = info["metric_period"]
        self.ts = info["ts"]
        self.substeps = info["substeps"]
        self.resolution = info["resolution"]
        self.model_path = info["model_path"]
        self.dead_zone = DeadZone(*info["dead_zone"])
        self.trajectory = info["trajectory"]
        self.controllers = info["controllers"]
        self.harness_only = info["harness_only"]

    def require_ideal_plant(self) -> None:
        """The official-``mujoco`` helpers run the file's plain model, no more: refuse the
        rest, which only ``run_scenario(path)`` (the harness) runs faithfully."""
        if self.harness_only:
            keys = ", ".join(self.harness_only)
            raise ValueError(
                f"{self.path}: {keys}: the official-mujoco helpers run the ideal plant only; "
                "run_scenario(path) without mode= runs this scenario through the harness"
            )

    def controller(self, name: str) -> Controller:
        """The scenario's controller of that display name, with its params."""
        for c in self.controllers:
            if c["name"] == name:
                return Controller(c["kind"], c["params_json"], name, self.ts, self.dead_zone)
        raise KeyError(f"{self.path}: no controller named {name!r}")


def load_model(path: str, ts: float = 2e-4, substeps: Optional[int] = None):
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


def _result(r: Dict[str, Any]) -> Dict[str, Any]:
    """A run from the harness, its trace's columns as numpy arrays."""
    import json

    import numpy as np

    r["trace"] = {k: np.frombuffer(v, dtype="<f8") for k, v in r["trace"].items()}
    if "cross_axis_json" in r:
        r["cross_axis"] = json.loads(r.pop("cross_axis_json"))
    return r


def run_scenario(
    path: str,
    controller: Any = None,
    *,
    controllers: Optional[Dict[str, Any]] = None,
    name: Optional[str] = None,
    out: Optional[str] = None,
    mcap: bool = False,
    substeps: Optional[int] = None,
    mode: Optional[str] = None,
):
    """Runs a scenario file through the suite's harness.

    ``controller`` is a Python object with ``step(t, x_d, v_d, a_d, x, v) -> float`` (and
    optionally ``reset()`` and ``estimates() -> dict``) to run in place of the scenario's
    controllers, under ``name`` (default: its ``name`` attribute, or "python"); or the name
    of one of the scenario's own controllers; or None, all of them. ``controllers`` maps
    kind names the scenario uses (``kind = "mine"``) to Python objects. ``out`` writes
    figures, report.html and summary.json there (and MCAP logs with ``mcap=True``).

    Returns the run as a dict (``rms_um``, ``max_um``, …, ``metrics``, ``final_estimates``
    and ``trace``: numpy arrays ``t``, ``x_d``, ``x``, ``x_measured``, ``e``, ``v``, ``w`` and
    the estimates), or, for several runs, a dict of them by controller name.

    With ``mode="loop"`` or ``"callback"`` it instead runs the named built-in controller
    with the official ``mujoco`` package (``run_loop`` / ``install_callback``), for the plain
    model of the file, as the cross-check with the native harness does.
    """
    if mode is not None:
        return _run_official(path, controller or "C3", mode, substeps)
    runs = _native.run_scenario(str(path), controller, controllers, name, None if out is None else str(out), mcap, substeps)
    results = [_result(r) for r in runs]
    return results[0] if len(results) == 1 else {r["controller"]: r for r in results}


def check(
    spec: str,
    controllers: Optional[Dict[str, Any]] = None,
    out: Optional[str] = None,
    baseline: Optional[str] = None,
    tolerance: float = 0.05,
) -> Dict[str, Any]:
    """Runs a validation spec; its scenarios name each Python controller of ``controllers``
    by its key (``kind = "mine"``). Returns ``{"pass": bool, "bars": [...], "text": str,
    "runs": [...], "changes": [...]}``; each bar has ``name``, ``scenario``, ``controller``,
    ``measured``, ``min``, ``max`` and ``pass``. ``out`` writes check.html, summary.json and
    junit.xml there, as ``gantry-suite check --out`` does. ``baseline`` (a previous results
    folder) compares every run's metrics with it, at ``tolerance`` (relative) where the spec
    sets none, as ``--baseline`` and ``--tolerance`` do: ``changes`` lists each comparison,
    a regression fails ``pass``, and ``out`` gets baseline.txt."""
    r = _native.check(
        str(spec),
        controllers,
        None if out is None else str(out),
        None if baseline is None else str(baseline),
        tolerance,
    )
    r["runs"] = [_result(x) for x in r["runs"]]
    return r


def sweep(
    file: str,
    controllers: Optional[Dict[str, Any]] = None,
    out: Optional[str] = None,
) -> Dict[str, Any]:
    """Runs a parameter sweep file, as ``gantry-suite sweep FILE`` does, its rows one after
    another in this process; its base scenario names each Python controller of
    ``controllers`` by its key (``kind = "mine"``), and ``kind = "python"`` entries work as
    on the command line (here, in this process). Returns ``{"metric": str, "params": [...],
    "rows": [...], "text": str, "files": [...]}``: each row has ``row``, ``controller``,
    ``params`` (the swept values by key), ``status`` (``"ok"`` or what stopped the run) and
    ``metrics``. ``out`` writes sweep.csv, sweep.json, sweep.html and the metric's plot there."""
    r = _native.sweep(str(file), controllers, None if out is None else str(out))
    table = _json.loads(r["json"])
    table["text"] = r["text"]
    table["files"] = r["files"]
    return table


def _run_official(path: str, controller_name: str, mode: str, substeps: Optional[int]) -> Dict[str, Any]:
    import mujoco

    sc = Scenario(path)
    sc.require_ideal_plant()
    n_sub = substeps if substeps is not None else sc.substeps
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
