//! Engine, clutch, automatic six-speed gearbox, centre coupling and axle differentials.
//!
//! A quasi-static drivetrain: the engine speed follows the wheels through the gear (clutch locked)
//! or is held at the launch speed by a slipping clutch when pulling away; the engine's rotating
//! inertia is reflected onto the driven wheels (I_e·(gear·final)², split like the torque). The
//! centre coupling splits the torque statically (`rear_torque_fraction`) plus a viscous term on
//! the front/rear speed difference; each axle has an open or a limited-slip differential.

use super::spec::{CarSpec, DiffSpec};

const RPM_PER_RADPS: f64 = 60.0 / std::f64::consts::TAU;

/// Wheel order used everywhere: front-left, front-right, rear-left, rear-right.
pub const FL: usize = 0;
pub const FR: usize = 1;
pub const RL: usize = 2;
pub const RR: usize = 3;

/// The drivetrain's state.
#[derive(Debug, Clone, PartialEq)]
pub struct Powertrain {
    /// Current gear, 1-based.
    pub gear: usize,
    /// Engine speed, rpm.
    pub rpm: f64,
    /// Remaining torque interruption of the current shift, s.
    pub shift_timer_s: f64,
    /// Time since the last shift, s.
    pub since_shift_s: f64,
    /// A gear chosen by the driver (1-based), or `None` for the automatic gearbox. A request
    /// shifts straight to that gear with the gearbox's torque interruption.
    pub requested_gear: Option<usize>,
}

/// What the drivetrain hands to the wheels for one substep.
#[derive(Debug, Clone, Copy)]
pub struct DriveOutput {
    /// Drive torque per wheel, N·m (positive forward).
    pub torque_nm: [f64; 4],
    /// Extra spin inertia per wheel from the engine, kg·m².
    pub reflected_inertia_kgm2: [f64; 4],
    /// |engine torque| × engine speed, engine braking included (what burns fuel), W.
    pub crank_power_w: f64,
}

/// Full-throttle torque of the engine at `rpm` (linear in the curve, zero outside it).
pub fn full_torque_nm(spec: &CarSpec, rpm: f64) -> f64 {
    let c = &spec.engine.torque_curve;
    if rpm <= c[0][0] {
        return c[0][1];
    }
    for w in c.windows(2) {
        if rpm <= w[1][0] {
            let t = (rpm - w[0][0]) / (w[1][0] - w[0][0]);
            return w[0][1] + t * (w[1][1] - w[0][1]);
        }
    }
    0.0
}

/// Splits `torque` between two sides spinning at `w_left`, `w_right` by a differential.
fn split(diff: &DiffSpec, torque: f64, w_left: f64, w_right: f64) -> (f64, f64) {
    match *diff {
        DiffSpec::Open => (0.5 * torque, 0.5 * torque),
        DiffSpec::LimitedSlip { preload_nm, lock_ratio, viscous_nm_per_radps } => {
            let cap = preload_nm + lock_ratio * torque.abs();
            let lock = (viscous_nm_per_radps * (w_left - w_right)).clamp(-cap, cap);
            (0.5 * torque - lock, 0.5 * torque + lock)
        }
    }
}

impl Powertrain {
    pub fn new(spec: &CarSpec) -> Self {
        Self {
            gear: 1,
            rpm: spec.engine.idle_rpm,
            shift_timer_s: 0.0,
            since_shift_s: f64::INFINITY,
            requested_gear: None,
        }
    }

    /// Overall ratio from crank to wheel in the current gear.
    pub fn ratio(&self, spec: &CarSpec) -> f64 {
        spec.gearbox.ratios[self.gear - 1] * spec.gearbox.final_drive
    }

    /// Picks the gear for the wheel speeds (used when a car is placed at speed).
    pub fn select_gear_for(&mut self, spec: &CarSpec, wheel_radps: [f64; 4]) {
        let w_in = self.input_speed(spec, wheel_radps);
        self.gear = 1;
        while self.gear < spec.gearbox.ratios.len()
            && w_in * self.ratio(spec) * RPM_PER_RADPS > spec.gearbox.shift_up_rpm
        {
            self.gear += 1;
        }
        self.rpm = (w_in * self.ratio(spec) * RPM_PER_RADPS).max(spec.engine.idle_rpm);
    }

