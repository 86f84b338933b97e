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
#[command(
    name = "gantry-suite",
    version,
    about = "MuJoCo-backed validation suite for precision motion controllers"
)]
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
    /// Do not write an MCAP log per run.
    #[arg(long)]
    no_mcap: bool,
    /// Log every N-th control tick only (1 = all, 5 kHz).
    #[arg(long, default_value_t = 1)]
    mcap_decimate: usize,
}

impl Common {
    fn logging(&self) -> anyhow::Result<Option<runner::Logging>> {
        if self.no_mcap {
            return Ok(None);
        }
        if self.mcap_decimate == 0 {
            anyhow::bail!("--mcap-decimate = 0: must be at least 1");
        }
        Ok(Some(runner::Logging {
            dir: self.out.clone(),
            options: crate::mcaplog::LogOptions {
                decimate: self.mcap_decimate,
                ..Default::default()
            },
        }))
    }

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
    /// Runs a validation spec: exit 0 when every bar passes, 1 when one fails, 2 on an error.
    Check {
        /// The spec (TOML); default: specs/paper.toml.
        spec: Option<PathBuf>,
        /// JUnit XML report (default: <out>/junit.xml).
        #[arg(long)]
        junit: Option<PathBuf>,
        /// Folder for the reports.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Table I with each hardware effect of a profile alone and all together (default profile:
    /// scenarios/hardware_like.toml), beside the paper's hardware figures.
    Ablation {
        /// The profile (TOML with [effects] and optional [[extra]] rows).
        #[arg(long)]
        profile: Option<PathBuf>,
        /// Folder with exp1.toml and exp2.toml (default: this repository's scenarios/).
        #[arg(long)]
        scenarios: Option<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/ablation")]
        out: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Runs a parameter sweep (grid or seeded random) in parallel: one row per (variant,
    /// controller) in sweep.csv and sweep.json, and a plot of the chosen metric.
    Sweep {
        /// The sweep file (TOML).
        file: PathBuf,
        /// Output folder.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Worker threads (default: one per core).
        #[arg(long)]
        jobs: Option<usize>,
        /// Run part I of N only (1 <= I <= N), for a batch scheduler; `merge` joins the parts.
        #[arg(long, value_parser = parse_shard)]
        shard: Option<crate::sweep::Shard>,
    },
    /// Joins the parts of a sharded sweep (their sweep.json files or folders) into the table
    /// of the unsplit sweep, with its plot.
    Merge {
        /// The parts.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
    },
    /// Reads a run's MCAP log back: recomputes its metrics from the log alone, says whether
    /// the file is complete, and can regenerate the run's figures.
    Review {
        /// The log (.mcap).
        file: PathBuf,
        /// Write the run's figures into this folder.
        #[arg(long)]
        plots: Option<PathBuf>,
        /// Print the recomputed figures as JSON (the fields of summary.json).
        #[arg(long)]
        json: bool,
    },
}

pub fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(2)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    // Ctrl-C: every running loop stops at its next tick and finishes its log.
    let _ = ctrlc::set_handler(|| {
        eprintln!("\ninterrupt: stopping the runs and finishing their logs ...");
        crate::sim::request_stop();
    });
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            if let Some(crate::HarnessError::Interrupted { .. }) = e.downcast_ref::<crate::HarnessError>() {
                eprintln!("interrupted: {e:#}; every log written so far was finished properly (status 'interrupted')");
                return ExitCode::from(130);
            }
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

fn parse_shard(s: &str) -> Result<crate::sweep::Shard, String> {
    s.parse()
}

fn progress_line(o: &RunOutcome) {
    let t = o.result.truth.scaled(1e6);
    println!(
        "  [{}] {:<4} done in {:5.2} s: ‖e‖₂ = {:8.3} µm, ‖e‖∞ = {:8.3} µm",
        o.scenario, o.controller, o.wall_s, t.rms, t.max
    );
}

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    let start = Instant::now();
    match cli.command {
        Command::Compare {
            common,
            scenarios,
            model,
        } => {
            set_jobs(common.jobs)?;
            let dir = scenarios.unwrap_or_else(default_scenarios_dir);
            let mut list = vec![
                Scenario::load(&dir.join("exp1.toml"))?,
                Scenario::load(&dir.join("exp2.toml"))?,
            ];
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
            let outs = runner::run_all_logged(&list, common.substeps(), common.logging()?.as_ref(), &progress_line)?;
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
            let files = report::write_outputs(
                &common.out,
                "gantry-suite: the paper's comparative experiments",
                &list,
                &outs,
                true,
                &text,
                serde_json::json!({}),
            )?;
            println!(
                "wrote {} files: {}",
                files.len(),
                common.out.join("report.html").display()
            );
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(ExitCode::SUCCESS)
        }
        Command::Run { file, common } => {
            set_jobs(common.jobs)?;
            let sc = Scenario::load(&file)?;
            report::prepare_out_dir(&common.out)?;
            println!(
                "run {}: {} controller(s), {} s",
                file.display(),
                sc.file.controllers.len(),
                sc.file.duration
            );
            let list = vec![sc];
            let outs = runner::run_all_logged(&list, common.substeps(), common.logging()?.as_ref(), &progress_line)?;
            let mut text = String::new();
            for o in &outs {
                let (t, m) = (o.result.truth.scaled(1e6), o.result.measured.scaled(1e6));
                text.push_str(&format!(
                    "{:<6} ‖e‖₂ = {:8.3} µm  ‖e‖∞ = {:8.3} µm  (measured {:.3} / {:.3})\n",
                    o.controller, t.rms, t.max, m.rms, m.max
                ));
            }
            text.push('\n');
            let cross = report::cross_axis_table(&outs);
            if !cross.is_empty() {
                text.push_str(&cross);
                text.push('\n');
            }
            for o in outs.iter().filter(|o| !o.theta_names.is_empty()) {
                text.push_str(&report::estimates_table(o));
                text.push('\n');
            }
            print!("\n{text}");
            let title = format!("gantry-suite: {}", list[0].file.name);
            let files = report::write_outputs(&common.out, &title, &list, &outs, false, &text, serde_json::json!({}))?;
            println!(
                "wrote {} files: {}",
                files.len(),
                common.out.join("report.html").display()
            );
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(ExitCode::SUCCESS)
        }
        Command::Review { file, plots, json } => review(&file, plots.as_deref(), json),
        Command::Sweep { file, out, jobs, shard } => {
            set_jobs(jobs)?;
            let plan = crate::sweep::Plan::load(&file)?;
            report::prepare_out_dir(&out)?;
            let todo = (0..plan.rows.len())
                .filter(|i| shard.is_none_or(|s| s.contains(*i)))
                .count();
            println!(
                "sweep {}: {} rows ({} parameter(s) × controllers){}, {} threads",
                file.display(),
                plan.rows.len(),
                plan.params.len(),
                shard
                    .map(|s| format!(", shard {}/{}: {todo} rows", s.index, s.count))
                    .unwrap_or_default(),
                rayon::current_num_threads()
            );
            let table = plan.run(shard, true)?;
            print!("{}", table.summary());
            let files = table.write(&out)?;
            let failed = table.rows.iter().filter(|r| r.status != "ok").count();
            if failed > 0 {
                println!("{failed} row(s) did not finish (see their status)");
            }
            println!(
                "wrote {}",
                files
                    .iter()
                    .map(|f| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(ExitCode::SUCCESS)
        }
        Command::Ablation {
            profile,
            scenarios,
            out,
            jobs,
        } => {
            set_jobs(jobs)?;
            let dir = scenarios.unwrap_or_else(default_scenarios_dir);
            let profile_path = profile.unwrap_or_else(|| default_scenarios_dir().join("hardware_like.toml"));
            let prof = crate::ablation::Profile::load(&profile_path)?;
            let exp1 = Scenario::load(&dir.join("exp1.toml"))?;
            let exp2 = Scenario::load(&dir.join("exp2.toml"))?;
            report::prepare_out_dir(&out)?;
            let rows = prof.rows();
            println!(
                "ablation {}: {} rows × 6 runs, {} threads",
                profile_path.display(),
                rows.len(),
                rayon::current_num_threads()
            );
            let table = crate::ablation::run(&exp1, &exp2, &prof)?;
            let text = crate::ablation::text(&table);
            print!("\n{text}");
            let files = crate::ablation::write(&out, &table, &text, &profile_path)?;
            println!(
                "\nwrote {}",
                files
                    .iter()
                    .map(|f| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(ExitCode::SUCCESS)
        }
        Command::Merge { parts, out } => {
            let table = crate::sweep::merge(&parts)?;
            report::prepare_out_dir(&out)?;
            let files = table.write(&out)?;
            println!(
                "merged {} part(s): {} rows of sweep {}",
                parts.len(),
                table.rows.len(),
                table.sweep
            );
            println!(
                "wrote {}",
                files
                    .iter()
                    .map(|f| f.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { spec, junit, out, jobs } => {
            set_jobs(jobs)?;
            let path = spec.unwrap_or_else(crate::check::default_spec_path);
            let spec = crate::check::Spec::load(&path)?;
            report::prepare_out_dir(&out)?;
            let junit = junit.unwrap_or_else(|| out.join("junit.xml"));
            println!(
                "check {}: {} scenario(s), {} bar(s)",
                path.display(),
                spec.scenarios.len(),
                spec.file.bars.len()
            );
            let results = crate::check::evaluate(&spec, &|s: &Scenario, i: usize| s.controller(i), &progress_line)?;
            let text = crate::check::summary_text(&spec, &results);
            print!("\n{text}");
            report::write_atomic(&junit, crate::check::junit_xml(&spec, &results).as_bytes())?;
            println!("JUnit report: {}", junit.display());
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(if results.iter().all(|r| r.pass) {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(1)
            })
        }
    }
}

fn review(file: &Path, plots: Option<&Path>, json: bool) -> anyhow::Result<ExitCode> {
    let log = crate::mcaplog::read_log(file)?;
    let h = &log.header;
    let (t, m) = log.metrics();
    let (t, m) = (t.scaled(1e6), m.scaled(1e6));
    let last_t = log.ticks.last().map_or(0.0, |(k, _)| *k as f64 * h.ts);
    let complete = log.is_complete();
    if json {
        let last = log.ticks.last().map(|(_, t)| t.breakdown).unwrap_or_default();
        let v = serde_json::json!({
            "file": file.display().to_string(),
            "complete": complete,
            "experiment": h.scenario_name,
            "controller": h.controller,
            "rms_um": t.rms, "max_um": t.max,
            "rms_measured_um": m.rms, "max_measured_um": m.max,
            "theta_names": h.theta_names,
            "final_estimates": &last.theta[..last.n_theta as usize],
            "ticks": log.ticks.len(),
            "reaches_t": last_t,
            "tool_point": log.tool_norms(),
            "counts": log.counts,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!(
            "{}: {} / {} (model {}, sha256 {}…)",
            file.display(),
            h.scenario_name,
            h.controller,
            h.model_path,
            &h.model_sha256[..12.min(h.model_sha256.len())]
        );
        for (topic, n) in &log.counts {
            println!("  {topic:<14} {n} messages");
        }
        let status = log
            .end
            .as_ref()
            .and_then(|e| e.get("status"))
            .map_or("none (the run did not end)", |s| s.as_str());
        println!(
            "  run_end status: {status}{}",
            log.end
                .as_ref()
                .and_then(|e| e.get("message"))
                .filter(|m| !m.is_empty())
                .map(|m| format!(": {m}"))
                .unwrap_or_default()
        );
        if complete {
            println!(
                "  complete: {} ticks logged of {} (decimate {}), t = 0 … {last_t:.4} s",
                log.ticks.len(),
                h.steps,
                h.decimate
            );
        } else {
            println!(
                "  INCOMPLETE: {}{}; the data reaches t = {last_t:.4} s ({} ticks of {} planned)",
                if log.has_summary {
                    "finished"
                } else {
                    "no summary section (the file was cut short)"
                },
                log.read_error
                    .as_ref()
                    .map(|e| format!(", reading stopped: {e}"))
                    .unwrap_or_default(),
                log.ticks.len(),
                h.steps
            );
        }
        let approx = if h.decimate > 1 {
            " (decimated log: approximate)"
        } else {
            ""
        };
        println!(
            "  last {} s: ‖e‖₂ = {:.6} µm, ‖e‖∞ = {:.6} µm (true x); {:.6} / {:.6} µm (measured){approx}",
            h.metric_period, t.rms, t.max, m.rms, m.max
        );
        if let Some(c) = log.tool_norms() {
            let f = |n: &crate::metrics::Norms| format!("{:.4} / {:.4}", n.rms, n.max);
            println!(
                "  tool point (RMS / max, µm): X {}, Y {}; induced X {}, Y {}; contour {}",
                f(&c.tool_x),
                f(&c.tool_y),
                f(&c.induced_x),
                f(&c.induced_y),
                f(&c.contour)
            );
        }
    }
    if let Some(dir) = plots {
        report::prepare_out_dir(dir)?;
        let files = report::log_figures(dir, &log)?;
        println!("wrote {} figure files into {}", files.len(), dir.display());
    }
    Ok(if complete { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
