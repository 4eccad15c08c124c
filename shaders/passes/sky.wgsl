// sky: the sky behind the scene — the analytic gradient, the glow around the sun and the sun
// disc (replaced by the physical atmosphere later).
// Reads: gbuffer.depth. Writes: lighting.hdr where no geometry is. Taps: lighting.hdr.
#import pavilion::view::{View, ray_from_pixel}
#import pavilion::math::{finite_rgb, fullscreen_position}
#import pavilion::sky_model::{sky_radiance, sun_disc}

struct SkyParams {
    // x 1 = draw the sun disc, y intensity multiplier, z/w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> sky: SkyParams;
@group(1) @binding(0) var gbuf_depth: texture_depth_2d;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let depth = textureLoad(gbuf_depth, vec2<i32>(frag.xy), 0);
    if depth > 0.0 {
        discard;
    }
    let dir = ray_from_pixel(view, frag.xy);
    var l = sky_radiance(view, dir);
    if sky.params.x > 0.5 {
        l += sun_disc(view, dir);
    }
    return vec4<f32>(finite_rgb(l * sky.params.y * view.camera_pos.w), 1.0);
}
