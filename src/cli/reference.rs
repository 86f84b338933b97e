//! The command line's reference page, `docs/src/reference/cli.md`, written from clap's own
//! description of the commands (the doc comments of [`super`]): the flags are described
//! once, where clap reads them for `--help`, and `tests/it/docs.rs` fails when the page and
//! this disagree (`GANTRY_BLESS=1 cargo test --test it docs::` rewrites it).
use clap::CommandFactory;

use super::Cli;

/// The markers around the generated part of the page.
pub const BEGIN: &str = "<!-- BEGIN GENERATED from clap by src/cli/reference.rs: GANTRY_BLESS=1 cargo test --test it docs:: rewrites it -->";
/// The end marker.
pub const END: &str = "<!-- END GENERATED -->";

/// Text for a Markdown paragraph: one line, angle brackets escaped (`<out>` is no tag).
fn prose(s: &str) -> String {
    s.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Text for a Markdown table cell: [`prose`] with `|` escaped.
fn cell(s: &str) -> String {
    prose(s).replace('|', "\\|")
}

/// An argument as one types it: `--out <OUT>`, `FILE`.
fn spelling(a: &clap::Arg) -> String {
    let values: Vec<String> = a
        .get_value_names()
        .map(|v| v.iter().map(|n| n.to_string()).collect())
        .unwrap_or_else(|| vec![a.get_id().as_str().to_uppercase()]);
    let takes = a.get_num_args().is_none_or(|n| n.takes_values());
    match a.get_long() {
        None => values.join(" "),
        Some(l) if takes && !matches!(a.get_action(), clap::ArgAction::SetTrue) => {
            format!("--{l} {}", values.join(" "))
        }
        Some(l) => format!("--{l}"),
    }
}

/// The rows of `args`: spelling, default, what it is.
fn table(args: &[&clap::Arg]) -> String {
    let mut out = String::from("| argument | default | what |\n|----------|---------|------|\n");
    for a in args {
        let help = a
            .get_long_help()
            .or(a.get_help())
            .map(|h| h.to_string())
            .unwrap_or_default();
        let default: Vec<String> = a
            .get_default_values()
            .iter()
            .map(|v| v.to_string_lossy().into_owned())
            .collect();
        let default = if default.is_empty() || matches!(a.get_action(), clap::ArgAction::SetTrue) {
            String::new()
        } else {
            format!("`{}`", default.join(","))
        };
        out.push_str(&format!("| `{}` | {default} | {} |\n", cell(&spelling(a)), cell(&help)));
    }
    out
}

/// Whether `a` is one of clap's own (`--help`, `--version`).
fn own(a: &clap::Arg) -> bool {
    matches!(a.get_id().as_str(), "help" | "version")
}

/// The generated part of the page: the commands in a table, the flags every command takes,
/// then each command with its usage and its arguments.
pub fn markdown() -> String {
    let mut cmd = Cli::command();
    cmd.build();
    let subs: Vec<&clap::Command> = cmd
        .get_subcommands()
        .filter(|s| !s.is_hide_set() && s.get_name() != "help")
        .collect();
    let mut out = String::from("| command | what it does |\n|---------|--------------|\n");
    for s in &subs {
        let about = s.get_about().map(|a| a.to_string()).unwrap_or_default();
        out.push_str(&format!(
            "| [`{name}`](#gantry-suite-{name}) | {} |\n",
            cell(&about),
            name = s.get_name()
        ));
    }
    let global: Vec<&clap::Arg> = cmd.get_arguments().filter(|a| a.is_global_set() && !own(a)).collect();
    out.push_str("\nEvery command takes:\n\n");
    out.push_str(&table(&global));
    for s in subs {
        let about = s
            .get_long_about()
            .or(s.get_about())
            .map(|a| a.to_string())
            .unwrap_or_default();
        let usage = s.clone().render_usage().to_string();
        let usage = usage.trim_start_matches("Usage: ");
        let args: Vec<&clap::Arg> = s
            .get_arguments()
            .filter(|a| !own(a) && !a.is_global_set() && !a.is_hide_set())
            .collect();
        out.push_str(&format!(
            "\n### `gantry-suite {}`\n\n{}\n\n```text\n{usage}\n```\n\n{}",
            s.get_name(),
            prose(&about),
            table(&args)
        ));
    }
    out
}
