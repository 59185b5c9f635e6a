use crate::config::{Check, ConfigError, Validate};
use serde::Deserialize;
use std::path::Path;

/// Physics stepping. The paper: physics at 0.002 s, control at 20 Hz, so 25 substeps per step.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Physics step, s.
    pub physics_dt_s: f64,
    /// Physics steps per control step (control period = physics_dt_s × substeps).
    pub substeps: usize,
    /// Rapier solver iterations per physics step.
    pub solver_iterations: usize,
    /// Gravitational acceleration, m/s².
    pub gravity_mps2: f64,
}

impl Validate for SimConfig {
    fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let ck = Check { file };
        ck.range("physics_dt_s", self.physics_dt_s, 1e-4, 0.02)?;
        ck.range("substeps", self.substeps as f64, 1.0, 1000.0)?;
        ck.range("solver_iterations", self.solver_iterations as f64, 1.0, 50.0)?;
        ck.range("gravity_mps2", self.gravity_mps2, 0.0, 100.0)?;
        Ok(())
    }
}

impl SimConfig {
    /// Control period, s.
    pub fn control_dt_s(&self) -> f64 {
        self.physics_dt_s * self.substeps as f64
    }
}

impl Default for SimConfig {
    /// The paper's stepping: 2 ms physics, 25 substeps (20 Hz control), one solver iteration.
    fn default() -> Self {
        Self { physics_dt_s: 0.002, substeps: 25, solver_iterations: 1, gravity_mps2: 9.81 }
    }
}
