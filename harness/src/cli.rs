//! The command line. `main()` maps outcomes to exit codes: 0 success, 1 a check failed,
//! 2 an error (bad input, a run that diverged), never a panic.
use std::process::ExitCode;
use std::time::Instant;

use clap::{Parser, Subcommand};
use rust_ctrl::{Controller, Diarc, DiarcParams};

use crate::model::{Gantry, Substeps};
use crate::sim::{AxisLoop, LoopSpec};

#[derive(Parser, Debug)]
#[command(name = "gantry-suite", version, about = "MuJoCo-backed validation suite for precision motion controllers")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The main job: the paper's closed loop on the Y axis, with its tracking figures.
    Compare {
        /// MJCF model (default: models/gantry.xml of this repository).
        #[arg(long)]
        model: Option<std::path::PathBuf>,
        /// Physics substeps per control period.
        #[arg(long, conflicts_with = "timestep")]
        substeps: Option<usize>,
        /// Physics timestep (s); must divide the control period exactly.
        #[arg(long)]
        timestep: Option<f64>,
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

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Compare { model, substeps, timestep } => {
            let substeps = match (substeps, timestep) {
                (Some(n), _) => Substeps::Count(n),
                (None, Some(dt)) => Substeps::Timestep(dt),
                (None, None) => Substeps::FromModel,
            };
            let start = Instant::now();
            let path = model.unwrap_or_else(crate::default_model_path);
            let spec = LoopSpec::paper();
            let g = Gantry::load(&path, spec.ts, substeps)?;
            let truth = g.truth_y.theta(&spec.dead_zone);
            let mut ctrl = Diarc::new(DiarcParams::default())?;
            println!("model {} ({} substep(s), dt = {} s)", path.display(), g.substeps, g.timestep());
            println!("running {} on the Y axis for {} s ...", ctrl.name(), spec.duration);
            let r = AxisLoop::new(&g).run(&spec, &mut ctrl)?;
            let (t, m) = (r.truth.scaled(1e6), r.measured.scaled(1e6));
            println!("last period: ‖e‖₂ = {:.3} µm, ‖e‖∞ = {:.3} µm (true position); {:.3} / {:.3} µm (measured); paper C3 2.70 / 9.95 µm", t.rms, t.max, m.rms, m.max);
            let th = r.last().theta;
            println!("{:>10} {:>10} {:>10}", "param", "final", "truth");
            for (i, name) in ctrl.theta_names().iter().enumerate() {
                println!("{name:>10} {:>10.4} {:>10.4}", th[i], truth[i]);
            }
            println!("wall time {:.2} s", start.elapsed().as_secs_f64());
            Ok(ExitCode::SUCCESS)
        }
    }
}
