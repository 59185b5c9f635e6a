//! The SCR (Simulated Car Racing championship) protocol over UDP: TORCS's `scr_server` robot, so
//! the championship's clients and gym_torcs drive griplimit unchanged.

pub mod protocol;
pub mod sensors;
pub mod server;

pub use protocol::{ClientControls, Identification, SensorMessage};
pub use server::{Pacing, RaceSummary, ScrConfig, ScrServer, ScrStats};