    fn input_speed(&self, spec: &CarSpec, w: [f64; 4]) -> f64 {
        let fr = spec.drivetrain.rear_torque_fraction;
        let front = 0.5 * (w[FL] + w[FR]);
        let rear = 0.5 * (w[RL] + w[RR]);
        (1.0 - fr) * front + fr * rear
    }

    /// Advances shifting by `dt_s` and returns the wheel torques for the pedal `throttle` in [0, 1];
    /// `torque_scale` in [0, 1] scales the engine's drive torque (traction control).
    pub fn update(
        &mut self,
        spec: &CarSpec,
        throttle: f64,
        torque_scale: f64,
        wheel_radps: [f64; 4],
        dt_s: f64,
    ) -> DriveOutput {
        let e = &spec.engine;
        let g = &spec.gearbox;
        let w_in = self.input_speed(spec, wheel_radps);
        let mut ratio = self.ratio(spec);
        let mut rpm_wheels = w_in * ratio * RPM_PER_RADPS;

        self.since_shift_s += dt_s;
        if let Some(want) = self.requested_gear.map(|n| n.clamp(1, g.ratios.len())) {
            // the driver's gear
            if want != self.gear && self.shift_timer_s <= 0.0 {
                self.gear = want;
                self.shift_timer_s = g.shift_time_s;
                self.since_shift_s = 0.0;
                ratio = self.ratio(spec);
                rpm_wheels = w_in * ratio * RPM_PER_RADPS;
            }
        } else if self.shift_timer_s <= 0.0 && self.since_shift_s >= g.min_shift_interval_s {
            // automatic shifting
            if rpm_wheels > g.shift_up_rpm && self.gear < g.ratios.len() {
                self.gear += 1;
                self.shift_timer_s = g.shift_time_s;
                self.since_shift_s = 0.0;
            } else if self.gear > 1
                && rpm_wheels * g.ratios[self.gear - 2] / g.ratios[self.gear - 1] < g.shift_down_rpm
            {
                self.gear -= 1;
                self.shift_timer_s = g.shift_time_s;
                self.since_shift_s = 0.0;
            }
            ratio = self.ratio(spec);
            rpm_wheels = w_in * ratio * RPM_PER_RADPS;
        }
        let shifting = self.shift_timer_s > 0.0;
        self.shift_timer_s = (self.shift_timer_s - dt_s).max(0.0);

        // clutch: slipping below the launch speed (or open when coasting), locked above it
        let floor = if throttle > 0.0 { e.launch_rpm } else { e.idle_rpm };
        let clutch_locked = rpm_wheels >= floor;
        self.rpm = rpm_wheels.max(floor);
        let engine_nm = if shifting {
            0.0
        } else if self.rpm >= e.rev_limit_rpm {
            -e.engine_brake_nm
        } else {
            let drag = e.engine_brake_nm * self.rpm / e.rev_limit_rpm;
            let t =
                torque_scale * throttle * full_torque_nm(spec, self.rpm) - (1.0 - throttle) * drag;
            if clutch_locked { t } else { t.max(0.0) }
        };
        let t_in = engine_nm * ratio * g.efficiency;

        // centre coupling and axle differentials
        let d = &spec.drivetrain;
        let fr = d.rear_torque_fraction;
        let front_w = 0.5 * (wheel_radps[FL] + wheel_radps[FR]);
        let rear_w = 0.5 * (wheel_radps[RL] + wheel_radps[RR]);
        let vc = d.centre_viscous_nm_per_radps * (front_w - rear_w);
        let t_front = (1.0 - fr) * t_in - vc;
        let t_rear = fr * t_in + vc;
        let (fl, frt) = split(&d.front_diff, t_front, wheel_radps[FL], wheel_radps[FR]);
        let (rl, rr) = split(&d.rear_diff, t_rear, wheel_radps[RL], wheel_radps[RR]);

        let refl = if clutch_locked { e.inertia_kgm2 * ratio * ratio } else { 0.0 };
        let rf = 0.5 * (1.0 - fr) * refl;
        let rrf = 0.5 * fr * refl;
        DriveOutput {
            torque_nm: [fl, frt, rl, rr],
            reflected_inertia_kgm2: [rf, rf, rrf, rrf],
            crank_power_w: engine_nm.abs() * self.rpm / RPM_PER_RADPS,
        }
    }
}
