//! `init MODEL.xml --out DIR`: a scenario and a spec for a model of one's own, each value
//! explained (see `harness::setup::scaffold`). Writes nothing over an existing file.
use crate::ExitCode;
use std::path::Path;

use anyhow::{Context as _, bail};
use harness::judge::check::Spec;
use harness::plant::model::AxisNames;
use harness::render::output::write_atomic;
use harness::rust_ctrl::DeadZone;
use harness::setup::experiment::Overrides;
use harness::setup::scaffold::{self, Request};

use super::Env;
use crate::cli::InitArgs;

fn axis(s: &str) -> anyhow::Result<(char, AxisNames)> {
    let bad = || format!("--axis {s}: must be y=JOINT:ACTUATOR or x=JOINT:ACTUATOR");
    let (which, rest) = s.split_once('=').with_context(bad)?;
    let (joint, actuator) = rest.split_once(':').with_context(bad)?;
    let which = match which {
        "y" => 'y',
        "x" => 'x',
        _ => bail!(bad()),
    };
    if joint.is_empty() || actuator.is_empty() {
        bail!(bad());
    }
    Ok((
        which,
        AxisNames {
            joint: joint.into(),
            actuator: actuator.into(),
        },
    ))
}

fn dead_zone(s: &str) -> anyhow::Result<DeadZone> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("--dead-zone {s}: must be four numbers m_r,b_r,m_l,b_l (volts)"))?;
    let [m_r, b_r, m_l, b_l] = v[..] else {
        bail!("--dead-zone {s}: must be four numbers m_r,b_r,m_l,b_l (volts)");
    };
    let dz = DeadZone { m_r, b_r, m_l, b_l };
    dz.validate("--dead-zone").map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(dz)
}

pub(crate) fn run(args: &InitArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let InitArgs {
        model,
        axes,
        dead_zone: dz,
        payload,
        lock,
        name,
        out,
    } = args;
    let model = &env.defaults.resolve(crate::Shipped::Model, model);
    let (model, payload, out, dz) = (model.as_path(), *payload, out.as_path(), dz.as_deref());
    let (mut y, mut x) = (None, None);
    for a in axes.iter() {
        match axis(a)? {
            ('y', n) => y = Some(n),
            (_, n) => x = Some(n),
        }
    }
    if !(payload.is_finite() && payload >= 0.0) {
        bail!("--payload {payload}: must be a mass >= 0 (kg)");
    }
    let name = name.clone().unwrap_or_else(|| {
        model
            .file_stem()
            .map(|s| {
                s.to_string_lossy()
                    .chars()
                    .map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' })
                    .collect()
            })
            .unwrap_or_else(|| "stage".into())
    });
    if !harness::setup::scenario::is_file_name(&name) {
        bail!("--name {name}: must be non-empty letters, digits, '_' or '-'");
    }
    let scenario_path = out.join(format!("{name}.toml"));
    let spec_path = out.join("spec.toml");
    for p in [&scenario_path, &spec_path] {
        if p.exists() {
            bail!(
                "{} exists: init writes nothing over a file; choose another --out or --name",
                p.display()
            );
        }
    }
    let req = Request {
        model: model.to_path_buf(),
        y,
        x,
        dead_zone: dz.map(dead_zone).transpose()?,
        lock: lock.to_vec(),
        payload_max: payload,
        name,
        out_dir: out.to_path_buf(),
    };
    // The folder first (the scenario's model path is made relative to it); one made here is
    // removed again if init fails.
    let existed = out.is_dir();
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let made = scaffold::scaffold(&req).and_then(|s| {
        check_as_check_will(&s, &scenario_path, &spec_path, env)?;
        Ok(s)
    });
    let s = match made {
        Ok(s) => s,
        Err(e) => {
            if !existed {
                let _ = std::fs::remove_dir(out);
            }
            return Err(e.into());
        }
    };
    say!("{}: axes the harness can drive:", model.display());
    for c in &s.candidates {
        say!(
            "  {} (motor {}, carriage body {})",
            c.names.joint,
            c.names.actuator,
            c.body
        );
    }
    if !s.refusals.is_empty() {
        say!("and what it cannot drive, and why:");
        for r in &s.refusals {
            say!("  {r}");
        }
    }
    say!("\nwhat the scenario holds, and why:");
    for line in &s.explanation {
        say!("  - {line}");
    }
    write_atomic(&scenario_path, s.scenario.as_bytes())?;
    write_atomic(&spec_path, s.spec.as_bytes())?;
    say!(
        "\nwrote {} and {}\nnext: gantry-suite check {} --out {}",
        scenario_path.display(),
        spec_path.display(),
        spec_path.display(),
        out.join("res").display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Loads the spec and scenario `s` would write, at their paths, as `check` will (every key,
/// the model, the plans, the bars against the runs): `init` never writes one that `check`
/// refuses.
fn check_as_check_will(
    s: &scaffold::Scaffold,
    scenario_path: &Path,
    spec_path: &Path,
    env: &Env,
) -> Result<(), harness::HarnessError> {
    let read = |p: &Path| {
        if p == scenario_path {
            Ok(s.scenario.clone())
        } else if p == spec_path {
            Ok(s.spec.clone())
        } else {
            harness::render::output::read_text(p)
        }
    };
    Spec::load_with(spec_path, &env.ctx, &Overrides::default(), &read).map(drop)
}
