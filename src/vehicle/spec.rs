//! The car file format (`configs/cars/*.toml`). SI units; every key documented in docs/car.md
//! ("Car files"); unknown keys are errors.

use super::tire::PacejkaCoefficients;
use crate::config::{Check, ConfigError, Validate};
use serde::Deserialize;
use std::path::Path;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CarSpec {
    pub name: String,
    pub body: BodySpec,
    pub suspension: AxlePair<SuspensionSpec>,
    pub tire: TireSpec,
    pub engine: EngineSpec,
    pub gearbox: GearboxSpec,
    pub drivetrain: DrivetrainSpec,
    pub brakes: BrakeSpec,
    pub traction_control: TractionControlSpec,
    pub aero: AeroSpec,
    pub steering: SteeringSpec,
    pub damage: DamageSpec,
    pub fuel: FuelSpec,
    pub camera: CameraSpec,
}

/// The camera fixed to the chassis (it follows the body's pitch and roll).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Position in the body frame (x forward, y left, z up) from the sprung centre of mass, m.
    pub position_m: [f64; 3],
    /// Downward pitch of the view from the body's x axis, degrees.
    pub pitch_deg: f64,
    /// Vertical field of view, degrees.
    pub fov_deg: f64,
}

#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxlePair<T> {
    pub front: T,
    pub rear: T,
}

/// The sprung body (chassis).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BodySpec {
    /// Sprung mass (total mass minus the four unsprung masses), kg.
    pub sprung_mass_kg: f64,
    /// Principal moments of inertia of the sprung mass about its centre of mass: roll, pitch, yaw, kg·m².
    pub inertia_kgm2: [f64; 3],
    /// Static height of the sprung centre of mass above flat ground, m.
    pub cg_height_m: f64,
    /// Fraction of the static weight on the front axle.
    pub weight_front_fraction: f64,
    pub wheelbase_m: f64,
    /// Collision box of the body: length, width, height, m.
    pub size_m: [f64; 3],
    /// Static height of the underside of the body above flat ground, m.
    pub ground_clearance_m: f64,
}

