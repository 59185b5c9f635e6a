//! The track in a Rapier world: its mesh chunks as fixed trimesh colliders, and the collision
//! groups of the track and the car.

use super::{Material, SurfaceSpec, Track};
use rapier3d::prelude::*;

/// Collision groups: the car, the track's ground (road, kerbs, grass), the track's barriers.
pub const GROUP_CAR: Group = Group::GROUP_1;
pub const GROUP_GROUND: Group = Group::GROUP_2;
pub const GROUP_BARRIER: Group = Group::GROUP_3;

const BARRIER_FLAG: u128 = 1 << 64;

/// The track's chunks as fixed trimesh colliders: one for the ground (road, kerbs, grass) and one
/// for the barriers of each chunk. The collider's `user_data` indexes the chunk's per-triangle
/// materials so a wheel's ray hit tells its surface.
#[derive(Debug, Clone)]
pub struct TrackColliders {
    materials: Vec<Vec<Material>>,
    surfaces: [SurfaceSpec; 4],
    user_data: Vec<(ColliderHandle, u128)>,
}

impl TrackColliders {
    /// Builds the colliders of `track` into `world`.
    pub fn build(world: &mut PhysicsWorld, track: &Track) -> Self {
        let mut materials = Vec::new();
        let mut user_data = Vec::new();
        for chunk in track.mesh_chunks() {
            for barrier in [false, true] {
                let (v, t, m) = chunk.submesh(|mat| (mat == Material::Barrier) == barrier);
                if t.is_empty() {
                    continue;
                }
                let verts: Vec<Vector> = v.iter().map(|p| Vector::new(p[0], p[1], p[2])).collect();
                let idx = materials.len() as u128 | if barrier { BARRIER_FLAG } else { 0 };
                let co = ColliderBuilder::trimesh(verts, t)
                    .expect("track chunk meshes are built valid")
                    .collision_groups(InteractionGroups::new(
                        if barrier { GROUP_BARRIER } else { GROUP_GROUND },
                        GROUP_CAR,
                        InteractionTestMode::And,
                    ))
                    .friction(
                        track
                            .surface(if barrier { Material::Barrier } else { Material::Road })
                            .friction as f32,
                    )
                    .user_data(idx)
                    .build();
                let h = world.insert_collider(co, None);
                user_data.push((h, idx));
                materials.push(m);
            }
        }
        let s = &track.spec.surfaces;
        TrackColliders { materials, surfaces: [s.road, s.kerb, s.grass, s.barrier], user_data }
    }

    /// Material of triangle `face` of collider `h` (road if unknown).
    pub fn material(&self, h: ColliderHandle, face: u32) -> Material {
        self.lookup(h)
            .and_then(|ud| self.materials.get((ud & 0xFFFF_FFFF) as usize))
            .and_then(|m| m.get(face as usize).copied())
            .unwrap_or(Material::Road)
    }

    /// Whether collider `h` is a barrier of the track.
    pub fn is_barrier(&self, h: ColliderHandle) -> bool {
        self.lookup(h).is_some_and(|ud| ud & BARRIER_FLAG != 0)
    }

    fn lookup(&self, h: ColliderHandle) -> Option<u128> {
        let i = h.into_raw_parts().0 as usize;
        self.user_data
            .get(i)
            .filter(|(hh, _)| *hh == h)
            .map(|(_, u)| *u)
            .or_else(|| self.user_data.iter().find(|(hh, _)| *hh == h).map(|(_, u)| *u))
    }

    /// Surface properties of a material.
    pub fn surface(&self, m: Material) -> SurfaceSpec {
        self.surfaces[m as usize]
    }

    /// Number of colliders.
    pub fn len(&self) -> usize {
        self.user_data.len()
    }

    pub fn is_empty(&self) -> bool {
        self.user_data.is_empty()
    }
}
