//! The command line's shape (clap): the commands, their flags, and the flags they share.
// The doc comments below are `--help` text, written for a terminal, not for rustdoc.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]
use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

pub mod reference;
use harness::plant::model::Substeps;
use harness::studies::sweep::Shard;

/// The command line (clap's): the command and the flags every command takes.
#[derive(Parser, Debug)]
#[command(
    name = "gantry-suite",
    version,
    about = "MuJoCo-backed validation suite for precision motion controllers"
)]
pub struct Cli {
    /// The command.
    #[command(subcommand)]
    pub command: Command,
    /// A default of one controller parameter for every [[controllers]] entry of the given
    /// kinds in every scenario the command loads (a key an entry sets itself keeps its
    /// value): KIND[,KIND...].KEY=VALUE, VALUE in TOML. Repeatable. E.g. C1, C2 and C4 under the other reading of their E bound:
    /// --params 'c1,c2,c4.theta_min=[0.7,0.1,1.0,-2.0]' --params 'c1,c2,c4.theta_max=[1.0,0.4,2.0,2.0]'
    #[arg(long = "params", global = true, value_name = "KINDS.KEY=VALUE")]
    pub params: Vec<String>,
}

/// Flags every command that runs something has.
#[derive(Args, Debug, Clone)]
pub struct Common {
    /// Output folder (default: out/, out/ablation/ for ablation, out/sweep/ for sweep and merge).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run foreign controllers (FMUs, Python classes) in this process, not each run in a
    /// worker process of its own. Faster to start, but a crash, a hang or a runaway
    /// allocation in their code then takes the whole command down, and nothing limits what
    /// it may write or send. (A Python class needs the wheel's `gantry-suite` for this.)
    #[arg(long)]
    pub in_process: bool,
    /// Wall time (s) a foreign controller's run may take before its worker is killed
    /// (status timed_out); overrides the scenarios' `run_timeout`. Default: no limit.
    #[arg(long, value_name = "SECS")]
    pub run_timeout: Option<f64>,
    /// Address space (MB) of a foreign controller's worker; past it the run is
    /// out_of_memory [default: 4096].
    #[arg(long, value_name = "MB")]
    pub run_memory: Option<u64>,
    /// Refuse to run an FMU or a Python class unless every limit of its worker can hold
    /// (Landlock, seccomp): exit 2, naming what this machine's kernel lacks. For CI that runs
    /// other people's FMUs.
    #[arg(long)]
    pub require_sandbox: bool,
    /// A file or folder the workers of FMUs and Python classes may read besides the system's
    /// files, their own folders and the files the scenario names. Repeatable; each run's
    /// record in summary.json lists what was added.
    #[arg(long, value_name = "PATH")]
    pub allow_read: Vec<PathBuf>,
    /// Seconds the runs may take to stop after SIGTERM or SIGINT before they are killed; the
    /// command then writes what finished and exits 143 (130) [default: 3].
    #[arg(long, value_name = "SECS")]
    pub grace: Option<f64>,
}

impl Common {
    /// `--out`, or the command's default.
    pub fn out_or(&self, default: &str) -> PathBuf {
        self.out.clone().unwrap_or_else(|| PathBuf::from(default))
    }
}

/// The physics override of `compare`, `run` and `check`.
#[derive(Args, Debug, Clone)]
pub struct PhysicsFlags {
    /// Physics substeps per control period (overrides the scenarios').
    #[arg(long, conflicts_with = "timestep")]
    pub substeps: Option<usize>,
    /// Physics timestep (s), which must divide the control period (overrides the scenarios').
    #[arg(long)]
    pub timestep: Option<f64>,
}

impl PhysicsFlags {
    /// The flags as the substeps every scenario runs with (none: the scenarios' own).
    pub fn substeps(&self) -> Option<Substeps> {
        match (self.substeps, self.timestep) {
            (Some(n), _) => Some(Substeps::Count(n)),
            (None, Some(dt)) => Some(Substeps::Timestep(dt)),
            (None, None) => None,
        }
    }
}

