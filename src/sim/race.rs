//! Several cars on one track in one Rapier world: they collide with each other as with the
//! barriers, and each keeps its own lap count against the one race clock.
//!
//! Car-to-car impacts: when two chassis start touching, each car takes the damage of a barrier hit
//! at the speed its own velocity changes by in a perfectly inelastic collision, the closing speed
//! along the contact normal times m_other / (m_self + m_other) (both cars' velocities from before
//! the substep), so two equal cars meeting at v take what one car hitting a wall at v/2 takes.

use super::world::{new_world, remove_car, spawn_car};
use super::{CarView, LapEvent, Odometer, SimConfig, StartState};
use crate::track::{Track, TrackColliders};
use crate::vehicle::{Car, CarSpec, Controls};
use rapier3d::prelude::*;
use std::sync::Arc;

/// A car is placed on a free spot: no other car's centre of mass within this distance, m.
pub const MIN_START_CLEARANCE_M: f64 = 6.0;
/// How far back a car placed on an occupied spot is moved per try, m.
const START_STEP_BACK_M: f64 = 8.0;

/// One car of the race.
#[derive(Debug, Clone)]
pub struct RaceCar {
    pub car: Car,
    pub odometer: Odometer,
    /// Where the car was last placed.
    pub start: StartState,
    /// Car-to-car contacts started so far.
    pub car_contacts: u32,
}

/// Cars on a track in one world, stepped together.
pub struct Race {
    pub world: PhysicsWorld,
    pub track: Arc<Track>,
    pub colliders: TrackColliders,
    pub config: SimConfig,
    /// Race clock, s.
    pub time_s: f64,
    /// Control steps since the start.
    pub steps: u64,
    pub cars: Vec<RaceCar>,
    /// Pairs (i, j), i < j, whose chassis touched after the last substep.
    touching: Vec<(usize, usize)>,
}

impl Race {
    /// Builds the world and places one car of `spec` at each of `starts` (moved back along the
    /// track where an earlier car already stands).
    pub fn new(
        track: Arc<Track>,
        spec: &CarSpec,
        config: SimConfig,
        starts: &[StartState],
    ) -> Self {
        let mut world = new_world(&config);
        let colliders = TrackColliders::build(&mut world, &track);
        let mut race = Race {
            world,
            track,
            colliders,
            config,
            time_s: 0.0,
            steps: 0,
            cars: Vec::with_capacity(starts.len()),
            touching: Vec::new(),
        };
        for &start in starts {
            let start = race.free_start(start, None);
            let car = spawn_car(&mut race.world, &race.track, spec, start);
            let odometer = Odometer::start(&race.track, &race.world, &car, start.s_m, 0.0);
            race.cars.push(RaceCar { car, odometer, start, car_contacts: 0 });
        }
        race
    }

