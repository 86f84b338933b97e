//! What a run records: each tick ([`Tick`], and [`XTick`] for the X axis and the tool
//! point), the ticks it keeps for figures and metrics (`Keeper`, bounded by
//! [`TRACE_CAP`]), and what it returns ([`RunResult`]: the kept trace, the metric window's
//! norms, every estimate's range, the actuator's clipping count).
use rust_ctrl::interface::{Breakdown, Reference};
use rust_ctrl::norms::Norms;

/// One tick's record.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tick {
    /// Its time (s): k·Ts.
    pub t: f64,
    /// The reference at t.
    pub reference: Reference,
    /// MuJoCo's true position (m) at the control instant.
    pub x: f64,
    /// Its true velocity (m/s).
    pub xdot: f64,
    /// The encoder's position (m).
    pub q: f64,
    /// The velocity estimate (m/s).
    pub qv: f64,
    /// The controller's output v (V), the dead-zone's input.
    pub v: f64,
    /// The dead-zone's output w = D(v) (V, the motor's command).
    pub w: f64,
    /// Disturbance f_u applied over this period (m/s²).
    pub f_u: f64,
    /// The controller's breakdown (its estimates among it).
    pub breakdown: Breakdown,
}

/// One tick of the X axis and the tool point in a two-axis run (same index as [`Tick`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct XTick {
    /// X's reference at t.
    pub reference: Reference,
    /// X's true position (m).
    pub x: f64,
    /// Its encoder's position (m).
    pub q: f64,
    /// X's command (V).
    pub v: f64,
    /// The tool point in the world (m), MuJoCo's site position at the control instant.
    pub tool: [f64; 3],
}

/// The X axis's part of a two-axis run.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct XResult {
    /// X's controller.
    pub controller: String,
    /// X's ticks at the same indices as Y's [`RunResult::trace`].
    pub trace: Vec<XTick>,
    /// X's ticks of the metric window, where the trace is decimated (see [`RunResult::window`]).
    window: Option<Vec<XTick>>,
    /// X's tracking error ‖e‖ over the last period from MuJoCo's true position (m).
    pub truth: Norms,
    /// X's controller at the last tick (final estimates).
    pub last: Breakdown,
}

/// The outcome of a run.
///
/// **Memory.** A run keeps every tick up to [`TRACE_CAP`] ticks (52 s at Ts = 0.2 ms:
/// every scenario of the repository), and beyond that a trace decimated to at most
/// `TRACE_CAP` ticks for the figures, plus the metric window's ticks in full: what it holds
/// grows with `metric_period`, not with `duration`. The decimated trace keeps, of each run of
/// `stride` consecutive ticks, the first one and the one with the largest |x − x_d| (the
/// peaks a plot must show), and the run's last tick. Metrics never read a decimated trace:
/// ‖e‖ comes from the window, `estimates_outside_bounds` from every tick's estimates
/// ([`RunResult::theta_extent`]), the MCAP log gets every tick as it happens.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunResult {
    /// The ticks the figures are drawn from: every tick, or the decimated trace (see above).
    pub trace: Vec<Tick>,
    /// The metric window's ticks where the trace is decimated; none: the trace's last ones.
    window: Option<Vec<Tick>>,
    /// The run's number of ticks.
    pub steps: usize,
    /// Every estimate's smallest and largest value over all ticks, and whether it was NaN.
    pub theta_extent: ThetaExtent,
    /// ‖e‖ over the last period from MuJoCo's true position (m).
    pub truth: Norms,
    /// The same from the measured position (m).
    pub measured: Norms,
    /// Number of ticks the metrics were taken over (the last ones).
    pub n_metric: usize,
    /// The X axis and the tool point, in a two-axis run.
    pub x_axis: Option<XResult>,
    /// The ticks whose command Y's actuator clipped (see [`crate::plant::model::AxisIndex::ctrl_limit`]).
    pub saturation: Saturation,
    /// The range the Y axis's mass took over the run, where a joint no axis drives rides on
    /// or carries it ([`crate::plant::model::OtherJoint`]); none otherwise (its mass is
    /// `dof_M0` throughout).
    pub mass_range: Option<MassRange>,
    /// The ticks at which the controller's estimator updated (its breakdown's `update`; 0
    /// for a law that does not say, see `Controller::monitors_updates`).
    pub updates: usize,
}

