//! Where one car is along the track: lap distance, distance raced, the laps it completed, and its
//! kinematic acceleration over the last control step.

use super::LapEvent;
use crate::track::{Track, TrackCoord};
use crate::vehicle::Car;
use rapier3d::prelude::*;

/// A car's progress along the track, updated once per control step.
#[derive(Debug, Clone, PartialEq)]
pub struct Odometer {
    /// Lap distance of the car's centre of mass, m.
    pub s_m: f64,
    /// Signed distance travelled along the centreline since the start, m.
    pub distance_m: f64,
    /// Lap times completed so far, s.
    pub laps: Vec<f64>,
    /// Clock time at which the current lap began, s.
    pub lap_start_time_s: f64,
    /// Lap distance where the car started, m.
    pub start_s_m: f64,
    last_velocity: [f64; 3],
    /// Kinematic acceleration over the last control step in the body frame (forward, left), m/s².
    pub accel_body_mps2: [f64; 2],
    /// The latest track coordinates of the car.
    pub coord: TrackCoord,
}

impl Odometer {
    /// Starts counting for `car`, placed at lap distance `start_s_m`, at clock time `time_s`.
    pub fn start(
        track: &Track,
        world: &PhysicsWorld,
        car: &Car,
        start_s_m: f64,
        time_s: f64,
    ) -> Self {
        let start_s_m = start_s_m.rem_euclid(track.length_m);
        let coord = track.project(chassis_position(world, car), Some(start_s_m));
        Self {
            s_m: coord.s_m,
            distance_m: 0.0,
            laps: Vec::new(),
            lap_start_time_s: time_s,
            start_s_m,
            last_velocity: car.velocity(world).0,
            accel_body_mps2: [0.0; 2],
            coord,
        }
    }

    /// Updates after a control step of `dt_s` that ended at clock time `time_s`; returns the lap
    /// finished in this step, if any (a lap is one track length of distance raced).
    pub fn update(
        &mut self,
        track: &Track,
        world: &PhysicsWorld,
        car: &Car,
        time_s: f64,
        dt_s: f64,
    ) -> Option<LapEvent> {
        let coord = track.project(chassis_position(world, car), Some(self.s_m));
        self.distance_m += track.delta_s(self.s_m, coord.s_m);
        self.s_m = coord.s_m;
        self.coord = coord;
        let (v, _) = car.velocity(world);
        let a = [
            (v[0] - self.last_velocity[0]) / dt_s,
            (v[1] - self.last_velocity[1]) / dt_s,
            (v[2] - self.last_velocity[2]) / dt_s,
        ];
        self.last_velocity = v;
        let rot = *world.bodies[car.chassis].rotation();
        let fwd = rot * Vector::X;
        let left = rot * Vector::Y;
        let dot = |u: Vector| a[0] * u.x as f64 + a[1] * u.y as f64 + a[2] * u.z as f64;
        self.accel_body_mps2 = [dot(fwd), dot(left)];
        let done = self.laps.len() as f64 + 1.0;
        if self.distance_m >= done * track.length_m {
            let lap_time = time_s - self.lap_start_time_s;
            self.laps.push(lap_time);
            self.lap_start_time_s = time_s;
            return Some(LapEvent { lap: self.laps.len(), lap_time_s: lap_time });
        }
        None
    }
}

/// World position of the chassis centre of mass, m.
pub(crate) fn chassis_position(world: &PhysicsWorld, car: &Car) -> [f64; 3] {
    let t = world.bodies[car.chassis].translation();
    [t.x as f64, t.y as f64, t.z as f64]
}
