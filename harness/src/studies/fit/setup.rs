//! A fit file loaded and checked before anything is replayed: the base scenario, each
//! parameter (where it starts, whether it is an integer, what it sets), every recording
//! read and cut into segments with their starting states, and the plant of any parameter
//! vector (the base with the values set, compiled like a sweep's row).
//!
//! **A segment's starting state, from the recording alone.** The position and velocity at
//! a segment's first tick come from a least-squares cubic through the recorded positions
//! within `[replay] window` either side (±3 ms by default: 31 samples at 5 kHz). A cubic,
//! not a quadratic: at 20 Hz of a multisine a quadratic's bias (the third derivative times
//! the window's second moment) is 0.2 mm/s at ±5 ms, a cubic's is the fifth derivative's,
//! a hundred times less; the price is noise, about 0.1 mm/s at 0.5 µm of it. The fit then
//! corrects each segment's start (multiple shooting, [`super::lm`]); the held-out
//! recordings are replayed from the estimates alone, and scored also from the state
//! observed over the recording before each segment (`score.rs`, [`Fit::before`]).
use std::path::{Path, PathBuf};
use std::sync::Arc;

use rayon::prelude::*;

use super::FitRule;
use super::file::FitFile;
use super::recording::{self, Needs, Recording};
use crate::error::{HarnessError, Problem, Rule};
use crate::plant::attribute::{self, AttributeEdit};
use crate::plant::model::Gantry;
use crate::plant::replay::{Replay, Segment};
use crate::plant::settings::LoopSpec;
use crate::render::output::read_text;
use crate::setup::experiment::{Context, Experiment, Overrides};
use crate::setup::scenario::{from_toml, is_file_name};
use crate::studies::sweep::keypath::{get_path, set_path};

/// What a parameter sets.
#[derive(Clone, Debug)]
pub enum Target {
    /// A scenario key.
    Scenario,
    /// An MJCF attribute.
    Model(AttributeEdit),
}

/// One fitted parameter.
#[derive(Clone, Debug)]
pub struct Param {
    /// Its key as the fit file writes it.
    pub key: String,
    /// Its bounds.
    pub lo: f64,
    /// Its upper bound.
    pub hi: f64,
    /// The base's value.
    pub start: f64,
    /// An integer key: tried at every value in range, not optimised.
    pub integer: bool,
    /// What it sets.
    pub target: Target,
}

/// One segment of a recording.
#[derive(Clone, Copy, Debug)]
pub struct Seg {
    /// Its first row.
    pub start: usize,
    /// Its periods.
    pub len: usize,
    /// The estimated state at `start` (m, m/s).
    pub state: [f64; 2],
    /// The estimated state at the pre-roll's start.
    pub warm_state: [f64; 2],
}

/// A recording with its segments.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// The recording.
    pub rec: Recording,
    /// Its segments, in order.
    pub segments: Vec<Seg>,
}

/// The plant of one parameter vector.
pub type Plant = Arc<(Arc<Gantry>, LoopSpec)>;

/// A fit file, loaded (see the module comment).
pub struct Fit<'a> {
    /// The file as written.
    pub file: FitFile,
    /// Where it was read.
    pub path: PathBuf,
    /// The base scenario's path.
    pub base_path: PathBuf,
    /// The base, loaded.
    pub base: Experiment,
    /// The base with every default filled in: each vector's scenario starts from it.
    base_table: toml::Table,
    /// The parameters, in the file's (sorted) order.
    pub params: Vec<Param>,
    /// The fitted recordings.
    pub train: Vec<Prepared>,
    /// The held-out recordings.
    pub held_out: Vec<Prepared>,
    /// Pre-roll ticks.
    pub warm: usize,
    /// Half the window of the cubic that estimates a state (ticks).
    pub window: usize,
    /// How long before a segment its start is observed (ticks; `[replay] observe`).
    pub observe: usize,
    /// The largest start correction (m, m/s; `[replay] start_bound`).
    pub d_bound: [f64; 2],
    ctx: &'a Context,
}