/// The MCAP logs of `compare`, `run` and `check`.
#[derive(Args, Debug, Clone)]
pub struct LogFlags {
    /// Do not write an MCAP log per run.
    #[arg(long)]
    pub no_mcap: bool,
    /// Log every N-th control tick only (1 = all, 5 kHz).
    #[arg(long, default_value_t = 1)]
    pub mcap_decimate: usize,
}

/// The commands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// The main job: the paper's comparative experiments I and II, beside the paper's figures.
    Compare(CompareArgs),
    /// Runs one scenario file.
    Run(RunArgs),
    /// Runs a validation spec: exit 0 when every bar passes (and, with --baseline, no metric
    /// got worse), 1 when one fails, 2 on an error. Writes summary.json, a result folder that
    /// can serve as the next baseline.
    Check(CheckArgs),
    /// Table I with each hardware effect of a profile alone and all together (default profile:
    /// scenarios/hardware_like.toml), beside the paper's hardware figures.
    Ablation(AblationArgs),
    /// Runs a parameter sweep (grid or seeded random) in parallel: one row per (variant,
    /// controller) in sweep.csv and sweep.json, and a plot of the chosen metric.
    Sweep(SweepArgs),
    /// Identifies the plant of a base scenario from recorded runs (CSV or the suite's MCAP
    /// logs) by replaying them segment by segment, and checks it on recordings held out:
    /// fit.json (values, standard errors, 95 % intervals, correlations), fitted.toml (and
    /// fitted.xml) that every command takes, replay/*.csv and fit.html.
    Fit(FitArgs),
    /// Writes an excitation reference for a stage, to run on the hardware with its own
    /// controller and record for `fit`: slow reversals across the travel (friction, the
    /// dead-zone), then a multisine (inertia, damping), inside the travel and the command range.
    Excite(ExciteArgs),
    /// Joins the parts of a sharded sweep (their sweep.json files or folders) into the table
    /// of the unsplit sweep, with its plot.
    Merge(MergeArgs),
    /// What changed between two result folders (their summary.json: every run's metrics) or
    /// two MCAP logs of a run (the metrics, and where the error traces part, with a figure).
    /// A run is matched by scenario, controller and substeps, or by scenario and controller
    /// alone where each folder has it once (said, with both substep counts). Exit 0 when
    /// nothing differs, 1 when a compared figure does, 3 when none does but some runs are in
    /// one folder only (listed), 2 on an error.
    Diff(DiffArgs),
    /// A long run for its memory and speed: one controller of a scenario (default: C3 of
    /// Experiment I) for `--duration` simulated seconds without logs, printing the resident
    /// memory and the throughput every `--every` simulated seconds.
    Soak(SoakArgs),
    /// Writes a scenario and a spec for a model of one's own: introspects the MJCF (its
    /// drivable slide joints and motors, each axis's M, B, A, E and gravity, the truth θ for
    /// the dead-zone) and explains each value it chose (Ω, θ(0), H of Lemma 2).
    Init(InitArgs),
    /// Writes the scenario's plant (MuJoCo's gantry with its dead-zone, payloads, mechanisms
    /// and effects) as an FMI 2.0 co-simulation FMU, for a controller in Simulink,
    /// OpenModelica or Python (fmpy): inputs the command of each driven axis, outputs the
    /// encoder, the true state, the tool point and the dead-zone's output.
    ExportFmu(ExportFmuArgs),
    /// The worker process of a foreign controller's run (the suite starts it itself; see
    /// harness::run::isolate).
    #[command(name = "__worker", hide = true)]
    Worker,
    /// Describes a `kind = "python"` entry from inside Python (the suite starts it itself;
    /// see src/python_kind.rs).
    #[command(name = "__describe", hide = true)]
    Describe,
    /// Reads a run's MCAP log back: recomputes its metrics from the log alone, says whether
    /// the file is complete, and can regenerate the run's figures.
    Review(ReviewArgs),
}

