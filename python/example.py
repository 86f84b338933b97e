"""C3 on the gantry with the official MuJoCo Python bindings, then a controller of your
own through the suite's harness.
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

# Your own controller, in Python, through the suite's harness (every scenario feature).


class MyPD:
    name = "MyPD"

    def step(self, t, x_d, v_d, a_d, x, v):
        return (a_d - 4e4 * (x - x_d) - 400.0 * (v - v_d)) / 1.55


r = g.run_scenario("scenarios/exp1.toml", controller=MyPD())
print(f"MyPD: ‖e‖₂ = {r['rms_um']:.3f} µm, ‖e‖∞ = {r['max_um']:.3f} µm over {len(r['trace']['t'])} ticks")