/// How often an actuator's limits clipped a command in a run: MuJoCo applies the clipped
/// value, so the plant got less than the controller asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Saturation {
    /// Ticks whose dead-zone output w lay outside the limits.
    pub ticks: usize,
    /// The first such tick's time (s).
    pub first_t: Option<f64>,
}

impl Saturation {
    #[inline]
    pub(crate) fn count(&mut self, w: f64, limit: Option<[f64; 2]>, t: f64) {
        if let Some([lo, hi]) = limit
            && (w < lo || w > hi)
        {
            self.ticks += 1;
            self.first_t.get_or_insert(t);
        }
    }
}

impl RunResult {
    /// The last tick's breakdown (final estimates).
    pub fn last(&self) -> Breakdown {
        self.trace.last().map(|t| t.breakdown).unwrap_or_default()
    }

    /// The metric window: the run's last `n_metric` ticks, every one.
    pub fn window(&self) -> &[Tick] {
        match &self.window {
            Some(w) => w,
            None => &self.trace[self.trace.len() - self.n_metric.min(self.trace.len())..],
        }
    }

    /// Whether [`RunResult::trace`] is decimated (a run longer than [`TRACE_CAP`] ticks).
    pub fn is_decimated(&self) -> bool {
        self.window.is_some()
    }

    /// Lets the ticks go, keeping the first and the last (and X's): for a caller that needs
    /// a finished run's figures of merit and not its figures (the ablation's rows). Every
    /// [`crate::measure::metrics::Metric`] reads the norms, extents and final estimates, which stay;
    /// the metric window and the figures do not survive, so draw before shedding.
    pub fn shed_ticks(&mut self) {
        fn ends<T: Copy>(v: &mut Vec<T>) {
            if let (Some(&a), Some(&b)) = (v.first(), v.last()) {
                *v = if v.len() == 1 { vec![a] } else { vec![a, b] };
            }
        }
        ends(&mut self.trace);
        self.window = None;
        if let Some(x) = &mut self.x_axis {
            ends(&mut x.trace);
            x.window = None;
        }
    }
}

impl XResult {
    /// X's ticks of the metric window (see [`RunResult::window`]).
    pub fn window(&self, n_metric: usize) -> &[XTick] {
        match &self.window {
            Some(w) => w,
            None => &self.trace[self.trace.len() - n_metric.min(self.trace.len())..],
        }
    }
}

/// The range of the mass the Y axis saw over a run (kg): its diagonal entry of MuJoCo's
/// mass matrix, and its effective mass with every other dof free, `1/(M⁻¹)_yy` (what a force
/// on the axis accelerates: less than the diagonal when a coupled joint gives way).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MassRange {
    /// The smallest and largest `M_yy`.
    pub qm: [f64; 2],
    /// The smallest and largest `1/(M⁻¹)_yy`.
    pub effective: [f64; 2],
}

/// The most ticks a run keeps for its figures (see [`RunResult`]).
pub const TRACE_CAP: usize = 1 << 18;

/// Every estimate's range over a run, for `estimates_outside_bounds`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThetaExtent {
    /// Each estimate's smallest value (NaN left out).
    pub min: [f64; rust_ctrl::interface::MAX_THETA],
    /// Each estimate's largest value.
    pub max: [f64; rust_ctrl::interface::MAX_THETA],
    /// Whether it was ever NaN.
    pub nan: [bool; rust_ctrl::interface::MAX_THETA],
    /// How many estimates the controller has.
    pub n: usize,
}

impl Default for ThetaExtent {
    fn default() -> Self {
        Self {
            min: [f64::INFINITY; rust_ctrl::interface::MAX_THETA],
            max: [f64::NEG_INFINITY; rust_ctrl::interface::MAX_THETA],
            nan: [false; rust_ctrl::interface::MAX_THETA],
            n: 0,
        }
    }
}

impl ThetaExtent {
    #[inline]
    pub(crate) fn add(&mut self, b: &Breakdown) {
        let th = b.theta();
        self.n = self.n.max(th.len());
        for (i, &v) in th.iter().enumerate() {
            if v.is_nan() {
                self.nan[i] = true;
            } else {
                self.min[i] = self.min[i].min(v);
                self.max[i] = self.max[i].max(v);
            }
        }
    }
}