/// The arguments of `compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// The flags every command has.
    #[command(flatten)]
    pub common: Common,
    /// The physics step.
    #[command(flatten)]
    pub physics: PhysicsFlags,
    /// The MCAP logs.
    #[command(flatten)]
    pub logs: LogFlags,
    /// Folder with exp1.toml and exp2.toml (default: this repository's scenarios/).
    #[arg(long)]
    pub scenarios: Option<PathBuf>,
    /// MJCF model for both experiments (default: each scenario's own).
    #[arg(long)]
    pub model: Option<PathBuf>,
}

/// The arguments of `run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The scenario (TOML).
    pub file: PathBuf,
    /// The flags every command has.
    #[command(flatten)]
    pub common: Common,
    /// The physics step.
    #[command(flatten)]
    pub physics: PhysicsFlags,
    /// The MCAP logs.
    #[command(flatten)]
    pub logs: LogFlags,
}

/// The arguments of `check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The spec (TOML); default: specs/paper.toml.
    pub spec: Option<PathBuf>,
    /// JUnit XML report (default: <out>/junit.xml).
    #[arg(long)]
    pub junit: Option<PathBuf>,
    /// A previous result folder (or its summary.json): fail when a run's metric is worse
    /// than there by more than the tolerance.
    #[arg(long)]
    pub baseline: Option<PathBuf>,
    /// How much worse a metric may get against the baseline (a spec's [baseline]
    /// tolerance table overrides it per metric).
    #[arg(long, default_value = "5%", value_parser = parse_percent)]
    pub tolerance: harness::judge::baseline::Percent,
    /// Also write this check's figures as a baseline file (every run's metrics, no paths:
    /// the file to commit, as specs/baselines/ holds).
    #[arg(long)]
    pub save_baseline: Option<PathBuf>,
    /// The physics step, as `run` takes it (it replaces a spec's substeps lists).
    #[command(flatten)]
    pub physics: PhysicsFlags,
    /// The MCAP logs, one per run, as `run` writes them.
    #[command(flatten)]
    pub logs: LogFlags,
    /// The flags every command has.
    #[command(flatten)]
    pub common: Common,
}

/// The arguments of `ablation`.
#[derive(Args, Debug)]
pub struct AblationArgs {
    /// The profile (TOML with [effects] and optional [[extra]] rows).
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// Folder with exp1.toml and exp2.toml (default: this repository's scenarios/).
    #[arg(long)]
    pub scenarios: Option<PathBuf>,
    /// The flags every command has.
    #[command(flatten)]
    pub common: Common,
}

/// The arguments of `sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The sweep file (TOML).
    pub file: PathBuf,
    /// The flags every command has.
    #[command(flatten)]
    pub common: Common,
    /// Run part I of N only (1 <= I <= N), for a batch scheduler; `merge` joins the parts.
    /// `auto/N` takes I from the scheduler: Slurm's `SLURM_ARRAY_TASK_ID` counted from
    /// `SLURM_ARRAY_TASK_MIN`, or Kubernetes' 0-based `JOB_COMPLETION_INDEX`.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<ShardArg>,
    /// Keep the rows an earlier, interrupted run of this sweep finished into the same
    /// --out (its rows/ folder), and run only the others.
    #[arg(long)]
    pub resume: bool,
}

/// The arguments of `fit`.
#[derive(Args, Debug)]
pub struct FitArgs {
    /// The fit file (TOML).
    pub file: PathBuf,
    /// Output folder [default: out/fit].
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Worker threads (default: one per core). The fit is the same on any number.
    #[arg(long)]
    pub jobs: Option<usize>,
}

/// The arguments of `excite`.
#[derive(Args, Debug)]
pub struct ExciteArgs {
    /// The scenario of the stage (its model's travel, its dead-zone, its Ts).
    pub scenario: PathBuf,
    /// The CSV to write (t, x_d).
    #[arg(long)]
    pub out: PathBuf,
    /// Its length (s).
    #[arg(long, default_value_t = 30.0)]
    pub duration: f64,
}