/// One axle's suspension (per wheel).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SuspensionSpec {
    /// Track width (wheel centre to wheel centre), m.
    pub track_m: f64,
    /// Unsprung mass per wheel (hub, upright, wheel, brake), kg.
    pub unsprung_mass_kg: f64,
    /// Wheel rate of the spring, N/m.
    pub spring_n_per_m: f64,
    /// Damper rate at the wheel, N·s/m.
    pub damper_n_s_per_m: f64,
    /// Travel from the static position in compression, m.
    pub bump_travel_m: f64,
    /// Travel from the static position in extension, m.
    pub rebound_travel_m: f64,
    /// Anti-roll bar rate at the wheel (force per metre of left/right travel difference), N/m; 0 = none.
    pub anti_roll_n_per_m: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TireSpec {
    /// Loaded rolling radius, m.
    pub radius_m: f64,
    /// Radial (vertical) stiffness, N/m.
    pub vertical_stiffness_n_per_m: f64,
    /// Radial damping, N·s/m.
    pub vertical_damping_n_s_per_m: f64,
    /// Spin inertia of wheel, tire, disc and half shaft, kg·m².
    pub spin_inertia_kgm2: f64,
    /// Rolling-resistance coefficient (force / load).
    pub rolling_resistance: f64,
    /// Speed floor of the slip definitions, m/s (see `tire.rs`).
    pub low_speed_mps: f64,
    /// Magic Formula coefficients.
    pub pacejka: PacejkaCoefficients,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EngineSpec {
    /// Full-throttle torque curve: (rpm, N·m) points, rpm increasing; linear in between.
    pub torque_curve: Vec<[f64; 2]>,
    pub idle_rpm: f64,
    /// Engine speed held by the slipping clutch when pulling away, rpm.
    pub launch_rpm: f64,
    /// Fuel cut above this speed, rpm.
    pub rev_limit_rpm: f64,
    /// Engine braking (closed throttle) torque at the rev limit, N·m, proportional to rpm.
    pub engine_brake_nm: f64,
    /// Rotating inertia of crank, flywheel and clutch, kg·m².
    pub inertia_kgm2: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearboxSpec {
    /// Forward gear ratios, first to last.
    pub ratios: Vec<f64>,
    pub final_drive: f64,
    /// Mechanical efficiency from crank to wheels.
    pub efficiency: f64,
    /// Automatic shifting: shift up above this engine speed, rpm.
    pub shift_up_rpm: f64,
    /// Shift down when the engine speed in the next lower gear would be below this, rpm.
    pub shift_down_rpm: f64,
    /// Torque interruption during a shift, s.
    pub shift_time_s: f64,
    /// Least time between two shifts (stops up/down hunting while the wheels spin), s.
    pub min_shift_interval_s: f64,
}

/// A differential between two outputs.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields, tag = "type", rename_all = "snake_case")]
pub enum DiffSpec {
    /// Equal torque to both sides whatever their speeds.
    Open,
    /// Clutch-pack limited-slip: a locking torque proportional to the speed difference, capped at
    /// `preload_nm + lock_ratio·|input torque|`.
    LimitedSlip { preload_nm: f64, lock_ratio: f64, viscous_nm_per_radps: f64 },
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DrivetrainSpec {
    /// Static share of the drive torque sent to the rear axle by the centre coupling (1 = RWD, 0 = FWD).
    pub rear_torque_fraction: f64,
    /// Viscous coupling between front and rear axle speeds in the centre, N·m per rad/s.
    pub centre_viscous_nm_per_radps: f64,
    pub front_diff: DiffSpec,
    pub rear_diff: DiffSpec,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BrakeSpec {
    /// Brake torque of all four wheels together at full pedal, N·m.
    pub max_torque_nm: f64,
    /// Fraction of the brake torque on the front axle.
    pub front_bias: f64,
    /// Anti-lock: below a slip of −`abs_slip` a wheel's brake torque is reduced linearly, to zero at −2·`abs_slip`.
    pub abs: bool,
    pub abs_slip: f64,
    /// ABS works above this wheel speed over ground (like real systems, it lets the wheels stop), m/s.
    pub abs_min_speed_mps: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractionControlSpec {
    /// Cut engine torque while a wheel's slip exceeds `slip` (linearly, to none at twice `slip`).
    pub enabled: bool,
    pub slip: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSpec {
    pub air_density_kg_m3: f64,
    /// Drag coefficient × frontal area (body and wing), m².
    pub drag_area_m2: f64,
    /// Downforce coefficient × area acting at the front axle, m².
    pub downforce_area_front_m2: f64,
    /// Downforce coefficient × area acting at the rear axle, m².
    pub downforce_area_rear_m2: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SteeringSpec {
    /// Road-wheel angle at full steering input, degrees.
    pub lock_deg: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DamageSpec {
    /// Damage added per barrier impact per (m/s)² of normal impact speed (TORCS armco: 1.5·½).
    pub barrier_per_mps2: f64,
    /// Impacts slower than this add no damage, m/s.
    pub min_impact_speed_mps: f64,
    /// TORCS's maximum damage (the car is out beyond it).
    pub max_damage: f64,
    /// Drag is multiplied by (1 + damage / drag_damage_scale).
    pub drag_damage_scale: f64,
}

/// Fuel, burnt as in TORCS's simuv2 (`engine.cpp`): the engine's |torque|·speed, engine braking
/// included, times the consumption; at an empty tank the engine stops. The fuel's mass is not
/// part of the dynamics (the body mass is the car's with its race fuel).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuelSpec {
    /// Tank capacity, l.
    pub tank_l: f64,
    /// Fuel at the start, l.
    pub initial_l: f64,
    /// Fuel burnt per megajoule of crank work, l/MJ (TORCS: its `fuel cons factor` × 0.1).
    pub consumption_l_per_mj: f64,
}

impl Validate for CarSpec {
    /// Checks every value's range; the error names the field.
    fn validate(&self, file: &Path) -> Result<(), ConfigError> {
        let ck = Check { file };
        let b = &self.body;
        ck.positive("body.sprung_mass_kg", b.sprung_mass_kg)?;
        for (i, v) in b.inertia_kgm2.iter().enumerate() {
            ck.positive(&format!("body.inertia_kgm2[{i}]"), *v)?;
        }
        ck.positive("body.cg_height_m", b.cg_height_m)?;
        ck.range("body.weight_front_fraction", b.weight_front_fraction, 0.05, 0.95)?;
        ck.positive("body.wheelbase_m", b.wheelbase_m)?;
        for (i, v) in b.size_m.iter().enumerate() {
            ck.positive(&format!("body.size_m[{i}]"), *v)?;
        }
        ck.positive("body.ground_clearance_m", b.ground_clearance_m)?;
        if b.ground_clearance_m >= b.cg_height_m {
            return Err(ck.fail("body.ground_clearance_m", "expected less than body.cg_height_m"));
        }
        for (axle, s) in [("front", &self.suspension.front), ("rear", &self.suspension.rear)] {
            let f = |k: &str| format!("suspension.{axle}.{k}");
            ck.positive(&f("track_m"), s.track_m)?;
            ck.positive(&f("unsprung_mass_kg"), s.unsprung_mass_kg)?;
            ck.positive(&f("spring_n_per_m"), s.spring_n_per_m)?;
            ck.non_negative(&f("damper_n_s_per_m"), s.damper_n_s_per_m)?;
            ck.positive(&f("bump_travel_m"), s.bump_travel_m)?;
            ck.positive(&f("rebound_travel_m"), s.rebound_travel_m)?;
            ck.non_negative(&f("anti_roll_n_per_m"), s.anti_roll_n_per_m)?;
        }
        let t = &self.tire;
        ck.positive("tire.radius_m", t.radius_m)?;
        ck.positive("tire.vertical_stiffness_n_per_m", t.vertical_stiffness_n_per_m)?;
        ck.non_negative("tire.vertical_damping_n_s_per_m", t.vertical_damping_n_s_per_m)?;
        ck.positive("tire.spin_inertia_kgm2", t.spin_inertia_kgm2)?;
        ck.range("tire.rolling_resistance", t.rolling_resistance, 0.0, 0.5)?;
        ck.range("tire.low_speed_mps", t.low_speed_mps, 0.05, 10.0)?;
        let p = &t.pacejka;
        ck.positive("tire.pacejka.nominal_load_n", p.nominal_load_n)?;
        for (k, v) in [
            ("pcx1", p.pcx1),
            ("pdx1", p.pdx1),
            ("pkx1", p.pkx1),
            ("pcy1", p.pcy1),
            ("pdy1", p.pdy1),
            ("pky1", p.pky1),
            ("pky2", p.pky2),
        ] {
            ck.positive(&format!("tire.pacejka.{k}"), v)?;
        }
        for (k, v) in [("pdx2", p.pdx2), ("pdy2", p.pdy2)] {
            ck.range(&format!("tire.pacejka.{k}"), v, -0.9, 0.5)?;
        }
        for (k, v) in [("pex1", p.pex1), ("pey1", p.pey1)] {
            ck.range(&format!("tire.pacejka.{k}"), v, -10.0, 1.0)?;
        }
        let e = &self.engine;
        if e.torque_curve.len() < 2 {
            return Err(ck.fail("engine.torque_curve", "expected at least two [rpm, N·m] points"));
        }
        for (i, w) in e.torque_curve.windows(2).enumerate() {
            if w[1][0].partial_cmp(&w[0][0]) != Some(std::cmp::Ordering::Greater) {
                return Err(ck.fail(
                    &format!("engine.torque_curve[{}]", i + 1),
                    "expected rpm strictly increasing",
                ));
            }
        }
        for (i, pt) in e.torque_curve.iter().enumerate() {
            ck.non_negative(&format!("engine.torque_curve[{i}]"), pt[1])?;
        }
        ck.positive("engine.idle_rpm", e.idle_rpm)?;
        ck.range("engine.launch_rpm", e.launch_rpm, e.idle_rpm, e.rev_limit_rpm)?;
        ck.positive("engine.rev_limit_rpm", e.rev_limit_rpm)?;
        ck.non_negative("engine.engine_brake_nm", e.engine_brake_nm)?;
        ck.non_negative("engine.inertia_kgm2", e.inertia_kgm2)?;
        let g = &self.gearbox;
        if g.ratios.is_empty() {
            return Err(ck.fail("gearbox.ratios", "expected at least one forward gear"));
        }
        for (i, r) in g.ratios.iter().enumerate() {
            ck.positive(&format!("gearbox.ratios[{i}]"), *r)?;
        }
        ck.positive("gearbox.final_drive", g.final_drive)?;
        ck.range("gearbox.efficiency", g.efficiency, 0.1, 1.0)?;
        ck.range("gearbox.shift_up_rpm", g.shift_up_rpm, e.idle_rpm, e.rev_limit_rpm)?;
        ck.range("gearbox.shift_down_rpm", g.shift_down_rpm, e.idle_rpm, g.shift_up_rpm)?;
        ck.range("gearbox.shift_time_s", g.shift_time_s, 0.0, 2.0)?;
        ck.range("gearbox.min_shift_interval_s", g.min_shift_interval_s, g.shift_time_s, 10.0)?;
        let d = &self.drivetrain;
        ck.range("drivetrain.rear_torque_fraction", d.rear_torque_fraction, 0.0, 1.0)?;
        ck.non_negative("drivetrain.centre_viscous_nm_per_radps", d.centre_viscous_nm_per_radps)?;
        for (k, diff) in [("front_diff", d.front_diff), ("rear_diff", d.rear_diff)] {
            if let DiffSpec::LimitedSlip { preload_nm, lock_ratio, viscous_nm_per_radps } = diff {
                ck.non_negative(&format!("drivetrain.{k}.preload_nm"), preload_nm)?;
                ck.range(&format!("drivetrain.{k}.lock_ratio"), lock_ratio, 0.0, 1.0)?;
                ck.non_negative(
                    &format!("drivetrain.{k}.viscous_nm_per_radps"),
                    viscous_nm_per_radps,
                )?;
            }
        }
        ck.positive("brakes.max_torque_nm", self.brakes.max_torque_nm)?;
        ck.range("brakes.front_bias", self.brakes.front_bias, 0.0, 1.0)?;
        ck.range("brakes.abs_slip", self.brakes.abs_slip, 0.01, 1.0)?;
        ck.non_negative("brakes.abs_min_speed_mps", self.brakes.abs_min_speed_mps)?;
        ck.range("traction_control.slip", self.traction_control.slip, 0.01, 1.0)?;
        let a = &self.aero;
        ck.positive("aero.air_density_kg_m3", a.air_density_kg_m3)?;
        ck.non_negative("aero.drag_area_m2", a.drag_area_m2)?;
        ck.range("aero.downforce_area_front_m2", a.downforce_area_front_m2, -10.0, 20.0)?;
        ck.range("aero.downforce_area_rear_m2", a.downforce_area_rear_m2, -10.0, 20.0)?;
        ck.range("steering.lock_deg", self.steering.lock_deg, 1.0, 80.0)?;
        ck.non_negative("damage.barrier_per_mps2", self.damage.barrier_per_mps2)?;
        ck.non_negative("damage.min_impact_speed_mps", self.damage.min_impact_speed_mps)?;
        ck.positive("damage.max_damage", self.damage.max_damage)?;
        ck.positive("damage.drag_damage_scale", self.damage.drag_damage_scale)?;
        ck.positive("fuel.tank_l", self.fuel.tank_l)?;
        ck.range("fuel.initial_l", self.fuel.initial_l, 0.0, self.fuel.tank_l)?;
        ck.range("fuel.consumption_l_per_mj", self.fuel.consumption_l_per_mj, 0.0, 10.0)?;
        for (i, v) in self.camera.position_m.iter().enumerate() {
            ck.range(&format!("camera.position_m[{i}]"), *v, -10.0, 10.0)?;
        }
        ck.range("camera.pitch_deg", self.camera.pitch_deg, -45.0, 45.0)?;
        ck.range("camera.fov_deg", self.camera.fov_deg, 10.0, 150.0)?;
        Ok(())
    }
}

impl CarSpec {
    /// Total mass (sprung + four unsprung), kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.body.sprung_mass_kg
            + 2.0 * (self.suspension.front.unsprung_mass_kg + self.suspension.rear.unsprung_mass_kg)
    }

    /// Distance from the centre of mass (sprung) to the front axle and to the rear axle, m.
    pub fn axle_distances_m(&self) -> (f64, f64) {
        let l = self.body.wheelbase_m;
        let a = l * (1.0 - self.body.weight_front_fraction);
        (a, l - a)
    }
}
