//! The fit itself: the integer keys tried value by value, the continuous ones by
//! [`super::lm`], every replay of a pass in parallel; then the covariance at the optimum,
//! what cannot be identified or where the start corrections ran into their bound, and each
//! recording scored (`score.rs`).
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::lm::{self, Solution, Task, TracePoint};
use super::setup::{Fit, Plant};
use super::stop::Stop;
use super::warn::{identifiability, short_of_the_minimum};
use crate::error::HarnessError;
use crate::error::{Warning, WarningKind};

/// The two phases of a fit: the parameters alone, every other segment from its estimated
/// start, to a coarse tolerance, at each value of the integer keys; then every segment with
/// the shooting nodes, for the integer keys' values that a few shooting iterations from the
/// best first phase's values choose ([`Fit::screen`]). Far from the optimum a start
/// correction would answer a model error, not the estimate's; and a wrong integer value
/// leaves the others in a basin of their own, which the second phase would not leave.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Single,
    Shooting,
}

/// How a fit runs: its pool, its stop flag, its progress lines.
pub struct FitOptions<'a> {
    /// The pool the replays run on (none: rayon's global one).
    pub pool: Option<&'a rayon::ThreadPool>,
    /// Set to stop between replays.
    pub stop: &'a AtomicBool,
    /// Called with each progress line.
    pub on_line: &'a (dyn Fn(&str) + Sync),
}

impl std::fmt::Debug for FitOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FitOptions")
            .field("pool", &self.pool.is_some())
            .finish_non_exhaustive()
    }
}

/// One parameter's result.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ParamResult {
    /// Its key.
    pub key: String,
    /// Where it started (the base's value).
    pub start: f64,
    /// The fitted value.
    pub value: f64,
    /// Its standard error (NaN: not identifiable here): the statistical one and the
    /// optimiser's remaining step in quadrature, `√(std_error_statistical² + remaining²)`.
    pub std_error: f64,
    /// The cluster-robust standard error at the point the optimiser stopped: what the
    /// recordings' spread says.
    pub std_error_statistical: f64,
    /// The Gauss-Newton step still left at that point (see [`Solution::remaining`]): how
    /// far the optimiser's last quadratic model of the cost puts the minimum. The cost
    /// of a replay is rough at the scale of a standard error (the friction's stick and
    /// slip, the dead-zone's kink, tick by tick), and the optimiser stops where its steps
    /// stop paying, not at that minimum: on the example, 0.1-1.1 standard errors short of
    /// it when a fresh Jacobian predicts no less than the one before. The error of the
    /// value is that of the minimum plus this one, so the interval counts both.
    pub remaining: f64,
    /// The 95 % interval, value ± 1.96 standard errors (`std_error`).
    pub interval_95: [f64; 2],
    /// The bounds it was fitted in.
    pub bounds: [f64; 2],
    /// An integer key (tried value by value: no standard error).
    pub integer: bool,
    /// Whether it ended on a bound.
    pub on_bound: bool,
}

/// One recording's segment-replay RMS.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Score {
    /// The recording's name.
    pub name: String,
    /// `fit` or `validate`.
    pub role: &'static str,
    /// Its file.
    pub file: String,
    /// Its segments.
    pub segments: usize,
    /// RMS (µm) of the base's plant, every segment from its estimated state.
    pub rms_before_um: f64,
    /// RMS (µm) of the fitted plant, the same way.
    pub rms_after_um: f64,
    /// RMS (µm) of the fitted plant with each segment's start (x, ẋ) fitted to that
    /// segment: a fitted recording's by the fit itself (its shooting nodes), a held-out
    /// one's with the parameters held (see `Fit::starts_fitted`).
    pub rms_after_starts_fitted_um: f64,
    /// RMS (µm) of the fitted plant with each segment started from the state observed over
    /// the `[replay] observe` seconds before it, the recording there fitted through the
    /// plant: a prediction from the past alone (see `Fit::observed`).
    pub rms_after_observed_um: f64,
}

