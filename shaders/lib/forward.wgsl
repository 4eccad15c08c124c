// Forward shading of a scene surface by every light of the frame, as the lighting pass shades
// the G-buffer: the directional light through the sun's cascades, the image-based light with
// the material's own occlusion, the lanterns' and the glTF files' point and spot lights through
// their cube shadows, and emission. Its bindings are groups 0 and 2 of the forward pipelines
// (the transparent pass and the planar reflection; transparent::PIPELINE in
// src/render/passes/transparent.rs); the material is group 1 (pavilion::material).
#define_import_path pavilion::forward

#import pavilion::view::View
#import pavilion::gbuffer::GBufferOptions
#import pavilion::material::MaterialSample
#import pavilion::brdf::{Surface, brdf_cos, f0_of, with_wet}
#import pavilion::shadow::{Cascades, shadow_visibility, shadow_visibility_filtered}
#import pavilion::lighting::LightingParams
#import pavilion::lanterns::{Lanterns, lantern_shadow, lantern_shadow_layer, point_falloff, spot_cone}
#import pavilion::math::{unspecialised_bool, unspecialised_u32}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> options: GBufferOptions;
@group(0) @binding(2) var<uniform> lighting: LightingParams;
@group(0) @binding(3) var<uniform> cascades: Cascades;
@group(0) @binding(4) var<uniform> lanterns: Lanterns;

@group(2) @binding(0) var shadow_map: texture_depth_2d_array;
@group(2) @binding(1) var shadow_sampler: sampler_comparison;
@group(2) @binding(2) var shadow_moments: texture_2d_array<f32>;
@group(2) @binding(3) var lantern_map: texture_depth_2d_array;
@group(2) @binding(4) var env_irradiance: texture_cube<f32>;
@group(2) @binding(5) var env_specular: texture_cube<f32>;
@group(2) @binding(6) var brdf_lut: texture_2d<f32>;
@group(2) @binding(7) var env_sampler: sampler;

// The light leaving the surface point `pos` with material `m` towards the view's camera
// (pre-exposed, as the lighting pass writes it). `variance` (a constant at each entry point)
// filters the sun's shadow by the moments (VSM / EVSM) instead of PCF: the pipelines without it
// hold none of that code for the driver to compile.
fn shade_forward(m: MaterialSample, pos: vec3<f32>, variance: bool) -> vec3<f32> {
    let n = m.n;
    let v = normalize(view.camera_pos.xyz - pos);
    let s = with_wet(Surface(m.base.rgb, m.roughness, m.metalness), pos.y, lighting.snow.y);
    let exposure = view.camera_pos.w;
    var color = vec3<f32>(0.0);

    // The directional light, through the sun's cascades.
    let l = view.light_dir.xyz;
    let n_dot_l = dot(n, l);
    let e = view.light_illuminance.rgb;
    // Conditions on the uniforms alone are read with a per-fragment value: lavapipe would
    // compile the shader again for every material drawn (lib/math.wgsl, "Branches on uniforms").
    if (n_dot_l > 0.0) & (max(max(e.r, e.g), e.b) > 0.0) {
        var vis = 1.0;
        if unspecialised_bool(lighting.params.z > 0.5, n_dot_l) {
            let view_dist = -(view.view_from_world * vec4<f32>(pos, 1.0)).z;
            if variance {
                vis = shadow_visibility_filtered(cascades, shadow_map, shadow_sampler, shadow_moments, pos, n, n_dot_l, view_dist);
            } else {
                vis = shadow_visibility(cascades, shadow_map, shadow_sampler, pos, n, n_dot_l, view_dist);
            }
        }
        color += brdf_cos(s, n, v, l) * e * vis * exposure;
    }

    // Image-based light (pre-exposed maps), with the material's own occlusion.
    let n_dot_v = max(dot(n, v), 1e-4);
    let env = textureSampleLevel(brdf_lut, env_sampler, vec2<f32>(n_dot_v, s.roughness), 0.0).rg;
    let spec_weight = f0_of(s) * env.x + env.y;
    let irradiance = textureSampleLevel(env_irradiance, env_sampler, n, 0.0).rgb;
    let diffuse = (1.0 - s.metalness) * s.base_color * irradiance * (vec3<f32>(1.0) - spec_weight);
    let mip = s.roughness * max(lighting.params.w - 1.0, 0.0);
    let reflected = textureSampleLevel(env_specular, env_sampler, reflect(-v, n), mip).rgb;
    color += (diffuse * lighting.params.x + reflected * spec_weight * lighting.params.y) * m.ao;

    // The lanterns and the files' point and spot lights, through their cube shadows.
    for (var i = 0u; i < unspecialised_u32(u32(lanterns.params.x), n_dot_l); i++) {
        let to_light = lanterns.lights[i].xyz - pos;
        let dist = length(to_light);
        let li = to_light / max(dist, 1e-4);
        let falloff = point_falloff(dist, lanterns.lights[i].w, lanterns.colors[i].w) * spot_cone(lanterns.cones[i], lanterns.spots[i].xyz, -li);
        if dot(n, li) > 0.0 && falloff > 0.0 {
            var vis = 1.0;
            if lanterns.cones[i].z > 0.5 {
                let at = lantern_shadow_layer(lanterns.lights[i].xyz, i, lanterns.params.w, pos, n);
                vis = lantern_shadow(lanterns.faces[u32(at.w)], lantern_map, shadow_sampler, at, lanterns.params.z, lanterns.params.w);
            }
            color += brdf_cos(s, n, v, li) * lanterns.colors[i].rgb * falloff * vis * exposure;
        }
    }
    return color + m.emissive * exposure;
}
