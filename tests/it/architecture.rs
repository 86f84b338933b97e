//! The architecture of ARCHITECTURE.md, checked:
//! - the harness's folders are its layers: a module uses only modules of its own folder or
//!   of lower folders, in the order [`LAYERS`] gives, and the modules of one folder use each
//!   other without a cycle;
//! - no function of any crate ([`SIZED`]) is longer than [`MAX_FN_LINES`] lines and no file
//!   longer than [`MAX_FILE_LINES`], but for the exceptions ARCHITECTURE.md names with a reason;
//! - the harness's rules are typed errors, not messages made at the call (the compiler holds
//!   `HarnessError::rule` to an `impl Error`; this checks no `Problem::Rule` is made by hand);
//! - rust-ctrl knows no MuJoCo, the harness is a library without the command line's crates
//!   and without the FMU import (`fmi`);
//! - no comment in the code tells history ("issue 19", "before the refit"): a comment says
//!   why, not when.
use crate::support;
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The harness's folders (and its one file at the bottom), bottom layer first: a module may
/// use only those of its own layer's folder or of lower layers.
const LAYERS: &[&str] = &[
    "error", "plant", "measure", "setup", "run", "render", "judge", "present", "studies",
];

/// The longest function and file of any crate (lines, with doc comments and tests).
const MAX_FN_LINES: usize = 120;
const MAX_FILE_LINES: usize = 600;

/// Every `.rs` file under `dir`, sorted.
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = vec![];
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// A line's code, without its comment (a `//` inside a string is rare enough here).
fn code(line: &str) -> &str {
    line.split("//").next().unwrap()
}

/// The crate modules a line of code names, as paths of up to two segments
/// (`crate::plant::model::Gantry` → `plant::model`).
fn named(line: &str) -> Vec<Vec<String>> {
    let code = code(line);
    let mut out = vec![];
    for (i, _) in code.match_indices("crate::") {
        let segs: Vec<String> = code[i + 7..]
            .split("::")
            .take(2)
            .map(|s| {
                s.chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect::<String>()
            })
            .take_while(|s: &String| s.starts_with(|c: char| c.is_ascii_lowercase()))
            .collect();
        if !segs.is_empty() {
            out.push(segs);
        }
    }
    out
}

/// Module (its first two path segments under `harness/src`) → the modules its code names.
/// `plant/model/resolve.rs` is module `plant::model`; `error.rs` is `error`.
fn harness_graph(files: &[(String, String)]) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
    let mut g: BTreeMap<Vec<String>, BTreeSet<Vec<String>>> = BTreeMap::new();
    for (rel, text) in files {
        let parts: Vec<&str> = rel.trim_end_matches(".rs").split('/').collect();
        if parts == ["lib"] {
            continue;
        }
        let module: Vec<String> = match parts.as_slice() {
            [f] => vec![f.to_string()],
            [f, "mod"] => vec![f.to_string()],
            [f, m, ..] => vec![f.to_string(), m.to_string()],
            [] => unreachable!(),
        };
        let deps = g.entry(module.clone()).or_default();
        // `super::x` in a folder's file (`plant/model.rs`, `plant/model/mod.rs`) is a sibling.
        let sibling_super = parts.len() == 2 || (parts.len() == 3 && parts[2] == "mod");
        for line in text.lines() {
            for d in named(line) {
                deps.insert(d);
            }
            if sibling_super {
                for (i, _) in code(line).match_indices("super::") {
                    let m: String = code(line)[i + 7..]
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if m.starts_with(|c: char| c.is_ascii_lowercase()) {
                        deps.insert(vec![parts[0].to_string(), m]);
                    }
                }
            }
        }
    }
    g
}