/// One value of the integer keys, screened.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Screened {
    /// The integer keys' values.
    pub values: Vec<f64>,
    /// The cost after the first phase (m²).
    pub cost: f64,
    /// The cost after the screening's shooting iterations on the same segments (m²; none
    /// without a choice to make).
    pub shooting_cost: Option<f64>,
}

/// One recording replayed with the fitted plant, for `replay/<name>.csv` and the page.
#[derive(Clone, Debug)]
pub struct ReplayTrace {
    /// The recording's name.
    pub name: String,
    /// `fit` or `validate`.
    pub role: &'static str,
    /// (t, measured, simulated, segment) per replayed row: each segment from its state
    /// estimated from the recording (`rms_after_um`).
    pub rows: Vec<(f64, f64, f64, usize)>,
    /// The same rows replayed from the state observed before each segment
    /// (`rms_after_observed_um`, the prediction score the page's residual shows).
    pub observed: Vec<f64>,
}

/// Everything a fit found.
#[derive(Clone, Debug)]
pub struct FitOutcome {
    /// The parameters, in order.
    pub params: Vec<ParamResult>,
    /// The continuous parameters' correlation matrix (in their order).
    pub correlation: Vec<Vec<f64>>,
    /// The continuous parameters' keys, the matrix's order.
    pub correlated: Vec<String>,
    /// The recordings' scores, fitted first.
    pub scores: Vec<Score>,
    /// The integer keys' screening (empty without integer keys).
    pub screening: Vec<Screened>,
    /// The optimiser's trace (of the chosen integer values).
    pub trace: Vec<TracePoint>,
    /// Iterations.
    pub iterations: usize,
    /// Replays.
    pub rollouts: usize,
    /// Why the optimiser stopped: converged, converged on a stalled model (short of its
    /// model's minimum by [`ParamResult::remaining`]), or at `max_iterations`.
    pub stop: Stop,
    /// The cost's RMS (µm) with the segments' start corrections fitted.
    pub rms_shooting_um: f64,
    /// Wall time (s).
    pub wall_s: f64,
    /// What cannot be identified, each naming the parameter and the excitation to add.
    pub warnings: Vec<Warning>,
    /// The fitted plant's replays.
    pub replays: Vec<ReplayTrace>,
    /// The fitted values, in the parameters' order.
    pub values: Vec<f64>,
}

impl FitOutcome {
    /// Whether the optimiser converged (stalled or not), not stopped at `max_iterations`.
    pub fn converged(&self) -> bool {
        self.stop != Stop::MaxIterations
    }
}

