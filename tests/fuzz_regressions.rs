//! Every input the fuzz targets once crashed on (`tests/fuzz_regressions/<target>/`) goes back
//! through the same parser and follow-up queries as in `fuzz/src/lib.rs`, which this file
//! includes, and must come back (Ok or Err) without a panic. Runs on stable, without the fuzzer.

#[allow(dead_code)]
#[path = "../fuzz/src/lib.rs"]
mod drivers;

use std::path::Path;

#[test]
fn every_saved_fuzz_crash_returns_without_panicking() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_regressions");
    let mut replayed = 0;
    let mut failures = Vec::new();
    let mut dirs: Vec<_> = std::fs::read_dir(&root)
        .expect("tests/fuzz_regressions exists")
        .map(|e| e.expect("readable entry").path())
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    for dir in dirs {
        let target = dir.file_name().unwrap().to_string_lossy().into_owned();
        let Some(&(_, run)) = drivers::TARGETS.iter().find(|(name, _)| *name == target) else {
            panic!("{}: no fuzz target of that name", dir.display());
        };
        let mut files: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.is_file())
            .collect();
        files.sort();
        for file in files {
            let bytes = std::fs::read(&file).unwrap();
            if std::panic::catch_unwind(|| run(&bytes)).is_err() {
                failures.push(file.display().to_string());
            }
            replayed += 1;
        }
    }
    assert!(failures.is_empty(), "panicked on: {failures:#?}");
    assert!(replayed > 0, "no saved inputs under {}", root.display());
}
