//! `review FILE.mcap`: a run's log read back: how it ended, whether it is complete, its
//! metrics recomputed from the log alone (bit for bit those of the run when the log is not
//! decimated), a two-axis log's tool-point figures, and optionally its figures again; with
//! `--plot TOPIC.FIELD,…` any logged signals drawn (`--from`/`--to` a time window), with
//! `--csv FILE` exported.
use crate::ExitCode;
use crate::cli::ReviewArgs;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use harness::error::SettingError;
use harness::measure::crossaxis::ToolNorms;
use harness::measure::metrics::Norms;
use harness::present::report;
use harness::render::output::{prepare_out_dir, write_atomic};
use harness::render::plots::{self, PALETTE, Panel, Series};
use harness::run::mcaplog::LogContents;
use harness::run::mcaplog::read::{read_bytes, read_log_bytes};
use harness::run::mcaplog::signals::{Signal, read_signals, signals_csv};
use serde::Serialize;

/// `review --json`: the figures of summary.json, recomputed from the log.
#[derive(Serialize)]
struct Reviewed<'a> {
    file: String,
    complete: bool,
    experiment: &'a str,
    controller: &'a str,
    rms_um: f64,
    max_um: f64,
    rms_measured_um: f64,
    max_measured_um: f64,
    theta_names: &'a [String],
    final_estimates: Vec<f64>,
    ticks: usize,
    reaches_t: f64,
    tool_point: Option<ToolNorms>,
    counts: &'a BTreeMap<String, u64>,
}

/// `review --plot … [--csv F] [--from T] [--to T] [--out DIR]`.
#[derive(Debug, Default)]
pub(crate) struct Signals {
    pub paths: Vec<String>,
    pub csv: Option<PathBuf>,
    pub from: Option<f64>,
    pub to: Option<f64>,
    pub out: Option<PathBuf>,
}

impl Signals {
    /// Checks the options together: --csv and a window need signals, a window is ordered.
    fn check(&self) -> Result<(), SettingError> {
        if self.paths.is_empty() {
            for (key, given) in [
                ("--csv", self.csv.is_some()),
                ("--from", self.from.is_some()),
                ("--to", self.to.is_some()),
                ("--out", self.out.is_some()),
            ] {
                if given {
                    return Err(SettingError::new(
                        key,
                        "given",
                        "goes with --plot TOPIC.FIELD[,…], the signals it is about",
                    ));
                }
            }
        }
        for (key, v) in [("--from", self.from), ("--to", self.to)] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(SettingError::new(key, v, "must be a time ≥ 0 (s)"));
            }
        }
        if let (Some(a), Some(b)) = (self.from, self.to)
            && a >= b
        {
            return Err(SettingError::new("--to", b, format!("must be later than --from {a}")));
        }
        Ok(())
    }

    /// The signals of `file` (none without --plot), read before anything is printed: a
    /// path the log lacks stops the command first.
    fn read(&self, file: &Path, bytes: &[u8]) -> anyhow::Result<Vec<Signal>> {
        if self.paths.is_empty() {
            return Ok(vec![]);
        }
        let signals = read_signals(file, bytes, &self.paths, self.from, self.to)?;
        if let Some(s) = signals.iter().find(|s| s.samples.is_empty()) {
            anyhow::bail!(
                "{}: signal {} has no samples between {} and {} s",
                file.display(),
                s.path,
                self.from.unwrap_or(0.0),
                self.to.map_or("the end".into(), |t| t.to_string())
            );
        }
        Ok(signals)
    }

    /// Draws `signals` of `file` (one panel each) and writes the CSV; returns the files.
    fn write(&self, file: &Path, signals: &[Signal]) -> anyhow::Result<Vec<PathBuf>> {
        let dir = self
            .out
            .clone()
            .unwrap_or_else(|| file.parent().map_or_else(|| PathBuf::from("."), Path::to_path_buf));
        std::fs::create_dir_all(&dir).map_err(|err| harness::HarnessError::Write { path: dir.clone(), err })?;
        let stem = format!(
            "{}_signals",
            file.file_stem().map_or_else(|| "log".into(), |s| s.to_string_lossy())
        );
        let panels: Vec<Panel> = signals
            .iter()
            .enumerate()
            .map(|(i, s)| Panel {
                title: s.path.clone(),
                y_label: s.path.rsplit('.').next().unwrap_or(&s.path).to_string(),
                series: vec![Series::line(
                    s.path.clone(),
                    s.samples.iter().map(|&(_, t, v)| (t, v)).collect(),
                    PALETTE[i % PALETTE.len()],
                )],
                x_label: None,
                log_y: false,
            })
            .collect();
        let title = format!("{}: {}", file.display(), self.paths.join(", "));
        let names = plots::figure(&dir, &stem, &title, &panels)?;
        let mut files: Vec<PathBuf> = names.iter().map(|n| dir.join(n)).collect();
        if let Some(csv) = &self.csv {
            write_atomic(csv, signals_csv(signals).as_bytes())?;
            files.push(csv.clone());
        }
        Ok(files)
    }
}

