//! The car in a Rapier world: a multibody of the chassis (free root) and four unsprung hubs on
//! prismatic suspension joints, with ray-cast wheels carrying a Pacejka tire each.
//!
//! Per physics substep ([`Car::apply_forces`], then the world step, then [`Car::after_step`]):
//! 1. each hub casts a ray along the chassis −z axis; the tire's radial spring and damper give the
//!    normal load Fz where the ray hits within the tire radius; the hit triangle's material sets
//!    the surface friction;
//! 2. each wheel's spin is integrated from drive, brake and rolling-resistance torque and the
//!    tire's Fx·r, linearly implicit in the tire force so stiff slip curves stay stable at 2 ms;
//! 3. the tire forces (Fz along the surface normal, Fx and Fy in the ground plane) act on the hub
//!    at the contact point; the suspension spring-damper is the joint's implicit motor, the
//!    anti-roll bars act between hub pairs and chassis; drag and downforce act on the chassis.

use super::powertrain::{FL, FR, Powertrain, RL, RR};
use super::spec::CarSpec;
use super::tire::TireForce;
use crate::track::Material;
use crate::track::{GROUP_BARRIER, GROUP_CAR, GROUP_GROUND, TrackColliders};
use rapier3d::prelude::*;

/// Driver controls: the throttle and brake pedals, each in [0, 1], and `steer` ∈ [−1, 1] (+ left,
/// as a fraction of the steering lock). The paper's agent drives both pedals with one action,
/// `throttle_brake` ∈ [−1, 1] (+ throttle, − brake: [`Controls::new`]); a TORCS client and the
/// expected-pedals test action press them separately, both at once if they like
/// ([`Controls::pedals`]). Values are clipped.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Controls {
    pub throttle: f64,
    pub brake: f64,
    pub steer: f64,
}

impl Controls {
    /// The paper's two actions: + throttle, − brake, one pedal at a time.
    pub fn new(throttle_brake: f64, steer: f64) -> Self {
        Self { throttle: throttle_brake.max(0.0), brake: (-throttle_brake).max(0.0), steer }
    }
    /// Both pedals and the steering, as given.
    pub fn pedals(throttle: f64, brake: f64, steer: f64) -> Self {
        Self { throttle, brake, steer }
    }
    /// The controls clipped: pedals to [0, 1], steering to [−1, 1] (NaN becomes 0).
    pub fn clipped(self) -> Self {
        let c = |v: f64, lo: f64| if v.is_nan() { 0.0 } else { v.clamp(lo, 1.0) };
        Self {
            throttle: c(self.throttle, 0.0),
            brake: c(self.brake, 0.0),
            steer: c(self.steer, -1.0),
        }
    }
    /// Throttle less brake, in [−1, 1]: the paper's single pedal action when one pedal is up.
    pub fn throttle_brake(&self) -> f64 {
        self.throttle - self.brake
    }
}

/// State and last forces of one wheel.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Wheel {
    /// Spin speed, rad/s (positive rolling forward).
    pub omega_radps: f64,
    /// Tire radial compression, m (0 in the air).
    pub compression_m: f64,
    /// Normal load, N.
    pub fz_n: f64,
    pub kappa: f64,
    pub alpha_rad: f64,
    pub force: TireForce,
    /// Suspension travel from the static position, m (+ compression).
    pub travel_m: f64,
    pub material: Option<Material>,
    /// Drive and brake torque applied in the last substep, N·m.
    pub drive_nm: f64,
    pub brake_nm: f64,
}

/// The car and its handles in the world.
#[derive(Debug, Clone)]
pub struct Car {
    pub spec: CarSpec,
    pub chassis: RigidBodyHandle,
    pub chassis_collider: ColliderHandle,
    pub hubs: [RigidBodyHandle; 4],
    /// Hub static positions in the chassis frame (the joint anchors), m.
    anchors: [Vector; 4],
    pub wheels: [Wheel; 4],
    pub powertrain: Powertrain,
    /// Road-wheel steer angle, rad (+ left).
    pub steer_rad: f64,
    /// Accumulated damage (TORCS points).
    pub damage: f64,
    /// Barrier contacts started so far.
    pub impacts: u32,
    /// Fuel in the tank, l (the engine stops at 0).
    pub fuel_l: f64,
    in_barrier_contact: bool,
    /// Chassis velocity before the last step (for impact speeds).
    pre_linvel: Vector,
    pre_angvel: Vector,
    pub controls: Controls,
    /// With `false` the tires carry the car (Fz) but give no longitudinal or lateral force (for
    /// energy checks: the car then coasts without friction).
    pub planar_tire_forces: bool,
    /// Per wheel, the ground triangle (collider, face) its ray hit in the last substep: tried
    /// first, since a wheel stays on one triangle for several substeps.
    ray_cache: [Option<(ColliderHandle, u32)>; 4],
}

