//! Helpers shared by the integration tests.
#![allow(dead_code)]

use griplimit::config::Validate;
use griplimit::track::Track;
use griplimit::vehicle::CarSpec;
use std::path::Path;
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