impl std::fmt::Debug for Fit<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Fit")
            .field("path", &self.path)
            .field("params", &self.params)
            .field("train", &self.train.len())
            .field("held_out", &self.held_out.len())
            .finish_non_exhaustive()
    }
}

impl<'a> Fit<'a> {
    /// Reads and checks the fit file at `path`.
    pub fn load(path: &Path, ctx: &'a Context) -> Result<Self, HarnessError> {
        let text = read_text(path)?;
        let file: FitFile = from_toml(&text, path)?;
        let rule = |key: &str, r: FitRule| HarnessError::rule(path, key, r);
        if !is_file_name(&file.name) {
            return Err(HarnessError::rule(
                path,
                "name",
                Rule::BadName {
                    name: file.name.clone(),
                },
            ));
        }
        let dir = path.parent().unwrap_or(Path::new("."));
        let base_path = dir.join(&file.base);
        if !base_path.is_file() {
            return Err(rule("base", FitRule::Base(base_path.clone())));
        }
        let base = Experiment::load(&base_path, ctx, &Overrides::default())
            .map_err(|e| HarnessError::in_file(path, "base", Problem::Nested(Box::new(e))))?;
        let base_table = toml::Table::try_from(&base.file)
            .map_err(|e| HarnessError::in_file(&base_path, "(top level)", Problem::Parse(e.to_string())))?;
        if file.params.is_empty() {
            return Err(rule("params", FitRule::NoParams));
        }
        let params = file
            .params
            .iter()
            .map(|(k, b)| param(k, *b, &base_table, &base.model_path).map_err(|r| rule(&format!("params.\"{k}\""), r)))
            .collect::<Result<Vec<_>, _>>()?;
        let r = &file.replay;
        let ts = base.loop_spec.ts;
        for (key, v, min) in [
            ("replay.segment", r.segment, 10.0 * ts),
            ("replay.window", r.window, 2.0 * ts),
        ] {
            if !(v.is_finite() && v >= min) {
                return Err(rule(key, FitRule::Duration { value: v, min }));
            }
        }
        for (i, &b) in r.start_bound.iter().enumerate() {
            if !(b.is_finite() && b > 0.0) {
                return Err(rule(&format!("replay.start_bound[{i}]"), FitRule::Positive(b)));
            }
        }
        for (key, v) in [("replay.warmup", r.warmup), ("replay.observe", r.observe)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(rule(key, FitRule::Duration { value: v, min: 0.0 }));
            }
        }
        if file.recordings.is_empty() {
            return Err(rule("recordings", FitRule::NoRecordings));
        }
        let seg = (r.segment / ts).round() as usize;
        let warm = (r.warmup / ts).round() as usize;
        let window = (r.window / ts).round() as usize;
        let observe = (r.observe / ts).round() as usize;
        let d_bound = r.start_bound;
        let travel = base.gantry.y.range.unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
        let t = &base.gantry.truth_y;
        let needs = Needs {
            ts,
            rows: warm + seg + 1,
            segment: r.segment,
            travel,
            axis: recording::AxisModel {
                b: t.b,
                a: t.a,
                e: t.e,
                g: t.gravity,
                dead_zone: base.file.dead_zone,
            },
        };
        let read_all = |entries: &[super::file::RecordingEntry], table: &str| {
            entries
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    let rec = recording::read(e, dir, &format!("{table}[{i}]"), &needs)?;
                    Ok(prepare(rec, seg, warm, window))
                })
                .collect::<Result<Vec<_>, HarnessError>>()
        };
        let train = read_all(&file.recordings, "recordings")?;
        let held_out = read_all(&file.validate, "validate")?;
        let fit = Self {
            file,
            path: path.to_path_buf(),
            base_path,
            base,
            base_table,
            params,
            train,
            held_out,
            warm,
            window,
            observe,
            d_bound,
            ctx,
        };
        fit.check_bounds()?;
        Ok(fit)
    }

    /// Every parameter's bounds give a plant the scenario accepts (the others at their
    /// start), so that no value the optimiser may try is refused half way.
    fn check_bounds(&self) -> Result<(), HarnessError> {
        let start = self.starts();
        let tries: Vec<(usize, f64)> = self
            .params
            .iter()
            .enumerate()
            .flat_map(|(i, p)| [(i, p.lo), (i, p.hi)])
            .collect();
        let built: Vec<Result<Plant, HarnessError>> = tries
            .par_iter()
            .map(|&(i, v)| {
                let mut x = start.clone();
                x[i] = v;
                self.plant(&x)
            })
            .collect();
        for ((i, v), b) in tries.iter().zip(built) {
            b.map_err(|e| {
                HarnessError::in_file(
                    &self.path,
                    format!("params.\"{}\" = {v}", self.params[*i].key),
                    Problem::Nested(Box::new(e)),
                )
            })?;
        }
        Ok(())
    }

    /// Every parameter's start, in order.
    pub fn starts(&self) -> Vec<f64> {
        self.params.iter().map(|p| p.start).collect()
    }

    /// The plant with `values` (one per parameter, in order) set in the base.
    pub fn plant(&self, values: &[f64]) -> Result<Plant, HarnessError> {
        let t = self.scenario_with(values)?;
        let edits = self
            .params
            .iter()
            .zip(values)
            .filter_map(|(p, &v)| match &p.target {
                Target::Model(e) => Some(AttributeEdit { value: v, ..e.clone() }),
                Target::Scenario => None,
            })
            .collect();
        let text = toml::to_string(&t)
            .map_err(|e| HarnessError::in_file(&self.path, "params", Problem::Parse(e.to_string())))?;
        let over = Overrides {
            edits,
            ..Overrides::default()
        };
        let e = Experiment::parse(text, &self.base_path, self.ctx, &over)?;
        Ok(Arc::new((e.gantry, e.loop_spec)))
    }

    /// The base's table with `values` set (the scenario keys only): `fitted.toml`'s.
    pub fn scenario_with(&self, values: &[f64]) -> Result<toml::Table, HarnessError> {
        let mut t = self.base_table.clone();
        for (p, &v) in self.params.iter().zip(values) {
            if let Target::Scenario = p.target {
                let value = if p.integer {
                    toml::Value::Integer(v.round() as i64)
                } else {
                    toml::Value::Float(v)
                };
                set_path(&mut t, &p.key, value).map_err(|e| HarnessError::rule(&self.path, p.key.clone(), e))?;
            }
        }
        Ok(t)
    }

    /// Replays segment `seg` of `rec` on `plant` from its estimated start plus `d`: the
    /// encoder's reading after each period.
    pub fn replay(&self, plant: &Plant, rec: &Prepared, seg: &Seg, d: [f64; 2]) -> Result<Vec<f64>, HarnessError> {
        let mut r = Replay::new(plant.0.clone(), plant.1.clone())?;
        let from = seg.start - self.warm.min(seg.start);
        let segment = Segment {
            warm_from: rec.rec.first_tick + from,
            warm_state: seg.warm_state,
            start: rec.rec.first_tick + seg.start,
            state: [seg.state[0] + d[0], seg.state[1] + d[1]],
            commands: &rec.rec.commands[from..seg.start + seg.len],
        };
        let mut out = vec![0.0; seg.len];
        r.run(&segment, &mut out)?;
        Ok(out)
    }

    /// [`Self::replay`] minus the recording: the segment's residuals (m).
    pub fn residual(&self, plant: &Plant, rec: &Prepared, seg: &Seg, d: [f64; 2]) -> Result<Vec<f64>, HarnessError> {
        let mut r = self.replay(plant, rec, seg, d)?;
        for (x, m) in r
            .iter_mut()
            .zip(&rec.rec.positions[seg.start + 1..=seg.start + seg.len])
        {
            *x -= m;
        }
        Ok(r)
    }

    /// Every segment of `rec` replayed on `plant`, segment j from its estimate plus `d[j]`,
    /// in parallel.
    pub fn replay_all(&self, plant: &Plant, rec: &Prepared, d: &[[f64; 2]]) -> Result<Vec<Vec<f64>>, HarnessError> {
        rec.segments
            .par_iter()
            .zip(d)
            .map(|(s, &dj)| self.replay(plant, rec, s, dj))
            .collect()
    }

    /// The `w` ticks of `rec` before segment `seg`'s start, as a segment of their own with
    /// its estimated states (clipped at the recording's first row).
    pub fn before(&self, rec: &Prepared, seg: &Seg, w: usize) -> Seg {
        let start = seg.start.saturating_sub(w);
        seg_at(&rec.rec, start, seg.start - start, self.warm, self.window)
    }

    /// The fitted recordings' segments, in order: (recording, segment).
    pub fn train_segments(&self) -> Vec<(usize, usize)> {
        self.train
            .iter()
            .enumerate()
            .flat_map(|(i, p)| (0..p.segments.len()).map(move |j| (i, j)))
            .collect()
    }
}

