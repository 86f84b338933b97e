//! The documents, checked: README.md is a front page (at most [`MAX_README_LINES`] lines);
//! every page of the book (docs/src) is in its SUMMARY.md; and every relative link of
//! README.md, ARCHITECTURE.md and the book leads to a file that is there and, with a
//! `#fragment`, to a heading of that file (the anchor mdBook and GitHub make of it). `mdbook
//! build docs` (in `.ci/run`) renders the book.
use crate::support;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const MAX_README_LINES: usize = 250;

/// The book's pages under docs/src, sorted.
fn pages(dir: &Path) -> Vec<PathBuf> {
    let mut out = vec![];
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(pages(&p));
        } else if p.extension().is_some_and(|x| x == "md") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// The lines of a Markdown text outside its code fences.
fn prose(text: &str) -> Vec<&str> {
    let mut fence = false;
    let mut out = vec![];
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fence = !fence;
            continue;
        }
        if !fence {
            out.push(line);
        }
    }
    out
}

/// The anchor of a heading: lower case, letters, digits, `-` and `_` kept, spaces to `-`,
/// the rest dropped (mdBook's and GitHub's rule).
fn anchor(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter_map(|c| match c {
            ' ' => Some('-'),
            c if c.is_alphanumeric() || c == '-' || c == '_' => Some(c),
            _ => None,
        })
        .collect()
}

fn anchors(text: &str) -> BTreeSet<String> {
    prose(text)
        .iter()
        .filter_map(|l| {
            let hashes = l.chars().take_while(|&c| c == '#').count();
            (1..=6)
                .contains(&hashes)
                .then(|| l[hashes..].strip_prefix(' '))
                .flatten()
        })
        .map(anchor)
        .collect()
}

/// Every `[label](target)` of a text's prose, targets without a scheme only.
fn links(text: &str) -> Vec<String> {
    let mut out = vec![];
    for line in prose(text) {
        let mut rest = line;
        while let Some(at) = rest.find("](") {
            let tail = &rest[at + 2..];
            let end = tail.find(')').unwrap_or(tail.len());
            let target = &tail[..end];
            if !target.contains("://") && !target.starts_with("mailto:") && !target.contains(' ') {
                out.push(target.to_string());
            }
            rest = &tail[end..];
        }
    }
    out
}

/// What is wrong with the links of `file` (its text `text`).
fn broken_links(file: &Path, text: &str) -> Vec<String> {
    let dir = file.parent().unwrap();
    let mut out = vec![];
    for target in links(text) {
        let (path, frag) = target.split_once('#').unwrap_or((&target, ""));
        let dest = if path.is_empty() {
            file.to_path_buf()
        } else {
            dir.join(path)
        };
        if !dest.exists() {
            out.push(format!("{}: ({target}): no such file", file.display()));
            continue;
        }
        if !frag.is_empty() && dest.extension().is_some_and(|x| x == "md") {
            let there = if path.is_empty() {
                text.to_string()
            } else {
                std::fs::read_to_string(&dest).unwrap()
            };
            if !anchors(&there).contains(frag) {
                out.push(format!("{}: ({target}): no heading #{frag} there", file.display()));
            }
        }
    }
    out
}

fn documents() -> Vec<PathBuf> {
    let mut all = vec![
        support::root().join("README.md"),
        support::root().join("ARCHITECTURE.md"),
    ];
    all.extend(pages(&support::root().join("docs/src")));
    all
}

#[test]
fn the_readme_is_a_front_page() {
    let text = std::fs::read_to_string(support::root().join("README.md")).unwrap();
    let n = text.lines().count();
    assert!(
        n <= MAX_README_LINES,
        "README.md is {n} lines (at most {MAX_README_LINES})"
    );
}

#[test]
fn every_page_of_the_book_is_in_its_summary() {
    let src = support::root().join("docs/src");
    let summary = std::fs::read_to_string(src.join("SUMMARY.md")).unwrap();
    let listed: BTreeSet<PathBuf> = links(&summary).iter().map(|l| src.join(l)).collect();
    for page in pages(&src) {
        if page.ends_with("SUMMARY.md") {
            continue;
        }
        assert!(
            listed.contains(&page),
            "{} is not in docs/src/SUMMARY.md",
            page.display()
        );
    }
    for l in &listed {
        assert!(l.exists(), "SUMMARY.md lists {}, which is not there", l.display());
    }
}

#[test]
fn every_relative_link_of_the_documents_resolves() {
    let mut broken = vec![];
    let mut count = 0;
    for doc in documents() {
        let text = std::fs::read_to_string(&doc).unwrap();
        count += links(&text).len();
        broken.extend(broken_links(&doc, &text));
    }
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
    assert!(count > 50, "only {count} links found: the scan is broken");
}

