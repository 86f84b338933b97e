//! The architecture of ARCHITECTURE.md, checked: the harness's modules depend on each other
//! downward only (no cycle), in the layer order the map gives; rust-ctrl knows no MuJoCo;
//! the harness is a library without the command line's crates.
use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The harness's modules, bottom layer first: a module may use only those of lower layers.
const LAYERS: &[&[&str]] = &[
    &["error", "mjcf"],
    &["output", "plots", "html", "effects", "fmu"],
    &["variant"],
    &["model"],
    &["scenario", "sim"],
    &["crossaxis", "experiment", "plant"],
    &["metrics", "scaffold"],
    &["mcaplog"],
    &["runner"],
    &["baseline", "sweep"],
    &["check", "diff"],
    &["paper"],
    &["summary"],
    &["report"],
    &["ablation"],
];

/// Module → the crate modules its code (not its comments) names.
fn harness_graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("harness/src");
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            let rel = p.strip_prefix(&src).unwrap().to_string_lossy().to_string();
            let module = rel.split(['/', '.']).next().unwrap().to_string();
            if module == "lib" {
                continue;
            }
            let deps = g.entry(module.clone()).or_default();
            for line in std::fs::read_to_string(&p).unwrap().lines() {
                let code = line.split("//").next().unwrap();
                for (i, _) in code.match_indices("crate::") {
                    let name: String = code[i + 7..]
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    // Lower case: a module (upper case: an item of the crate root, a version).
                    if name.starts_with(|c: char| c.is_ascii_lowercase()) && name != module {
                        deps.insert(name);
                    }
                }
            }
        }
    }
    g
}

#[test]
fn the_harness_modules_depend_downward_only() {
    let g = harness_graph();
    let layer_of: BTreeMap<&str, usize> = LAYERS
        .iter()
        .enumerate()
        .flat_map(|(i, l)| l.iter().map(move |m| (*m, i)))
        .collect();
    let mut wrong = vec![];
    for (m, deps) in &g {
        let Some(&lm) = layer_of.get(m.as_str()) else {
            wrong.push(format!(
                "module {m} is not in the layer map (tests/architecture.rs, ARCHITECTURE.md)"
            ));
            continue;
        };
        for d in deps {
            match layer_of.get(d.as_str()) {
                None => wrong.push(format!("{m} uses {d}, which is not in the layer map")),
                Some(&ld) if ld >= lm => wrong.push(format!(
                    "{m} (layer {lm}) uses {d} (layer {ld}): an arrow up or sideways"
                )),
                _ => {}
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
    for l in LAYERS.iter().flat_map(|l| l.iter()) {
        assert!(g.contains_key(*l), "the layer map names {l}, which is no module");
    }
}

#[test]
fn rust_ctrl_knows_no_mujoco_and_the_harness_no_command_line() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let manifest = |p: &str| std::fs::read_to_string(root.join(p)).unwrap();
    let deps = |text: &str| -> Vec<String> {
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
    };
    let ctrl = deps(&manifest("rust-ctrl/Cargo.toml"));
    assert!(ctrl.iter().all(|d| !d.contains("mujoco")), "{ctrl:?}");
    let harness = deps(&manifest("harness/Cargo.toml"));
    for cli in ["clap", "anyhow", "signal-hook", "indicatif"] {
        assert!(
            !harness.iter().any(|d| d == cli),
            "the harness library depends on {cli}: {harness:?}"
        );
    }
}
