// lighting: deferred shading of the G-buffer: the sun through the cascaded shadow map with the
// Cook-Torrance BRDF, plus ambient light from the analytic sky.
// Reads: gbuffer.*, shadows.map. Writes: lighting.hdr (pre-exposed). Taps: lighting.hdr.
#import pavilion::view::{View, world_from_pixel}
#import pavilion::math::{PI, finite_rgb, fullscreen_position}
#import pavilion::brdf::{Surface, brdf_cos, f0_of, env_brdf_approx}
#import pavilion::shadow::{Cascades, shadow_visibility}
#import pavilion::sky_model::{sky_gradient}

struct LightingParams {
    // x ambient intensity, y specular ambient intensity, z shadows on (1/0), w unused.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> cascades: Cascades;
@group(0) @binding(2) var<uniform> lighting: LightingParams;

@group(1) @binding(0) var gbuf_albedo: texture_2d<f32>;
@group(1) @binding(1) var gbuf_normal: texture_2d<f32>;
@group(1) @binding(2) var gbuf_material: texture_2d<f32>;
@group(1) @binding(3) var gbuf_emissive: texture_2d<f32>;
@group(1) @binding(4) var gbuf_depth: texture_depth_2d;
@group(1) @binding(5) var shadow_map: texture_depth_2d_array;
@group(1) @binding(6) var shadow_sampler: sampler_comparison;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

// Irradiance from the sky hemisphere and the ground for a normal, from the gradient sky.
fn ambient_irradiance(n: vec3<f32>) -> vec3<f32> {
    let sky_avg = mix(view.sky_horizon.rgb, view.sky_zenith.rgb, 0.6);
    let t = clamp(n.y * 0.5 + 0.5, 0.0, 1.0);
    return PI * mix(view.ground_radiance.rgb, sky_avg, t);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let depth = textureLoad(gbuf_depth, pixel, 0);
    if depth <= 0.0 {
        discard;
    }
    let albedo = textureLoad(gbuf_albedo, pixel, 0);
    let n = normalize(textureLoad(gbuf_normal, pixel, 0).xyz);
    let mat = textureLoad(gbuf_material, pixel, 0);
    let emissive = textureLoad(gbuf_emissive, pixel, 0).rgb;

    let pos = world_from_pixel(view, frag.xy, depth);
    let to_cam = view.camera_pos.xyz - pos;
    let v = normalize(to_cam);
    let view_dist = -(view.view_from_world * vec4<f32>(pos, 1.0)).z;
    let s = Surface(albedo.rgb, mat.r, mat.g);
    let l = view.dir_to_sun.xyz;
    let n_dot_l = dot(n, l);

    var color = vec3<f32>(0.0);
    if n_dot_l > 0.0 && max(max(view.sun_illuminance.r, view.sun_illuminance.g), view.sun_illuminance.b) > 0.0 {
        var vis = 1.0;
        if lighting.params.z > 0.5 {
            vis = shadow_visibility(cascades, shadow_map, shadow_sampler, pos, n, n_dot_l, view_dist);
        }
        color += brdf_cos(s, n, v, l) * view.sun_illuminance.rgb * vis;
    }

    // Ambient: Lambert over the sky irradiance, and the sky seen in the reflection direction
    // through the split-sum environment BRDF; both attenuated by material AO.
    let ao = albedo.a;
    let n_dot_v = max(dot(n, v), 1e-4);
    let f0 = f0_of(s);
    let env = env_brdf_approx(n_dot_v, s.roughness);
    let spec_weight = f0 * env.x + env.y;
    let diffuse = (1.0 - s.metalness) * s.base_color / PI * ambient_irradiance(n) * (vec3<f32>(1.0) - spec_weight);
    let r = reflect(-v, n);
    let sky_r = mix(sky_gradient(view, r), ambient_irradiance(r) / PI, s.roughness * s.roughness);
    color += (diffuse * lighting.params.x + sky_r * spec_weight * lighting.params.y) * ao;
    color += emissive;
    return vec4<f32>(finite_rgb(color * view.camera_pos.w), 1.0);
}
