use super::camera::CameraPose;
use super::scene::{Scene, Vertex};
use crate::track::Track;

/// Pixel format handed to the caller.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// One byte per pixel, luma computed in the shader (the agent's input).
    Gray,
    /// Three bytes per pixel (for people).
    Rgb,
}

impl ImageFormat {
    pub fn channels(self) -> usize {
        match self {
            ImageFormat::Gray => 1,
            ImageFormat::Rgb => 3,
        }
    }
}

/// Renderer settings.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderConfig {
    pub width: u32,
    pub height: u32,
    pub format: ImageFormat,
    /// Largest number of views per `render` call.
    pub max_batch: u32,
    /// Chunks farther than this from the eye are not drawn, m.
    pub view_distance_m: f32,
    /// Near and far planes, m (far well beyond the view distance: llvmpipe clips slowly).
    pub near_m: f32,
    pub far_m: f32,
    /// Fog from `fog_start_m` to the view distance fades far geometry into the sky.
    pub fog_start_m: f32,
}

impl RenderConfig {
    /// The agent's camera: 84x84 grayscale.
    pub fn agent(max_batch: u32) -> Self {
        Self {
            width: 84,
            height: 84,
            format: ImageFormat::Gray,
            max_batch,
            view_distance_m: 150.0,
            near_m: 0.1,
            far_m: 3000.0,
            fog_start_m: 80.0,
        }
    }

    /// The same camera in colour at `width` x `height`, one view per call: what people look at.
    pub fn people(width: u32, height: u32) -> Self {
        Self { width, height, format: ImageFormat::Rgb, ..Self::agent(1) }
    }

    /// Bytes of one returned image: `height` rows of `width × channels`.
    pub fn frame_bytes(&self) -> usize {
        self.width as usize * self.height as usize * self.format.channels()
    }
}

/// Why rendering could not start or failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(
        "no Vulkan adapter found ({0}); on a machine without a GPU install Mesa's lavapipe: apt-get install mesa-vulkan-drivers libvulkan1"
    )]
    NoAdapter(String),
    #[error("cannot open the graphics device: {0}")]
    Device(String),
    #[error("render config: {0}")]
    Config(String),
    #[error("reading the frames back failed: {0}")]
    Readback(String),
}

const SHADER: &str = include_str!("../../assets/track.wgsl");
const UNIFORM_STRIDE: u64 = 256;
/// Chunks farther than this (from the eye to their bounding sphere) are drawn at the coarse level, m.
const LOD_DISTANCE_M: f32 = 12.0;
/// Roadside objects farther than this are not drawn, m.
const OBJECT_DISTANCE_M: f32 = 100.0;
/// Adjacent draws that need clipping are merged while their sum stays below this many triangles
/// (llvmpipe's clipping cost grows with the square of a draw's size; each draw has a fixed cost).
const CLIP_MERGE_TRIANGLES: u32 = 32;
const SKY: [f64; 3] = [0.70, 0.80, 0.92];

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct CameraUniform {
    view_proj: [[f32; 4]; 4],
    eye: [f32; 4],
    fog: [f32; 4],
}

/// An offscreen renderer holding one track's scene on the device.
pub struct Renderer {
    pub config: RenderConfig,
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipeline: wgpu::RenderPipeline,
    vertex_buffer: wgpu::Buffer,
    uniform_buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    color: wgpu::Texture,
    layer_views: Vec<wgpu::TextureView>,
    depth_views: Vec<wgpu::TextureView>,
    readback: wgpu::Buffer,
    padded_row: u32,
    scene: Scene,
    adapter_name: String,
    adapter_type: wgpu::DeviceType,
}