/// Why the base has no value at `key`: a key no scenario has there (a typo: the nearest
/// names the schema has at that place), or one it has and the base leaves out. Told apart by
/// setting the key in a copy of the base and reading it as a scenario, whose tables refuse
/// unknown keys naming the ones they take.
fn no_start(key: &str, base: &toml::Table) -> FitRule {
    let mut t = base.clone();
    if set_path(&mut t, key, toml::Value::Float(1.0)).is_err() {
        return FitRule::NoStart;
    }
    let Err(e) = toml::Value::Table(t).try_into::<crate::setup::scenario::ScenarioFile>() else {
        return FitRule::NoStart;
    };
    let message = e.to_string();
    let Some(at) = message.find("unknown field `") else {
        return FitRule::NoStart;
    };
    let rest = &message[at + "unknown field `".len()..];
    let given = rest.split('`').next().unwrap_or("").to_string();
    let expected: Vec<String> = rest
        .split_once("expected")
        .map(|(_, e)| e.split('`').skip(1).step_by(2).map(String::from).collect())
        .unwrap_or_default();
    FitRule::UnknownKey {
        nearest: nearest(&given, &expected),
        given,
    }
}

/// The names of `names` nearest to `given` (edit distance), at most three, the nearest
/// first; all of them when none is near.
fn nearest(given: &str, names: &[String]) -> Vec<String> {
    let mut d: Vec<(usize, &String)> = names.iter().map(|n| (edit_distance(given, n), n)).collect();
    d.sort();
    let near: Vec<String> = d
        .iter()
        .filter(|(k, n)| *k <= (n.len() / 3).max(2))
        .take(3)
        .map(|(_, n)| (*n).clone())
        .collect();
    if near.is_empty() { names.to_vec() } else { near }
}

