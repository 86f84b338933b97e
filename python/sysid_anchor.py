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
``--heldout-segment`` seconds (0.1, the fit file's; the segments after its 10 ms pre-roll)
from the estimated states, the RMS (um)
against the encoder; again with each segment's start fitted to it, the parameters held,
as the fit does it (`fit_starts`); and from the start observed over the ``--observe``
seconds (0.05) before each segment (`observed`), a prediction from the recording before it,
the ratio the fit is measured by. It prints its fitted values, held-out RMS and wall time beside the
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


def simulate(model, x0, v0, ctrl, meas, d):
    """Each segment replayed from (x0, v0) + d: its residuals against ``meas`` (m)."""
    data = mujoco.MjData(model)
    init = np.stack([initial(model, a, b) for a, b in zip(x0 + d[:, 0], v0 + d[:, 1])])
    return rollout.rollout(model, data, init, ctrl)[1][:, :, 0] - meas


def fit_starts(model, x0, v0, ctrl, meas):
    """Each segment's start correction (x, v) that fits it, the parameters held: the fit's
    own few damped Gauss-Newton iterations (lm.rs `nodes`), same bounds and steps, so that
    both plants' held-out figures with the starts fitted or observed are made the same way."""
    n = len(x0)
    d = np.zeros((n, 2))
    mu = np.full(n, 1e-3)
    sim = lambda dd: simulate(model, x0, v0, ctrl, meas, dd)
    for _ in range(GN_STARTS):
        r0 = sim(d)
        rx = (sim(d + [FD_STATE[0], 0.0]) - r0) / FD_STATE[0]
        rv = (sim(d + [0.0, FD_STATE[1]]) - r0) / FD_STATE[1]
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
        better = (sim(trial) ** 2).sum(axis=1) < (r0 ** 2).sum(axis=1)
        d[better] = trial[better]
        mu = np.where(better, np.maximum(mu / 3.0, 1e-9), mu * 10.0)
    return d


def observed(model, q, u, starts, seg, w, window, ts):
    """Each segment replayed from its start observed over the ``w`` rows before it (score.rs
    `observed`): the start of that stretch fitted to the recording there (`fit_starts`),
    then the rollout run on through the segment; the segments' residuals (m)."""
    out = []
    pre = [s - max(0, s - w) for s in starts]
    for length in sorted(set(pre)):  # rollouts batch equal lengths
        group = [s for s, p in zip(starts, pre) if p == length]
        b = [s - length for s in group]
        est = np.array([state_at(q, i, window, ts) for i in b])
        ctrl = np.stack([u[i:i + length] for i in b])
        meas = np.stack([q[i + 1:i + length + 1] for i in b])
        d = fit_starts(model, est[:, 0], est[:, 1], ctrl, meas) if length > 0 else np.zeros((len(b), 2))
        ctrl = np.stack([u[i:s + seg] for i, s in zip(b, group)])
        meas = np.stack([q[i + 1:s + seg + 1] for i, s in zip(b, group)])
        r = simulate(model, est[:, 0], est[:, 1], ctrl, meas, d)[:, length:]
        out.extend(zip(group, r))
    return np.stack([r for _, r in sorted(out, key=lambda x: x[0])])


def replay_rms(spec, opt, recording, seg_s, observe_s, shape):
    """The held-out recording replayed in segments, as `fit` scores it (the segments after
    its 10 ms pre-roll): RMS (um) from the estimated states, with each segment's start
    fitted to it (`fit_starts`), and from the start observed before it (`observed`)."""
    s2 = spec.copy() if hasattr(spec, "copy") else spec
    for p in opt.values():
        p.apply_modifier(s2)
    model = s2.compile()
    t, v, q = recording
    ts = t[1] - t[0]
    seg, w, warm = int(round(seg_s / ts)), int(round(0.003 / ts)), int(round(0.01 / ts))
    u = controls(model, shape(v))
    starts = list(range(warm, len(t) - seg, seg))
    est = np.array([state_at(q, s, w, ts) for s in starts])
    ctrl = np.stack([u[s:s + seg] for s in starts])
    meas = np.stack([q[s + 1:s + seg + 1] for s in starts])
    rms = lambda r: float(np.sqrt(np.mean(r ** 2)) * 1e6)
    zero = np.zeros((len(starts), 2))
    plain = rms(simulate(model, est[:, 0], est[:, 1], ctrl, meas, zero))
    d = fit_starts(model, est[:, 0], est[:, 1], ctrl, meas)
    fitted = rms(simulate(model, est[:, 0], est[:, 1], ctrl, meas, d))
    obs = rms(observed(model, q, u, starts, seg, int(round(observe_s / ts)), w, ts))
    return plain, fitted, obs


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--model", required=True)
    ap.add_argument("--train", required=True)
    ap.add_argument("--heldout", required=True)
    ap.add_argument("--fit-json", help="gantry-suite fit's fit.json, printed beside")
    ap.add_argument("--segment", type=float, default=0.5)
    ap.add_argument("--heldout-segment", type=float, default=0.1)
    ap.add_argument("--observe", type=float, default=0.05,
                    help="s before a held-out segment its start is observed ([replay] observe)")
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
        rms, rms_fitted, rms_obs = replay_rms(spec_of(a.model), opt, held, a.heldout_segment, a.observe, shape)
        values = {k: float(p.value[0]) for k, p in opt.items()}
        rows.append({"variant": name, "segments": n, "wall_s": wall, "heldout_rms_um": rms,
                     "heldout_rms_starts_fitted_um": rms_fitted,
                     "heldout_rms_observed_um": rms_obs, "values": values})
        print(f"mujoco.sysid, {name}: {n} segments of {a.segment} s, {wall:.1f} s wall, "
              f"held-out RMS {rms:.3f} um ({rms_fitted:.3f} um with the starts fitted, "
              f"{rms_obs:.3f} um observed); "
              + ", ".join(f"{k} = {v:.4f}" for k, v in values.items()))
    best = min(rows, key=lambda r: r["heldout_rms_um"])
    out = {"sysid": rows, "best": best["variant"]}
    if a.fit_json:
        f = json.load(open(a.fit_json))
        validate = [r for r in f["recordings"] if r["role"] == "validate"][0]
        held_fit = validate["rms_after_um"]
        held_fit_starts = validate["rms_after_starts_fitted_um"]
        held_fit_obs = validate["rms_after_observed_um"]
        best_starts = min(rows, key=lambda r: r["heldout_rms_starts_fitted_um"])
        best_obs = min(rows, key=lambda r: r["heldout_rms_observed_um"])
        vals = {p["key"]: p["value"] for p in f["params"]}
        ratio = best["heldout_rms_um"] / held_fit
        ratio_starts = best_starts["heldout_rms_starts_fitted_um"] / held_fit_starts
        ratio_obs = best_obs["heldout_rms_observed_um"] / held_fit_obs
        print(f"gantry-suite fit: {f['wall_s']:.1f} s wall, held-out RMS {held_fit:.3f} um "
              f"({held_fit_starts:.3f} um with the starts fitted, {held_fit_obs:.3f} um observed); "
              f"damping = {vals.get('model.joint.y.damping', float('nan')):.4f}, "
              f"frictionloss = {vals.get('model.joint.y.frictionloss', float('nan')):.4f}, "
              f"mass = {vals.get('model.body.y_carriage.mass', float('nan')):.4f}")
        print(f"held out: fit {ratio_obs:.1f}x closer than mujoco.sysid's best variant "
              f"({best_obs['variant']}) from the states observed before each segment, "
              f"{ratio:.1f}x from the estimated states ({best['variant']}), "
              f"{ratio_starts:.1f}x with the starts fitted ({best_starts['variant']}); "
              f"wall time fit {f['wall_s']:.1f} s, mujoco.sysid {best['wall_s']:.1f} s")
        out.update({"fit_wall_s": f["wall_s"], "fit_heldout_rms_um": held_fit, "ratio": ratio,
                    "fit_heldout_rms_starts_fitted_um": held_fit_starts,
                    "ratio_starts_fitted": ratio_starts,
                    "fit_heldout_rms_observed_um": held_fit_obs, "ratio_observed": ratio_obs})
    if a.out:
        with open(a.out, "w") as fh:
            json.dump(out, fh, indent=2)


if __name__ == "__main__":
    main()
