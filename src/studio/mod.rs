//! The track studio: a local web server that serves a single-page track editor and computes, for
//! every edit, the validation, the track length, the QSS lap times, the camera's views and a test
//! drive, with the same code the simulator, the renderer and the drivers run.
//!
//! It binds 127.0.0.1 unless told otherwise. Requests are JSON; a malformed or oversized body, an
//! unknown field or a file name outside the tracks folder gets a 4xx with a message and changes
//! nothing on disk. Saving writes the file atomically after copying the previous version to
//! `NAME.toml.bak`; a track saved unchanged is written back byte for byte.

mod evaluate;
mod server;

pub use evaluate::{Evaluation, Issue, evaluate, problems};
pub use server::{StudioConfig, serve};
