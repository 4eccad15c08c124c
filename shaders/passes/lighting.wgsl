// lighting: deferred shading of the G-buffer: the directional light (the sun, or the moon at
// night) through the cascaded shadow map with the Cook-Torrance BRDF, plus image-based light
// from the environment: irradiance for the diffuse part, the roughness-prefiltered specular
// map times the split-sum BRDF table for reflections.
// The clouds' shadow comes from their weather map where the light's ray meets the layer.
// Reads: gbuffer.*, ssao.blurred, shadows.map, environment.irradiance/specular, lighting.brdf_lut, clouds.weather.
// Writes: lighting.hdr (pre-exposed). Taps: lighting.hdr.
#import pavilion::view::{View, world_from_pixel}
#import pavilion::math::{PI, finite_rgb, fullscreen_position}
#import pavilion::brdf::{Surface, brdf_cos, f0_of, with_snow, with_wet}
#import pavilion::shadow::{Cascades, shadow_visibility, shadow_visibility_filtered}
#import pavilion::clouds::{CloudParams, cloud_shadow}
#import pavilion::lighting::LightingParams

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> cascades: Cascades;
@group(0) @binding(2) var<uniform> lighting: LightingParams;
@group(0) @binding(3) var<uniform> clouds: CloudParams;

@group(1) @binding(0) var gbuf_albedo: texture_2d<f32>;
@group(1) @binding(1) var gbuf_normal: texture_2d<f32>;
@group(1) @binding(2) var gbuf_material: texture_2d<f32>;
@group(1) @binding(3) var gbuf_emissive: texture_2d<f32>;
@group(1) @binding(4) var gbuf_depth: texture_depth_2d;
@group(1) @binding(5) var shadow_map: texture_depth_2d_array;
@group(1) @binding(6) var shadow_sampler: sampler_comparison;
// Blurred shadow moments (VSM / EVSM filters only; a placeholder otherwise).
@group(1) @binding(7) var shadow_moments: texture_2d_array<f32>;
@group(2) @binding(0) var env_irradiance: texture_cube<f32>;
@group(2) @binding(1) var env_specular: texture_cube<f32>;
@group(2) @binding(2) var brdf_lut: texture_2d<f32>;
@group(2) @binding(3) var env_sampler: sampler;
@group(2) @binding(4) var cloud_weather: texture_2d<f32>;
@group(2) @binding(5) var weather_sampler: sampler;
// Ambient occlusion from the ssao pass (1 everywhere when it is off).
@group(2) @binding(6) var ssao_visibility: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(frag, false);
}

// The variance filters' pipeline (passes.shadows.filter Vsm or Evsm): the same pass reading
// the blurred moments. An entry point of its own, so the PCF pipeline holds none of their code
// (on a driver that compiles on first use, about half of this shader's compile time).
@fragment
fn fs_variance(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    return shade(frag, true);
}

fn shade(frag: vec4<f32>, variance: bool) -> vec4<f32> {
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
    let s = with_wet(with_snow(Surface(albedo.rgb, mat.r, mat.g), n, pos.y, lighting.snow.x), pos.y, lighting.snow.y);
    let l = view.light_dir.xyz;
    let n_dot_l = dot(n, l);

    var color = vec3<f32>(0.0);
    let e = view.light_illuminance.rgb;
    if n_dot_l > 0.0 && max(max(e.r, e.g), e.b) > 0.0 {
        var vis = 1.0;
        if lighting.params.z > 0.5 {
            if variance {
                vis = shadow_visibility_filtered(cascades, shadow_map, shadow_sampler, shadow_moments, pos, n, n_dot_l, view_dist);
            } else {
                vis = shadow_visibility(cascades, shadow_map, shadow_sampler, pos, n, n_dot_l, view_dist);
            }
        }
        vis *= cloud_shadow(clouds, cloud_weather, weather_sampler, pos, l);
        color += brdf_cos(s, n, v, l) * e * vis * view.camera_pos.w;
    }

    // Image-based light (the maps are pre-exposed already), attenuated by material AO and SSAO.
    // (A 1x1 white texture stands in when the ssao pass is off.)
    let ao_size = vec2<i32>(textureDimensions(ssao_visibility));
    let ao = albedo.a * textureLoad(ssao_visibility, min(pixel, ao_size - 1), 0).r;
    let n_dot_v = max(dot(n, v), 1e-4);
    let f0 = f0_of(s);
    let env = textureSampleLevel(brdf_lut, env_sampler, vec2<f32>(n_dot_v, s.roughness), 0.0).rg;
    let spec_weight = f0 * env.x + env.y;
    let irradiance = textureSampleLevel(env_irradiance, env_sampler, n, 0.0).rgb;
    let diffuse = (1.0 - s.metalness) * s.base_color * irradiance * (vec3<f32>(1.0) - spec_weight);
    let r = reflect(-v, n);
    let mip = s.roughness * max(lighting.params.w - 1.0, 0.0);
    let reflected = textureSampleLevel(env_specular, env_sampler, r, mip).rgb;
    color += (diffuse * lighting.params.x + reflected * spec_weight * lighting.params.y) * ao;
    color += emissive * view.camera_pos.w;
    return vec4<f32>(finite_rgb(color), 1.0);
}