/// What is wrong with graph `g` against `layers`: a folder that is no layer, an arrow to a
/// higher or unknown folder, a cycle among one folder's modules.
fn layer_problems(g: &BTreeMap<Vec<String>, BTreeSet<Vec<String>>>, layers: &[&str]) -> Vec<String> {
    let layer = |f: &str| layers.iter().position(|l| *l == f);
    let mut wrong = vec![];
    for (m, deps) in g {
        let Some(lm) = layer(&m[0]) else {
            wrong.push(format!(
                "{} is in no layer (tests/it/architecture.rs, ARCHITECTURE.md)",
                m.join("::")
            ));
            continue;
        };
        for d in deps {
            match layer(&d[0]) {
                None => wrong.push(format!("{} uses {}, which is in no layer", m.join("::"), d.join("::"))),
                Some(ld) if ld > lm => wrong.push(format!(
                    "{} (layer {lm}, {}) uses {} (layer {ld}, {}): an arrow up",
                    m.join("::"),
                    m[0],
                    d.join("::"),
                    d[0]
                )),
                _ => {}
            }
        }
    }
    // Within a folder: the modules' graph has no cycle (depth-first, three colours).
    let within: BTreeMap<&Vec<String>, Vec<&Vec<String>>> = g
        .iter()
        .map(|(m, deps)| {
            let same: Vec<&Vec<String>> = deps
                .iter()
                .filter(|d| d.len() == 2 && m.len() == 2 && d[0] == m[0] && *d != m)
                .collect();
            (m, same)
        })
        .collect();
    fn visit<'a>(
        m: &'a Vec<String>,
        within: &BTreeMap<&'a Vec<String>, Vec<&'a Vec<String>>>,
        state: &mut BTreeMap<&'a Vec<String>, u8>,
        path: &mut Vec<&'a Vec<String>>,
        wrong: &mut Vec<String>,
    ) {
        match state.get(m) {
            Some(2) => return,
            Some(1) => {
                let start = path.iter().position(|p| *p == m).unwrap_or(0);
                let mut cycle: Vec<String> = path[start..].iter().map(|p| p.join("::")).collect();
                cycle.push(m.join("::"));
                wrong.push(format!("a cycle: {}", cycle.join(" → ")));
                return;
            }
            _ => {}
        }
        state.insert(m, 1);
        path.push(m);
        for d in within.get(m).into_iter().flatten() {
            visit(d, within, state, path, wrong);
        }
        path.pop();
        state.insert(m, 2);
    }
    let mut state = BTreeMap::new();
    for m in within.keys() {
        visit(m, &within, &mut state, &mut vec![], &mut wrong);
    }
    wrong
}

fn harness_sources() -> Vec<(String, String)> {
    let src = support::root().join("harness/src");
    rust_files(&src)
        .into_iter()
        .map(|p| {
            let rel = p.strip_prefix(&src).unwrap().to_string_lossy().replace('\\', "/");
            (rel, std::fs::read_to_string(&p).unwrap())
        })
        .collect()
}

#[test]
fn the_harness_folders_depend_downward_only() {
    let files = harness_sources();
    let g = harness_graph(&files);
    let wrong = layer_problems(&g, LAYERS);
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    // Every layer is a folder (or the error file) that holds code.
    for l in LAYERS {
        assert!(
            g.keys().any(|m| m[0] == *l),
            "the layer map names {l}, which holds no module"
        );
    }
    // The top of the crate: each folder is a module of lib.rs.
    let lib = std::fs::read_to_string(support::root().join("harness/src/lib.rs")).unwrap();
    for l in LAYERS {
        assert!(lib.contains(&format!("pub mod {l};")), "lib.rs has no `pub mod {l};`");
    }
}

/// The check itself: an import from a higher folder is an arrow up, a folder outside the map
/// is named, and a cycle among one folder's modules is found.
#[test]
fn the_layer_check_finds_an_arrow_up_and_a_cycle() {
    let file = |rel: &str, text: &str| (rel.to_string(), text.to_string());
    let ok = harness_graph(&[
        file("plant/model.rs", "use crate::error::HarnessError;"),
        file("run/runner.rs", "use crate::plant::model::Gantry;"),
    ]);
    assert!(layer_problems(&ok, LAYERS).is_empty());
    let up = harness_graph(&[file(
        "plant/model.rs",
        "use crate::judge::check::Spec; // and a comment naming crate::studies is no use",
    )]);
    let p = layer_problems(&up, LAYERS);
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].contains("plant::model") && p[0].contains("judge::check") && p[0].contains("arrow up"),
        "{p:?}"
    );
    let stray = harness_graph(&[file("attic/old.rs", "")]);
    assert!(layer_problems(&stray, LAYERS)[0].contains("attic::old is in no layer"));
    let cycle = harness_graph(&[
        file("plant/model.rs", "use super::variant::Variant;"),
        file("plant/variant/mod.rs", "use crate::plant::model::Gantry;"),
    ]);
    let p = layer_problems(&cycle, LAYERS);
    assert!(
        p.iter()
            .any(|w| w.starts_with("a cycle: plant::model → plant::variant → plant::model")),
        "{p:?}"
    );
}

