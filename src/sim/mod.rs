//! A track and its cars in one Rapier world, stepped at a fixed physics rate, and each car's
//! per-step state.

mod car_view;
mod odometer;
mod race;
mod sample;
mod sim_config;
mod world;

pub use car_view::CarView;
pub use odometer::Odometer;
pub use race::{MIN_START_CLEARANCE_M, Race, RaceCar};
pub use sample::Sample;
pub use sim_config::SimConfig;
pub use world::{LapEvent, Sim, StartState};
