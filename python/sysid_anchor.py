"""The anchor beside `gantry-suite fit`: MuJoCo's own system identification, `mujoco.sysid`
(from the PyPI wheel ``mujoco[sysid]==3.17.0``), on the very recordings the fit fitted, for
the parameters MuJoCo can express, as a MuJoCo user would run it.

    python python/sysid_anchor.py --model models/gantry.xml \
        --train train.csv --heldout heldout.csv --fit-json DIR/fit.json

A recording is a CSV with ``t``, the command ``v`` (V) and the encoder's position (m), as
``gantry-suite review LOG.mcap --plot /control.v,/measurement.position --csv F`` writes it.
The model is the gantry's MJCF with a position sensor on ``y`` added. Fitted: the ``y``
joint's damping and frictionloss and the ``y_motor``'s gear, in segments of ``--segment``
seconds (0.5), each started from the state estimated from the recording (a least-squares
cubic through +-3 ms of positions, as the fit does). Two variants: the command as it is
(MuJoCo has no dead-zone), and the paper's nominal dead-zone (36) applied to it first.
Each is scored like `fit`'s held-out figure: the held-out recording replayed in segments of
``--heldout-segment`` seconds (0.1, the fit file's) from the estimated states, the RMS (um)
against the encoder; and again with each segment's start fitted to it, the parameters held,
as the fit does it (`fit_starts`). It prints its fitted values, held-out RMS and wall time beside the
fit's (from ``--fit-json``), in one run, and writes them as JSON with ``--out``.
"""

import argparse
import json
import time

import mujoco
import mujoco.rollout as rollout
import numpy as np
from mujoco import sysid

NOMINAL_DEAD_ZONE = (0.9, 1.2, 1.0, -1.0)  # m_r, b_r, m_l, b_l: eq. (36)


def load(path):
    """(t, v, q) of a recording CSV (columns t, then the command, then the position)."""
    data = np.genfromtxt(path, delimiter=",", names=True)
    names = data.dtype.names
    t = data["t"]
    v = data[[n for n in names if n.endswith("v")][0]]
    q = data[[n for n in names if "position" in n or n in ("x", "q")][0]]
    return t, v, q


def state_at(q, i, w, ts):
    """Position and velocity at row i from a least-squares cubic over rows i +- w."""
    lo, hi = max(0, i - w), min(len(q), i + w + 1)
    tau = (np.arange(lo, hi) - i) / w
    c = np.polyfit(tau, q[lo:hi] - q[i], 3)
    return q[i] + c[3], c[2] / (w * ts)


def dead_zone(v, m_r, b_r, m_l, b_l):
    return np.where(v >= b_r, m_r * (v - b_r), np.where(v <= b_l, m_l * (v - b_l), 0.0))


def spec_of(model_xml):
    spec = mujoco.MjSpec.from_file(model_xml)
    spec.add_sensor(
        name="y_pos",
        type=mujoco.mjtSensor.mjSENS_JOINTPOS,
        objtype=mujoco.mjtObj.mjOBJ_JOINT,
        objname="y",
    )
    return spec


def segments(n, seg, w):
    return list(range(w, n - seg - 1, seg))


def initial(model, x, v):
    qpos = np.zeros(model.nq)
    qvel = np.zeros(model.nv)
    jy = model.joint("y")
    qpos[jy.qposadr[0]] = x
    qvel[jy.dofadr[0]] = v
    return sysid.create_initial_state(model, qpos, qvel)


def controls(model, v):
    u = np.zeros((len(v), model.nu))
    u[:, model.actuator("y_motor").id] = v
    return u


def params():
    p = sysid.ParameterDict()
    def damping(s, q):
        d = np.array(s.joint("y").damping, dtype=float).reshape(-1)
        d[0] = q.value[0]
        s.joint("y").damping = d

    p.add(sysid.Parameter("y.damping", nominal=16.0, min_value=8.0, max_value=30.0, modifier=damping))
    p.add(sysid.Parameter("y.frictionloss", nominal=4.6, min_value=2.0, max_value=8.0,
                          modifier=lambda s, q: setattr(s.joint("y"), "frictionloss", q.value[0])))

    def gear(s, q):
        g = s.actuator("y_motor").gear
        g[0] = q.value[0]
        s.actuator("y_motor").gear = g

    p.add(sysid.Parameter("y_motor.gear", nominal=31.0, min_value=15.0, max_value=60.0, modifier=gear))
    return p


