//! Helpers shared by the integration tests.
#![allow(dead_code)]

use griplimit::config::Validate;
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::Path;
use std::process::Command;
use std::sync::Arc;

/// A path inside the crate.
pub fn root(p: &str) -> String {
    format!("{}/{p}", env!("CARGO_MANIFEST_DIR"))
}

/// `tracks/NAME.toml`, built.
pub fn track(name: &str) -> Arc<Track> {
    Arc::new(Track::load(Path::new(&root(&format!("tracks/{name}.toml")))).unwrap())
}

/// The 155-DTM.
pub fn car() -> CarSpec {
    CarSpec::load(Path::new(&root("configs/cars/155-dtm.toml"))).unwrap()
}

/// The `griplimit` binary, run in the crate (its runtime folder in the temp folder, for wgpu).
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_griplimit"));
    c.current_dir(env!("CARGO_MANIFEST_DIR")).env("XDG_RUNTIME_DIR", std::env::temp_dir());
    c
}

/// configs/train/oval_state.toml made tiny: 2 instances, episodes and test episodes of
/// `max_steps`, `total_steps` in all, rollouts of 32, one epoch of minibatches of 32, a test every
/// 64 steps.
pub fn tiny_oval_state(max_steps: u32, total_steps: u32) -> String {
    let text = std::fs::read_to_string(root("configs/train/oval_state.toml")).unwrap();
    let text = text
        .replace("instances = 8", "instances = 2")
        .replace("max_steps = 1000", &format!("max_steps = {max_steps}"))
        .replace("total_steps = 400_000", &format!("total_steps = {total_steps}"))
        .replace("n_steps = 256", "n_steps = 32")
        .replace("minibatch_size = 512", "minibatch_size = 32")
        .replace("epochs = 10", "epochs = 1")
        .replace("test_every_steps = 10_000", "test_every_steps = 64")
        .replace("test_max_steps = 1000", &format!("test_max_steps = {max_steps}"));
    assert!(text.contains(&format!("\nmax_steps = {max_steps}")), "oval_state.toml changed");
    assert!(text.contains(&format!("test_max_steps = {max_steps}")), "oval_state.toml changed");
    text
}
