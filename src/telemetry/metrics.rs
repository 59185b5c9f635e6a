//! How a lap was driven, against what the car could do: the measures by which a driver (classical
//! or learned) is compared with a professional (full throttle, maximum braking, a round g-g
//! diagram; the paper's section on driving behaviour).
//!
//! The bounds are the car's tire-implied ones at each sample's speed, from the quasi-steady-state
//! envelope ([`crate::vehicle::qss::Envelope`]: peak friction at the mean wheel load with the
//! downforce at that speed, on the flat).

use crate::sim::Sample;
use crate::vehicle::CarSpec;
use crate::vehicle::qss::Envelope;
use serde::{Deserialize, Serialize};

/// Throttle at or above which the car is at full throttle.
pub const FULL_THROTTLE: f64 = 0.95;
/// Brake pedal above which a sample counts as braking.
pub const BRAKING: f64 = 0.05;
/// Friction-ellipse use at or above which a sample counts as at the limit.
pub const AT_LIMIT: f64 = 0.8;
/// Wheel slip ratio beyond which a wheel counts as locked (below −) or spinning (above +).
pub const SLIP_LIMIT: f64 = 0.2;
/// Forward speed below which slip is not judged, m/s.
const SLIP_MIN_SPEED_MPS: f64 = 5.0;

/// The driving measures of a stretch of samples (a lap).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DrivingMetrics {
    /// Time of the stretch, s.
    pub time_s: f64,
    /// Share of the time at full throttle (≥ [`FULL_THROTTLE`]).
    pub full_throttle_share: f64,
    /// Share of the time braking (brake > [`BRAKING`]).
    pub braking_share: f64,
    /// Largest and mean deceleration while braking, m/s².
    pub peak_braking_mps2: f64,
    pub mean_braking_mps2: f64,
    /// The largest braking deceleration over the tire-implied bound at that speed.
    pub peak_braking_of_bound: f64,
    /// Share of the time using at least [`AT_LIMIT`] of the friction ellipse
    /// √((a_x/a_x,max)² + (a_y/a_y,max)²).
    pub at_limit_share: f64,
    /// Largest lateral acceleration, m/s².
    pub peak_lateral_mps2: f64,
    /// Time with at least one wheel locked (slip < −[`SLIP_LIMIT`]) or spinning (> +), s.
    pub wheel_lock_s: f64,
    pub wheel_spin_s: f64,
}

/// One line: "full throttle 72 %, braking 19 % (peak …), at ≥ 80 % of the friction ellipse 17 %, …".
impl std::fmt::Display for DrivingMetrics {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "full throttle {:.0} %, braking {:.0} % (peak {:.1} m/s², {:.2} of the tire's bound; mean {:.1}), at ≥ 80 % of the friction ellipse {:.0} %, peak lateral {:.1} m/s², a wheel locked {:.2} s, spinning {:.2} s",
            100.0 * self.full_throttle_share,
            100.0 * self.braking_share,
            self.peak_braking_mps2,
            self.peak_braking_of_bound,
            self.mean_braking_mps2,
            100.0 * self.at_limit_share,
            self.peak_lateral_mps2,
            self.wheel_lock_s,
            self.wheel_spin_s
        )
    }
}

/// The measures of `samples` (consecutive control steps) for the car `car` on a road of friction
/// `road_friction`; each sample stands for the time since the one before it.
pub fn driving_metrics(
    samples: &[Sample],
    car: &CarSpec,
    road_friction: f64,
    g: f64,
) -> DrivingMetrics {
    let env = Envelope::new(car, road_friction, g);
    let r = car.tire.radius_m;
    let mut m = DrivingMetrics::default();
    let (mut braking_t, mut braking_sum) = (0.0, 0.0);
    for w in samples.windows(2) {
        let (s, dt) = (&w[1], w[1].time_s - w[0].time_s);
        if dt <= 0.0 {
            continue;
        }
        m.time_s += dt;
        if s.throttle >= FULL_THROTTLE {
            m.full_throttle_share += dt;
        }
        let (ax_max, ay_max) = (env.ax_max(s.speed_mps, 0.0), env.ay_max(s.speed_mps, 0.0));
        if s.brake > BRAKING {
            let decel = -s.ax_mps2;
            m.braking_share += dt;
            braking_t += dt;
            braking_sum += decel * dt;
            if decel > m.peak_braking_mps2 {
                m.peak_braking_mps2 = decel;
                m.peak_braking_of_bound = decel / ax_max;
            }
        }
        if (s.ax_mps2 / ax_max).hypot(s.ay_mps2 / ay_max) >= AT_LIMIT {
            m.at_limit_share += dt;
        }
        m.peak_lateral_mps2 = m.peak_lateral_mps2.max(s.ay_mps2.abs());
        if s.vx_mps > SLIP_MIN_SPEED_MPS {
            let slip = s.wheel_radps.map(|w| (w * r - s.vx_mps) / s.vx_mps);
            if slip.iter().any(|&k| k < -SLIP_LIMIT) {
                m.wheel_lock_s += dt;
            }
            if slip.iter().any(|&k| k > SLIP_LIMIT) {
                m.wheel_spin_s += dt;
            }
        }
    }
    if m.time_s > 0.0 {
        m.full_throttle_share /= m.time_s;
        m.braking_share /= m.time_s;
        m.at_limit_share /= m.time_s;
    }
    if braking_t > 0.0 {
        m.mean_braking_mps2 = braking_sum / braking_t;
    }
    m
}