#[test]
fn the_link_check_finds_a_missing_file_and_a_missing_heading() {
    let readme = support::root().join("README.md");
    let text = "# Top\n\n## A heading, with `code`\n\n[ok](#a-heading-with-code) [gone](#nowhere) \
                [file](ARCHITECTURE.md) [missing](NOPE.md) [far](https://example.org/x)\n\
                ```\n[in a fence](NOT-CHECKED.md)\n```\n";
    let broken = broken_links(&readme, text);
    assert_eq!(broken.len(), 2, "{broken:?}");
    assert!(
        broken[0].contains("#nowhere") && broken[1].contains("NOPE.md"),
        "{broken:?}"
    );
}

/// Where `text`'s part between `begin` and `end` differs from `generated` (none: it is
/// the same, whitespace at its ends aside): the first line that differs, both ways.
pub(crate) fn disagreement(text: &str, begin: &str, end: &str, generated: &str) -> Option<String> {
    let (Some(a), Some(b)) = (text.find(begin), text.find(end)) else {
        return Some(format!("the markers {begin} … {end} are missing"));
    };
    let now = text[a + begin.len()..b].trim();
    let want = generated.trim();
    if now == want {
        return None;
    }
    let line = now
        .lines()
        .zip(want.lines())
        .position(|(x, y)| x != y)
        .unwrap_or(now.lines().count().min(want.lines().count()));
    Some(format!(
        "at its line {}:\n  page: {:?}\n  made: {:?}",
        line + 1,
        now.lines().nth(line).unwrap_or(""),
        want.lines().nth(line).unwrap_or("")
    ))
}

/// `page`'s part between `begin` and `end` is `generated`; under `GANTRY_BLESS=1` the page
/// is rewritten to it instead.
pub(crate) fn generated_part_is(page: &Path, begin: &str, end: &str, generated: &str) {
    let text = std::fs::read_to_string(page).unwrap();
    let Some(wrong) = disagreement(&text, begin, end, generated) else {
        return;
    };
    if std::env::var("GANTRY_BLESS").is_ok_and(|v| v == "1") && text.contains(begin) && text.contains(end) {
        let (a, b) = (text.find(begin).unwrap(), text.find(end).unwrap());
        let fresh = format!("{}{begin}\n{}\n{}", &text[..a], generated.trim(), &text[b..]);
        std::fs::write(page, fresh).unwrap();
        return;
    }
    panic!(
        "{} disagrees with what it is made from, {wrong}\nrewrite it with GANTRY_BLESS=1 cargo test --test it",
        page.display()
    );
}

/// The command line's reference is clap's description of it, and the two agree.
#[test]
fn the_cli_reference_is_generated_from_clap() {
    let md = gantry_suite::cli::reference::markdown();
    for name in ["compare", "check", "fit", "review", "init"] {
        assert!(md.contains(&format!("### `gantry-suite {name}`")), "{name}");
    }
    assert!(md.contains("| `--out OUT` |"), "{md}");
    assert!(md.contains("| `--tolerance TOLERANCE` | `5%` |"), "{md}");
    assert!(!md.contains("__worker"), "the hidden commands stay hidden");
    use gantry_suite::cli::reference::{BEGIN, END};
    generated_part_is(&support::repo("docs/src/reference/cli.md"), BEGIN, END, &md);
}

/// The first cells of the Markdown table under `heading` in `page` (its rows' keys).
fn first_cells(page: &str, header: &str) -> Vec<String> {
    let text = std::fs::read_to_string(support::repo(page)).unwrap();
    let Some(at) = text.find(header) else {
        panic!("{page} has no table headed {header:?}");
    };
    text[at..]
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split('|').nth(1).unwrap_or("").trim().to_string())
        .collect()
}

/// The reference tables the code points to are there once, with a row for every key the
/// code has: the effects of `[effects]` and the topics of a run's log.
#[test]
fn the_reference_tables_name_every_key_of_the_code() {
    let effects = first_cells("docs/src/reference/effects.md", "| key | effect | how it acts |");
    for key in harness::plant::effects::Effects::KEYS {
        assert!(
            effects
                .iter()
                .any(|c| c.contains(&format!("`{key}")) || c.contains(&format!(", `{key}`"))),
            "docs/src/reference/effects.md has no row for [effects] {key}: {effects:?}"
        );
    }
    let topics = first_cells("docs/src/guides/logs.md", "| topic | fields |");
    for t in harness::run::mcaplog::all_topics() {
        assert!(
            topics.iter().any(|c| c == &format!("`{t}`")),
            "docs/src/guides/logs.md has no row for the topic {t}: {topics:?}"
        );
    }
    // Once: no other page (nor README) repeats either table.
    for page in pages(&support::repo("docs/src")) {
        let text = std::fs::read_to_string(&page).unwrap();
        for (header, home) in [
            ("| key | effect |", "reference/effects.md"),
            ("| topic | fields |", "guides/logs.md"),
        ] {
            if !page.ends_with(home) {
                assert!(!text.contains(header), "{} repeats the table of {home}", page.display());
            }
        }
    }
}