def fit_variant(spec, train, seg_s, shape):
    t, v, q = train
    ts = t[1] - t[0]
    model = spec.compile()
    seg, w = int(round(seg_s / ts)), int(round(0.003 / ts))
    u = controls(model, shape(v))
    starts = segments(len(t), seg, w)
    names, states, ctrl_ts, sens_ts = [], [], [], []
    for j, s in enumerate(starts):
        x0, v0 = state_at(q, s, w, ts)
        names.append(f"segment_{j}")
        states.append(initial(model, x0, v0))
        tt = t[s:s + seg + 1] - t[s]
        ctrl_ts.append(sysid.TimeSeries(tt, u[s:s + seg + 1]))
        sens_ts.append(sysid.TimeSeries.from_names(tt, q[s:s + seg + 1].reshape(-1, 1), model))
    ms = sysid.ModelSequences("gantry_y", spec, names, states, ctrl_ts, sens_ts)
    residual_fn = sysid.build_residual_fn(models_sequences=[ms])
    p0 = params()
    t0 = time.perf_counter()
    opt, _ = sysid.optimize(initial_params=p0, residual_fn=residual_fn, optimizer="mujoco", verbose=False)
    wall = time.perf_counter() - t0
    return opt, wall, len(starts)


D_BOUND = (5e-6, 1e-3)  # m, m/s: the fit's largest start correction (solve.rs D_BOUND)
FD_STATE = (1e-7, 1e-5)  # m, m/s: its finite-difference steps (lm.rs FD_STATE)
GN_STARTS = 12  # damped Gauss-Newton iterations per segment (solve.rs GN_STARTS)


def fit_starts(model, x0, v0, ctrl, meas):
    """Each segment's start (x, v) corrected to fit that segment, the parameters held: the
    fit's own few damped Gauss-Newton iterations (lm.rs `nodes`), same bounds and steps, so
    that both plants' held-out figures with the starts fitted are made the same way."""
    data = mujoco.MjData(model)

    def sim(dx, dv):
        init = np.stack([initial(model, a, b) for a, b in zip(x0 + dx, v0 + dv)])
        return rollout.rollout(model, data, init, ctrl)[1][:, :, 0] - meas

    n = len(x0)
    d = np.zeros((n, 2))
    mu = np.full(n, 1e-3)
    for _ in range(GN_STARTS):
        r0 = sim(d[:, 0], d[:, 1])
        rx = (sim(d[:, 0] + FD_STATE[0], d[:, 1]) - r0) / FD_STATE[0]
        rv = (sim(d[:, 0], d[:, 1] + FD_STATE[1]) - r0) / FD_STATE[1]
        trial = d.copy()
        for j in range(n):
            L = np.stack([rx[j], rv[j]], axis=1)
            c = L.T @ L
            c[0, 0] *= 1.0 + mu[j]
            c[1, 1] *= 1.0 + mu[j]
            try:
                step = -np.linalg.solve(c, L.T @ r0[j])
            except np.linalg.LinAlgError:
                step = np.zeros(2)
            trial[j] = np.clip(d[j] + step, [-D_BOUND[0], -D_BOUND[1]], list(D_BOUND))
        r1 = sim(trial[:, 0], trial[:, 1])
        better = (r1 ** 2).sum(axis=1) < (r0 ** 2).sum(axis=1)
        d[better] = trial[better]
        mu = np.where(better, np.maximum(mu / 3.0, 1e-9), mu * 10.0)
    return sim(d[:, 0], d[:, 1])


