//! Each recording scored after a fit: its segments replayed on the base's plant and on the
//! fitted one, from the states estimated from the recording; on the fitted one also with
//! each segment's start fitted to it, and from the start an observer would have had (the
//! recording before the segment, through the plant). The three figures answer different
//! questions (see the helpers of `Fit::score`): how far the plant is from the recording when
//! replayed as the fit replays it, how far it is at best, and how far it predicts.
use rayon::prelude::*;

use super::lm::{self, Task};
use super::setup::{Fit, Plant, Prepared, Seg};
use super::solve::{ReplayTrace, Score};
use crate::error::HarnessError;

/// The damped Gauss-Newton iterations that fit a scored segment's start (see
/// [`Fit::starts_fitted`]).
const GN_STARTS: usize = 12;

/// Each segment's start correction (m, m/s), in order.
type Starts = Vec<[f64; 2]>;

impl Fit<'_> {
    /// Each segment of `rec` replayed on `plant` from its start fitted to the segment: the
    /// estimate plus a correction (x, ẋ) within the fit's bounds, by the shooting nodes'
    /// own damped Gauss-Newton ([`lm::Problem::nodes`], `GN_STARTS` iterations: 4 leave
    /// the example's fitted recording at 4.7 µm, 12 at its 0.52 µm noise floor), the
    /// parameters held.
    ///
    /// Why beside the replay from the estimates: the estimate's velocity is 0.1-0.5 mm/s
    /// off (see [`Self::observed`]), which an open loop (unstable below the Stribeck
    /// velocity) grows within a segment to many µm, so the plain figure is mostly the
    /// estimate's, the same for every plant, and bounds how much closer one plant can be
    /// than another.
    /// With the starts fitted, the figure is the plant's (identification toolboxes'
    /// comparisons estimate the initial state for this reason); two numbers per segment,
    /// against its hundreds of samples, fitted the same way for any plant scored.
    fn starts_fitted(&self, plant: &Plant, rec: &Prepared) -> Result<Vec<Vec<f64>>, HarnessError> {
        let d = self.fit_starts(plant, rec, &rec.segments)?;
        self.replay_all(plant, rec, &d)
    }

    /// Each segment of `rec` replayed on `plant` from its start observed over the
    /// `[replay] observe` seconds before it: the start of that stretch fitted to the
    /// recording there (as [`Self::starts_fitted`] fits a segment's), then the replay run on
    /// through the segment, which is scored. A prediction: nothing of the scored segment is
    /// used, only the recording before it (its commands and positions), through the plant
    /// scored, as an observer on the stage would estimate its state.
    ///
    /// Why beside the other two: the estimates' cubic sees only ±3 ms of positions, and
    /// the closed loop's velocity moves tick by tick with its commands (0.1-0.5 mm/s on the
    /// example's held-out run), which the cubic smooths away; replayed from there, even the
    /// true plant is 14.9 µm off the held-out recording, noise-free positions or not. The
    /// plant that knows the commands can follow the velocity through them: observed over
    /// 50 ms, the true plant's held-out figure is 0.57 µm, over 20 ms 0.82, over 10 ms 2.1.
    fn observed(&self, plant: &Plant, rec: &Prepared) -> Result<Vec<Vec<f64>>, HarnessError> {
        let before: Vec<Seg> = rec.segments.iter().map(|s| self.before(rec, s, self.observe)).collect();
        let d = self.fit_starts(plant, rec, &before)?;
        rec.segments
            .par_iter()
            .zip(&before)
            .zip(&d)
            .map(|((s, b), &dj)| {
                let whole = Seg {
                    len: b.len + s.len,
                    ..*b
                };
                let mut out = self.replay(plant, rec, &whole, dj)?;
                out.drain(..b.len);
                Ok(out)
            })
            .collect()
    }

    /// The start corrections of `segs` (segments of `rec`) that fit each to the recording
    /// on `plant`, the parameters held: the shooting nodes' own damped Gauss-Newton
    /// ([`lm::Problem::nodes`], `GN_STARTS` iterations), within the fit's bounds.
    fn fit_starts(&self, plant: &Plant, rec: &Prepared, segs: &[Seg]) -> Result<Vec<[f64; 2]>, HarnessError> {
        let eval = |_: &[Vec<f64>], tasks: &[Task]| -> Result<Vec<Vec<f64>>, HarnessError> {
            tasks
                .par_iter()
                .map(|&(_, j, d)| self.residual(plant, rec, &segs[j], d))
                .collect()
        };
        let problem = lm::Problem {
            lo: vec![],
            hi: vec![],
            segments: segs.len(),
            eval: &eval,
            shoot: true,
            d_bound: self.d_bound,
            max_iterations: 0,
            tolerance: 0.0,
            rel_tolerance: 0.0,
            on_iteration: &|_| {},
        };
        Ok(problem.nodes(&[], GN_STARTS, &mut 0)?.0)
    }

    /// Each recording's RMS before and after, and the fitted replays. The fitted
    /// recordings' starts fitted are the fit's own shooting nodes `d` where given (the
    /// joint optimum, in [`Self::train_segments`]' order); the others' are fitted here.
    pub(super) fn score(
        &self,
        values: &[f64],
        d: Option<&[[f64; 2]]>,
    ) -> Result<(Vec<Score>, Vec<ReplayTrace>), HarnessError> {
        let before = self.plant(&self.starts())?;
        let after = self.plant(values)?;
        let mut nodes = d.unwrap_or_default().iter().copied();
        let all: Vec<(&Prepared, &'static str, Option<Starts>)> = self
            .train
            .iter()
            .map(|p| {
                let dj = d.is_some().then(|| nodes.by_ref().take(p.segments.len()).collect());
                (p, "fit", dj)
            })
            .chain(self.held_out.iter().map(|p| (p, "validate", None)))
            .collect();
        let mut scores = vec![];
        let mut replays = vec![];
        for (rec, role, fitted) in all {
            let estimated = vec![[0.0; 2]; rec.segments.len()];
            let b = self.replay_all(&before, rec, &estimated)?;
            let a = self.replay_all(&after, rec, &estimated)?;
            let f = match fitted {
                Some(dj) => self.replay_all(&after, rec, &dj)?,
                None => self.starts_fitted(&after, rec)?,
            };
            let o = self.observed(&after, rec)?;
            let rms = |sims: &[Vec<f64>]| {
                let (mut sum, mut n) = (0.0, 0usize);
                for (s, seg) in sims.iter().zip(&rec.segments) {
                    for (i, x) in s.iter().enumerate() {
                        let e = x - rec.rec.positions[seg.start + 1 + i];
                        sum += e * e;
                        n += 1;
                    }
                }
                (sum / n.max(1) as f64).sqrt() * 1e6
            };
            scores.push(Score {
                name: rec.rec.name.clone(),
                role,
                file: rec.rec.path.display().to_string(),
                segments: rec.segments.len(),
                rms_before_um: rms(&b),
                rms_after_um: rms(&a),
                rms_after_starts_fitted_um: rms(&f),
                rms_after_observed_um: rms(&o),
            });
            let ts = rec.rec.ts;
            let mut rows = vec![];
            for (j, (s, seg)) in a.iter().zip(&rec.segments).enumerate() {
                for (i, x) in s.iter().enumerate() {
                    let k = seg.start + 1 + i;
                    rows.push(((rec.rec.first_tick + k) as f64 * ts, rec.rec.positions[k], *x, j));
                }
            }
            replays.push(ReplayTrace {
                name: rec.rec.name.clone(),
                role,
                rows,
                observed: o.iter().flatten().copied().collect(),
            });
        }
        Ok((scores, replays))
    }
}
