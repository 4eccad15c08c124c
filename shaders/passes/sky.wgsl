// sky: the sky behind the scene and the atmosphere in front of it. Where there is no
// geometry: the sky-view LUT (or, at the Reference level, a per-pixel ray march of the same
// model with the light's transmittance integrated directly), the sun and moon discs and the
// stars, all seen through the atmosphere's transmittance. Over geometry: aerial perspective
// from the froxel LUT, blended as hdr * transmittance + in-scattering.
// Reads: gbuffer.depth, sky.transmittance, sky.multiscatter, sky.view, sky.aerial.
// Writes: lighting.hdr (blend One, SrcAlpha). Taps: lighting.hdr.
#import pavilion::view::{View, ray_from_pixel, world_from_pixel}
#import pavilion::math::{finite_rgb, fullscreen_position}
#import pavilion::atmosphere::{Atmosphere, AERIAL_SLICES, sky_view_uv, integrate_scattering,
    atmosphere_origin, lights_of, light_transmittance, aerial_slice}
#import pavilion::sky_model::{sun_disc, moon_disc, stars}

struct SkyParams {
    // x 1 = draw the sun disc, y intensity multiplier, z 1 = draw the moon, w 1 = reference march
    // (what fs_reference does; the pipeline is chosen by it).
    params: vec4<f32>,
    // x reference steps, y 1 = aerial perspective, z 1 = draw the background, w unused.
    more: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> atmosphere: Atmosphere;
@group(0) @binding(2) var<uniform> sky: SkyParams;
@group(1) @binding(0) var gbuf_depth: texture_depth_2d;
@group(1) @binding(1) var transmittance_lut: texture_2d<f32>;
@group(1) @binding(2) var multiscatter_lut: texture_2d<f32>;
@group(1) @binding(3) var sky_view_lut: texture_2d<f32>;
@group(1) @binding(4) var aerial_lut: texture_2d_array<f32>;
@group(1) @binding(5) var clamp_sampler: sampler;
@group(1) @binding(6) var wrap_sampler: sampler;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

// Aerial perspective at a world-space distance along the pixel's ray: two slices blended,
// fading from no atmosphere at the eye into the first slice.
fn aerial(uv: vec2<f32>, distance_m: f32) -> vec4<f32> {
    let s = aerial_slice(distance_m * 0.001) - 1.0;
    if s < 0.0 {
        let first = textureSampleLevel(aerial_lut, clamp_sampler, uv, 0, 0.0);
        let w = clamp(s + 1.0, 0.0, 1.0);
        return mix(vec4<f32>(0.0, 0.0, 0.0, 1.0), first, w);
    }
    let i = min(u32(floor(s)), u32(AERIAL_SLICES) - 1u);
    let j = min(i + 1u, u32(AERIAL_SLICES) - 1u);
    let a = textureSampleLevel(aerial_lut, clamp_sampler, uv, i, 0.0);
    let b = textureSampleLevel(aerial_lut, clamp_sampler, uv, j, 0.0);
    return mix(a, b, clamp(s - floor(s), 0.0, 1.0));
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(frag, false);
}

// The Reference level's pipeline: the same pass with the sky marched per pixel. An entry point
// of its own, so the other levels' pipeline holds none of the march's code.
@fragment
fn fs_reference(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(frag, true);
}

// Aerial perspective over the pixels that hold a surface (the pipeline's depth test picks
// them; the others are the sky's entry points').
@fragment
fn fs_aerial(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let depth = textureLoad(gbuf_depth, vec2<i32>(frag.xy), 0);
    if depth <= 0.0 {
        discard;
    }
    let uv = frag.xy * view.viewport.zw;
    let pos = world_from_pixel(view, frag.xy, depth);
    let ap = aerial(uv, length(pos - view.camera_pos.xyz));
    return vec4<f32>(finite_rgb(ap.rgb), clamp(ap.a, 0.0, 1.0));
}

// The sky where no surface is (the pipeline's depth test picks those pixels).
fn shade(frag: vec4<f32>, reference: bool) -> vec4<f32> {
    if sky.more.z < 0.5 {
        return vec4<f32>(0.0, 0.0, 0.0, 0.0);
    }
    let dir = ray_from_pixel(view, frag.xy);
    let origin = atmosphere_origin(atmosphere, view.camera_pos.xyz);
    let r = length(origin);
    var l: vec3<f32>;
    if reference {
        let lights = lights_of(view.dir_to_sun.xyz, view.sun_top.rgb, view.dir_to_moon.xyz, view.moon_top.rgb);
        let s = integrate_scattering(atmosphere, transmittance_lut, multiscatter_lut, clamp_sampler, origin, dir,
            1e9, u32(sky.more.x), lights, true, true);
        l = s.luminance * sky.params.y * view.camera_pos.w;
    } else {
        l = textureSampleLevel(sky_view_lut, wrap_sampler, sky_view_uv(atmosphere, r, dir), 0.0).rgb;
    }
    // Discs and stars behind the whole atmosphere: dimmed by its transmittance along the ray.
    let t = light_transmittance(atmosphere, transmittance_lut, clamp_sampler, r, dot(origin, dir) / r);
    // Stars only where the brightest (magnitude -1.5) could show against the sky: skips the
    // star search by day.
    let sigma = max(view.sky.y * 0.8, 1e-5);
    let brightest = 2.08e-6 * 3.98 / (6.2832 * sigma * sigma) * view.sky.x * view.camera_pos.w;
    var behind = vec3<f32>(0.8, 1.0, 0.9) * view.sky.w;
    behind += stars(view, dir, brightest > 0.002 * dot(l, vec3<f32>(0.2126, 0.7152, 0.0722)));
    if sky.params.x > 0.5 {
        behind += sun_disc(view, dir);
    }
    if sky.params.z > 0.5 {
        behind += moon_disc(view, dir);
    }
    l += behind * t * view.camera_pos.w;
    return vec4<f32>(finite_rgb(l), 0.0);
}
