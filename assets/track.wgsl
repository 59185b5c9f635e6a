// The cameras: flat-shaded track, kerbs, grass, barriers and roadside objects with depth.
// Colours are procedural from the track coordinates (s, d) so edge lines, kerb stripes and the
// mowing pattern of the grass move through the image as optical flow.

struct Camera {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    // x: fog start (m), y: fog end (m)
    fog: vec4<f32>,
};

@group(0) @binding(0) var<uniform> cam: Camera;

struct VertexIn {
    @location(0) pos: vec3<f32>,
    // s (m), d (m), half width (m), material
    @location(1) track: vec4<f32>,
    @location(2) color: vec3<f32>,
};

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) track: vec3<f32>,
    @location(1) @interpolate(flat) material: u32,
    @location(2) color: vec3<f32>,
    @location(3) dist: f32,
};

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    var out: VertexOut;
    out.clip = cam.view_proj * vec4<f32>(v.pos, 1.0);
    out.track = v.track.xyz;
    out.material = u32(v.track.w + 0.5);
    out.color = v.color;
    out.dist = distance(v.pos, cam.eye.xyz);
    return out;
}

const SKY: vec3<f32> = vec3<f32>(0.70, 0.80, 0.92);

// The palette, shared by the colour and the grayscale shading.
const ASPHALT: vec3<f32> = vec3<f32>(0.24, 0.24, 0.26);
const EDGE_LINE: f32 = 0.92; // white: the same in all three channels
const KERB_RED: vec3<f32> = vec3<f32>(0.80, 0.10, 0.10);
const KERB_WHITE: f32 = 0.95;
const GRASS: vec3<f32> = vec3<f32>(0.30, 0.56, 0.20);
const GRASS_MOWN: vec3<f32> = vec3<f32>(0.38, 0.66, 0.25);
const BARRIER: vec3<f32> = vec3<f32>(0.52, 0.54, 0.58);
const POST: f32 = 0.20;

fn stripe(x: f32, period: f32) -> f32 {
    return step(0.5, fract(x / period));
}

fn shade(in: VertexOut) -> vec3<f32> {
    let s = in.track.x;
    let d = in.track.y;
    let hw = in.track.z;
    var c = in.color;
    switch in.material {
        case 0u: { // road: asphalt with white edge lines
            c = ASPHALT + 0.02 * stripe(s, 3.0);
            if (abs(d) > hw - 0.3) {
                c = vec3<f32>(EDGE_LINE);
            }
        }
        case 1u: { // kerb: red and white stripes
            c = mix(KERB_RED, vec3<f32>(KERB_WHITE), stripe(s, 2.0));
        }
        case 2u: { // grass: mowing stripes
            c = mix(GRASS, GRASS_MOWN, stripe(s, 6.0));
        }
        case 3u: { // barrier: grey with dark posts
            c = mix(BARRIER, vec3<f32>(POST), step(0.85, fract(s / 4.0)));
        }
        default: { // objects: their own colour
        }
    }
    let fog = clamp((in.dist - cam.fog.x) / (cam.fog.y - cam.fog.x), 0.0, 1.0);
    return mix(c, SKY, fog);
}

// Colour for people into an RGBA8 target.
@fragment
fn fs_rgb(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade(in), 1.0);
}

// The agent's grayscale camera (ITU-R BT.601 luma into an R8 target). It computes the same shade
// as `shade` but in luma from the start, with two varyings instead of four: llvmpipe's triangle
// setup costs per varying, and the agent's views are dominated by setup (about 680 triangles on
// 7,056 pixels).
struct GrayOut {
    @builtin(position) clip: vec4<f32>,
    // s (m), d (m), half width (m), distance from the eye (m)
    @location(0) t: vec4<f32>,
    // material, luma of the vertex colour (both constant per triangle)
    @location(1) @interpolate(flat) m: vec2<f32>,
};

const LUMA: vec3<f32> = vec3<f32>(0.299, 0.587, 0.114);

@vertex
fn vs_gray(v: VertexIn) -> GrayOut {
    var out: GrayOut;
    out.clip = cam.view_proj * vec4<f32>(v.pos, 1.0);
    out.t = vec4<f32>(v.track.xyz, distance(v.pos, cam.eye.xyz));
    out.m = vec2<f32>(v.track.w, dot(v.color, LUMA));
    return out;
}

@fragment
fn fs_gray(in: GrayOut) -> @location(0) vec4<f32> {
    let s = in.t.x;
    let d = in.t.y;
    let hw = in.t.z;
    var y = in.m.y;
    switch u32(in.m.x + 0.5) {
        case 0u: { // road: asphalt with white edge lines
            y = dot(ASPHALT, LUMA) + 0.02 * stripe(s, 3.0);
            if (abs(d) > hw - 0.3) {
                y = EDGE_LINE;
            }
        }
        case 1u: { // kerb: red and white stripes
            y = mix(dot(KERB_RED, LUMA), KERB_WHITE, stripe(s, 2.0));
        }
        case 2u: { // grass: mowing stripes
            y = mix(dot(GRASS, LUMA), dot(GRASS_MOWN, LUMA), stripe(s, 6.0));
        }
        case 3u: { // barrier: grey with dark posts
            y = mix(dot(BARRIER, LUMA), POST, step(0.85, fract(s / 4.0)));
        }
        default: { // objects: their own colour
        }
    }
    let fog = clamp((in.t.w - cam.fog.x) / (cam.fog.y - cam.fog.x), 0.0, 1.0);
    let g = mix(y, dot(SKY, LUMA), fog);
    return vec4<f32>(g, g, g, 1.0);
}
