//! A track and a car in one Rapier world, stepped at a fixed physics rate, and its per-step state.

mod sample;
mod sim_config;
mod world;

pub use sample::Sample;
pub use sim_config::SimConfig;
pub use world::{LapEvent, Sim, StartState};
