// lanterns light: the point and spot lights added to the lit G-buffer — the windowed
// inverse-square falloff (and a spot's cone) through each light's cube shadow, with the same
// BRDF (and settled snow) as the lighting pass. Drawn only while a light burns (the lanterns at
// dusk and night, a glTF file's lights always), so by day in a scene without them it costs nothing.
// Reads: gbuffer.*, lanterns.shadow. Writes: lighting.hdr (added).
#import pavilion::view::{View, world_from_pixel}
#import pavilion::math::{finite_rgb, fullscreen_position}
#import pavilion::brdf::{Surface, brdf_cos, with_snow, with_wet}
#import pavilion::lanterns::{Lanterns, lantern_shadow, lantern_shadow_layer, point_falloff, spot_cone}
#import pavilion::lighting::LightingParams

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> lanterns: Lanterns;
@group(0) @binding(2) var<uniform> lighting: LightingParams;
@group(1) @binding(0) var gbuf_albedo: texture_2d<f32>;
@group(1) @binding(1) var gbuf_normal: texture_2d<f32>;
@group(1) @binding(2) var gbuf_material: texture_2d<f32>;
@group(1) @binding(3) var gbuf_depth: texture_depth_2d;
@group(1) @binding(4) var lantern_map: texture_depth_2d_array;
@group(1) @binding(5) var shadow_sampler: sampler_comparison;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let depth = textureLoad(gbuf_depth, pixel, 0);
    if depth <= 0.0 {
        discard;
    }
    let n = normalize(textureLoad(gbuf_normal, pixel, 0).xyz);
    let mat = textureLoad(gbuf_material, pixel, 0);
    let pos = world_from_pixel(view, frag.xy, depth);
    let v = normalize(view.camera_pos.xyz - pos);
    let s = with_wet(with_snow(Surface(textureLoad(gbuf_albedo, pixel, 0).rgb, mat.r, mat.g), n, pos.y, lighting.snow.x), pos.y, lighting.snow.y);
    var color = vec3<f32>(0.0);
    for (var i = 0u; i < u32(lanterns.params.x); i++) {
        let to_light = lanterns.lights[i].xyz - pos;
        let dist = length(to_light);
        let l = to_light / max(dist, 1e-4);
        let falloff = point_falloff(dist, lanterns.lights[i].w, lanterns.colors[i].w) * spot_cone(lanterns.cones[i], lanterns.spots[i].xyz, -l);
        if dot(n, l) > 0.0 && falloff > 0.0 {
            var vis = 1.0;
            if lanterns.cones[i].z > 0.5 {
                let at = lantern_shadow_layer(lanterns.lights[i].xyz, i, lanterns.params.w, pos, n);
                vis = lantern_shadow(lanterns.faces[u32(at.w)], lantern_map, shadow_sampler, at, lanterns.params.z, lanterns.params.w);
            }
            color += brdf_cos(s, n, v, l) * lanterns.colors[i].rgb * falloff * vis * view.camera_pos.w;
        }
    }
    return vec4<f32>(finite_rgb(color), 1.0);
}
