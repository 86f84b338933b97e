//! Python bindings of rust-ctrl: every controller, the dead-zone and its inverse, the
//! reference trajectory, the encoder, and a `Loop` that does one control tick's arithmetic
//! (measure, control, dead-zone) in Rust, so that a Python loop around the official
//! `mujoco` bindings computes exactly what the native harness computes.
//!
//! Controllers come from rust-ctrl's registry, the one the harness uses: parameters come in
//! as JSON text (the Python wrapper `gantry_ctrl` turns keyword arguments or a scenario's
//! `params` table into it), become the table a scenario file's `params` is, and are overlaid
//! on the kind's defaults by the same code. The `Loop` is rust-ctrl's tick core, the
//! harness's own; the norms are rust-ctrl's too.
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rust_ctrl::interface::{Breakdown, Input, Measurement, Reference};
use rust_ctrl::reference::{Sine, Sinusoids, Trajectory as RTrajectory};
use rust_ctrl::registry::{BuildArgs, BuildError, Registry};
use rust_ctrl::sensor::{Encoder as REncoder, Sensor};
use rust_ctrl::tick::TickCore;
use rust_ctrl::{Controller as RController, DeadZone as RDeadZone, Norms};

mod cli;
mod kind;
mod object;
mod suite;

fn err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A dead-zone (2), volts, E not folded in.
#[pyclass(module = "gantry_ctrl._native")]
#[derive(Clone)]
struct DeadZone(RDeadZone);

#[pymethods]
impl DeadZone {
    #[new]
    fn new(m_r: f64, b_r: f64, m_l: f64, b_l: f64) -> PyResult<Self> {
        RDeadZone::new(m_r, b_r, m_l, b_l).map(Self).map_err(err)
    }
    /// Eq. (36).
    #[staticmethod]
    fn exp1() -> Self {
        Self(RDeadZone::EXP1)
    }
    /// Eq. (39) without E.
    #[staticmethod]
    fn exp2() -> Self {
        Self(RDeadZone::EXP2)
    }
    /// w = D(v), eq. (2).
    fn apply(&self, v: f64) -> f64 {
        self.0.apply(v)
    }
    /// v = D_I(w_d), eqs. (4)-(6); `v_prev` decides the tie at w_d = 0.
    #[pyo3(signature = (w_d, v_prev = 0.0))]
    fn inverse(&self, w_d: f64, v_prev: f64) -> f64 {
        self.0.inverse(w_d, v_prev)
    }
    /// [m_r, m_r*b_r, m_l, m_l*b_l] with the slopes multiplied by `gain` (E).
    #[pyo3(signature = (gain = 1.0))]
    fn products(&self, gain: f64) -> [f64; 4] {
        self.0.scaled(gain).products()
    }
    fn __repr__(&self) -> String {
        format!(
            "DeadZone(m_r={}, b_r={}, m_l={}, b_l={})",
            self.0.m_r, self.0.b_r, self.0.m_l, self.0.b_l
        )
    }
}

/// A reference trajectory with its derivatives.
#[pyclass(module = "gantry_ctrl._native")]
#[derive(Clone)]
struct Trajectory(RTrajectory);

#[pymethods]
impl Trajectory {
    /// Trajectory (35).
    #[staticmethod]
    fn paper() -> Self {
        Self(RTrajectory::paper())
    }
    /// offset + Σ amplitude·sin(omega·t + phase); `terms` = [(amplitude, omega, phase), …].
    #[staticmethod]
    fn sinusoids(offset: f64, terms: Vec<(f64, f64, f64)>) -> PyResult<Self> {
        let s = Sinusoids {
            offset,
            terms: terms
                .into_iter()
                .map(|(amplitude, omega, phase)| Sine {
                    amplitude,
                    omega,
                    phase,
                })
                .collect(),
        };
        s.validate("trajectory").map_err(err)?;
        Ok(Self(RTrajectory::Sinusoids(s)))
    }
    /// (x_d, v_d, a_d) at time t.
    fn at(&self, t: f64) -> (f64, f64, f64) {
        let r = self.0.at(t);
        (r.x, r.v, r.a)
    }
}

