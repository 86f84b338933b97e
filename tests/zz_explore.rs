use harness::check::{self, Spec};
use harness::experiment::Context;
use harness::runner::RunOptions;
use rust_ctrl::{Diarc, DiarcParams, Faults, Registry};
mod support;

fn run(faults: Faults, spec: &str) {
    let mut registry = Registry::builtin();
    registry.replace("c3", "C3", move |a| {
        let p = a.overlay(DiarcParams {
            ts: a.ts,
            ..DiarcParams::default()
        })?;
        Ok(Diarc::new(a.name, p)?.with_faults(faults))
    });
    let ctx = Context::new(registry, support::defaults().model);
    let spec = Spec::load(std::path::Path::new(spec), &ctx).unwrap();
    match check::evaluate(&spec, &RunOptions::default()) {
        Ok(c) => {
            let text = check::summary_text(&spec, &c.bars);
            eprintln!("==== {faults:?}\n{text}");
        }
        Err(e) => eprintln!("==== {faults:?}: ERROR {e}"),
    }
}

#[test]
fn explore() {
    let spec = std::env::var("SPEC").unwrap_or("specs/paper.toml".into());
    let all = [
        Faults {
            no_projection: true,
            reports_no_bounds: true,
            ..Default::default()
        },
        Faults {
            sign_friction: true,
            ..Default::default()
        },
        Faults {
            weak_feedback: true,
            ..Default::default()
        },
        Faults {
            no_covariance_limit: true,
            ..Default::default()
        },
        Faults {
            monitor_newer_only: true,
            ..Default::default()
        },
        Faults::default(),
    ];
    let only: Option<usize> = std::env::var("ONLY").ok().map(|s| s.parse().unwrap());
    for (i, f) in all.into_iter().enumerate() {
        if only.is_none_or(|o| o == i) {
            run(f, &spec);
        }
    }
}
