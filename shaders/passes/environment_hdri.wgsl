// environment (HDRI capture): the lat-long map into the cube map the filter turns into
// image-based light, in place of the sky capture (`passes.sky.hdri`). With the light extracted
// from the map, the map read here has that region filled from its surroundings, so the light
// is not counted twice. Values are pre-exposed. A fragment shader drawn once per face.
// Writes: environment.cube.
#import pavilion::view::View
#import pavilion::math::{PI, finite_rgb, fullscreen_position}
#import pavilion::cubemap::{EnvParams, cube_dir}
#import pavilion::hdri::{Hdri, hdri_radiance}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> hdri: Hdri;
@group(0) @binding(2) var<uniform> env: EnvParams;
@group(1) @binding(0) var map: texture_2d<f32>;
@group(1) @binding(1) var map_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let uv = frag.xy / env.params.x * 2.0 - 1.0;
    let dir = cube_dir(u32(env.params.w), uv);
    // A face's texel spans about (pi / 2) / size radians.
    let l = hdri_radiance(hdri, map, map_sampler, dir, 0.5 * PI / env.params.x) * view.camera_pos.w;
    return vec4<f32>(finite_rgb(l), 1.0);
}
