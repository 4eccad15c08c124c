// clouds (march): the volumetric and 2D cloud layers along each pixel's ray, up to the scene
// depth, at the level's resolution, jittered per pixel and frame; aerial perspective from the
// sky's froxel LUT at the clouds' weighted distance.
// Reads: gbuffer.depth, sky.transmittance, sky.aerial, clouds.shape/detail/weather.
// Writes: clouds.march (rgb pre-exposed luminance, a transmittance), clouds.data (r optical
// depth, g distance in km, b 1 where the ray stopped at the scene's geometry). Taps: clouds.transmittance, clouds.density.
#import pavilion::view::{View, ray_from_pixel, world_from_pixel}
#import pavilion::math::{finite_rgb, fullscreen_position}
#import pavilion::noise::pixel_jitter
#import pavilion::atmosphere::{Atmosphere, AERIAL_SLICES, aerial_slice}
#import pavilion::clouds::{CloudParams, march_clouds_full}

struct MarchParams {
    // x steps, y light steps, z resolution scale, w 1 = jitter.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> atmosphere: Atmosphere;
@group(0) @binding(2) var<uniform> clouds: CloudParams;
@group(0) @binding(3) var<uniform> march: MarchParams;
@group(1) @binding(0) var gbuf_depth: texture_depth_2d;
@group(1) @binding(1) var transmittance_lut: texture_2d<f32>;
@group(1) @binding(2) var aerial_lut: texture_2d_array<f32>;
@group(1) @binding(3) var clamp_sampler: sampler;
@group(1) @binding(4) var cloud_shape: texture_3d<f32>;
@group(1) @binding(5) var cloud_detail: texture_3d<f32>;
@group(1) @binding(6) var cloud_weather: texture_2d<f32>;
@group(1) @binding(7) var noise_sampler: sampler;
@group(1) @binding(8) var blue_noise: texture_2d<f32>;

struct MarchOut {
    @location(0) color: vec4<f32>,
    @location(1) data: vec4<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> MarchOut {
    let scale = march.params.z;
    let pixel = frag.xy / scale;
    // The scene depth at the full-resolution pixel this sample covers (max depth = nearest).
    let full = vec2<i32>(pixel);
    let depth = textureLoad(gbuf_depth, min(full, vec2<i32>(view.viewport.xy) - 1), 0);
    let dir = ray_from_pixel(view, pixel);
    var t_limit = 1e9;
    if depth > 0.0 {
        t_limit = length(world_from_pixel(view, pixel, depth) - view.camera_pos.xyz);
    }
    var jitter = 0.5;
    if march.params.w > 0.5 {
        let dims = vec2<i32>(textureDimensions(blue_noise));
        let bn = textureLoad(blue_noise, vec2<i32>(frag.xy) % dims, 0).r;
        // Golden-ratio rotation per frame keeps the blue-noise pattern moving over time.
        jitter = fract(bn + view.near_far.w * 0.61803398875);
    }
    let s = march_clouds_full(view, atmosphere, clouds, cloud_shape, cloud_detail, cloud_weather, noise_sampler,
        transmittance_lut, clamp_sampler, view.camera_pos.xyz, dir, t_limit, u32(march.params.x), u32(march.params.y), jitter);
    // Aerial perspective between the eye and the clouds (the LUT ends at 32 km).
    var rgb = s.rgb;
    if s.a < 1.0 {
        let uv = pixel * view.viewport.zw;
        let slice = min(aerial_slice(s.depth * 0.001), AERIAL_SLICES) - 1.0;
        let i = u32(clamp(floor(slice), 0.0, AERIAL_SLICES - 1.0));
        let ap = textureSampleLevel(aerial_lut, clamp_sampler, uv, i, 0.0);
        var air = ap.rgb;
        if view.camera_pos.y < clouds.layer.x {
            // The air under the layer is in its shadow: the direct light reaches it dimmed by the
            // layer's average cover, and the cloud base's own light takes the rest of its place.
            let through = clouds.ambient_bottom.w;
            let base = s.rgb / max(1.0 - s.a, 1e-3);
            air = ap.rgb * through + base * (1.0 - ap.a) * (1.0 - through);
        }
        rgb = rgb * ap.a + air * (1.0 - s.a);
    }
    var out: MarchOut;
    out.color = vec4<f32>(finite_rgb(rgb), clamp(s.a, 0.0, 1.0));
    out.data = vec4<f32>(min(s.tau, 60000.0), min(s.depth * 0.001, 60000.0), select(0.0, 1.0, depth > 0.0), 1.0);
    return out;
}