impl Fit<'_> {
    /// Runs the fit (see the module comment).
    pub fn run(&self, opts: &FitOptions) -> Result<FitOutcome, HarnessError> {
        match opts.pool {
            Some(p) => p.install(|| self.run_here(opts)),
            None => self.run_here(opts),
        }
    }

    fn run_here(&self, opts: &FitOptions) -> Result<FitOutcome, HarnessError> {
        let start = Instant::now();
        let cont: Vec<usize> = (0..self.params.len()).filter(|&i| !self.params[i].integer).collect();
        let ints: Vec<usize> = (0..self.params.len()).filter(|&i| self.params[i].integer).collect();
        let combos = combos(
            &ints
                .iter()
                .map(|&i| (self.params[i].lo, self.params[i].hi))
                .collect::<Vec<_>>(),
        );
        let segs = self.train_segments();
        let p0: Vec<f64> = cont.iter().map(|&i| self.params[i].start).collect();
        let max = self.file.optimizer.max_iterations;
        // The first phase only finds the basin: every other segment does (deterministic).
        let half: Vec<(usize, usize)> = if segs.len() >= 40 {
            segs.iter().copied().step_by(2).collect()
        } else {
            segs.clone()
        };
        let mut rollouts = 0;
        let mut firsts = vec![];
        for c in &combos {
            (opts.on_line)(&if combos.len() > 1 {
                format!(
                    "{}: the parameters alone, each segment from its estimated start:",
                    describe(&ints, c, self)
                )
            } else {
                "the parameters alone, each segment from its estimated start:".to_string()
            });
            let s = self.solve(Phase::Single, &cont, &ints, c, &half, (&p0, None), max, opts)?;
            rollouts += s.rollouts;
            firsts.push((c.clone(), s));
        }
        let (chosen, first, screening) = self.screen(&cont, &ints, &half, firsts, &mut rollouts, opts)?;
        (opts.on_line)("with the segments' starts corrected (multiple shooting):");
        let left = max.saturating_sub(first.iterations).max(1);
        let sol = self.solve(
            Phase::Shooting,
            &cont,
            &ints,
            &chosen,
            &segs,
            (&first.p, None),
            left,
            opts,
        )?;
        let sol = chain(first, sol, rollouts);
        rollouts += sol.rollouts;
        let values = assemble(self.params.len(), &cont, &sol.p, &ints, &chosen);
        let (params, correlation) = self.intervals(&cont, &sol, &values);
        let mut warnings = identifiability(&params, &cont, &correlation);
        warnings.extend(self.on_start_bound(&sol.d));
        if sol.stop == Stop::MaxIterations {
            warnings.push(format!(
                "the optimiser stopped at [optimizer] max_iterations = {max} without converging (rms {:.4} µm): \
                 the values and intervals hold only at an optimum; raise max_iterations, or see the trace in fit.html",
                (sol.cost / sol.residuals.max(1) as f64).sqrt() * 1e6
            ));
        }
        warnings.extend(short_of_the_minimum(&params));
        // A converged fit's own shooting nodes are its recordings' starts fitted; an
        // unconverged one's are not yet, so they are fitted as the held-out ones are.
        (opts.on_line)(&format!(
            "scoring the recordings (from the estimated starts, with the starts fitted, observed), {:.1} s so far:",
            start.elapsed().as_secs_f64()
        ));
        let (scores, replays) = self.score(&values, (sol.stop != Stop::MaxIterations).then_some(&sol.d[..]))?;
        let n: usize = sol.residuals.max(1);
        Ok(FitOutcome {
            params,
            correlation,
            correlated: cont.iter().map(|&i| self.params[i].key.clone()).collect(),
            scores,
            screening,
            iterations: sol.iterations,
            rollouts,
            stop: sol.stop,
            rms_shooting_um: (sol.cost / n as f64).sqrt() * 1e6,
            trace: sol.trace,
            wall_s: start.elapsed().as_secs_f64(),
            warnings: warnings
                .into_iter()
                .map(|m| Warning::new(WarningKind::Fit, m))
                .collect(),
            replays,
            values,
        })
    }

    /// Which values of the integer keys go on, from each one's first phase (`firsts`): every
    /// value is taken [`SCREEN_ITERATIONS`] iterations with the starts corrected, on the
    /// first phase's segments (`segs`), all from the best first phase's values, and the
    /// lowest cost there is chosen. It goes on from where its screening ended, or, when it is
    /// the best first phase's own value, from where that phase ended (the same fit as without
    /// the screening). The first phase's cost alone is a poor judge: its floor is the
    /// estimated starts' error, far above what a wrong integer value costs once the starts
    /// are corrected. The measurements behind this: docs/src/design/fit.md, "The integer
    /// keys' screening".
    fn screen(
        &self,
        cont: &[usize],
        ints: &[usize],
        segs: &[(usize, usize)],
        mut firsts: Vec<(Vec<f64>, Solution)>,
        rollouts: &mut usize,
        opts: &FitOptions,
    ) -> Result<(Vec<f64>, Solution, Vec<Screened>), HarnessError> {
        if firsts.len() == 1 {
            let (c, s) = firsts.into_iter().next().expect("one");
            return Ok((c, s, vec![]));
        }
        let mut screening: Vec<Screened> = firsts
            .iter()
            .map(|(c, s)| Screened {
                values: c.clone(),
                cost: s.cost,
                shooting_cost: None,
            })
            .collect();
        // Every value from the best first phase's basin.
        let lead = (0..firsts.len())
            .min_by(|&a, &b| firsts[a].1.cost.total_cmp(&firsts[b].1.cost))
            .expect("two or more values");
        let k = SCREEN_ITERATIONS;
        let mut best: Option<(Vec<f64>, Solution, usize)> = None;
        for (c, row) in firsts.iter().map(|f| &f.0).zip(&mut screening) {
            let before = *rollouts;
            (opts.on_line)(&format!(
                "{}: {k} iterations with the starts corrected, from {}'s first phase:",
                describe(ints, c, self),
                describe(ints, &firsts[lead].0, self)
            ));
            let s = self.solve(Phase::Shooting, cont, ints, c, segs, (&firsts[lead].1.p, None), k, opts)?;
            *rollouts += s.rollouts;
            row.shooting_cost = Some(s.cost);
            if best.as_ref().is_none_or(|b| s.cost < b.1.cost) {
                best = Some((c.clone(), s, before));
            }
        }
        let (chosen, sol, before) = best.expect("two or more values");
        let (lead_values, lead_first) = firsts.swap_remove(lead);
        // The first phase's own value goes on from where that phase ended, as without the
        // screening; another goes on from where its screening ended.
        let sol = if chosen == lead_values {
            lead_first
        } else {
            chain(lead_first, sol, before)
        };
        (opts.on_line)(&format!("chose {}", describe(ints, &chosen, self)));
        Ok((chosen, sol, screening))
    }

    /// A warning when more than 1 % of the fitted segments' start corrections `d` ended on
    /// `[replay] start_bound`: the estimates are further off than the bound lets the fit
    /// correct, and what it cannot correct goes into the parameters.
    fn on_start_bound(&self, d: &[[f64; 2]]) -> Option<String> {
        let b = self.d_bound;
        let on = |i: usize| d.iter().filter(|dj| dj[i].abs() >= 0.999 * b[i]).count();
        let (x, v) = (on(0), on(1));
        (100 * x.max(v) > d.len()).then(|| {
            format!(
                "{x} of {} segments' position corrections and {v} velocity corrections ended on [replay] \
                 start_bound = [{}, {}] (m, m/s): the states estimated from the recordings are further off \
                 than it allows (a light stage whose commands jitter moves its velocity tick by tick, which \
                 the estimate smooths away), and what the starts cannot take goes into the parameters; raise it",
                d.len(),
                b[0],
                b[1]
            )
        })
    }

    /// Levenberg-Marquardt over the continuous parameters with the integer ones at `ints_at`.
    #[allow(clippy::too_many_arguments)]
    fn solve(
        &self,
        phase: Phase,
        cont: &[usize],
        ints: &[usize],
        ints_at: &[f64],
        segs: &[(usize, usize)],
        (p0, d0): (&[f64], Option<&[[f64; 2]]>),
        max_iterations: usize,
        opts: &FitOptions,
    ) -> Result<Solution, HarnessError> {
        let total = self.params.len();
        let eval = |vectors: &[Vec<f64>], tasks: &[Task]| -> Result<Vec<Vec<f64>>, HarnessError> {
            let plants = vectors
                .par_iter()
                .map(|v| self.plant(&assemble(total, cont, v, ints, ints_at)))
                .collect::<Result<Vec<Plant>, _>>()?;
            tasks
                .par_iter()
                .map(|&(i, j, d)| {
                    if opts.stop.load(Ordering::Relaxed) {
                        return Err(HarnessError::Stopped {
                            what: "the fit stopped between replays",
                        });
                    }
                    let (r, s) = segs[j];
                    let rec = &self.train[r];
                    self.residual(&plants[i], rec, &rec.segments[s], d)
                })
                .collect()
        };
        let t0 = Instant::now();
        let on_iteration = |p: &TracePoint| {
            let n: usize = segs.iter().map(|&(r, s)| self.train[r].segments[s].len).sum();
            (opts.on_line)(&format!(
                "  iteration {:>2}: rms {:9.3} µm, λ {:.1e}, {} replays, {:.1} s",
                p.iteration,
                (p.cost / n as f64).sqrt() * 1e6,
                p.lambda,
                p.rollouts,
                t0.elapsed().as_secs_f64()
            ));
        };
        let problem = lm::Problem {
            lo: cont.iter().map(|&i| self.params[i].lo).collect(),
            hi: cont.iter().map(|&i| self.params[i].hi).collect(),
            segments: segs.len(),
            eval: &eval,
            shoot: phase == Phase::Shooting,
            d_bound: self.d_bound,
            max_iterations,
            tolerance: match phase {
                Phase::Single => 0.0,
                Phase::Shooting => self.file.optimizer.tolerance,
            },
            rel_tolerance: match phase {
                Phase::Single => 1e-3,
                Phase::Shooting => 0.0,
            },
            on_iteration: &on_iteration,
        };
        problem.solve(p0, d0)
    }

    /// Standard errors, intervals and correlations from the information at the optimum.
    fn intervals(&self, cont: &[usize], sol: &Solution, values: &[f64]) -> (Vec<ParamResult>, Vec<Vec<f64>>) {
        let n = cont.len();
        // The cluster-robust covariance (see lm's module comment).
        let j = sol.d.len().max(n + 1) as f64;
        let cov = sol
            .information
            .clone()
            .try_inverse()
            .map(|si| &si * &sol.meat * &si * (j / (j - n as f64)))
            .unwrap_or_else(|| nalgebra::DMatrix::from_element(n, n, f64::NAN));
        let se: Vec<f64> = (0..n).map(|i| cov[(i, i)].max(0.0).sqrt()).collect();
        // The statistical covariance's: what the recordings can tell apart.
        let correlation = (0..n)
            .map(|i| (0..n).map(|j| cov[(i, j)] / (se[i] * se[j])).collect())
            .collect();
        let params = self
            .params
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let v = values[i];
                let k = cont.iter().position(|&c| c == i);
                let stat = k.map_or(f64::NAN, |k| se[k]);
                let remaining = k.map_or(f64::NAN, |k| sol.remaining[k]);
                let s = stat.hypot(remaining);
                let eps = 1e-9 * (p.hi - p.lo);
                ParamResult {
                    key: p.key.clone(),
                    start: p.start,
                    value: v,
                    std_error: s,
                    std_error_statistical: stat,
                    remaining,
                    interval_95: [v - 1.96 * s, v + 1.96 * s],
                    bounds: [p.lo, p.hi],
                    integer: p.integer,
                    on_bound: !p.integer && (v <= p.lo + eps || v >= p.hi - eps),
                }
            })
            .collect();
        (params, correlation)
    }
}

