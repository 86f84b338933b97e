//! Files in and out. Every output is written under a temporary name and renamed into place,
//! so a file that exists is complete; a folder is checked writable before any run starts.
use std::path::Path;

use crate::error::HarnessError;

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), HarnessError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_string())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".partial-{}-{name}", std::process::id()));
    let err = |err: std::io::Error| HarnessError::Write {
        path: path.to_path_buf(),
        err,
    };
    std::fs::write(&tmp, bytes).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })?;
    std::fs::rename(&tmp, path).map_err(err)
}

/// The files whose presence says a result folder is complete: removed by
/// [`prepare_out_dir`] before a command starts, written last by the command (a run's or
/// check's summary, a sweep's table, a fit's numbers).
pub const COMPLETION_FILES: [&str; 3] = ["summary.json", "sweep.json", "fit.json"];

/// Creates the output folder, checks that it is writable and removes a previous command's
/// [`COMPLETION_FILES`], before any run starts: an interrupted command never leaves an
/// older summary.json beside its own partial files.
pub fn prepare_out_dir(dir: &Path) -> Result<(), HarnessError> {
    let err = |err: std::io::Error| HarnessError::Write {
        path: dir.to_path_buf(),
        err,
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    let probe = dir.join(format!(".write-test-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)?;
    for f in COMPLETION_FILES {
        match std::fs::remove_file(dir.join(f)) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                return Err(HarnessError::Write {
                    path: dir.join(f),
                    err: e,
                });
            }
            _ => {}
        }
    }
    Ok(())
}

/// The text of a file, its error naming the file.
pub fn read_text(path: &Path) -> Result<String, HarnessError> {
    std::fs::read_to_string(path).map_err(|err| HarnessError::Read {
        path: path.to_path_buf(),
        err,
    })
}

/// Pretty JSON of a value, as an error of the file it is for.
pub fn to_json(path: &Path, v: &impl serde::Serialize) -> Result<String, HarnessError> {
    serde_json::to_string_pretty(v).map_err(|e| HarnessError::Write {
        path: path.to_path_buf(),
        err: std::io::Error::other(e),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_atomic_write_leaves_only_the_file() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("out");
        prepare_out_dir(&dir).unwrap();
        write_atomic(&dir.join("a.txt"), b"hello").unwrap();
        assert_eq!(read_text(&dir.join("a.txt")).unwrap(), "hello");
        let names: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["a.txt"]);
        let e = write_atomic(&dir.join("no/such/dir/b.txt"), b"x").unwrap_err();
        assert!(e.to_string().starts_with("cannot write"), "{e}");
        let e = read_text(&dir.join("missing.txt")).unwrap_err();
        assert!(e.to_string().contains("missing.txt"), "{e}");
    }
}