/// Levenshtein's distance between `a` and `b` (characters).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let cur = row[j + 1];
            row[j + 1] = (prev + usize::from(ca != *cb)).min(row[j] + 1).min(cur + 1);
            prev = cur;
        }
    }
    row[b.len()]
}

/// One parameter's entry checked: bounds ordered, the start (the base's value) inside.
fn param(key: &str, b: [f64; 2], base: &toml::Table, model: &Path) -> Result<Param, FitRule> {
    let [lo, hi] = b;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(FitRule::Bounds { lo, hi });
    }
    let (start, integer, target) = if key.starts_with("model.") {
        let e = AttributeEdit::parse(key, 0.0).map_err(FitRule::Attribute)?;
        let mut spec = mujoco_rs::prelude::MjSpec::from_xml(model).map_err(|e| FitRule::Model(e.to_string()))?;
        let v = attribute::read(&mut spec, &e).map_err(|e| FitRule::Model(e.to_string()))?;
        (v, false, Target::Model(e))
    } else {
        match get_path(base, key) {
            Some(toml::Value::Float(v)) => (*v, false, Target::Scenario),
            Some(toml::Value::Integer(v)) => (*v as f64, true, Target::Scenario),
            Some(other) => {
                return Err(FitRule::NotANumber {
                    found: other.to_string(),
                });
            }
            None => return Err(no_start(key, base)),
        }
    };
    if integer && (lo.fract() != 0.0 || hi.fract() != 0.0 || hi - lo > 64.0) {
        return Err(FitRule::IntegerBounds { lo, hi });
    }
    if !(start >= lo && start <= hi) {
        return Err(FitRule::StartOutside { start, lo, hi });
    }
    Ok(Param {
        key: key.into(),
        lo,
        hi,
        start,
        integer,
        target,
    })
}