/// The ticks a run keeps (see [`RunResult`]): all of them, or the decimated trace and the
/// metric window. Its vectors are allocated before the loop; `push` allocates nothing.
pub(crate) struct Keeper {
    n: usize,
    /// First tick of the metric window.
    w0: usize,
    /// Ticks per decimation bucket; 0: keep every tick.
    stride: usize,
    two_axis: bool,
    trace: Vec<Tick>,
    x_trace: Vec<XTick>,
    window: Vec<Tick>,
    x_window: Vec<XTick>,
    /// The current bucket's first tick and its peak (|e|, index), with their X ticks.
    first: Option<(usize, Tick, XTick)>,
    peak: Option<(f64, usize, Tick, XTick)>,
}

impl Keeper {
    pub(crate) fn new(n: usize, n_metric: usize, cap: usize, two_axis: bool) -> Self {
        let cap = cap.max(4);
        let stride = if n <= cap { 0 } else { n.div_ceil(cap / 2 - 1) };
        let kept = if stride == 0 { n } else { cap };
        let window = if stride == 0 { 0 } else { n_metric };
        let x = |m: usize| if two_axis { m } else { 0 };
        Self {
            n,
            w0: n - n_metric.min(n),
            stride,
            two_axis,
            trace: Vec::with_capacity(kept),
            x_trace: Vec::with_capacity(x(kept)),
            window: Vec::with_capacity(window),
            x_window: Vec::with_capacity(x(window)),
            first: None,
            peak: None,
        }
    }

    fn keep(&mut self, tick: Tick, xt: XTick) {
        self.trace.push(tick);
        if self.two_axis {
            self.x_trace.push(xt);
        }
    }

    fn flush(&mut self) {
        let first = self.first.take();
        let peak = self.peak.take();
        if let Some((k, t, x)) = first {
            self.keep(t, x);
            if let Some((_, kp, tp, xp)) = peak
                && kp != k
            {
                self.keep(tp, xp);
            }
        }
    }

    #[inline]
    pub(crate) fn push(&mut self, k: usize, tick: Tick, xt: XTick) {
        if self.stride == 0 {
            self.keep(tick, xt);
            return;
        }
        if k >= self.w0 {
            self.window.push(tick);
            if self.two_axis {
                self.x_window.push(xt);
            }
        }
        if k.is_multiple_of(self.stride) {
            self.flush();
            self.first = Some((k, tick, xt));
        }
        let e = (tick.x - tick.reference.x).abs();
        if self.peak.is_none_or(|p| e > p.0) {
            self.peak = Some((e, k, tick, xt));
        }
        if k + 1 == self.n {
            let last = (k, tick, xt);
            self.flush();
            if self.trace.last().is_none_or(|t| t.t != last.1.t) {
                self.keep(last.1, last.2);
            }
        }
    }

    /// The run's result once its last tick is kept: the norms over the metric window (Y's
    /// true and measured position, X's), the kept trace, every estimate's range, the
    /// actuator's clipping count, and X's controller with its last breakdown.
    pub(crate) fn finish(
        mut self,
        n_metric: usize,
        theta_extent: ThetaExtent,
        saturation: Saturation,
        updates: usize,
        mass_range: Option<MassRange>,
        x: Option<(String, Breakdown)>,
    ) -> RunResult {
        let n = self.n;
        let decimated = self.stride != 0;
        let window: &[Tick] = if decimated {
            &self.window
        } else {
            &self.trace[n - n_metric..]
        };
        let truth = Norms::of(window.iter().map(|tk| tk.x - tk.reference.x));
        let measured = Norms::of(window.iter().map(|tk| tk.q - tk.reference.x));
        let x_axis = x.map(|(controller, last)| {
            let xw: &[XTick] = if decimated {
                &self.x_window
            } else {
                &self.x_trace[n - n_metric..]
            };
            let truth = Norms::of(xw.iter().map(|tk| tk.x - tk.reference.x));
            XResult {
                controller,
                trace: std::mem::take(&mut self.x_trace),
                window: decimated.then(|| std::mem::take(&mut self.x_window)),
                truth,
                last,
            }
        });
        RunResult {
            trace: self.trace,
            window: decimated.then_some(self.window),
            steps: n,
            theta_extent,
            truth,
            measured,
            n_metric,
            x_axis,
            saturation,
            updates,
            mass_range,
        }
    }
}
