//! Drivers: anything that maps the simulator state to controls each control step.

mod baseline;

pub use baseline::{BaselineConfig, BaselineDriver, pure_pursuit};

use crate::sim::Sim;
use crate::vehicle::Controls;

/// A driver is asked for controls once per control step.
pub trait Driver {
    fn act(&mut self, sim: &Sim) -> Controls;
}
