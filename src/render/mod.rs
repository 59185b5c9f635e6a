//! The offscreen wgpu camera: what the agent sees.
//!
//! Headless (no window, no surface). On a machine without a GPU, Mesa's lavapipe Vulkan driver
//! (Debian `mesa-vulkan-drivers`) gives a CPU adapter. Views of a batch render into the layers of one
//! texture array with one readback; chunks of the track are culled on the CPU to the view distance
//! and the view frustum, one draw call per visible chunk.

mod camera;
pub mod output;
mod renderer;
pub mod scene;

pub use camera::{CameraPose, camera_pose, camera_pose_from_sample};
pub use renderer::{ImageFormat, RenderConfig, RenderError, Renderer};
pub use scene::Scene;