/// The encoder: rounding to the resolution, backward-difference velocity.
#[pyclass(module = "gantry_ctrl._native")]
struct Encoder(REncoder);

#[pymethods]
impl Encoder {
    #[new]
    #[pyo3(signature = (resolution = 0.5e-6, ts = 2e-4))]
    fn new(resolution: f64, ts: f64) -> Self {
        Self(REncoder::new(resolution, ts))
    }
    /// (q, v) for the true position x.
    fn read(&mut self, x: f64) -> (f64, f64) {
        self.0.read(x)
    }
    fn reset(&mut self) {
        self.0.reset()
    }
}

fn build(
    kind: &str,
    params_json: &str,
    name: Option<&str>,
    ts: f64,
    dead_zone: Option<&DeadZone>,
) -> PyResult<Box<dyn RController>> {
    let params: toml::Table = serde_json::from_str(params_json).map_err(|e| err(format!("params: {e}")))?;
    let registry = Registry::builtin();
    let kind = kind.to_ascii_lowercase();
    let default = registry.default_name(&kind).unwrap_or(&kind).to_string();
    let args = BuildArgs {
        name: name.unwrap_or(&default),
        ts,
        plant_dead_zone: dead_zone.map_or(RDeadZone::EXP1, |d| d.0),
        params: Some(&params),
        settings: None,
        base_dir: None,
    };
    registry.build(&kind, &args).map_err(|e| match e {
        BuildError::Params { key, message } if !key.is_empty() => err(format!("params.{key}: {message}")),
        BuildError::Params { message, .. } => err(format!("params: {message}")),
        e => err(e),
    })
}

fn breakdown_dict<'py>(py: Python<'py>, v: f64, b: &Breakdown, names: &[&str]) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("v", v)?;
    d.set_item("w_da1", b.w_da1)?;
    d.set_item("w_da2", b.w_da2)?;
    d.set_item("w_ds", b.w_ds)?;
    d.set_item("w_d", b.w_d)?;
    d.set_item("s", b.s)?;
    d.set_item("d_c", b.d_c)?;
    d.set_item("cov_bound", b.cov_bound)?;
    d.set_item("update", format!("{:?}", b.update).to_lowercase())?;
    let theta = PyDict::new(py);
    for (i, n) in names.iter().enumerate().take(b.n_theta as usize) {
        theta.set_item(*n, b.theta[i])?;
    }
    d.set_item("theta", theta)?;
    Ok(d)
}

/// A controller of rust-ctrl: kind 'c1' … 'c5' or 'pd', parameters as JSON overriding
/// Section IV's defaults; `dead_zone` is C4's true dead-zone.
#[pyclass(module = "gantry_ctrl._native", unsendable)]
struct Controller {
    inner: Box<dyn RController>,
    last: (f64, Breakdown),
}

#[pymethods]
impl Controller {
    #[new]
    #[pyo3(signature = (kind, params_json = "{}", name = None, ts = 2e-4, dead_zone = None))]
    fn new(kind: &str, params_json: &str, name: Option<&str>, ts: f64, dead_zone: Option<&DeadZone>) -> PyResult<Self> {
        Ok(Self {
            inner: build(kind, params_json, name, ts, dead_zone)?,
            last: (0.0, Breakdown::default()),
        })
    }
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }
    #[getter]
    fn theta_names(&self) -> Vec<&'static str> {
        self.inner.theta_names().to_vec()
    }
    /// One control tick: returns the command v (V).
    fn step(&mut self, t: f64, x_d: f64, v_d: f64, a_d: f64, x: f64, v: f64) -> f64 {
        let out = self.inner.step(&Input {
            t,
            reference: Reference { x: x_d, v: v_d, a: a_d },
            measured: Measurement { x, v },
        });
        self.last = (out.v, out.breakdown);
        out.v
    }
    /// The last tick's breakdown: v, w_da1, w_da2, w_ds, w_d, s, d_c, cov_bound, update, theta.
    fn breakdown<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        breakdown_dict(py, self.last.0, &self.last.1, self.inner.theta_names())
    }
    /// The current estimates, in `theta_names` order.
    fn estimates(&self) -> Vec<f64> {
        self.last.1.theta().to_vec()
    }
    fn reset(&mut self) {
        self.inner.reset();
        self.last = (0.0, Breakdown::default());
    }
}

