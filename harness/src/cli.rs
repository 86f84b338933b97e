//! The command line. `main()` maps outcomes to exit codes: 0 success, 1 a check failed,
//! 2 an error (bad input, a run that diverged, an unwritable output), never a panic.
//!
//! - `compare`: the paper's comparative experiments I and II (scenarios/exp1.toml,
//!   scenarios/exp2.toml): Table I beside the paper's, the findings, C3's estimates beside
//!   the ground truth and Fig. 5, figures 4-9, summary.json and report.html in `--out`.
//! - `run FILE.toml`: any scenario, with the same outputs for its controllers.
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::{Args, Parser, Subcommand};

use crate::model::Substeps;
use crate::report;
use crate::runner::{self, RunOutcome};
use crate::scenario::Scenario;

#[derive(Parser, Debug)]
#[command(name = "gantry-suite", version, about = "MuJoCo-backed validation suite for precision motion controllers")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Args, Debug, Clone)]
struct Common {
    /// Output folder for summary.json, figures and report.html.
    #[arg(long, default_value = "out")]
    out: PathBuf,
    /// Physics substeps per control period (overrides the scenarios').
    #[arg(long, conflicts_with = "timestep")]
    substeps: Option<usize>,
    /// Physics timestep (s), which must divide the control period (overrides the scenarios').
    #[arg(long)]
    timestep: Option<f64>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    jobs: Option<usize>,
}

impl Common {
    fn substeps(&self) -> Option<Substeps> {
        match (self.substeps, self.timestep) {
            (Some(n), _) => Some(Substeps::Count(n)),
            (None, Some(dt)) => Some(Substeps::Timestep(dt)),
            (None, None) => None,
        }
    }
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The main job: the paper's comparative experiments I and II, beside the paper's figures.
    Compare {
        #[command(flatten)]
        common: Common,
        /// Folder with exp1.toml and exp2.toml (default: this repository's scenarios/).
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// MJCF model for both experiments (default: each scenario's own).
        #[arg(long)]
        model: Option<PathBuf>,
    },
    /// Runs one scenario file.
    Run {
        /// The scenario (TOML).
        file: PathBuf,
        #[command(flatten)]
        common: Common,
    },
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() { ExitCode::from(2) } else { ExitCode::SUCCESS };
        }
    };
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

/// The repository's scenarios/ folder.
pub fn default_scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join("scenarios")
}

fn set_jobs(jobs: Option<usize>) -> anyhow::Result<()> {
    if let Some(n) = jobs {
        if n == 0 {
            anyhow::bail!("--jobs = 0: must be at least 1");
        }
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global()?;
    }
    Ok(())
}

fn progress_line(o: &RunOutcome) {
    let t = o.result.truth.scaled(1e6);
    println!("  [{}] {:<4} done in {:5.2} s: ‖e‖₂ = {:8.3} µm, ‖e‖∞ = {:8.3} µm", o.scenario, o.controller, o.wall_s, t.rms, t.max);
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    let start = Instant::now();
    match cli.command {
        Command::Compare { common, scenarios, model } => {
            set_jobs(common.jobs)?;
            let dir = scenarios.unwrap_or_else(default_scenarios_dir);
            let mut list = vec![Scenario::load(&dir.join("exp1.toml"))?, Scenario::load(&dir.join("exp2.toml"))?];
            if let Some(m) = &model {
                for s in &mut list {
                    s.model_path = m.clone();
                }
            }
            report::prepare_out_dir(&common.out)?;
            let n_runs: usize = list.iter().map(|s| s.file.controllers.len()).sum();
            println!(
                "compare: Experiment I ({}) and II ({}), {n_runs} runs of {} s on {} thread(s)",
                list[0].path.display(),
                list[1].path.display(),
                list[0].file.duration,
                rayon::current_num_threads()
            );
            let outs = runner::run_all(&list, common.substeps(), &progress_line)?;
            let mut text = String::new();
            text.push_str(&format!(
                "model {} ({} physics substep(s) per Ts, dt = {} s)\n\n",
                outs[0].model_path.display(),
                outs[0].substeps,
                outs[0].timestep
            ));
            text.push_str(&report::table_one(&outs));
            text.push('\n');
            let findings = report::findings(&outs);
            text.push_str(&report::findings_text(&findings));
            text.push('\n');
            for o in outs.iter().filter(|o| o.controller == "C3" || o.controller == "C4") {
                text.push_str(&report::estimates_table(o));
                text.push('\n');
            }
            print!("\n{text}");
            println!("writing {} ...", common.out.display());
            let files = report::write_outputs(&common.out, "gantry-suite: the paper's comparative experiments", &list, &outs, true, &text, serde_json::json!({}))?;
            println!("wrote {} files: {}", files.len(), common.out.join("report.html").display());
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(ExitCode::SUCCESS)
        }
        Command::Run { file, common } => {
            set_jobs(common.jobs)?;
            let sc = Scenario::load(&file)?;
            report::prepare_out_dir(&common.out)?;
            println!("run {}: {} controller(s), {} s", file.display(), sc.file.controllers.len(), sc.file.duration);
            let list = vec![sc];
            let outs = runner::run_all(&list, common.substeps(), &progress_line)?;
            let mut text = String::new();
            for o in &outs {
                let (t, m) = (o.result.truth.scaled(1e6), o.result.measured.scaled(1e6));
                text.push_str(&format!(
                    "{:<6} ‖e‖₂ = {:8.3} µm  ‖e‖∞ = {:8.3} µm  (measured {:.3} / {:.3})\n",
                    o.controller, t.rms, t.max, m.rms, m.max
                ));
            }
            text.push('\n');
            for o in outs.iter().filter(|o| !o.theta_names.is_empty()) {
                text.push_str(&report::estimates_table(o));
                text.push('\n');
            }
            print!("\n{text}");
            let title = format!("gantry-suite: {}", list[0].file.name);
            let files = report::write_outputs(&common.out, &title, &list, &outs, false, &text, serde_json::json!({}))?;
            println!("wrote {} files: {}", files.len(), common.out.join("report.html").display());
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(ExitCode::SUCCESS)
        }
    }
}
