//! The car: file format, tire model, drivetrain and the Rapier multibody.

pub mod car;
pub mod min_time_line;
pub mod powertrain;
pub mod qss;
pub mod spec;
pub mod tire;

pub use car::{Car, Controls, Wheel, cast_wheel_ray};
pub use powertrain::Powertrain;
pub use spec::CarSpec;
pub use tire::{PacejkaCoefficients, SlipCurves, TireForce};
