//! The rows of the studies' CSV files, one struct per file (the header is the field names; SI units
//! as the names say; flags are 0 or 1).

use crate::telemetry::CsvF64;
use serde::Serialize;

/// `tire_fx.csv`: longitudinal force against slip ratio at a load.
#[derive(Serialize)]
pub struct TireFxRow {
    pub fz_n: CsvF64,
    pub kappa: CsvF64,
    pub fx_n: CsvF64,
}

/// `tire_fy.csv`: lateral force against slip angle at a load.
#[derive(Serialize)]
pub struct TireFyRow {
    pub fz_n: CsvF64,
    pub alpha_deg: CsvF64,
    pub fy_n: CsvF64,
}

/// `tire_combined.csv`: both forces under combined slip.
#[derive(Serialize)]
pub struct TireCombinedRow {
    pub alpha_deg: CsvF64,
    pub kappa: CsvF64,
    pub fx_n: CsvF64,
    pub fy_n: CsvF64,
}

/// `skidpad.csv`: one steady-state point on the circle.
#[derive(Serialize)]
pub struct SkidpadRow {
    pub speed_mps: CsvF64,
    pub ay_mps2: CsvF64,
    pub steer_rad: CsvF64,
    pub body_slip_rad: CsvF64,
    pub track_pos: CsvF64,
    pub ay_theory_mps2: CsvF64,
}

/// `braking.csv`: one control step of a stop.
#[derive(Serialize)]
pub struct BrakingRow {
    pub from_kmh: CsvF64,
    pub abs: u8,
    pub time_s: CsvF64,
    pub distance_m: CsvF64,
    pub speed_mps: CsvF64,
    pub ax_mps2: CsvF64,
    pub wheel_fl_radps: CsvF64,
    pub wheel_rl_radps: CsvF64,
}

/// `acceleration.csv`: one control step of a launch.
#[derive(Serialize)]
pub struct AccelerationRow {
    pub tc: u8,
    pub time_s: CsvF64,
    pub distance_m: CsvF64,
    pub speed_mps: CsvF64,
    pub gear: usize,
    pub rpm: CsvF64,
    pub wheel_rl_radps: CsvF64,
}

/// `step_steer.csv`: the response after the step.
#[derive(Serialize)]
pub struct StepSteerRow {
    pub time_s: CsvF64,
    pub yaw_rate_radps: CsvF64,
    pub ay_mps2: CsvF64,
}

/// `bumps.csv`: one control step of the pass, bumpy or smooth.
#[derive(Serialize)]
pub struct BumpsRow {
    pub bumpy: u8,
    pub s_m: CsvF64,
    pub load_fl_n: CsvF64,
    pub load_fr_n: CsvF64,
    pub load_rl_n: CsvF64,
    pub load_rr_n: CsvF64,
    pub track_pos: CsvF64,
}

/// `qss_centreline.csv`: the QSS speed profile on the centreline.
#[derive(Serialize)]
pub struct QssCentrelineRow {
    pub s_m: CsvF64,
    pub x_m: CsvF64,
    pub y_m: CsvF64,
    pub curvature_1pm: CsvF64,
    pub v_mps: CsvF64,
    pub v_corner_mps: CsvF64,
}

/// `qss_racing_line.csv`: the QSS speed profile on the minimum-curvature line.
#[derive(Serialize)]
pub struct QssRacingLineRow {
    pub s_m: CsvF64,
    pub track_s_m: CsvF64,
    pub offset_m: CsvF64,
    pub x_m: CsvF64,
    pub y_m: CsvF64,
    pub curvature_1pm: CsvF64,
    pub v_mps: CsvF64,
    pub v_corner_mps: CsvF64,
}

/// `corner_losses.csv`: each driver's flying lap against the QSS lap on the minimum-curvature line,
/// per corner sector (lap distances in m).
#[derive(Serialize)]
pub struct CornerLossRow {
    pub driver: String,
    pub corner: String,
    pub start_m: CsvF64,
    pub end_m: CsvF64,
    pub time_s: CsvF64,
    pub qss_s: CsvF64,
    pub loss_s: CsvF64,
}
