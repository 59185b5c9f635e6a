//! Drivers: anything that maps the simulator state to controls each control step, and the loop
//! that lets one drive laps.

mod baseline;
mod corner_margins;
mod drive;
mod practice;
mod racing;

pub use baseline::{BaselineConfig, BaselineDriver, pure_pursuit, steer_towards};
pub use corner_margins::{CornerMargin, CornerMargins, MAX_FRACTION};
pub use drive::{DriveEnd, DriveLimits, DriveSummary, LEFT_TRACK_POS, drive};
pub use practice::{Practice, PracticeConfig, PracticeRun, practise};
pub use racing::{LineKind, RacingConfig, RacingDriver, Steering};

use crate::sim::Sim;
use crate::vehicle::Controls;

/// A driver is asked for controls once per control step.
pub trait Driver {
    fn act(&mut self, sim: &Sim) -> Controls;
}

/// The classical drivers, by their command-line names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriverKind {
    /// Pure pursuit on the centreline with a grip-limited speed profile.
    Baseline,
    /// A racing line (by default the line of least QSS lap time) at its QSS speed profile.
    Racing,
}

impl DriverKind {
    pub fn name(self) -> &'static str {
        match self {
            DriverKind::Baseline => "baseline",
            DriverKind::Racing => "racing",
        }
    }

    /// The driver with its default tuning, or with `grip_fraction` (of the tire's peak friction
    /// for the baseline, of its lateral peak friction for the racing driver) when given.
    pub fn make(
        self,
        track: &crate::track::Track,
        car: &crate::vehicle::CarSpec,
        grip_fraction: Option<f64>,
        g: f64,
    ) -> Box<dyn Driver + Send> {
        match self {
            DriverKind::Baseline => {
                let mut c = BaselineConfig::default();
                if let Some(f) = grip_fraction {
                    c.grip_fraction = f;
                }
                Box::new(BaselineDriver::new(track, car, c, g))
            }
            DriverKind::Racing => {
                let mut c = RacingConfig::default();
                if let Some(f) = grip_fraction {
                    c.grip_fraction = f;
                }
                Box::new(RacingDriver::new(track, car, c, g))
            }
        }
    }
}
