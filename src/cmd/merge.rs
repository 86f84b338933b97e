//! `merge PART...`: the parts of a sharded sweep joined into the unsplit sweep's table and plot.
use crate::ExitCode;
use std::path::PathBuf;

use harness::render::output::prepare_out_dir;

use super::list;
use crate::cli::MergeArgs;

pub(crate) fn run(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let MergeArgs { ref parts, out } = args;
    let out = out.unwrap_or_else(|| PathBuf::from("out/sweep"));
    let table = harness::studies::sweep::merge(parts)?;
    prepare_out_dir(&out)?;
    let files = table.write(&out)?;
    say!(
        "merged {} part(s): {} rows of sweep {}",
        parts.len(),
        table.rows.len(),
        table.sweep
    );
    say!("wrote {}", list(&files));
    Ok(ExitCode::SUCCESS)
}