/// The screening's iterations with the starts corrected: the fewest that told the example's
/// delay apart on every seed measured (docs/src/design/fit.md, "The integer keys'
/// screening").
const SCREEN_ITERATIONS: usize = 4;

/// `b` continuing `a`: one trace (b's points numbered on from a's, its replays counted from
/// `offset`) and the iterations summed; the replays stay b's own.
fn chain(a: Solution, mut b: Solution, offset: usize) -> Solution {
    let k = a.trace.len();
    b.iterations += a.iterations;
    let mut trace = a.trace;
    trace.extend(b.trace.iter().skip(1).cloned().map(|mut t| {
        t.iteration += k - 1;
        t.rollouts += offset;
        t
    }));
    b.trace = trace;
    b
}

/// Every combination of the integer ranges (one empty combination without any).
fn combos(ranges: &[(f64, f64)]) -> Vec<Vec<f64>> {
    let mut out = vec![vec![]];
    for &(lo, hi) in ranges {
        let vals: Vec<f64> = (lo as i64..=hi as i64).map(|v| v as f64).collect();
        out = out
            .into_iter()
            .flat_map(|c| vals.iter().map(move |v| [c.clone(), vec![*v]].concat()))
            .collect();
    }
    out
}

/// The whole vector from the continuous and the integer parts.
fn assemble(n: usize, cont: &[usize], pc: &[f64], ints: &[usize], pi: &[f64]) -> Vec<f64> {
    let mut v = vec![0.0; n];
    for (k, &i) in cont.iter().enumerate() {
        v[i] = pc[k];
    }
    for (k, &i) in ints.iter().enumerate() {
        v[i] = pi[k];
    }
    v
}

fn describe(ints: &[usize], c: &[f64], fit: &Fit) -> String {
    ints.iter()
        .zip(c)
        .map(|(&i, v)| format!("{} = {v}", fit.params[i].key))
        .collect::<Vec<_>>()
        .join(", ")
}