impl Renderer {
    /// Opens the first Vulkan adapter (a GPU if there is one, else lavapipe) and uploads the scene.
    pub fn new(track: &Track, config: RenderConfig) -> Result<Self, RenderError> {
        if config.width == 0 || config.height == 0 || config.width > 4096 || config.height > 4096 {
            return Err(RenderError::Config(format!(
                "width and height must be in 1..=4096, got {}x{}",
                config.width, config.height
            )));
        }
        if config.max_batch == 0 || config.max_batch > 256 {
            return Err(RenderError::Config(format!(
                "max_batch must be in 1..=256, got {}",
                config.max_batch
            )));
        }
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = wgpu::Backends::VULKAN;
        let instance = wgpu::Instance::new(desc);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: None,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("griplimit"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::default(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;

        let scene = Scene::build(track);
        let vertex_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene"),
            size: (scene.vertices.len() * std::mem::size_of::<Vertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&vertex_buffer, 0, bytemuck::cast_slice(&scene.vertices));

        let uniform_buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("cameras"),
            size: UNIFORM_STRIDE * config.max_batch as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<CameraUniform>() as u64
                    ),
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera"),
            layout: &bgl,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &uniform_buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<CameraUniform>() as u64),
                }),
            }],
        });
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("track.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("track"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let (color_format, vertex_entry, fragment_entry) = match config.format {
            ImageFormat::Gray => (wgpu::TextureFormat::R8Unorm, "vs_gray", "fs_gray"),
            ImageFormat::Rgb => (wgpu::TextureFormat::Rgba8Unorm, "vs_main", "fs_rgb"),
        };
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("track"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some(vertex_entry),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4, 2 => Float32x3],
                })],
            },
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some(fragment_entry),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState { format: color_format, blend: None, write_mask: wgpu::ColorWrites::ALL })],
            }),
            multiview_mask: None,
            cache: None,
        });

        let size = wgpu::Extent3d {
            width: config.width,
            height: config.height,
            depth_or_array_layers: config.max_batch,
        };
        let color = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("frames"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: color_format,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size,
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let layer_view = |t: &wgpu::Texture, i: u32| {
            t.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: i,
                array_layer_count: Some(1),
                ..Default::default()
            })
        };
        let layer_views = (0..config.max_batch).map(|i| layer_view(&color, i)).collect();
        let depth_views = (0..config.max_batch).map(|i| layer_view(&depth, i)).collect();
        let bpp = match config.format {
            ImageFormat::Gray => 1,
            ImageFormat::Rgb => 4,
        };
        let padded_row = (config.width * bpp).div_ceil(256) * 256;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: padded_row as u64 * config.height as u64 * config.max_batch as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            config,
            device,
            queue,
            pipeline,
            vertex_buffer,
            uniform_buffer,
            bind_group,
            color,
            layer_views,
            depth_views,
            readback,
            padded_row,
            scene,
            adapter_name: info.name.clone(),
            adapter_type: info.device_type,
        })
    }

    /// The adapter in use, e.g. `llvmpipe (LLVM 15.0.6, 256 bits) (Cpu)`.
    pub fn adapter(&self) -> String {
        format!("{} ({:?})", self.adapter_name, self.adapter_type)
    }

    /// Whether the adapter is a software (CPU) one.
    pub fn is_cpu(&self) -> bool {
        self.adapter_type == wgpu::DeviceType::Cpu
    }

    /// Ranges to draw for a view: chunks within the view distance and inside the frustum. A chunk
    /// that reaches behind the camera plane is split into its small pieces (llvmpipe's slow
    /// clipping path costs with the square of a draw's size); runs of adjacent ranges wholly in
    /// front of the camera are merged into one draw.
    pub fn visible(&self, cam: &CameraPose) -> Vec<(u32, u32)> {
        let aspect = self.config.width as f32 / self.config.height as f32;
        let ty = (0.5 * cam.fov_rad).tan();
        let tx = ty * aspect;
        let (nx, ny) = ((1.0 + tx * tx).sqrt(), (1.0 + ty * ty).sqrt());
        let dot = |a: [f32; 3], b: [f32; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
        // (in view, wholly inside the view volume)
        let test = |c: &super::scene::DrawRange| -> (bool, bool) {
            let v = [
                c.center[0] - cam.eye_m[0],
                c.center[1] - cam.eye_m[1],
                c.center[2] - cam.eye_m[2],
            ];
            let z = dot(v, cam.forward);
            if z < -c.radius || dot(v, v).sqrt() - c.radius > self.config.view_distance_m {
                return (false, false);
            }
            let x = -dot(v, cam.left);
            let y = dot(v, cam.up);
            let planes =
                [(x - tx * z) / nx, (-x - tx * z) / nx, (y - ty * z) / ny, (-y - ty * z) / ny];
            let out = planes.iter().any(|&p| p > c.radius);
            let inside = planes.iter().all(|&p| p < -c.radius) && z - c.radius > self.config.near_m;
            (!out, inside)
        };
        let mut draws: Vec<(u32, u32, bool)> = Vec::new();
        let small = 3 * CLIP_MERGE_TRIANGLES;
        let mut push = |first: u32, count: u32, front: bool| {
            if let Some(last) = draws.last_mut() {
                let adjacent = last.0 + last.1 == first;
                // runs wholly inside merge freely; runs that need clipping only while small
                if adjacent && ((front && last.2) || last.1 + count <= small) {
                    last.1 += count;
                    last.2 &= front;
                    return;
                }
            }
            draws.push((first, count, front));
        };
        for c in &self.scene.chunks {
            let v = [
                c.road_center[0] - cam.eye_m[0],
                c.road_center[1] - cam.eye_m[1],
                c.road_center[2] - cam.eye_m[2],
            ];
            let dist = dot(v, v).sqrt() - c.road_half_length;
            if dist > self.config.view_distance_m {
                continue;
            }
            let level = if dist > LOD_DISTANCE_M {
                &self.scene.far[c.far.start as usize..c.far.end as usize]
            } else {
                &self.scene.near[c.near.start as usize..c.near.end as usize]
            };
            // roadside objects (the far level's fourth range) are left out in the distance
            let keep = if dist > OBJECT_DISTANCE_M { level.len().min(3) } else { level.len() };
            for p in &level[..keep] {
                let (vis, inside) = test(p);
                if vis {
                    push(p.first, p.count, inside);
                }
            }
        }
        draws.into_iter().map(|(f, c, _)| (f, c)).collect()
    }

    /// Renders one image per camera (at most `max_batch`) and returns them back to back, each
    /// `height` rows of `width × channels` bytes, top row first, rows unpadded.
    pub fn render(&mut self, cams: &[CameraPose]) -> Result<Vec<u8>, RenderError> {
        let n = cams.len() as u32;
        if n == 0 || n > self.config.max_batch {
            return Err(RenderError::Config(format!(
                "expected 1..={} views, got {n}",
                self.config.max_batch
            )));
        }
        let aspect = self.config.width as f32 / self.config.height as f32;
        let mut uniforms = vec![0u8; (UNIFORM_STRIDE * n as u64) as usize];
        for (i, cam) in cams.iter().enumerate() {
            let u = CameraUniform {
                view_proj: cam.view_proj(aspect, self.config.near_m, self.config.far_m),
                eye: [cam.eye_m[0], cam.eye_m[1], cam.eye_m[2], 1.0],
                fog: [self.config.fog_start_m, self.config.view_distance_m, 0.0, 0.0],
            };
            let o = i * UNIFORM_STRIDE as usize;
            uniforms[o..o + std::mem::size_of::<CameraUniform>()]
                .copy_from_slice(bytemuck::bytes_of(&u));
        }
        self.queue.write_buffer(&self.uniform_buffer, 0, &uniforms);
        let clear = match self.config.format {
            ImageFormat::Gray => {
                let y = 0.299 * SKY[0] + 0.587 * SKY[1] + 0.114 * SKY[2];
                wgpu::Color { r: y, g: y, b: y, a: 1.0 }
            }
            ImageFormat::Rgb => wgpu::Color { r: SKY[0], g: SKY[1], b: SKY[2], a: 1.0 },
        };
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frames") });
        for (i, cam) in cams.iter().enumerate() {
            let draws = self.visible(cam);
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("view"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &self.layer_views[i],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(clear),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth_views[i],
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[(i as u64 * UNIFORM_STRIDE) as u32]);
            pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
            for (first, count) in draws {
                pass.draw(first..first + count, 0..1);
            }
        }
        enc.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.config.height),
                },
            },
            wgpu::Extent3d {
                width: self.config.width,
                height: self.config.height,
                depth_or_array_layers: n,
            },
        );
        self.queue.submit(Some(enc.finish()));
        let bytes = self.padded_row as u64 * self.config.height as u64 * n as u64;
        let slice = self.readback.slice(..bytes);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let (w, h) = (self.config.width as usize, self.config.height as usize);
        let mut out = Vec::with_capacity(n as usize * self.config.frame_bytes());
        {
            let data =
                slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?;
            for img in 0..n as usize {
                for row in 0..h {
                    let o = (img * h + row) * self.padded_row as usize;
                    match self.config.format {
                        ImageFormat::Gray => out.extend_from_slice(&data[o..o + w]),
                        ImageFormat::Rgb => {
                            for px in data[o..o + 4 * w].chunks_exact(4) {
                                out.extend_from_slice(&px[..3]);
                            }
                        }
                    }
                }
            }
        }
        self.readback.unmap();
        Ok(out)
    }
}
