// volumetrics: light scattered towards the eye by a height-fog medium along each view ray,
// with the directional light's visibility from the cascaded shadow map at every step (light
// shafts), the Henyey-Greenstein phase (normalised over the sphere) and the sky's light as
// isotropic ambient. Density falls off exponentially with height. Steps are jittered by blue
// noise; the march runs at the level's resolution.
// Reads: gbuffer.depth, shadows.map. Writes: volumetrics.march (rgb pre-exposed in-scattering,
// a transmittance). Taps: volumetrics.inscatter, volumetrics.transmittance.
#import pavilion::view::{View, ray_from_pixel, world_from_pixel}
#import pavilion::math::{PI, finite_rgb, fullscreen_position}
#import pavilion::shadow::{Cascades, cascade_for}
#import pavilion::atmosphere::hg_phase

struct VolumetricsParams {
    // x density at sea level (1/m), y height scale (m), z phase g, w max distance (m).
    medium: vec4<f32>,
    // x steps, y resolution scale, z 1 = jitter, w 1 = shadows on.
    march: vec4<f32>,
    // rgb ambient radiance (pre-exposed) the fog scatters, w light intensity multiplier.
    ambient: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> cascades: Cascades;
@group(0) @binding(2) var<uniform> vol: VolumetricsParams;
@group(1) @binding(0) var gbuf_depth: texture_depth_2d;
@group(1) @binding(1) var shadow_map: texture_depth_2d_array;
@group(1) @binding(2) var shadow_sampler: sampler_comparison;
@group(1) @binding(3) var blue_noise: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn light_visibility(p: vec3<f32>) -> f32 {
    if vol.march.w < 0.5 || cascades.filtering.w < 0.5 {
        return 1.0;
    }
    let view_dist = -(view.view_from_world * vec4<f32>(p, 1.0)).z;
    let i = cascade_for(cascades, view_dist);
    if i >= u32(cascades.params.x) {
        return 1.0;
    }
    let clip = cascades.light_from_world[i] * vec4<f32>(p, 1.0);
    let uv = vec2<f32>(clip.x * 0.5 + 0.5, 0.5 - clip.y * 0.5);
    if clip.z >= 1.0 || any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) {
        return 1.0;
    }
    return textureSampleCompareLevel(shadow_map, shadow_sampler, uv, i, clip.z);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = frag.xy / vol.march.y;
    let full = min(vec2<i32>(pixel), vec2<i32>(view.viewport.xy) - 1);
    let depth = textureLoad(gbuf_depth, full, 0);
    let dir = ray_from_pixel(view, pixel);
    var t_end = vol.medium.w;
    if depth > 0.0 {
        t_end = min(t_end, length(world_from_pixel(view, pixel, depth) - view.camera_pos.xyz));
    }
    let steps = max(u32(vol.march.x), 1u);
    let dt = t_end / f32(steps);
    var jitter = 0.5;
    if vol.march.z > 0.5 {
        let dims = vec2<i32>(textureDimensions(blue_noise));
        jitter = fract(textureLoad(blue_noise, vec2<i32>(frag.xy) % dims, 0).r + view.near_far.w * 0.61803398875);
    }
    let l = view.light_dir.xyz;
    let phase = hg_phase(vol.medium.z, dot(dir, l));
    let e = view.light_illuminance.rgb * view.camera_pos.w * vol.ambient.w;
    let scale_h = max(vol.medium.y, 0.01);
    var lum = vec3<f32>(0.0);
    var trans = 1.0;
    for (var i = 0u; i < steps; i++) {
        let t = (f32(i) + jitter) * dt;
        let p = view.camera_pos.xyz + dir * t;
        let sigma = vol.medium.x * exp(-max(p.y, 0.0) / scale_h);
        if sigma <= 0.0 {
            continue;
        }
        let s = sigma * (e * light_visibility(p) * phase + vol.ambient.rgb);
        let step_t = exp(-sigma * dt);
        lum += trans * (s - s * step_t) / sigma;
        trans *= step_t;
    }
    return vec4<f32>(finite_rgb(lum), clamp(trans, 0.0, 1.0));
}
