//! `export-fmu SCENARIO.toml --out gantry.fmu`: the scenario's plant as an FMI 2.0
//! co-simulation FMU (see the `gantry-fmu` crate, `fmu-export/`).
use crate::ExitCode;

use super::Env;
use crate::cli::ExportFmuArgs;

pub(crate) fn run(args: ExportFmuArgs, env: &Env) -> anyhow::Result<ExitCode> {
    let ExportFmuArgs { ref scenario, ref out } = args;
    let scenario = &env.defaults.resolve(crate::Shipped::Scenario, scenario);
    let exe = std::env::current_exe()?;
    let library = gantry_fmu::export::find_library(&exe).map_err(|m| anyhow::anyhow!("export-fmu: {m}"))?;
    let e = gantry_fmu::export(scenario, &env.ctx, out, &library)?;
    say!(
        "wrote {} ({:.1} MB): FMI 2.0 co-simulation, GUID {}",
        e.path.display(),
        e.bytes as f64 / 1e6,
        e.guid
    );
    say!("  inputs:     {}", e.inputs.join(", "));
    say!("  outputs:    {}", e.outputs.join(", "));
    say!(
        "  parameters: {} (fmpy.dump shows them; the scenario's numbers, set at initialisation)",
        e.parameters
    );
    env.wall_time();
    Ok(ExitCode::SUCCESS)
}