    /// Car `i`, its world and its progress, read-only.
    pub fn view(&self, i: usize) -> CarView<'_> {
        let rc = &self.cars[i];
        CarView {
            world: &self.world,
            track: &self.track,
            car: &rc.car,
            odometer: &rc.odometer,
            time_s: self.time_s,
        }
    }

    /// Every car, read-only, in car order.
    pub fn views(&self) -> Vec<CarView<'_>> {
        (0..self.cars.len()).map(|i| self.view(i)).collect()
    }

    /// Advances one control step with one set of controls per car; returns per car the lap it
    /// finished in this step, if any.
    ///
    /// # Panics
    /// If `controls` does not hold one entry per car (a caller's bug).
    pub fn step(&mut self, controls: &[Controls]) -> Vec<Option<LapEvent>> {
        assert_eq!(controls.len(), self.cars.len(), "one set of controls per car");
        let dt = self.config.physics_dt_s;
        for _ in 0..self.config.substeps {
            for (rc, &c) in self.cars.iter_mut().zip(controls) {
                rc.car.apply_forces(&mut self.world, &self.colliders, c, dt);
            }
            self.world.step();
            for rc in &mut self.cars {
                rc.car.after_step(&self.world, &self.colliders);
            }
            self.car_contacts();
        }
        let dt_c = self.config.control_dt_s();
        self.time_s += dt_c;
        self.steps += 1;
        let (track, world, time_s) = (&self.track, &self.world, self.time_s);
        self.cars
            .iter_mut()
            .map(|rc| rc.odometer.update(track, world, &rc.car, time_s, dt_c))
            .collect()
    }

    /// Takes car `i` off and places a fresh one at `start` (or behind it, where another car
    /// stands); its laps restart from now. Returns where it was placed.
    pub fn reset_car(&mut self, i: usize, start: StartState) -> StartState {
        let spec = self.cars[i].car.spec.clone();
        remove_car(&mut self.world, &self.cars[i].car);
        let start = self.free_start(start, Some(i));
        let car = spawn_car(&mut self.world, &self.track, &spec, start);
        let odometer = Odometer::start(&self.track, &self.world, &car, start.s_m, self.time_s);
        self.cars[i] = RaceCar { car, odometer, start, car_contacts: self.cars[i].car_contacts };
        self.touching.retain(|&(a, b)| a != i && b != i);
        start
    }

    /// `start`, or the first spot [`START_STEP_BACK_M`] steps behind it with no car (other than
    /// `except`) within [`MIN_START_CLEARANCE_M`].
    fn free_start(&self, start: StartState, except: Option<usize>) -> StartState {
        let mut s = start;
        // a full lap of tries: a track too short for every car keeps the last one
        let tries = (self.track.length_m / START_STEP_BACK_M).ceil() as usize;
        for _ in 0..tries.max(1) {
            let p = self.track.surface_point(s.s_m, s.lateral_m, true);
            let clear = self.cars.iter().enumerate().all(|(j, rc)| {
                if Some(j) == except {
                    return true;
                }
                let t = self.world.bodies[rc.car.chassis].translation();
                let d = [t.x as f64 - p[0], t.y as f64 - p[1], t.z as f64 - p[2]];
                (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() >= MIN_START_CLEARANCE_M
            });
            if clear {
                return s;
            }
            s.s_m = (s.s_m - START_STEP_BACK_M).rem_euclid(self.track.length_m);
        }
        s
    }

    /// Looks at the chassis pairs after a substep: a contact that starts damages both cars.
    fn car_contacts(&mut self) {
        let mut now = Vec::new();
        for i in 0..self.cars.len() {
            for j in i + 1..self.cars.len() {
                let Some(closing) =
                    closing_speed(&self.world, &self.cars[i].car, &self.cars[j].car)
                else {
                    continue;
                };
                now.push((i, j));
                if self.touching.contains(&(i, j)) {
                    continue;
                }
                let (mi, mj) =
                    (self.cars[i].car.spec.total_mass_kg(), self.cars[j].car.spec.total_mass_kg());
                for (k, share) in [(i, mj / (mi + mj)), (j, mi / (mi + mj))] {
                    let rc = &mut self.cars[k];
                    rc.car_contacts += 1;
                    rc.car.add_impact_damage(closing * share);
                }
            }
        }
        self.touching = now;
    }
}

/// Whether the chassis of `a` and `b` touch after the step just taken, and if so their largest
/// closing speed along the contact normal before it, m/s (0 when they were separating).
fn closing_speed(world: &PhysicsWorld, a: &Car, b: &Car) -> Option<f64> {
    let pair = world.narrow_phase.contact_pair(a.chassis_collider, b.chassis_collider)?;
    let sign = if pair.collider1 == a.chassis_collider { 1.0 } else { -1.0 };
    let c1 = world.colliders[pair.collider1].position();
    let (com_a, com_b) =
        (world.bodies[a.chassis].center_of_mass(), world.bodies[b.chassis].center_of_mass());
    let (va, wa) = a.pre_step_velocity();
    let (vb, wb) = b.pre_step_velocity();
    let mut touching = false;
    let mut closing = 0.0f64;
    for m in pair.manifolds() {
        let n = m.data.normal * sign; // from a towards b
        // points actually touching (the narrow phase also reports predicted contacts)
        for pt in m.points.iter().filter(|pt| pt.dist <= 0.005) {
            touching = true;
            let p = c1.transform_point(pt.local_p1);
            let v_rel = (va + wa.cross(p - com_a)) - (vb + wb.cross(p - com_b));
            closing = closing.max(v_rel.dot(n) as f64);
        }
    }
    touching.then_some(closing)
}
