//! griplimit: a 3D racing sandbox in which a race car is driven at the tire grip limit, by a
//! classical driver or by a PPO agent that learns from camera pixels.
//!
//! The modules in layers, each importing only those above it in this list:
//! - [`config`]: TOML files with errors that name the file, the field and what was expected;
//!   [`files`]: atomic writes; [`progress`]: a bar on a terminal, plain lines in a log.
//! - [`track`]: TORCS-style tracks, geometry queries, the triangle mesh and its Rapier colliders.
//! - [`vehicle`]: the car: Rapier multibody chassis and suspension, ray-cast wheels, Pacejka tires,
//!   engine, gearbox, differentials, brakes, aero; the quasi-steady-state lap-time model.
//! - [`sim`]: a track and a car in one Rapier world, stepped at a fixed rate; its per-step state.
//! - [`telemetry`]: the per-step CSV and the episode recorder.
//! - [`driver`]: the classical baseline and racing drivers and the drive loop.
//! - [`render`]: the offscreen wgpu camera.
//! - [`env`]: the RL environment (Gymnasium's API), its reward and the vectorised version;
//!   [`scr`]: the SCR protocol server for TORCS clients.
//! - [`ppo`]: the PPO algorithm in burn: config, GAE, networks, loss, update, backends.
//! - [`train`]: run files, the training loop, test episodes, checkpoints and logs.
//! - [`plot`], [`study`], [`bench`]: lap and learning plots, physics-fidelity studies, benchmarks;
//!   [`studio`]: the track editor's web server (feature `studio`, on by default).
//!
//! [`ppo`], [`train`] and [`bench`] need the `learner` feature (on by default): without it the
//! library has no burn, and is what the Python package (python/) links.

#[cfg(feature = "learner")]
pub mod bench;
pub mod config;
pub mod driver;
pub mod env;
pub mod files;
pub mod plot;
#[cfg(feature = "learner")]
pub mod ppo;
pub mod progress;
pub mod render;
pub mod scr;
pub mod sim;
#[cfg(feature = "studio")]
pub mod studio;
pub mod study;
pub mod telemetry;
pub mod track;
#[cfg(feature = "learner")]
pub mod train;
pub mod vehicle;
