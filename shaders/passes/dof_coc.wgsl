// dof coc: the thin-lens circle of confusion of every pixel, signed (negative in front of the
// focus plane, positive behind), as a radius in pixels clamped to the largest allowed.
//   c = A f |z - S| / (z (S - f)),  A = f / N   (sensor millimetres, then pixels)
// Reads: gbuffer.depth. Writes: dof.coc. Taps: dof.coc.
#import pavilion::view::{View, world_from_pixel, lens_focus}
#import pavilion::math::fullscreen_position

struct DofParams {
    // x focal length (m), y aperture diameter (m), z focus distance (m; 0 autofocus), w pixels per metre on the sensor.
    lens: vec4<f32>,
    // x largest CoC radius (px), y samples, z method (0 box bands, 1 gather), w tile size (px).
    gather: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> dof: DofParams;
@group(1) @binding(0) var gbuf_depth: texture_depth_2d;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let depth = textureLoad(gbuf_depth, vec2<i32>(frag.xy), 0);
    let f = dof.lens.x;
    let s = max(lens_focus(dof.lens.z, gbuf_depth, view.world_from_clip, view.view_from_world, view.near_far.y), f * 1.001);
    var coc = 0.0;
    if depth <= 0.0 {
        // The sky is at infinity: c -> A f / (S - f).
        coc = dof.lens.y * f / (s - f);
    } else {
        let z = -(view.view_from_world * vec4<f32>(world_from_pixel(view, frag.xy, depth), 1.0)).z;
        coc = dof.lens.y * f * (z - s) / (max(z, 1e-4) * (s - f));
    }
    // Diameter on the sensor to a radius in pixels.
    let r = clamp(0.5 * coc * dof.lens.w, -dof.gather.x, dof.gather.x);
    return vec4<f32>(r, 0.0, 0.0, 1.0);
}
