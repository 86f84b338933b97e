//! A build that changed nothing rebuilds nothing: the harness's build script watches only
//! files that exist (cargo takes a watched path that is missing as changed, and would run
//! the script, rebuilding the harness and everything above it, on every build), in every
//! kind of checkout, and still sees a new commit. Checked on real repositories made here with
//! git: a `git init` one before and after its first commit, one with its refs packed (a
//! fresh clone's), a worktree, and a folder that is no repository.
use std::path::{Path, PathBuf};
use std::process::Command;

include!("../../harness/build/git_watch.rs");

fn git(dir: &Path, args: &[&str]) {
    let o = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args([
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@t",
            "-c",
            "init.defaultBranch=main",
        ])
        .args(args)
        .output()
        .expect("git runs");
    assert!(
        o.status.success(),
        "git {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Every watched path exists, and the watched set holds `must` (the file a commit changes).
fn check(ws: &Path, must: Option<&Path>) -> Vec<PathBuf> {
    let watched = git_files(ws);
    for p in &watched {
        assert!(
            p.exists(),
            "{} watches {}, which does not exist",
            ws.display(),
            p.display()
        );
    }
    if let Some(m) = must {
        assert!(
            watched.iter().any(|p| p == m || m.starts_with(p)),
            "{} does not watch {} ({watched:?})",
            ws.display(),
            m.display()
        );
    }
    watched
}

#[test]
fn the_build_script_watches_only_files_that_exist_in_every_kind_of_checkout() {
    let tmp = tempfile::tempdir().unwrap();
    let repo = tmp.path().join("repo");
    std::fs::create_dir_all(&repo).unwrap();
    // No repository: nothing to watch.
    assert!(check(&repo, None).is_empty());
    // `git init`, no commit yet: HEAD names refs/heads/main, which does not exist.
    git(&repo, &["init", "-q"]);
    let watched = check(&repo, Some(&repo.join(".git/HEAD")));
    assert!(!watched.iter().any(|p| p.ends_with("packed-refs")));
    // After a commit: the loose ref, which the next commit rewrites.
    std::fs::write(repo.join("a"), "a").unwrap();
    git(&repo, &["add", "a"]);
    git(&repo, &["commit", "-q", "-m", "a"]);
    check(&repo, Some(&repo.join(".git/refs/heads/main")));
    // Packed (a fresh clone, `git gc`): packed-refs, and the folder a commit writes into.
    git(&repo, &["pack-refs", "--all"]);
    assert!(!repo.join(".git/refs/heads/main").exists());
    check(&repo, Some(&repo.join(".git/packed-refs")));
    check(&repo, Some(&repo.join(".git/refs/heads")));
    // A worktree: `.git` is a file; its HEAD is in the worktree's folder, its branch's ref in
    // the common folder.
    let wt = tmp.path().join("wt");
    git(&repo, &["worktree", "add", "-q", "-b", "side", wt.to_str().unwrap()]);
    assert!(wt.join(".git").is_file());
    let watched = check(&wt, Some(&repo.join(".git/refs/heads/side")));
    assert!(watched.iter().any(|p| p.ends_with("worktrees/wt/HEAD")), "{watched:?}");
}
