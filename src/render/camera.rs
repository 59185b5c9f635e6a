use crate::sim::CarView;
use crate::vehicle::spec::CameraSpec;
use rapier3d::prelude::*;

/// A camera in the world: eye position (m) and orthonormal axes (forward, left, up), plus the
/// vertical field of view (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    pub eye_m: [f32; 3],
    pub forward: [f32; 3],
    pub left: [f32; 3],
    pub up: [f32; 3],
    pub fov_rad: f32,
}

/// The camera fixed to the car's chassis (it follows the body's pitch and roll).
pub fn camera_pose(view: CarView<'_>, cam: &CameraSpec) -> CameraPose {
    let body = view.world.bodies[view.car.chassis].position();
    let p = cam.position_m;
    let eye = body.transform_point(Vector::new(p[0] as f32, p[1] as f32, p[2] as f32));
    let pitch = cam.pitch_deg.to_radians() as f32;
    let local_f = Vector::new(pitch.cos(), 0.0, -pitch.sin());
    let local_u = Vector::new(pitch.sin(), 0.0, pitch.cos());
    let f = body.rotation * local_f;
    let l = body.rotation * Vector::Y;
    let u = body.rotation * local_u;
    CameraPose {
        eye_m: eye.into(),
        forward: f.into(),
        left: l.into(),
        up: u.into(),
        fov_rad: cam.fov_deg.to_radians() as f32,
    }
}

impl CameraPose {
    /// Column-major view-projection matrix into wgpu clip space (depth in [0, 1]).
    pub fn view_proj(&self, aspect: f32, near: f32, far: f32) -> [[f32; 4]; 4] {
        let e = self.eye_m;
        let r = [-self.left[0], -self.left[1], -self.left[2]];
        let u = self.up;
        let f = self.forward;
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        let t = 1.0 / (0.5 * self.fov_rad).tan();
        let sx = t / aspect;
        let sy = t;
        let a = far / (far - near);
        let b = -near * far / (far - near);
        // rows of the combined matrix: x_clip = sx·(r·(p−e)), y_clip = sy·(u·(p−e)),
        // z_clip = a·(f·(p−e)) + b, w_clip = f·(p−e)
        let row = |v: [f32; 3], s: f32, extra: f32| {
            [s * v[0], s * v[1], s * v[2], -s * dot(v, e) + extra]
        };
        let rx = row(r, sx, 0.0);
        let ry = row(u, sy, 0.0);
        let rz = row(f, a, b);
        let rw = row(f, 1.0, 0.0);
        // to column-major
        let mut m = [[0f32; 4]; 4];
        for c in 0..4 {
            m[c] = [rx[c], ry[c], rz[c], rw[c]];
        }
        m
    }
}

/// The chassis camera for a recorded telemetry sample (position and ISO 8855 attitude).
pub fn camera_pose_from_sample(s: &crate::sim::Sample, cam: &CameraSpec) -> CameraPose {
    let (sy, cy) = s.yaw_rad.sin_cos();
    let (sp, cp) = s.pitch_rad.sin_cos();
    let (sr, cr) = s.roll_rad.sin_cos();
    // R = Rz(yaw)·Ry(pitch)·Rx(roll): columns are the body x, y, z axes in the world
    let bx = [cy * cp, sy * cp, -sp];
    let by = [cy * sp * sr - sy * cr, sy * sp * sr + cy * cr, cp * sr];
    let bz = [cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr];
    let apply = |v: [f64; 3]| {
        [
            bx[0] * v[0] + by[0] * v[1] + bz[0] * v[2],
            bx[1] * v[0] + by[1] * v[1] + bz[1] * v[2],
            bx[2] * v[0] + by[2] * v[1] + bz[2] * v[2],
        ]
    };
    let p = apply(cam.position_m);
    let pitch = cam.pitch_deg.to_radians();
    let f = apply([pitch.cos(), 0.0, -pitch.sin()]);
    let u = apply([pitch.sin(), 0.0, pitch.cos()]);
    let f32s = |a: [f64; 3]| [a[0] as f32, a[1] as f32, a[2] as f32];
    CameraPose {
        eye_m: f32s([s.x_m + p[0], s.y_m + p[1], s.z_m + p[2]]),
        forward: f32s(f),
        left: f32s(by),
        up: f32s(u),
        fov_rad: cam.fov_deg.to_radians() as f32,
    }
}
