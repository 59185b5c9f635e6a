//! The drive loop of `griplimit drive`: a driver laps the track, optionally recorded, until its
//! laps are done or the drive fails.

use super::Driver;
use crate::sim::{LapEvent, Sample, Sim};
use crate::telemetry::{Recorder, is_clean};
use serde::{Deserialize, Serialize};

/// |track_pos| beyond which a drive has left the track. Looser than the environment's
/// `reward.off_track_limit` (1.2): a classical driver that runs wide over the kerbs and the grass
/// (|track_pos| 1–2.5 on Brondehach) is still driving; beyond 3 it is in the barriers.
pub const LEFT_TRACK_POS: f64 = 3.0;

/// How many laps to drive and how long one may take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveLimits {
    /// Laps to complete (at least 1).
    pub laps: usize,
    /// Simulated time after which an unfinished lap ends the drive, s.
    pub max_lap_time_s: f64,
}

/// Why a drive ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DriveEnd {
    /// All laps completed.
    LapsDone,
    /// |track_pos| beyond [`LEFT_TRACK_POS`].
    LeftTrack,
    /// The car's damage reached the car file's `damage.max_damage`.
    Destroyed,
    /// A lap took longer than [`DriveLimits::max_lap_time_s`].
    LapTimeout,
}

/// What a drive did (the JSON summary beside its telemetry).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriveSummary {
    pub end: DriveEnd,
    /// Control steps driven.
    pub steps: u64,
    /// Distance along the centreline from the start, m.
    pub distance_m: f64,
    /// Time of every completed lap, s.
    pub lap_times_s: Vec<f64>,
    /// Largest |track_pos| of any control step (1 with the car centre at an edge).
    pub max_abs_track_pos: f64,
    /// Damage at the end (TORCS's damage points, cumulative).
    pub damage: f64,
    /// Barrier impacts.
    pub impacts: u32,
    /// Lap distance and track position where the drive ended, m and 1.
    pub end_s_m: f64,
    pub end_track_pos: f64,
}

impl DriveSummary {
    /// Clean throughout ([`is_clean`]: the car centre within the road, no damage).
    pub fn clean(&self) -> bool {
        is_clean(self.max_abs_track_pos, self.damage)
    }

    /// What went wrong, in words (`None` when the laps were done).
    pub fn failure(&self, limits: &DriveLimits) -> Option<String> {
        match self.end {
            DriveEnd::LapsDone => None,
            DriveEnd::LeftTrack => Some(format!(
                "the car left the track at s = {:.0} m (track_pos {:.2})",
                self.end_s_m, self.end_track_pos
            )),
            DriveEnd::Destroyed => {
                Some(format!("the car is destroyed (damage {:.0})", self.damage))
            }
            DriveEnd::LapTimeout => Some(format!(
                "lap {} not finished within {} s",
                self.lap_times_s.len() + 1,
                limits.max_lap_time_s
            )),
        }
    }
}

/// Drives `sim` with `driver` until `limits.laps` laps are done or the drive fails (left the
/// track, destroyed, out of time). Every control step is recorded to `recorder` (with the
/// centreline progress of the step in the reward column: a drive has no reward) and reported to
/// `on_step` with the lap that ended in it, if any.
pub fn drive(
    sim: &mut Sim,
    driver: &mut dyn Driver,
    limits: &DriveLimits,
    mut recorder: Option<&mut Recorder>,
    mut on_step: impl FnMut(&Sample, Option<LapEvent>),
) -> std::io::Result<DriveSummary> {
    let max_damage = sim.car.spec.damage.max_damage;
    let mut max_track_pos = 0.0f64;
    let mut lap_start_s = sim.time_s;
    let mut completed = 0usize;
    let mut end = DriveEnd::LapsDone;
    let mut last = sim.sample();
    while completed < limits.laps {
        let c = driver.act(sim);
        let d0 = sim.odometer.distance_m;
        let lap = sim.step(c);
        let s = sim.sample();
        max_track_pos = max_track_pos.max(s.track_pos.abs());
        if let Some(r) = recorder.as_deref_mut() {
            r.record(&s, [c.throttle_brake(), c.steer], sim.odometer.distance_m - d0)?;
        }
        on_step(&s, lap);
        if let Some(l) = lap {
            completed = l.lap;
            lap_start_s = s.time_s;
        }
        last = s;
        if s.track_pos.abs() > LEFT_TRACK_POS {
            end = DriveEnd::LeftTrack;
        } else if s.damage >= max_damage {
            end = DriveEnd::Destroyed;
        } else if s.time_s - lap_start_s > limits.max_lap_time_s {
            end = DriveEnd::LapTimeout;
        }
        if end != DriveEnd::LapsDone {
            break;
        }
    }
    Ok(DriveSummary {
        end,
        steps: sim.steps,
        distance_m: sim.odometer.distance_m,
        lap_times_s: sim.odometer.laps.clone(),
        max_abs_track_pos: max_track_pos,
        damage: sim.car.damage,
        impacts: sim.car.impacts,
        end_s_m: last.s_m,
        end_track_pos: last.track_pos,
    })
}
