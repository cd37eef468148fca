//! A results directory's files and their bytes, to compare two directories whole (shared by
//! the integration tests and the MPI tests).

use std::collections::BTreeMap;
use std::path::Path;

/// Every file under `dir`, by relative path, with its bytes; the lock file and writers'
/// temporaries aside.
pub fn snapshot(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let entry = entry.unwrap();
            if islands::files::is_bookkeeping(&entry.file_name()) {
                continue;
            }
            let path = entry.path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let name = path.strip_prefix(dir).unwrap().display().to_string();
                files.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    files
}