#[inline]
fn v3(v: Vector) -> [f64; 3] {
    [v.x as f64, v.y as f64, v.z as f64]
}

impl Car {
    /// Static vertical load on each wheel (FL, FR, RL, RR) on flat ground, N.
    pub fn static_wheel_loads_n(spec: &CarSpec, g: f64) -> [f64; 4] {
        let f = spec.body.weight_front_fraction;
        let sprung = spec.body.sprung_mass_kg * g;
        let front = 0.5 * (sprung * f) + spec.suspension.front.unsprung_mass_kg * g;
        let rear = 0.5 * (sprung * (1.0 - f)) + spec.suspension.rear.unsprung_mass_kg * g;
        [front, front, rear, rear]
    }

    /// Builds the car in `world` with its chassis frame at `pose` (x forward, y left, z up, origin at
    /// the sprung centre of mass, placed `cg_height_m` above the ground point) moving forward at
    /// `speed_mps` with rolling wheels.
    pub fn spawn(world: &mut PhysicsWorld, spec: &CarSpec, pose: Pose, speed_mps: f64) -> Self {
        let g = -world.gravity.z as f64;
        let (a, b) = spec.axle_distances_m();
        let r = spec.tire.radius_m;
        let loads = Self::static_wheel_loads_n(spec, g);
        let hub_z =
            |load: f64| r - load / spec.tire.vertical_stiffness_n_per_m - spec.body.cg_height_m;
        let sf = &spec.suspension.front;
        let sr = &spec.suspension.rear;
        let anchors = [
            Vector::new(a as f32, (sf.track_m / 2.0) as f32, hub_z(loads[FL]) as f32),
            Vector::new(a as f32, (-sf.track_m / 2.0) as f32, hub_z(loads[FR]) as f32),
            Vector::new(-b as f32, (sr.track_m / 2.0) as f32, hub_z(loads[RL]) as f32),
            Vector::new(-b as f32, (-sr.track_m / 2.0) as f32, hub_z(loads[RR]) as f32),
        ];
        let fwd = pose.rotation * Vector::X;
        let v0 = fwd * speed_mps as f32;
        let inertia = spec.body.inertia_kgm2;
        let chassis = world.insert_body(
            RigidBodyBuilder::dynamic()
                .pose(pose)
                .linvel(v0)
                .can_sleep(false)
                .additional_mass_properties(MassProperties::new(
                    Vector::ZERO,
                    spec.body.sprung_mass_kg as f32,
                    Vector::new(inertia[0] as f32, inertia[1] as f32, inertia[2] as f32),
                )),
        );
        let [len, wid, hei] = spec.body.size_m;
        let bottom = spec.body.ground_clearance_m - spec.body.cg_height_m;
        // The body box meets the barriers and other cars only: the floor does not scrape the road
        // (its bump stops are the suspension's travel limits). A box over the upper half of the
        // body meets the ground, so a car that rolls over lands on its side or roof rather than
        // falling through.
        let round = 0.05f64.min(hei / 4.0);
        let collider = ColliderBuilder::round_cuboid(
            (len / 2.0 - round) as f32,
            (wid / 2.0 - round) as f32,
            (hei / 2.0 - round) as f32,
            round as f32,
        )
        .translation(Vector::new(0.0, 0.0, (bottom + hei / 2.0) as f32))
        .density(0.0)
        .friction(0.3)
        .restitution(0.0)
        .collision_groups(InteractionGroups::new(
            GROUP_CAR,
            GROUP_BARRIER | GROUP_CAR,
            InteractionTestMode::And,
        ))
        .build();
        let roll_box = ColliderBuilder::round_cuboid(
            (len / 2.0 - round) as f32,
            (wid / 2.0 - round) as f32,
            (hei / 4.0 - round) as f32,
            round as f32,
        )
        .translation(Vector::new(0.0, 0.0, (bottom + 0.75 * hei) as f32))
        .density(0.0)
        .friction(0.5)
        .restitution(0.0)
        .collision_groups(InteractionGroups::new(GROUP_CAR, GROUP_GROUND, InteractionTestMode::And))
        .build();
        world.insert_collider(roll_box, Some(chassis));
        let chassis_collider = world.insert_collider(collider, Some(chassis));
        let mut hubs = [RigidBodyHandle::invalid(); 4];
        for (i, anchor) in anchors.iter().enumerate() {
            let s = if i < 2 { sf } else { sr };
            let m = s.unsprung_mass_kg as f32;
            let hub_pose = Pose::from_parts(pose.transform_point(*anchor), pose.rotation);
            let hub = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(hub_pose)
                    .linvel(v0)
                    .can_sleep(false)
                    .additional_mass_properties(MassProperties::new(
                        Vector::ZERO,
                        m,
                        Vector::splat(0.05 * m),
                    )),
            );
            let w_s = loads[i] - s.unsprung_mass_kg * g;
            let joint = PrismaticJointBuilder::new(Vector::Z)
                .local_anchor1(*anchor)
                .local_anchor2(Vector::ZERO)
                .limits([-s.rebound_travel_m as f32, s.bump_travel_m as f32])
                .motor_model(MotorModel::ForceBased)
                .motor_position(
                    (-w_s / s.spring_n_per_m) as f32,
                    s.spring_n_per_m as f32,
                    s.damper_n_s_per_m as f32,
                );
            world.insert_multibody_joint(chassis, hub, joint);
            hubs[i] = hub;
        }
        // The multibody root ignores the builder's velocity: set the generalized velocity.
        if let Some(link) = world.multibody_joints.rigid_body_link(chassis).copied()
            && let Some(mb) = world.multibody_joints.get_multibody_mut(link.multibody)
        {
            let mut gv = mb.generalized_velocity_mut();
            gv[0] = v0.x;
            gv[1] = v0.y;
            gv[2] = v0.z;
        }
        let omega = speed_mps / r;
        let mut wheels = [Wheel::default(); 4];
        for w in &mut wheels {
            w.omega_radps = omega;
        }
        let mut powertrain = Powertrain::new(spec);
        powertrain.select_gear_for(spec, [omega; 4]);
        Car {
            spec: spec.clone(),
            chassis,
            chassis_collider,
            hubs,
            anchors,
            wheels,
            powertrain,
            steer_rad: 0.0,
            damage: 0.0,
            impacts: 0,
            fuel_l: spec.fuel.initial_l,
            in_barrier_contact: false,
            pre_linvel: v0,
            pre_angvel: Vector::ZERO,
            controls: Controls::default(),
            planar_tire_forces: true,
            ray_cache: [None; 4],
        }
    }

    /// Chassis pose (origin at the sprung centre of mass).
    pub fn pose(&self, world: &PhysicsWorld) -> Pose {
        *world.bodies[self.chassis].position()
    }

    /// Applies all car forces for one substep of `dt_s` seconds.
    pub fn apply_forces(
        &mut self,
        world: &mut PhysicsWorld,
        track: &TrackColliders,
        controls: Controls,
        dt_s: f64,
    ) {
        let spec = &self.spec;
        let c = controls.clipped();
        self.controls = c;
        self.steer_rad = c.steer * spec.steering.lock_deg.to_radians();
        let (rot, cpos, clin, cang) = {
            let ch = &world.bodies[self.chassis];
            (*ch.rotation(), ch.translation(), ch.linvel(), ch.angvel())
        };
        self.pre_linvel = clin;
        self.pre_angvel = cang;
        let up = rot * Vector::Z;
        let dir = -up;
        let r = spec.tire.radius_m;

        // drivetrain torques from the wheel speeds at the start of the substep
        let omegas = [
            self.wheels[0].omega_radps,
            self.wheels[1].omega_radps,
            self.wheels[2].omega_radps,
            self.wheels[3].omega_radps,
        ];
        // traction control cuts engine torque (as real systems do) while a driven wheel's slip from
        // the last substep exceeds the target: linearly, to zero at twice the target
        let mut torque_scale = 1.0;
        if spec.traction_control.enabled {
            let target = spec.traction_control.slip;
            let worst = self.wheels.iter().map(|w| w.kappa).fold(0.0, f64::max);
            if worst > target {
                torque_scale = (1.0 - (worst - target) / target).max(0.0);
            }
        }
        let mut drive = self.powertrain.update(spec, c.throttle, torque_scale, omegas, dt_s);
        if self.fuel_l <= 0.0 {
            // the engine has stopped: the wheels roll free of it
            drive.torque_nm = [0.0; 4];
            drive.reflected_inertia_kgm2 = [0.0; 4];
            self.powertrain.rpm = 0.0;
        } else {
            let burnt_l = drive.crank_power_w * dt_s * 1e-6 * spec.fuel.consumption_l_per_mj;
            self.fuel_l = (self.fuel_l - burnt_l).max(0.0);
        }
        let b = &spec.brakes;
        let brake_total = c.brake * b.max_torque_nm;
        let brake_axle =
            [0.5 * b.front_bias * brake_total, 0.5 * (1.0 - b.front_bias) * brake_total];

        // ray casts first (immutable world), then forces
        let mut hits: [Option<(f64, Vector, Material)>; 4] = [None; 4];
        for i in 0..4 {
            let origin = world.bodies[self.hubs[i]].translation();
            let ray = Ray::new(origin, dir);
            let Some((h, face, hit)) =
                cast_wheel_ray(&mut self.ray_cache[i], world, track, &ray, r as f32)
            else {
                continue;
            };
            let mut n = hit.normal;
            if n.dot(up) < 0.0 {
                n = -n;
            }
            hits[i] = Some((hit.time_of_impact as f64, n, track.material(h, face)));
        }

        // wheel headings in the chassis frame (the front wheels steered)
        let (steer_sin, steer_cos) = self.steer_rad.sin_cos();
        let headings = [Vector::new(steer_cos as f32, steer_sin as f32, 0.0), Vector::X];
        let mut travel = [0.0f64; 4];
        for i in 0..4 {
            let axle = i / 2;
            let hub = &world.bodies[self.hubs[i]];
            let hpos = hub.translation();
            let anchor_w = cpos + rot * self.anchors[i];
            travel[i] = ((hpos - anchor_w).dot(up)) as f64;
            let w = &mut self.wheels[i];
            w.travel_m = travel[i];
            let inertia = spec.tire.spin_inertia_kgm2 + drive.reflected_inertia_kgm2[i];
            let drive_nm = drive.torque_nm[i];
            let mut brake_nm = brake_axle[axle];
            let Some((toi, n, mat)) = hits[i] else {
                // in the air: spin from drive and brake only
                let wdot_free = drive_nm / inertia;
                let mut om = w.omega_radps + wdot_free * dt_s;
                let db = brake_nm * dt_s / inertia;
                om = if om.abs() <= db { 0.0 } else { om - om.signum() * db };
                *w = Wheel {
                    omega_radps: om,
                    travel_m: travel[i],
                    drive_nm,
                    brake_nm,
                    ..Wheel::default()
                };
                continue;
            };
            let surf = track.surface(mat);
            let compression = r - toi;
            let rate = (compression - w.compression_m) / dt_s;
            let fz = (spec.tire.vertical_stiffness_n_per_m * compression
                + spec.tire.vertical_damping_n_s_per_m * rate)
                .max(0.0);
            let contact = hpos + dir * toi as f32;
            // wheel heading in the ground plane
            let heading = rot * headings[axle];
            let f_dir = (heading - n * heading.dot(n)).normalize();
            let l_dir = n.cross(f_dir);
            let vel = hub.velocity_at_point(contact);
            let vx = vel.dot(f_dir) as f64;
            let vy = vel.dot(l_dir) as f64;
            let v_ref = vx.abs().max(spec.tire.low_speed_mps);
            let alpha = (vy / v_ref).atan();
            let mu = surf.friction;
            let tire = &spec.tire.pacejka;
            let kappa0 = (w.omega_radps * r - vx) / v_ref;
            if b.abs && brake_nm > 0.0 && vx.abs() > b.abs_min_speed_mps && kappa0 < -b.abs_slip {
                // release progressively: fully open at twice the target slip
                brake_nm *= (1.0 - (-kappa0 - b.abs_slip) / b.abs_slip).max(0.0);
            }
            // linearly implicit spin update
            let on = if self.planar_tire_forces { 1.0 } else { 0.0 };
            let curves = tire.curves(fz, alpha, mu);
            let f0 = on * curves.force(kappa0).fx_n;
            let eps = 1e-3;
            let slope = on
                * ((curves.force(kappa0 + eps).fx_n - curves.force(kappa0 - eps).fx_n)
                    / (2.0 * eps))
                    .max(0.0);
            let k_w = slope * r / v_ref; // dFx/dω
            let i_eff = inertia + dt_s * r * k_w;
            let om_free = w.omega_radps + (drive_nm - r * f0) * dt_s / i_eff;
            let resist =
                brake_nm + (spec.tire.rolling_resistance + surf.rolling_resistance) * fz * r;
            let d_res = resist * dt_s / i_eff;
            let om = if om_free.abs() <= d_res { 0.0 } else { om_free - om_free.signum() * d_res };
            let kappa = (om * r - vx) / v_ref;
            let force =
                if self.planar_tire_forces { curves.force(kappa) } else { TireForce::default() };
            let f = n * fz as f32 + f_dir * force.fx_n as f32 + l_dir * force.fy_n as f32;
            *w = Wheel {
                omega_radps: om,
                compression_m: compression,
                fz_n: fz,
                kappa,
                alpha_rad: alpha,
                force,
                travel_m: travel[i],
                material: Some(mat),
                drive_nm,
                brake_nm,
            };
            let hub = &mut world.bodies[self.hubs[i]];
            hub.reset_forces(false);
            hub.reset_torques(false);
            hub.add_force_at_point(f, contact, true);
        }
        for i in 0..4 {
            if hits[i].is_none() {
                let hub = &mut world.bodies[self.hubs[i]];
                hub.reset_forces(false);
                hub.reset_torques(false);
            }
        }

        // anti-roll bars: force k·(x_left − x_right) pushing the more compressed hub down
        let ch_forces = {
            let mut v: Vec<(Vector, Vector)> = Vec::with_capacity(4);
            for (axle, s) in [(0usize, &spec.suspension.front), (1usize, &spec.suspension.rear)] {
                if s.anti_roll_n_per_m <= 0.0 {
                    continue;
                }
                let (l, rr) = (2 * axle, 2 * axle + 1);
                let f = (s.anti_roll_n_per_m * (travel[l] - travel[rr])) as f32;
                world.bodies[self.hubs[l]].add_force(-up * f, true);
                world.bodies[self.hubs[rr]].add_force(up * f, true);
                v.push((up * f, cpos + rot * self.anchors[l]));
                v.push((-up * f, cpos + rot * self.anchors[rr]));
            }
            v
        };

        // aerodynamics
        let a = &spec.aero;
        let speed = clin.length() as f64;
        let q = 0.5 * a.air_density_kg_m3;
        let drag = q * a.drag_area_m2 * (1.0 + self.damage / spec.damage.drag_damage_scale) * speed;
        let fwd = rot * Vector::X;
        let vfwd = (clin.dot(fwd) as f64).max(0.0);
        let (da, db) = spec.axle_distances_m();
        let ch = &mut world.bodies[self.chassis];
        ch.reset_forces(false);
        ch.reset_torques(false);
        ch.add_force(-clin * drag as f32, true);
        let down_f = (q * a.downforce_area_front_m2 * vfwd * vfwd) as f32;
        let down_r = (q * a.downforce_area_rear_m2 * vfwd * vfwd) as f32;
        ch.add_force_at_point(-up * down_f, cpos + rot * Vector::new(da as f32, 0.0, 0.0), true);
        ch.add_force_at_point(-up * down_r, cpos + rot * Vector::new(-db as f32, 0.0, 0.0), true);
        for (f, p) in ch_forces {
            ch.add_force_at_point(f, p, true);
        }
    }

    /// Looks at the contacts of the step just taken: a barrier contact that starts adds damage
    /// proportional to the square of the normal impact speed (TORCS-like).
    pub fn after_step(&mut self, world: &PhysicsWorld, track: &TrackColliders) {
        let mut touching = false;
        let mut impact = 0.0f64;
        let com = world.bodies[self.chassis].center_of_mass();
        for pair in world.narrow_phase.contact_pairs_with(self.chassis_collider) {
            let other = if pair.collider1 == self.chassis_collider {
                pair.collider2
            } else {
                pair.collider1
            };
            if !track.is_barrier(other) {
                continue;
            }
            let sign = if pair.collider1 == self.chassis_collider { 1.0 } else { -1.0 };
            let c1 = world.colliders[pair.collider1].position();
            for m in pair.manifolds() {
                let n = m.data.normal * sign; // from the chassis towards the barrier
                // points actually touching (the narrow phase also reports predicted contacts)
                for pt in m.points.iter().filter(|pt| pt.dist <= 0.005) {
                    touching = true;
                    let p = c1.transform_point(pt.local_p1);
                    let v = self.pre_linvel + self.pre_angvel.cross(p - com);
                    impact = impact.max(v.dot(n) as f64);
                }
            }
        }
        if touching && !self.in_barrier_contact {
            self.impacts += 1;
            self.add_impact_damage(impact);
        }
        self.in_barrier_contact = touching;
    }

    /// Adds the damage of a barrier hit at normal impact speed `impact_mps` (TORCS-like: none
    /// below the minimum impact speed, then proportional to its square).
    pub fn add_impact_damage(&mut self, impact_mps: f64) {
        if impact_mps > self.spec.damage.min_impact_speed_mps {
            self.damage += self.spec.damage.barrier_per_mps2 * impact_mps * impact_mps;
        }
    }

    /// Chassis linear (m/s) and angular (rad/s) velocity before the last substep.
    pub fn pre_step_velocity(&self) -> (Vector, Vector) {
        (self.pre_linvel, self.pre_angvel)
    }

    /// Whether the chassis touches a barrier now.
    pub fn in_barrier_contact(&self) -> bool {
        self.in_barrier_contact
    }

    /// Wheel spin speeds (FL, FR, RL, RR), rad/s.
    pub fn wheel_speeds_radps(&self) -> [f64; 4] {
        [
            self.wheels[FL].omega_radps,
            self.wheels[FR].omega_radps,
            self.wheels[RL].omega_radps,
            self.wheels[RR].omega_radps,
        ]
    }

    /// World velocity of the chassis centre of mass, m/s, and its body-frame components.
    pub fn velocity(&self, world: &PhysicsWorld) -> ([f64; 3], [f64; 3]) {
        let ch = &world.bodies[self.chassis];
        let v = ch.linvel();
        let local = ch.rotation().inverse() * v;
        (v3(v), v3(local))
    }
}

