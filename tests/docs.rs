//! The documents, checked: README.md is a front page (at most [`MAX_README_LINES`] lines);
//! every page of the book (docs/src) is in its SUMMARY.md; and every relative link of
//! README.md, ARCHITECTURE.md and the book leads to a file that is there and, with a
//! `#fragment`, to a heading of that file (the anchor mdBook and GitHub make of it). `mdbook
//! build docs` (in `.ci/run`) renders the book.
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

const MAX_README_LINES: usize = 250;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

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
    let mut all = vec![root().join("README.md"), root().join("ARCHITECTURE.md")];
    all.extend(pages(&root().join("docs/src")));
    all
}

#[test]
fn the_readme_is_a_front_page() {
    let text = std::fs::read_to_string(root().join("README.md")).unwrap();
    let n = text.lines().count();
    assert!(
        n <= MAX_README_LINES,
        "README.md is {n} lines (at most {MAX_README_LINES})"
    );
}

#[test]
fn every_page_of_the_book_is_in_its_summary() {
    let src = root().join("docs/src");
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
    let readme = root().join("README.md");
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
