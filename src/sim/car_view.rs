//! A read-only look at one car in a world: its pose, track coordinates and telemetry sample, the
//! same for the one-car [`Sim`](super::Sim) and every car of a [`Race`](super::Race).

use super::odometer::chassis_position;
use super::{Odometer, Sample};
use crate::track::{Track, TrackCoord, wrap_angle};
use crate::vehicle::Car;
use rapier3d::prelude::*;

/// One car, its world and its progress at clock time `time_s`.
#[derive(Clone, Copy)]
pub struct CarView<'a> {
    pub world: &'a PhysicsWorld,
    pub track: &'a Track,
    pub car: &'a Car,
    pub odometer: &'a Odometer,
    /// Clock time, s.
    pub time_s: f64,
}

impl CarView<'_> {
    /// World position of the chassis centre of mass, m.
    pub fn position(&self) -> [f64; 3] {
        chassis_position(self.world, self.car)
    }

    /// The latest track coordinates of the car.
    pub fn coord(&self) -> TrackCoord {
        self.odometer.coord
    }

    /// Yaw of the chassis, rad (counter-clockwise from +x).
    pub fn yaw_rad(&self) -> f64 {
        let fwd = *self.world.bodies[self.car.chassis].rotation() * Vector::X;
        (fwd.y as f64).atan2(fwd.x as f64)
    }

    /// Pitch (+ nose down) and roll (+ right side down) of the chassis, rad (ISO 8855, z-y-x).
    pub fn attitude_rad(&self) -> (f64, f64) {
        let rot = *self.world.bodies[self.car.chassis].rotation();
        let f = rot * Vector::X;
        let l = rot * Vector::Y;
        let u = rot * Vector::Z;
        ((-f.z as f64).clamp(-1.0, 1.0).asin(), (l.z as f64).atan2(u.z as f64))
    }

    /// Track direction minus car yaw, rad in (−π, π] (TORCS/SCR `angle`).
    pub fn heading_error_rad(&self) -> f64 {
        wrap_angle(self.odometer.coord.heading_rad - self.yaw_rad())
    }

    /// Time into the current lap, s.
    pub fn cur_lap_time_s(&self) -> f64 {
        self.time_s - self.odometer.lap_start_time_s
    }

    /// The telemetry sample of the current state.
    pub fn sample(&self) -> Sample {
        let car = self.car;
        let (v, vb) = car.velocity(self.world);
        let p = self.position();
        let c = car.controls;
        let att = self.attitude_rad();
        let o = self.odometer;
        Sample {
            time_s: self.time_s,
            lap: o.laps.len() + 1,
            s_m: o.s_m,
            distance_m: o.distance_m,
            track_pos: o.coord.track_pos,
            lateral_m: o.coord.lateral_m,
            heading_error_rad: self.heading_error_rad(),
            speed_mps: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
            vx_mps: vb[0],
            vy_mps: vb[1],
            wheel_radps: car.wheel_speeds_radps(),
            ax_mps2: o.accel_body_mps2[0],
            ay_mps2: o.accel_body_mps2[1],
            steer: c.steer,
            steer_rad: car.steer_rad,
            throttle: c.throttle,
            brake: c.brake,
            gear: car.powertrain.gear,
            rpm: car.powertrain.rpm,
            damage: car.damage,
            x_m: p[0],
            y_m: p[1],
            z_m: p[2],
            yaw_rad: self.yaw_rad(),
            pitch_rad: att.0,
            roll_rad: att.1,
            wheel_load_n: [
                car.wheels[0].fz_n,
                car.wheels[1].fz_n,
                car.wheels[2].fz_n,
                car.wheels[3].fz_n,
            ],
        }
    }
}