/// Each function's length in lines (from its `fn` line to its closing brace) and the
/// file's, for every function of `text` (a brace counter over code without strings).
fn function_lengths(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let strip = |l: &str| -> String {
        let mut out = String::new();
        let mut in_str = false;
        let mut chars = code(l).chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '\\' if in_str => {
                    chars.next();
                }
                '"' => in_str = !in_str,
                '\'' if !in_str => {
                    // A char literal such as '{' (not a lifetime, which has no closing quote).
                    let rest: String = chars.clone().take(3).collect();
                    if rest.chars().nth(1) == Some('\'')
                        || (rest.starts_with('\\') && rest.chars().nth(2) == Some('\''))
                    {
                        for _ in 0..if rest.starts_with('\\') { 3 } else { 2 } {
                            chars.next();
                        }
                    }
                }
                _ if !in_str => out.push(c),
                _ => {}
            }
        }
        out
    };
    let mut out = vec![];
    for (i, l) in lines.iter().enumerate() {
        let t = l.trim_start();
        let t = ["pub(crate) ", "pub(super) ", "pub ", "const ", "unsafe ", "async "]
            .iter()
            .fold(t, |t, p| t.strip_prefix(p).unwrap_or(t));
        let Some(rest) = t.strip_prefix("fn ") else { continue };
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        let (mut depth, mut started) = (0i64, false);
        for (j, l2) in lines.iter().enumerate().skip(i) {
            for c in strip(l2).chars() {
                match c {
                    '{' => {
                        depth += 1;
                        started = true;
                    }
                    '}' => depth -= 1,
                    _ => {}
                }
            }
            if !started && strip(l2).contains(';') {
                break;
            }
            if started && depth == 0 {
                out.push((name.clone(), i + 1, j - i + 1));
                break;
            }
        }
    }
    out
}

/// ARCHITECTURE.md's exceptions to the size limits: the rows of its table under "Size
/// exceptions", `| path | what | reason |`.
fn size_exceptions() -> BTreeSet<(String, String)> {
    let text = std::fs::read_to_string(support::root().join("ARCHITECTURE.md")).unwrap();
    let Some(section) = text.split("### Size exceptions").nth(1) else {
        return BTreeSet::new();
    };
    section
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(|c| c.trim().trim_matches('`')).collect();
            (cells.len() >= 4 && !cells[3].is_empty()).then(|| (cells[1].to_string(), cells[2].to_string()))
        })
        .collect()
}

/// The source folders of every crate of the workspace (and the tests'), where the size
/// rules hold.
const SIZED: &[&str] = &[
    "harness/src",
    "rust-ctrl/src",
    "src",
    "fmu-controller/src",
    "fmu-export/src",
    "python/src",
    "examples/own-controller/src",
    "tests/it",
];

