//! One car on one track in its own Rapier world: placing it, stepping it at the control rate with
//! the physics substeps, lap counting, and its state as a [`Sample`].

use super::{CarView, Odometer, Sample, SimConfig};
use crate::track::{Track, TrackColliders, TrackCoord};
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
    /// The world's colliders before the first car was placed (the track's only): `reset` starts
    /// from a world holding just these, so an episode does not depend on the ones before it.
    track_only: ColliderSet,
    pub car: Car,
    pub config: SimConfig,
    /// Simulated time since the start, s.
    pub time_s: f64,
    /// Control steps since the start.
    pub steps: u64,
    /// The car's progress: lap distance, distance raced, laps.
    pub odometer: Odometer,
}

/// An empty world with the sim's gravity, time step and solver iterations.
pub(crate) fn new_world(config: &SimConfig) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::new(0.0, 0.0, -config.gravity_mps2 as f32);
    world.integration_parameters.dt = config.physics_dt_s as f32;
    world.integration_parameters.num_solver_iterations = config.solver_iterations;
    world
}

/// Places a car with its wheels on the track surface at `start`.
pub(crate) fn spawn_car(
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

/// Takes a car's bodies and colliders out of the world.
pub(crate) fn remove_car(world: &mut PhysicsWorld, car: &Car) {
    for h in std::iter::once(car.chassis).chain(car.hubs) {
        world.remove_body_with_colliders(h, true);
    }
}

impl Sim {
    /// Builds the world (track colliders once) and places the car.
    pub fn new(track: Arc<Track>, car: &CarSpec, config: SimConfig, start: StartState) -> Self {
        let mut world = new_world(&config);
        let colliders = TrackColliders::build(&mut world, &track);
        let track_only = world.colliders.clone();
        let car = spawn_car(&mut world, &track, car, start);
        let odometer = Odometer::start(&track, &world, &car, start.s_m, 0.0);
        Sim { world, track, colliders, track_only, car, config, time_s: 0.0, steps: 0, odometer }
    }

    /// Places a fresh car in a world holding only the track (as `new` built it); the clock restarts.
    pub fn reset(&mut self, start: StartState) {
        let spec = self.car.spec.clone();
        // a new world rather than the car taken out of the old one: the old one keeps traces of
        // the last episode (body and collider slots, the broad phase's tree, contact caches) that
        // change the next episode's floating-point results
        self.world = new_world(&self.config);
        self.world.colliders = self.track_only.clone();
        self.car = spawn_car(&mut self.world, &self.track, &spec, start);
        self.time_s = 0.0;
        self.steps = 0;
        self.odometer = Odometer::start(&self.track, &self.world, &self.car, start.s_m, 0.0);
    }

    /// The car, its world and its progress, read-only.
    pub fn view(&self) -> CarView<'_> {
        CarView {
            world: &self.world,
            track: &self.track,
            car: &self.car,
            odometer: &self.odometer,
            time_s: self.time_s,
        }
    }

    /// World position of the chassis centre of mass, m.
    pub fn position(&self) -> [f64; 3] {
        self.view().position()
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
        self.odometer.update(&self.track, &self.world, &self.car, self.time_s, dt_c)
    }

    /// The latest track coordinates of the car.
    pub fn coord(&self) -> TrackCoord {
        self.odometer.coord
    }

    /// Yaw of the chassis, rad (counter-clockwise from +x).
    pub fn yaw_rad(&self) -> f64 {
        self.view().yaw_rad()
    }

    /// Pitch (+ nose down) and roll (+ right side down) of the chassis, rad (ISO 8855, z-y-x).
    pub fn attitude_rad(&self) -> (f64, f64) {
        self.view().attitude_rad()
    }

    /// Track direction minus car yaw, rad in (−π, π] (TORCS/SCR `angle`).
    pub fn heading_error_rad(&self) -> f64 {
        self.view().heading_error_rad()
    }

    /// The telemetry sample of the current state.
    pub fn sample(&self) -> Sample {
        self.view().sample()
    }

    /// Lap distance where the run started, m.
    pub fn start_s_m(&self) -> f64 {
        self.odometer.start_s_m
    }
}
