//! Atomic file output: write to a temporary name beside the target, then
//! rename, so a reader never sees a half-written file and a failed run
//! leaves nothing behind.

use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (temp file in the same folder, then
/// rename). Creates the parent folder. A set of one file
/// ([`write_atomic_set`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_atomic_set(&[(path, &[bytes])])
}

/// Writes several files as a set: every file to its temporary name first
/// (each file's bytes given as parts, written one after the other, so text
/// formatted in blocks is not first joined into one buffer), then renames
/// them in order. When a write fails nothing is renamed; when
/// a rename fails the files already renamed are removed, so the folder never
/// holds a new file of the set beside an old one of the same set (it holds
/// the old set, or none of it). Creates the parent folders.
pub fn write_atomic_set(files: &[(&Path, &[&[u8]])]) -> std::io::Result<()> {
    let mut temps = Vec::with_capacity(files.len());
    let written = (|| {
        for (path, parts) in files {
            let dir = path.parent().filter(|p| !p.as_os_str().is_empty());
            if let Some(d) = dir {
                std::fs::create_dir_all(d)?;
            }
            let name = path
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("output");
            let tmp = path.with_file_name(format!(".{name}.tmp-{}", std::process::id()));
            temps.push(tmp.clone());
            let mut f = std::fs::File::create(&tmp)?;
            for part in *parts {
                f.write_all(part)?;
            }
            f.sync_all()?;
        }
        Ok(())
    })();
    let result = written.and_then(|()| {
        for (i, ((path, _), tmp)) in files.iter().zip(&temps).enumerate() {
            if let Err(e) = std::fs::rename(tmp, path) {
                for (done, _) in &files[..i] {
                    let _ = std::fs::remove_file(done);
                }
                return Err(e);
            }
        }
        Ok(())
    });
    if result.is_err() {
        for tmp in &temps {
            let _ = std::fs::remove_file(tmp);
        }
    }
    result
}

/// The process id in a temporary name `.NAME.tmp-PID` written by
/// [`write_atomic`], if `file_name` is one.
fn temp_owner(file_name: &str) -> Option<u32> {
    let rest = file_name.strip_prefix('.')?;
    let (_, pid) = rest.rsplit_once(".tmp-")?;
    if pid.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Removes, in `dir` and its sub-folders, the temporary files
/// `.NAME.tmp-PID` that [`write_atomic`] leaves behind when its process is
/// killed between writing and renaming, if process PID is no longer
/// running. Whether a process runs is read from `/proc/PID`; where there is
/// no `/proc` (not Linux) nothing is removed. A missing `dir` is not an
/// error. Returns how many files were removed.
pub fn remove_stale_temps(dir: &Path) -> std::io::Result<usize> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() || !dir.is_dir() {
        return Ok(0);
    }
    let mut removed = 0;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d)? {
            let entry = entry?;
            let kind = entry.file_type()?;
            if kind.is_dir() {
                stack.push(entry.path());
                continue;
            }
            let name = entry.file_name();
            let Some(pid) = name.to_str().and_then(temp_owner) else {
                continue;
            };
            if kind.is_file() && !proc.join(pid.to_string()).exists() {
                std::fs::remove_file(entry.path())?;
                removed += 1;
            }
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_set_is_written_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("quadlab-set-{}", std::process::id()));
        let (a, b) = (dir.join("a.csv"), dir.join("b.json"));
        write_atomic_set(&[(&a, &[b"1", b"23"]), (&b, &[b"2"])]).unwrap();
        assert_eq!(std::fs::read(&a).unwrap(), b"123", "parts in order");
        // b.json cannot be replaced (a folder is in the way): a stays old
        std::fs::remove_file(&b).unwrap();
        std::fs::create_dir_all(b.join("x")).unwrap();
        std::fs::remove_file(&a).unwrap();
        assert!(write_atomic_set(&[(&a, &[b"new"]), (&b, &[b"new"])]).is_err());
        assert!(!a.exists(), "the first file of a failed set is removed");
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 1, "{left:?}");
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn stale_temps_of_dead_processes_are_removed() {
        let dir = std::env::temp_dir().join(format!("quadlab-stale-{}", std::process::id()));
        let sub = dir.join("figures");
        std::fs::create_dir_all(&sub).unwrap();
        // a pid above the kernel's pid_max (4194304) never runs
        let dead = sub.join(".a.csv.tmp-4999999");
        let live = dir.join(format!(".b.csv.tmp-{}", std::process::id()));
        let other = dir.join("c.tmp-4999999");
        for p in [&dead, &live, &other] {
            std::fs::write(p, b"x").unwrap();
        }
        assert_eq!(remove_stale_temps(&dir).unwrap(), 1);
        assert!(!dead.exists() && live.exists() && other.exists());
        assert_eq!(remove_stale_temps(&dir.join("missing")).unwrap(), 0);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn writes_and_leaves_no_temp_file() {
        let dir = std::env::temp_dir().join(format!("quadlab-atomic-{}", std::process::id()));
        let p = dir.join("sub").join("a.txt");
        write_atomic(&p, b"hello").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"hello");
        let names: Vec<_> = std::fs::read_dir(p.parent().unwrap())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1);
        std::fs::remove_dir_all(dir).unwrap();
    }
}
