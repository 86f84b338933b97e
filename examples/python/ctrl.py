"""A controller of one's own in Python, for the command line: `kind = "python"` in
scenario.toml names this file and the class; `params` are its keyword arguments.

    gantry-suite run examples/python/scenario.toml
    gantry-suite check examples/python/spec.toml

Each run gets a fresh instance; `step` is called once per control tick with the
reference and the encoder's position and velocity, and returns the command in volts."""


class PDFF:
    """PD with acceleration feed-forward on a nominal plant, rust-ctrl's PD written out:
    w_d = k_ff a_d - k_p e - k_d ė, v = w_d / e_n (its defaults too)."""

    def __init__(self, k_p=1.0e4, k_d=200.0, k_ff=1.0, e_n=1.55):
        self.k_p, self.k_d, self.k_ff, self.e_n = k_p, k_d, k_ff, e_n

    def reset(self):
        pass

    def step(self, t, x_d, v_d, a_d, x, v):
        e, edot = x - x_d, v - v_d
        w_d = self.k_ff * a_d - self.k_p * e - self.k_d * edot
        return w_d / self.e_n


class Misbehaves(PDFF):
    """PDFF that raises at t >= fail_at (s): a failed run the suite records and goes past."""

    def __init__(self, fail_at=0.5, **kw):
        super().__init__(**kw)
        self.fail_at = fail_at

    def step(self, t, x_d, v_d, a_d, x, v):
        if t >= self.fail_at:
            raise RuntimeError(f"the controller gave up at t = {t:.3f} s")
        return super().step(t, x_d, v_d, a_d, x, v)