#[test]
fn no_function_or_file_of_any_crate_is_too_long_unless_argued() {
    let exceptions = size_exceptions();
    let mut wrong = vec![];
    for dir in SIZED {
        for p in rust_files(&support::root().join(dir)) {
            let text = std::fs::read_to_string(&p).unwrap();
            let path = p
                .strip_prefix(support::root())
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            let n = text.lines().count();
            if n > MAX_FILE_LINES && !exceptions.contains(&(path.clone(), "file".into())) {
                wrong.push(format!("{path}: {n} lines (at most {MAX_FILE_LINES})"));
            }
            for (name, line, len) in function_lengths(&text) {
                if len > MAX_FN_LINES && !exceptions.contains(&(path.clone(), format!("fn {name}"))) {
                    wrong.push(format!(
                        "{path}:{line}: fn {name} is {len} lines (at most {MAX_FN_LINES})"
                    ));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "split these, or name each in ARCHITECTURE.md's size exceptions with its reason:\n{}",
        wrong.join("\n")
    );
    // The counter itself, on a function with braces in strings and chars.
    let f = "fn a() {\n    let s = \"{\";\n    let c = '}';\n}\nfn b();\n";
    assert_eq!(function_lengths(f), vec![("a".to_string(), 1, 4)]);
}

#[test]
fn the_harness_rules_are_typed_errors_not_messages() {
    // `HarnessError::rule` takes an `impl Error`, which a `String` is not: the compiler holds
    // every call to a typed rule. What it cannot see is a `Problem::Rule` built by hand.
    let mut wrong = vec![];
    for (rel, text) in harness_sources() {
        if !rel.starts_with("error") && text.contains("Problem::Rule(") {
            wrong.push(format!("harness/src/{rel}: builds Problem::Rule by hand"));
        }
    }
    assert!(
        wrong.is_empty(),
        "a rule is a typed error of its module:\n{}",
        wrong.join("\n")
    );
}

/// The `[dependencies]` names of a manifest.
fn dependencies(manifest: &str) -> Vec<String> {
    let text = std::fs::read_to_string(support::root().join(manifest)).unwrap();
    let mut in_deps = false;
    let mut out = vec![];
    for line in text.lines() {
        if line.starts_with('[') {
            in_deps = line.trim() == "[dependencies]";
            continue;
        }
        if in_deps && let Some((name, _)) = line.split_once(['=', '.']) {
            out.push(name.trim().to_string());
        }
    }
    out
}

#[test]
fn rust_ctrl_knows_no_mujoco_and_the_harness_no_command_line_nor_fmu() {
    let ctrl = dependencies("rust-ctrl/Cargo.toml");
    assert!(ctrl.iter().all(|d| !d.contains("mujoco")), "{ctrl:?}");
    let harness = dependencies("harness/Cargo.toml");
    for other in ["clap", "anyhow", "signal-hook", "indicatif", "fmi"] {
        assert!(
            !harness.iter().any(|d| d == other),
            "the harness library depends on {other}: {harness:?}"
        );
    }
    // FMUs come into the suite through their own crate, which knows no MuJoCo.
    let fmu = dependencies("fmu-controller/Cargo.toml");
    assert!(
        fmu.iter().any(|d| d == "fmi") && !fmu.iter().any(|d| d.contains("mujoco") || d == "harness"),
        "{fmu:?}"
    );
}

/// A comment that tells history rather than why: an issue number, a session, "before the
/// refit", "until then".
fn history(line: &str) -> Option<&'static str> {
    let comment = line.split_once("//").map(|(_, c)| c)?;
    let lower = comment.to_lowercase();
    let issue = lower
        .match_indices("issue ")
        .any(|(i, _)| lower[i + 6..].starts_with(|c: char| c.is_ascii_digit()));
    if issue {
        return Some("an issue number");
    }
    ["before the refit", "since the refit", "until then", "session "]
        .into_iter()
        .find(|p| lower.contains(p))
}

#[test]
fn no_comment_tells_history() {
    let mut wrong = vec![];
    for dir in [
        "harness/src",
        "harness/benches",
        "rust-ctrl/src",
        "rust-ctrl/tests",
        "src",
        "tests",
        "fmu-export/src",
        "fmu-controller/src",
        "python/src",
        "examples",
        "benches",
        "fuzz/fuzz_targets",
    ] {
        for p in rust_files(&support::root().join(dir)) {
            for (n, line) in std::fs::read_to_string(&p).unwrap().lines().enumerate() {
                if p.ends_with("tests/it/architecture.rs") {
                    continue;
                }
                if let Some(what) = history(line) {
                    wrong.push(format!("{}:{}: {what}: {}", p.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "a comment says why, not when:\n{}", wrong.join("\n"));
    assert_eq!(history("let x = 1; // the issue 19 bound"), Some("an issue number"));
    assert_eq!(history("// the bound (38) gives"), None);
}
