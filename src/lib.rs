//! griplimit: a 3D racing sandbox in which a race car is driven at the tire grip limit.
//!
//! - [`track`]: TORCS-style tracks, geometry queries, the triangle mesh.
//! - [`vehicle`]: the car: Rapier multibody chassis and suspension, ray-cast wheels, Pacejka tires,
//!   engine, gearbox, differentials, brakes, aero.
//! - [`sim`]: a track and a car in one Rapier world, stepped at a fixed rate.
//! - [`telemetry`]: per-step samples and their CSV writer.
//! - [`driver`]: the classical baseline driver.

pub mod config;
pub mod track;
pub mod sim;
pub mod telemetry;
pub mod vehicle;
pub mod driver;
pub mod bench;
pub mod render;
pub mod env;
pub mod plot;
pub mod study;
pub mod ppo;