/// One control tick's arithmetic, as the native harness does it (rust-ctrl's tick core): the
/// encoder reads the true position, the controller steps on the reference at t = k·Ts, the
/// dead-zone maps v to the motor voltage w. It also keeps the tracking errors for the
/// paper's metrics.
#[pyclass(module = "gantry_ctrl._native", unsendable)]
struct Loop {
    ctrl: Py<Controller>,
    core: TickCore,
    traj: RTrajectory,
    ts: f64,
    k: usize,
    errors: Vec<f64>,
    measured_errors: Vec<f64>,
}

#[pymethods]
impl Loop {
    #[new]
    #[pyo3(signature = (controller, dead_zone, trajectory, ts = 2e-4, resolution = 0.5e-6))]
    fn new(
        controller: Py<Controller>,
        dead_zone: &DeadZone,
        trajectory: &Trajectory,
        ts: f64,
        resolution: f64,
    ) -> PyResult<Self> {
        let sensor = Sensor::new(resolution, ts, 0.0, 0).map_err(err)?;
        Ok(Self {
            ctrl: controller,
            core: TickCore::new(sensor, Some(dead_zone.0), 0).map_err(err)?,
            traj: trajectory.0.clone(),
            ts,
            k: 0,
            errors: vec![],
            measured_errors: vec![],
        })
    }
    /// Takes the true position x at t_k, returns the motor voltage w for this period.
    fn tick(&mut self, py: Python<'_>, x: f64) -> f64 {
        let t = self.k as f64 * self.ts;
        let r = self.traj.at(t);
        let mut c = self.ctrl.borrow_mut(py);
        let o = self.core.tick(t, r, x, c.inner.as_mut());
        c.last = (o.out.v, o.out.breakdown);
        self.errors.push(x - r.x);
        self.measured_errors.push(o.q - r.x);
        self.k += 1;
        o.w
    }
    #[getter]
    fn steps(&self) -> usize {
        self.k
    }
    /// (rms, max) of x − x_d over the last `n` ticks (true position), metres.
    fn norms(&self, n: usize) -> (f64, f64) {
        norms_of(&self.errors[self.errors.len() - n.min(self.errors.len())..])
    }
    /// The same from the measured position.
    fn measured_norms(&self, n: usize) -> (f64, f64) {
        norms_of(&self.measured_errors[self.measured_errors.len() - n.min(self.measured_errors.len())..])
    }
}

/// RMS and largest magnitude: rust-ctrl's norms, the harness's own.
fn norms_of(e: &[f64]) -> (f64, f64) {
    let n = Norms::of(e.iter().copied());
    (n.rms, n.max)
}

#[pyfunction]
fn norms(errors: Vec<f64>) -> (f64, f64) {
    norms_of(&errors)
}

/// S_f(ẋ) = (2/π)·atan(900·ẋ).
#[pyfunction]
fn s_f(xdot: f64) -> f64 {
    rust_ctrl::s_f(xdot)
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    // The official `mujoco` package, loaded first, shares this MuJoCo library and has its own
    // message handlers (MuJoCo's errors as Python exceptions): the harness keeps off them.
    harness::plant::model::leave_mujoco_logging_alone();
    m.add_class::<DeadZone>()?;
    m.add_class::<Trajectory>()?;
    m.add_class::<Encoder>()?;
    m.add_class::<Controller>()?;
    m.add_class::<Loop>()?;
    m.add_function(wrap_pyfunction!(norms, m)?)?;
    m.add_function(wrap_pyfunction!(s_f, m)?)?;
    m.add_function(wrap_pyfunction!(suite::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(suite::check_spec, m)?)?;
    m.add_function(wrap_pyfunction!(suite::sweep_file, m)?)?;
    m.add_function(wrap_pyfunction!(suite::scenario_info, m)?)?;
    m.add_function(wrap_pyfunction!(cli::cli_main, m)?)?;
    Ok(())
}
