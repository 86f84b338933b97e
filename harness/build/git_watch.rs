// Included by harness/build.rs (and by tests/it/architecture.rs, which checks it): the files a
// build script watches so that a new commit rebuilds, and nothing else does.
//
// Cargo takes a `rerun-if-changed` path that does not exist as changed, so a build that
// named a missing file would run the build script, and rebuild the harness and everything
// above it, every time. So every path returned exists.

/// The files (and a folder) whose change moves HEAD of the checkout at `ws`; each exists.
pub fn git_files(ws: &std::path::Path) -> Vec<std::path::PathBuf> {
    use std::fs;
    use std::path::PathBuf;
    let dot_git = ws.join(".git");
    let git_dir = if dot_git.is_dir() {
        dot_git
    } else if let Some(dir) = fs::read_to_string(&dot_git)
        .ok()
        .and_then(|t| t.trim().strip_prefix("gitdir:").map(|d| d.trim().to_string()))
    {
        let d = PathBuf::from(dir);
        if d.is_absolute() { d } else { ws.join(d) }
    } else {
        return vec![];
    };
    // A worktree's own HEAD is in its folder; the branches are in the common one.
    let common = fs::read_to_string(git_dir.join("commondir"))
        .ok()
        .map(|c| {
            let c = PathBuf::from(c.trim());
            let c = if c.is_absolute() { c } else { git_dir.join(c) };
            fs::canonicalize(&c).unwrap_or(c)
        })
        .unwrap_or_else(|| git_dir.clone());
    let mut out = vec![];
    let head = git_dir.join("HEAD");
    if head.is_file() {
        out.push(head.clone());
    }
    if let Ok(text) = fs::read_to_string(&head)
        && let Some(r) = text.trim().strip_prefix("ref: ")
    {
        let loose = [git_dir.join(r), common.join(r)].into_iter().find(|p| p.is_file());
        match loose {
            Some(p) => out.push(p),
            None => {
                // A packed ref (or a branch with no commit yet): packed-refs, if any, and
                // the folder the loose ref will be written into by the next commit (cargo
                // watches a folder's files).
                let packed = common.join("packed-refs");
                if packed.is_file() {
                    out.push(packed);
                }
                if let Some(dir) = common.join(r).parent().filter(|d| d.is_dir()) {
                    out.push(dir.to_path_buf());
                }
            }
        }
    }
    out
}

