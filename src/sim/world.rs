//! One car on one track in its own Rapier world: placing it, stepping it at the control rate with
//! the physics substeps, lap counting, and its state as a [`Sample`].

use super::{Sample, SimConfig};
use crate::track::TrackColliders;
use crate::track::{Track, wrap_angle};
use crate::vehicle::{Car, CarSpec, Controls};
use rapier3d::prelude::*;
use std::sync::Arc;

/// Where and how a car starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartState {
    /// Distance along the centreline, m.
    pub s_m: f64,
    /// Lateral offset, m (+ left).
    pub lateral_m: f64,
    /// Yaw relative to the track direction, rad (+ left).
    pub heading_offset_rad: f64,
    /// Forward speed, m/s.
    pub speed_mps: f64,
}

impl StartState {
    /// At rest on the centreline at `s_m`.
    pub fn at(s_m: f64) -> Self {
        Self { s_m, lateral_m: 0.0, heading_offset_rad: 0.0, speed_mps: 0.0 }
    }
}

/// A lap finished during a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LapEvent {
    /// 1-based lap number.
    pub lap: usize,
    pub lap_time_s: f64,
}

/// A car on a track in its own Rapier world.
pub struct Sim {
    pub world: PhysicsWorld,
    pub track: Arc<Track>,
    pub colliders: TrackColliders,
    pub car: Car,
    pub config: SimConfig,
    /// Simulated time since the start, s.
    pub time_s: f64,
    /// Control steps since the start.
    pub steps: u64,
    /// Lap distance of the car's centre of mass, m.
    pub s_m: f64,
    /// Signed distance travelled along the centreline since the start, m.
    pub distance_m: f64,
    /// Lap times completed so far, s.
    pub laps: Vec<f64>,
    lap_start_time_s: f64,
    start_s_m: f64,
    last_velocity: [f64; 3],
    last_accel_body: [f64; 2],
    last_coord: crate::track::TrackCoord,
}

impl Sim {
    /// Builds the world (track colliders once) and places the car.
    pub fn new(track: Arc<Track>, car: &CarSpec, config: SimConfig, start: StartState) -> Self {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::new(0.0, 0.0, -config.gravity_mps2 as f32);
        world.integration_parameters.dt = config.physics_dt_s as f32;
        world.integration_parameters.num_solver_iterations = config.solver_iterations;
        let colliders = TrackColliders::build(&mut world, &track);
        let car = Self::spawn_car(&mut world, &track, car, start);
        let mut sim = Sim {
            world,
            track,
            colliders,
            car,
            config,
            time_s: 0.0,
            steps: 0,
            s_m: start.s_m,
            distance_m: 0.0,
            laps: Vec::new(),
            lap_start_time_s: 0.0,
            start_s_m: start.s_m,
            last_velocity: [0.0; 3],
            last_accel_body: [0.0; 2],
            last_coord: crate::track::TrackCoord {
                s_m: 0.0,
                lateral_m: 0.0,
                track_pos: 0.0,
                heading_rad: 0.0,
            },
        };
        sim.init_state(start);
        sim
    }

    fn init_state(&mut self, start: StartState) {
        self.time_s = 0.0;
        self.steps = 0;
        self.distance_m = 0.0;
        self.laps.clear();
        self.lap_start_time_s = 0.0;
        self.start_s_m = start.s_m.rem_euclid(self.track.length_m);
        let p = self.position();
        self.last_coord = self.track.project(p, Some(self.start_s_m));
        self.s_m = self.last_coord.s_m;
        self.last_velocity = self.car.velocity(&self.world).0;
        self.last_accel_body = [0.0; 2];
    }

    fn spawn_car(
        world: &mut PhysicsWorld,
        track: &Track,
        spec: &CarSpec,
        start: StartState,
    ) -> Car {
        let f = track.frame(start.s_m);
        let ground = track.surface_point(start.s_m, start.lateral_m, true);
        let up = Vector::new(f.up[0] as f32, f.up[1] as f32, f.up[2] as f32);
        let t = Vector::new(f.tangent[0] as f32, f.tangent[1] as f32, f.tangent[2] as f32);
        let l = Vector::new(f.left[0] as f32, f.left[1] as f32, f.left[2] as f32);
        let base = Rotation::from_mat3(&Matrix::from_cols(t, l, up));
        let rot = Rotation::from_axis_angle(up, start.heading_offset_rad as f32) * base;
        let origin = Vector::new(ground[0] as f32, ground[1] as f32, ground[2] as f32)
            + up * spec.body.cg_height_m as f32;
        Car::spawn(world, spec, Pose::from_parts(origin, rot), start.speed_mps)
    }

