// Copies one layer of a depth texture (as a 2D array) into an Rgba32Float image.
#import pavilion::math::fullscreen_position

struct TapParams {
    // x unused, y depth layer, z/w unused.
    params: vec4<u32>,
};

@group(0) @binding(0) var<uniform> tap: TapParams;
@group(0) @binding(1) var source: texture_depth_2d_array;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let d = textureLoad(source, vec2<i32>(frag.xy), i32(tap.params.y), 0);
    return vec4<f32>(d, d, d, 1.0);
}
