//! A track and a car in one Rapier world, stepped at a fixed physics rate.

mod sim_config;
mod track_colliders;
mod world;

pub use sim_config::SimConfig;
pub use track_colliders::TrackColliders;
pub use world::{LapEvent, Sim, StartState};