    /// Removes the car and places a fresh one (the track colliders are kept).
    pub fn reset(&mut self, start: StartState) {
        let spec = self.car.spec.clone();
        for h in std::iter::once(self.car.chassis).chain(self.car.hubs) {
            self.world.remove_body_with_colliders(h, true);
        }
        self.car = Self::spawn_car(&mut self.world, &self.track, &spec, start);
        self.init_state(start);
    }

    /// World position of the chassis centre of mass, m.
    pub fn position(&self) -> [f64; 3] {
        let t = self.world.bodies[self.car.chassis].translation();
        [t.x as f64, t.y as f64, t.z as f64]
    }

    /// Advances one control step (`substeps` physics steps) with `controls`; returns the lap
    /// finished in this step, if any.
    pub fn step(&mut self, controls: Controls) -> Option<LapEvent> {
        let dt = self.config.physics_dt_s;
        for _ in 0..self.config.substeps {
            self.car.apply_forces(&mut self.world, &self.colliders, controls, dt);
            self.world.step();
            self.car.after_step(&self.world, &self.colliders);
        }
        let dt_c = self.config.control_dt_s();
        self.time_s += dt_c;
        self.steps += 1;
        let coord = self.track.project(self.position(), Some(self.s_m));
        self.distance_m += self.track.delta_s(self.s_m, coord.s_m);
        self.s_m = coord.s_m;
        self.last_coord = coord;
        // kinematic acceleration over the step, body frame
        let (v, _) = self.car.velocity(&self.world);
        let a = [
            (v[0] - self.last_velocity[0]) / dt_c,
            (v[1] - self.last_velocity[1]) / dt_c,
            (v[2] - self.last_velocity[2]) / dt_c,
        ];
        self.last_velocity = v;
        let rot = *self.world.bodies[self.car.chassis].rotation();
        let fwd = rot * Vector::X;
        let left = rot * Vector::Y;
        let dot = |u: Vector| a[0] * u.x as f64 + a[1] * u.y as f64 + a[2] * u.z as f64;
        self.last_accel_body = [dot(fwd), dot(left)];
        let lap_len = self.track.length_m;
        let done = self.laps.len() as f64 + 1.0;
        if self.distance_m >= done * lap_len {
            let lap_time = self.time_s - self.lap_start_time_s;
            self.laps.push(lap_time);
            self.lap_start_time_s = self.time_s;
            return Some(LapEvent { lap: self.laps.len(), lap_time_s: lap_time });
        }
        None
    }

    /// The latest track coordinates of the car.
    pub fn coord(&self) -> crate::track::TrackCoord {
        self.last_coord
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
        wrap_angle(self.last_coord.heading_rad - self.yaw_rad())
    }

    /// The telemetry sample of the current state.
    pub fn sample(&self) -> Sample {
        let (v, vb) = self.car.velocity(&self.world);
        let p = self.position();
        let c = self.car.controls;
        let att = self.attitude_rad();
        Sample {
            time_s: self.time_s,
            lap: self.laps.len() + 1,
            s_m: self.s_m,
            distance_m: self.distance_m,
            track_pos: self.last_coord.track_pos,
            lateral_m: self.last_coord.lateral_m,
            heading_error_rad: self.heading_error_rad(),
            speed_mps: (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
            vx_mps: vb[0],
            vy_mps: vb[1],
            wheel_radps: self.car.wheel_speeds_radps(),
            ax_mps2: self.last_accel_body[0],
            ay_mps2: self.last_accel_body[1],
            steer: c.steer,
            steer_rad: self.car.steer_rad,
            throttle: c.throttle(),
            brake: c.brake(),
            gear: self.car.powertrain.gear,
            rpm: self.car.powertrain.rpm,
            damage: self.car.damage,
            x_m: p[0],
            y_m: p[1],
            z_m: p[2],
            yaw_rad: self.yaw_rad(),
            pitch_rad: att.0,
            roll_rad: att.1,
            wheel_load_n: [
                self.car.wheels[0].fz_n,
                self.car.wheels[1].fz_n,
                self.car.wheels[2].fz_n,
                self.car.wheels[3].fz_n,
            ],
        }
    }

    /// Lap distance where the run started, m.
    pub fn start_s_m(&self) -> f64 {
        self.start_s_m
    }
}
