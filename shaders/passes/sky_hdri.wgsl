// sky (HDRI): the lat-long map behind the scene where there is no geometry, in place of the
// physical sky (`passes.sky.hdri` with `background: true`). No aerial perspective: the
// photograph's haze is its own. Reads: gbuffer.depth. Writes: lighting.hdr (blend One,
// SrcAlpha). Taps: lighting.hdr.
#import pavilion::view::{View, ray_from_pixel}
#import pavilion::math::{finite_rgb, fullscreen_position}
#import pavilion::hdri::{Hdri, hdri_radiance}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> hdri: Hdri;
@group(1) @binding(0) var gbuf_depth: texture_depth_2d;
@group(1) @binding(1) var map: texture_2d<f32>;
@group(1) @binding(2) var map_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    if textureLoad(gbuf_depth, vec2<i32>(frag.xy), 0) > 0.0 {
        discard;
    }
    let dir = ray_from_pixel(view, frag.xy);
    // view.sky.y: the angle one pixel spans.
    let l = hdri_radiance(hdri, map, map_sampler, dir, view.sky.y) * view.camera_pos.w;
    return vec4<f32>(finite_rgb(l), 0.0);
}
