// The floor of `bench`: the least a full-screen pass can cost at a size, one texel read and
// one written per pixel. The frame's passes are quoted as multiples of it, which holds across
// machines where milliseconds do not.
#import pavilion::math::fullscreen_position

@group(0) @binding(0) var source: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return textureLoad(source, vec2<i32>(frag.xy), 0);
}
