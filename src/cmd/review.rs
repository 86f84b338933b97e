//! `review FILE.mcap`: a run's log read back: how it ended, whether it is complete, its
//! metrics recomputed from the log alone (bit for bit those of the run when the log is not
//! decimated), a two-axis log's tool-point figures, and optionally its figures again.
use std::collections::BTreeMap;
use std::path::Path;
use std::process::ExitCode;

use harness::crossaxis::ToolNorms;
use harness::mcaplog::read_log;
use harness::metrics::Norms;
use harness::output::prepare_out_dir;
use harness::report;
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

pub(crate) fn run(file: &Path, plots: Option<&Path>, json: bool) -> anyhow::Result<ExitCode> {
    let log = read_log(file)?;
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
    if let Some(dir) = plots {
        prepare_out_dir(dir)?;
        let files = report::log_figures(dir, &log)?;
        say!("wrote {} figure files into {}", files.len(), dir.display());
    }
    Ok(if complete { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
