//! Drivers: anything that maps the simulator state to controls each control step, and the loop
//! that lets one drive laps.

mod baseline;
mod drive;

pub use baseline::{BaselineConfig, BaselineDriver, pure_pursuit};
pub use drive::{DriveEnd, DriveLimits, DriveSummary, LEFT_TRACK_POS, drive};

use crate::sim::Sim;
use crate::vehicle::Controls;

/// A driver is asked for controls once per control step.
pub trait Driver {
    fn act(&mut self, sim: &Sim) -> Controls;
}
