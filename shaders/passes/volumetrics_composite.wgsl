// volumetrics (composite): the march upsampled to the frame and blended over the scene as
// hdr * transmittance + in-scattering. Reads: volumetrics.march. Writes: lighting.hdr.
#import pavilion::math::fullscreen_position
#import pavilion::view::View

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var march: texture_2d<f32>;
@group(0) @binding(2) var linear_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return textureSampleLevel(march, linear_sampler, frag.xy * view.viewport.zw, 0.0);
}