/// The arguments of `merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The parts.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// Output folder (default: out/sweep/).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The arguments of `diff`.
#[derive(Args, Debug)]
pub struct DiffArgs {
    /// The earlier result folder, summary.json or .mcap log.
    pub a: PathBuf,
    /// The later one.
    pub b: PathBuf,
    /// Logs: the error traces part where they differ by more than this (µm).
    #[arg(long, default_value_t = 0.01)]
    pub threshold: f64,
    /// Folder for the logs' figure (default: out/diff/).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The arguments of `soak`.
#[derive(Args, Debug)]
pub struct SoakArgs {
    /// The scenario (default: scenarios/exp1.toml).
    #[arg(long)]
    pub scenario: Option<PathBuf>,
    /// Its controller to run (default: C3, or the first).
    #[arg(long)]
    pub controller: Option<String>,
    /// Simulated time (s).
    #[arg(long, default_value_t = 3600.0)]
    pub duration: f64,
    /// A line every this many simulated seconds.
    #[arg(long, default_value_t = 300.0)]
    pub every: f64,
}

/// The arguments of `init`.
#[derive(Args, Debug)]
pub struct InitArgs {
    /// The MJCF model.
    pub model: PathBuf,
    /// An axis to drive, `y=JOINT:ACTUATOR` or `x=JOINT:ACTUATOR` (default: the joint
    /// `y`, or the model's only drivable slide).
    #[arg(long = "axis", value_name = "AXIS=JOINT:ACTUATOR")]
    pub axes: Vec<String>,
    /// The simulated dead-zone `m_r,b_r,m_l,b_l` (volts; default: the paper's (36)).
    #[arg(long, value_name = "M_R,B_R,M_L,B_L")]
    pub dead_zone: Option<String>,
    /// The largest payload (kg) on the Y carriage that Ω must contain.
    #[arg(long, default_value_t = 0.0)]
    pub payload: f64,
    /// A joint nobody drives to weld where qpos0 puts it (a pole on a cart, a floating
    /// base): the scenario's plant.lock. Repeat for several.
    #[arg(long = "lock", value_name = "JOINT")]
    pub lock: Vec<String>,
    /// The scenario's name (default: the model file's stem).
    #[arg(long)]
    pub name: Option<String>,
    /// Where to write <name>.toml and spec.toml (must not hold them already).
    #[arg(long)]
    pub out: PathBuf,
}

/// The arguments of `export-fmu`.
#[derive(Args, Debug)]
pub struct ExportFmuArgs {
    /// The scenario (TOML); its controllers are not part of the FMU.
    pub scenario: PathBuf,
    /// The .fmu to write (replaced if it exists).
    #[arg(long)]
    pub out: PathBuf,
}

/// The arguments of `review`.
#[derive(Args, Debug)]
pub struct ReviewArgs {
    /// The log (.mcap).
    pub file: PathBuf,
    /// Write the run's figures into this folder.
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Print the recomputed figures as JSON (the fields of summary.json).
    #[arg(long)]
    pub json: bool,
    /// Draw these logged signals, TOPIC.FIELD separated by commas
    /// (`/tracking_error.true_um,/control.w`), as PNG and SVG: `<log>_signals.*`.
    #[arg(long, value_delimiter = ',')]
    pub plot: Vec<String>,
    /// Export the --plot signals to this CSV file (k, t, one column per signal).
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// The signals from this simulated time (s).
    #[arg(long)]
    pub from: Option<f64>,
    /// The signals up to this simulated time (s).
    #[arg(long)]
    pub to: Option<f64>,
    /// Where --plot's figures go (default: the log's folder).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `--shard I/N`, or `auto/N` resolved from the scheduler's environment when the command runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShardArg {
    /// `I/N`.
    Fixed(Shard),
    /// `auto/N`.
    Auto {
        /// N.
        count: usize,
    },
}

impl ShardArg {
    /// The shard, `auto` resolved from `var` (the process's environment): Slurm's
    /// `SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN` (the array's base, 0 when unset), else
    /// `JOB_COMPLETION_INDEX` (0-based), as part `index + 1` of `count`.
    pub fn resolve(self, var: impl Fn(&str) -> Option<String>) -> Result<Shard, String> {
        let count = match self {
            ShardArg::Fixed(s) => return Ok(s),
            ShardArg::Auto { count } => count,
        };
        let num = |name: &str| -> Result<Option<i64>, String> {
            match var(name) {
                None => Ok(None),
                Some(v) => v
                    .trim()
                    .parse::<i64>()
                    .map(Some)
                    .map_err(|_| format!("--shard auto/{count}: {name} = '{v}' is not a whole number")),
            }
        };
        let (index0, from) = if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            (
                id - min,
                format!("SLURM_ARRAY_TASK_ID = {id} from SLURM_ARRAY_TASK_MIN = {min}"),
            )
        } else if let Some(i) = num("JOB_COMPLETION_INDEX")? {
            (i, format!("JOB_COMPLETION_INDEX = {i}"))
        } else {
            return Err(format!(
                "--shard auto/{count}: neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX is set; give the part as I/{count}"
            ));
        };
        if index0 < 0 || index0 as usize >= count {
            return Err(format!(
                "--shard auto/{count}: {from} is part {} of {count}, which does not exist",
                index0 + 1
            ));
        }
        Ok(Shard {
            index: index0 as usize + 1,
            count,
        })
    }
}

