//! Every file shipped under `configs/`, `tracks/` and `docs/runs/*/config.toml` loads and passes its checks, so an edit that
//! breaks one (a typo'd key, a bad value) fails here and not in the middle of a run.

use griplimit::config::Validate;
use griplimit::sim::SimConfig;
use griplimit::track::Track;
use griplimit::train::RunFile;
use griplimit::vehicle::CarSpec;
use std::path::{Path, PathBuf};

fn files(dir: &str) -> Vec<PathBuf> {
    let d = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let mut v: Vec<PathBuf> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    assert!(!v.is_empty(), "no files in {}", d.display());
    v
}

#[test]
fn every_shipped_file_loads() {
    // run files name their track, car and stepping files relative to the repository root
    std::env::set_current_dir(env!("CARGO_MANIFEST_DIR")).unwrap();
    for p in files("configs/cars") {
        CarSpec::load(&p).unwrap_or_else(|e| panic!("{e}"));
    }
    SimConfig::load(Path::new("configs/sim.toml")).unwrap_or_else(|e| panic!("{e}"));
    for p in files("tracks") {
        Track::load(&p).unwrap_or_else(|e| panic!("{e}"));
    }
    let train = files("configs/train");
    assert!(train.len() >= 5);
    for p in train {
        let run = RunFile::load(&p).unwrap_or_else(|e| panic!("{e}"));
        // and the files it names load together
        run.shared().unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
    // the recorded runs' run files too (a run folder, or a folder of an A/B's or seeds' runs), so
    // that they can be run again
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/runs");
    let mut n = 0;
    for d in std::fs::read_dir(&docs).unwrap() {
        let d = d.unwrap().path();
        let mut dirs = vec![d.clone()];
        dirs.extend(
            std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().path()).filter(|p| p.is_dir()),
        );
        for p in dirs.iter().map(|d| d.join("config.toml")).filter(|p| p.exists()) {
            RunFile::load(&p).unwrap_or_else(|e| panic!("{e}"));
            n += 1;
        }
    }
    assert!(n >= 20, "{n} recorded run files");
}
