use crate::config::{Check, ConfigError, load_toml, parse_toml};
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

impl SimConfig {
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let c: SimConfig = load_toml(path)?;
        c.validate(path)?;
        Ok(c)
    }
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ConfigError> {
        let c: SimConfig = parse_toml(text, file)?;
        c.validate(file)?;
        Ok(c)
    }
    pub fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let ck = Check { file };
        ck.range("physics_dt_s", self.physics_dt_s, 1e-4, 0.02)?;
        ck.range("substeps", self.substeps as f64, 1.0, 1000.0)?;
        ck.range("solver_iterations", self.solver_iterations as f64, 1.0, 50.0)?;
        ck.range("gravity_mps2", self.gravity_mps2, 0.0, 100.0)?;
        Ok(())
    }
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