/// `rec` cut into segments of `seg` periods after a pre-roll of `warm`, each with its
/// starting states (see the module comment); a last piece shorter than a segment is left.
fn prepare(rec: Recording, seg: usize, warm: usize, window: usize) -> Prepared {
    let n = rec.positions.len();
    let mut segments = vec![];
    let mut s = warm;
    while s + seg < n {
        segments.push(seg_at(&rec, s, seg, warm, window));
        s += seg;
    }
    Prepared { rec, segments }
}

/// The segment of `rec` from row `start`, `len` periods, with its states estimated at its
/// start and where its pre-roll of `warm` starts (clipped at the first row).
fn seg_at(rec: &Recording, start: usize, len: usize, warm: usize, window: usize) -> Seg {
    Seg {
        start,
        len,
        state: state_at(&rec.positions, start, window, rec.ts),
        warm_state: state_at(&rec.positions, start - warm.min(start), window, rec.ts),
    }
}

/// Position and velocity at row `i` from a least-squares cubic over rows `i ± w`
/// (clipped at the ends).
pub(crate) fn state_at(x: &[f64], i: usize, w: usize, ts: f64) -> [f64; 2] {
    let lo = i.saturating_sub(w);
    let hi = (i + w).min(x.len() - 1);
    // Normal equations of Σ c_p·τ^p in τ = (k − i)/w, about x[i] for conditioning.
    let mut m = nalgebra::Matrix4::zeros();
    let mut r = nalgebra::Vector4::zeros();
    let scale = w.max(1) as f64;
    for (k, &xk) in x.iter().enumerate().take(hi + 1).skip(lo) {
        let tau = (k as f64 - i as f64) / scale;
        let phi = nalgebra::Vector4::new(1.0, tau, tau * tau, tau * tau * tau);
        m += phi * phi.transpose();
        r += phi * (xk - x[i]);
    }
    let c = m.lu().solve(&r).unwrap_or_else(nalgebra::Vector4::zeros);
    [x[i] + c[0], c[1] / (scale * ts)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_typo_is_told_from_a_key_the_base_leaves_out() {
        assert_eq!(edit_distance("static_rato", "static_ratio"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        let names: Vec<String> = ["shape", "static_ratio", "stribeck_velocity"]
            .map(String::from)
            .to_vec();
        assert_eq!(nearest("static_rato", &names), ["static_ratio"]);
        assert_eq!(nearest("zzzzzzzzzz", &names), names, "none near: all of them");
        let base: toml::Table =
            toml::from_str("name = \"b\"\n[effects]\nfriction = { shape = \"lugre\", static_ratio = 1.5 }\n").unwrap();
        match no_start("effects.friction.static_rato", &base) {
            FitRule::UnknownKey { given, nearest } => {
                assert_eq!(given, "static_rato");
                assert_eq!(nearest, ["static_ratio"]);
            }
            other => panic!("{other:?}"),
        }
        // A key the schema has that this base leaves out is no typo.
        assert_eq!(no_start("effects.cogging.amplitude", &base), FitRule::NoStart);
    }
}