/// The track surface under a wheel along `ray` within `max_toi_m`: (collider, triangle,
/// intersection). The ground is one layer (road, kerbs and grass are one height field along the
/// track), so a ray that hits the wheel's triangle of the last substep (`cache`) hits nothing
/// nearer on the ground and that triangle is the answer; otherwise (a new triangle, a barrier,
/// the air) the world's query pipeline casts the ray against every fixed collider.
pub fn cast_wheel_ray(
    cache: &mut Option<(ColliderHandle, u32)>,
    world: &PhysicsWorld,
    track: &TrackColliders,
    ray: &Ray,
    max_toi_m: f32,
) -> Option<(ColliderHandle, u32, RayIntersection)> {
    if let Some((h, face)) = *cache
        && let Some(co) = world.colliders.get(h)
        && let Some(mesh) = co.shape().as_trimesh()
        && let Some(hit) =
            mesh.triangle(face).cast_ray_and_get_normal(co.position(), ray, max_toi_m, true)
    {
        return Some((h, face, hit));
    }
    let qp = world.query_pipeline_with_filter(QueryFilter::only_fixed());
    let (h, hit) = qp.cast_ray_and_get_normal(ray, max_toi_m, true)?;
    // the hit triangle of a trimesh is the intersection's sub-shape
    let face = hit.subshape;
    *cache = if track.is_barrier(h) { None } else { Some((h, face)) };
    Some((h, face, hit))
}