fn parse_shard(s: &str) -> Result<ShardArg, String> {
    if let Some(n) = s.strip_prefix("auto/") {
        return match n.trim().parse::<usize>() {
            Ok(count) if count > 0 => Ok(ShardArg::Auto { count }),
            _ => Err(format!("'{s}': expected auto/N with N >= 1, for example auto/4")),
        };
    }
    s.parse().map(ShardArg::Fixed)
}

fn parse_percent(s: &str) -> Result<harness::judge::baseline::Percent, String> {
    s.parse()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env<'a>(vars: &'a [(&'a str, &'a str)]) -> impl Fn(&str) -> Option<String> + 'a {
        move |k| vars.iter().find(|(n, _)| *n == k).map(|(_, v)| v.to_string())
    }

    #[test]
    fn auto_shards_come_from_slurm_or_kubernetes() {
        let auto = parse_shard("auto/3").unwrap();
        let s = |index| Shard { index, count: 3 };
        // A 1-based Slurm array (--array=1-3) and a 0-based one (--array=0-2).
        assert_eq!(
            auto.resolve(env(&[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "1")])),
            Ok(s(1))
        );
        assert_eq!(
            auto.resolve(env(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_MIN", "1")])),
            Ok(s(3))
        );
        assert_eq!(
            auto.resolve(env(&[("SLURM_ARRAY_TASK_ID", "0"), ("SLURM_ARRAY_TASK_MIN", "0")])),
            Ok(s(1))
        );
        // Kubernetes' Indexed Job: 0-based.
        assert_eq!(auto.resolve(env(&[("JOB_COMPLETION_INDEX", "2")])), Ok(s(3)));
        let e = auto.resolve(env(&[("JOB_COMPLETION_INDEX", "3")])).unwrap_err();
        assert!(e.contains("part 4 of 3"), "{e}");
        let e = auto.resolve(env(&[])).unwrap_err();
        assert!(
            e.contains("neither SLURM_ARRAY_TASK_ID nor JOB_COMPLETION_INDEX"),
            "{e}"
        );
        assert!(parse_shard("auto/0").is_err());
        assert_eq!(parse_shard("2/4"), Ok(ShardArg::Fixed(Shard { index: 2, count: 4 })));
    }
}
