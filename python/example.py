"""Ten lines: C3 on the gantry with the official MuJoCo Python bindings.
Run from the repository root: python python/example.py"""
import mujoco
import gantry_ctrl as g

model, substeps = g.load_model("models/gantry.xml")              # timestep = Ts, autoreset off
data = mujoco.MjData(model)
c3 = g.controller("c3")                                            # Section IV's gains
loop = g.Loop(c3, g.DeadZone.exp1(), g.Trajectory.paper())         # encoder, dead-zone (36), trajectory (35)
g.run_loop(model, data, loop, steps=100_000, substeps=substeps)    # 20 s at 5 kHz
rms, peak = loop.norms(50_000)                                     # last period (10 s)
print(f"C3: ‖e‖₂ = {rms * 1e6:.3f} µm, ‖e‖∞ = {peak * 1e6:.3f} µm; θ̂ = {dict(zip(c3.theta_names, c3.estimates()))}")