pub(crate) fn run(args: ReviewArgs) -> anyhow::Result<ExitCode> {
    let ReviewArgs {
        ref file,
        plots,
        json,
        plot,
        csv,
        from,
        to,
        out,
    } = args;
    let plots = plots.as_deref();
    let signals = &Signals {
        paths: plot,
        csv,
        from,
        to,
        out,
    };
    signals.check()?;
    // The file is read once, for the run's figures and the signals alike, and let go
    // before anything is drawn.
    let bytes = read_bytes(file)?;
    let log = read_log_bytes(file, &bytes)?;
    let picked = signals.read(file, &bytes)?;
    drop(bytes);
    if log.ticks.is_empty() {
        anyhow::bail!(
            "{}: no ticks logged, so no figures to recompute: the run ended before its first logged tick (run_end status: {})",
            file.display(),
            log.status().unwrap_or("none, the file was cut short")
        );
    }
    let h = &log.header;
    let (t, m) = log.metrics();
    let (t, m) = (t.scaled(1e6), m.scaled(1e6));
    let last_t = log.ticks.last().map_or(0.0, |(k, _)| *k as f64 * h.ts);
    let complete = log.is_complete();
    if json {
        let last = log.ticks.last().map(|(_, t)| t.breakdown).unwrap_or_default();
        let v = Reviewed {
            file: file.display().to_string(),
            complete,
            experiment: &h.scenario_name,
            controller: &h.controller,
            rms_um: t.rms,
            max_um: t.max,
            rms_measured_um: m.rms,
            max_measured_um: m.max,
            theta_names: &h.theta_names,
            final_estimates: last.theta().to_vec(),
            ticks: log.ticks.len(),
            reaches_t: last_t,
            tool_point: log.tool_norms(),
            counts: &log.counts,
        };
        say!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print_text(file, &log, (&t, &m), last_t);
    }
    if let Some(dir) = plots {
        prepare_out_dir(dir)?;
        let files = report::log_figures(dir, &log)?;
        say!("wrote {} figure files into {}", files.len(), dir.display());
    }
    if !picked.is_empty() {
        let files = signals.write(file, &picked)?;
        if !json {
            say!("wrote {}", super::list(&files));
        }
    }
    Ok(if complete { ExitCode::SUCCESS } else { ExitCode::from(1) })
}

/// What `review` prints of a log (without `--json`): its run, topics, end, completeness and
/// figures, `t` and `m` the true and measured error norms (µm).
fn print_text(file: &Path, log: &LogContents, (t, m): (&Norms, &Norms), last_t: f64) {
    let h = &log.header;
    let complete = log.is_complete();
    say!(
        "{}: {} / {} (model {}, sha256 {}…)",
        file.display(),
        h.scenario_name,
        h.controller,
        h.model_path,
        &h.model_sha256[..12.min(h.model_sha256.len())]
    );
    for (topic, n) in &log.counts {
        say!("  {topic:<14} {n} messages");
    }
    let status = log.status().unwrap_or("none (the run did not end)");
    say!(
        "  run_end status: {status}{}",
        log.end
            .as_ref()
            .and_then(|e| e.get("message"))
            .filter(|m| !m.is_empty())
            .map(|m| format!(": {m}"))
            .unwrap_or_default()
    );
    if complete {
        say!(
            "  complete: {} ticks logged of {} (decimate {}), t = 0 … {last_t:.4} s",
            log.ticks.len(),
            h.steps,
            h.decimate
        );
    } else {
        say!(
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
    say!(
        "  last {} s: ‖e‖₂ = {:.6} µm, ‖e‖∞ = {:.6} µm (true x); {:.6} / {:.6} µm (measured){approx}",
        h.metric_period,
        t.rms,
        t.max,
        m.rms,
        m.max
    );
    if let Some(c) = log.tool_norms() {
        let f = |n: &Norms| format!("{:.4} / {:.4}", n.rms, n.max);
        say!(
            "  tool point (RMS / max, µm): X {}, Y {}; induced X {}, Y {}; contour {}",
            f(&c.tool_x),
            f(&c.tool_y),
            f(&c.induced_x),
            f(&c.induced_y),
            f(&c.contour)
        );
    }
}
