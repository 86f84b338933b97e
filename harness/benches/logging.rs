//! Cost of MCAP logging every signal at the full 5 kHz, against logging off, per closed-loop
//! step, in one run, with every channel a run's log has (`/tf` included); and the file size
//! per simulated second.
//! `cargo bench -p harness --bench logging`. Target: logging adds at most 25 %.
use std::time::Instant;

use harness::plant::AxisLoop;
use harness::run::mcaplog::{LogCompression, LogExtras, LogHeader, LogOptions, McapSink};
use rust_ctrl::{Controller, Diarc, DiarcParams};

mod common;
use common::median;

fn main() {
    let (g, spec) = common::paper_plant();
    let n = spec.steps();
    let mut lp = AxisLoop::new(&g);
    let mut c3 = Diarc::new("C3", DiarcParams::default()).unwrap();
    let dir = std::env::temp_dir().join(format!("gantry-logbench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let header = LogHeader {
        scenario_name: "bench".into(),
        scenario_path: "-".into(),
        scenario_text: String::new(),
        model_path: g.path.display().to_string(),
        model_sha256: String::new(),
        controller: "C3".into(),
        kind: "c3".into(),
        theta_names: c3.theta_names().iter().map(|s| s.to_string()).collect(),
        true_theta: vec![],
        ts: spec.ts,
        duration: spec.duration,
        metric_period: spec.metric_period,
        substeps: 1,
        timestep: g.timestep(),
        steps: n,
        decimate: 1,
        two_axis: false,
        command_params: vec![],
    };
    // Every channel a run's log has: the frames of /tf (100 Hz) and the attachments too.
    let (bodies, tool) = g.frame_names();
    let extras = LogExtras {
        origin_ns: harness::run::mcaplog::time_origin_ns(),
        bodies,
        tool,
        attachments: vec![(
            "gantry.xml".into(),
            "application/xml".into(),
            std::fs::read(&g.path).unwrap(),
        )],
    };
    let variants = [("zstd", LogCompression::Zstd), ("none", LogCompression::None)];
    let mut off = vec![];
    let mut on: Vec<Vec<f64>> = vec![vec![]; variants.len()];
    let mut sizes = vec![0u64; variants.len()];
    for _ in 0..11 {
        let t0 = Instant::now();
        std::hint::black_box(lp.run(&spec, &mut c3).unwrap().truth);
        off.push(t0.elapsed().as_secs_f64() / n as f64);
        for (i, (name, comp)) in variants.iter().enumerate() {
            let path = dir.join(format!("{name}.mcap"));
            let t0 = Instant::now();
            let mut sink =
                McapSink::create_with(&path, &header, LogOptions::default().with_compression(*comp), &extras).unwrap();
            std::hint::black_box(
                lp.run_axes(&spec, &mut c3, None, &mut sink, &harness::plant::NEVER_STOP)
                    .unwrap()
                    .truth,
            );
            sink.finish(harness::run::mcaplog::sink::RunEnd::Complete, "").unwrap();
            on[i].push(t0.elapsed().as_secs_f64() / n as f64);
            sizes[i] = std::fs::metadata(&path).unwrap().len();
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    let b = median(off.clone());
    println!(
        "closed loop, logging off:            {:.3} µs/step (median of 11 × {n} steps)",
        b * 1e6
    );
    for (i, (name, _)) in variants.iter().enumerate() {
        let m = median(on[i].clone());
        // The ratio of each round's pair (measured back to back), then the median: robust to
        // a shared machine's drift between rounds.
        let ratio = median(on[i].iter().zip(&off).map(|(a, b)| a / b).collect());
        println!(
            "closed loop, MCAP every tick ({name:>4}): {:.3} µs/step   +{:.0} % (median per-round ratio; target ≤ 25 %)   {:.2} MB per simulated second",
            m * 1e6,
            (ratio - 1.0) * 100.0,
            sizes[i] as f64 / spec.duration / 1e6
        );
    }
}