def replay_rms(spec, opt, recording, seg_s, shape):
    """The held-out recording replayed in segments: RMS (um) from the estimated states, and
    with each segment's start fitted to it (`fit_starts`)."""
    s2 = spec.copy() if hasattr(spec, "copy") else spec
    for p in opt.values():
        p.apply_modifier(s2)
    model = s2.compile()
    t, v, q = recording
    ts = t[1] - t[0]
    seg, w = int(round(seg_s / ts)), int(round(0.003 / ts))
    u = controls(model, shape(v))
    starts = segments(len(t), seg, w)
    est = np.array([state_at(q, s, w, ts) for s in starts])
    ctrl = np.stack([u[s:s + seg] for s in starts])
    meas = np.stack([q[s + 1:s + seg + 1] for s in starts])
    init = np.stack([initial(model, a, b) for a, b in est])
    data = mujoco.MjData(model)
    _, sensor = rollout.rollout(model, data, init, ctrl)
    plain = float(np.sqrt(np.mean((sensor[:, :, 0] - meas) ** 2)) * 1e6)
    fitted = float(np.sqrt(np.mean(fit_starts(model, est[:, 0], est[:, 1], ctrl, meas) ** 2)) * 1e6)
    return plain, fitted


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", required=True)
    ap.add_argument("--train", required=True)
    ap.add_argument("--heldout", required=True)
    ap.add_argument("--fit-json", help="gantry-suite fit's fit.json, printed beside")
    ap.add_argument("--segment", type=float, default=0.5)
    ap.add_argument("--heldout-segment", type=float, default=0.1)
    ap.add_argument("--out", help="write the figures as JSON here")
    a = ap.parse_args()
    train, held = load(a.train), load(a.heldout)
    variants = [
        ("no dead-zone", lambda v: v),
        ("nominal dead-zone (36)", lambda v: dead_zone(v, *NOMINAL_DEAD_ZONE)),
    ]
    rows = []
    for name, shape in variants:
        spec = spec_of(a.model)
        opt, wall, n = fit_variant(spec, train, a.segment, shape)
        rms, rms_fitted = replay_rms(spec_of(a.model), opt, held, a.heldout_segment, shape)
        values = {k: float(p.value[0]) for k, p in opt.items()}
        rows.append({"variant": name, "segments": n, "wall_s": wall, "heldout_rms_um": rms,
                     "heldout_rms_starts_fitted_um": rms_fitted, "values": values})
        print(f"mujoco.sysid, {name}: {n} segments of {a.segment} s, {wall:.1f} s wall, "
              f"held-out RMS {rms:.3f} um ({rms_fitted:.3f} um with the starts fitted); "
              + ", ".join(f"{k} = {v:.4f}" for k, v in values.items()))
    best = min(rows, key=lambda r: r["heldout_rms_um"])
    out = {"sysid": rows, "best": best["variant"]}
    if a.fit_json:
        f = json.load(open(a.fit_json))
        validate = [r for r in f["recordings"] if r["role"] == "validate"][0]
        held_fit = validate["rms_after_um"]
        held_fit_starts = validate["rms_after_starts_fitted_um"]
        best_starts = min(rows, key=lambda r: r["heldout_rms_starts_fitted_um"])
        vals = {p["key"]: p["value"] for p in f["params"]}
        ratio = best["heldout_rms_um"] / held_fit
        ratio_starts = best_starts["heldout_rms_starts_fitted_um"] / held_fit_starts
        print(f"gantry-suite fit: {f['wall_s']:.1f} s wall, held-out RMS {held_fit:.3f} um "
              f"({held_fit_starts:.3f} um with the starts fitted); "
              f"damping = {vals.get('model.joint.y.damping', float('nan')):.4f}, "
              f"frictionloss = {vals.get('model.joint.y.frictionloss', float('nan')):.4f}, "
              f"mass = {vals.get('model.body.y_carriage.mass', float('nan')):.4f}")
        print(f"held out: fit {ratio:.1f}x closer than mujoco.sysid's best variant ({best['variant']}) "
              f"from the estimated states, {ratio_starts:.1f}x with the starts fitted "
              f"({best_starts['variant']}); wall time fit {f['wall_s']:.1f} s, "
              f"mujoco.sysid {best['wall_s']:.1f} s")
        out.update({"fit_wall_s": f["wall_s"], "fit_heldout_rms_um": held_fit, "ratio": ratio,
                    "fit_heldout_rms_starts_fitted_um": held_fit_starts,
                    "ratio_starts_fitted": ratio_starts})
    if a.out:
        with open(a.out, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
