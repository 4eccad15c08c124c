// gbuffer: rasterise the scene's materials into the G-buffer (layout in lib/gbuffer.wgsl).
// Reads: scene geometry, material textures. Writes: gbuffer.*. Taps: gbuffer.albedo,
// gbuffer.normal, gbuffer.roughness, gbuffer.metalness, gbuffer.ao, gbuffer.emissive, gbuffer.depth.
#import pavilion::view::View
#import pavilion::scene::{Object, Material, VertexIn}
#import pavilion::gbuffer::{GBufferOut, GBufferOptions}
#import pavilion::material::{sample_material, vertex_color, alpha_cut}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> objects: array<Object>;
@group(0) @binding(2) var<uniform> options: GBufferOptions;

@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_color_tex: texture_2d<f32>;
@group(1) @binding(2) var normal_tex: texture_2d<f32>;
@group(1) @binding(3) var metallic_roughness_tex: texture_2d<f32>;
@group(1) @binding(4) var occlusion_tex: texture_2d<f32>;
@group(1) @binding(5) var emissive_tex: texture_2d<f32>;
@group(1) @binding(6) var base_color_sampler: sampler;
@group(1) @binding(7) var normal_sampler: sampler;
@group(1) @binding(8) var metallic_roughness_sampler: sampler;
@group(1) @binding(9) var occlusion_sampler: sampler;
@group(1) @binding(10) var emissive_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) color: vec4<f32>,
    @location(5) @interpolate(flat) has_colors: f32,
};

@vertex
fn vs_main(v: VertexIn, @builtin(instance_index) instance: u32) -> VertexOut {
    let obj = objects[instance];
    let world = obj.world_from_local * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = view.clip_from_world * world;
    out.world_pos = world.xyz;
    out.normal = (obj.normal_from_local * vec4<f32>(v.normal, 0.0)).xyz;
    out.tangent = vec4<f32>((obj.world_from_local * vec4<f32>(v.tangent.xyz, 0.0)).xyz, v.tangent.w);
    out.uv = v.uv;
    out.color = v.color;
    out.has_colors = obj.flags.x;
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let m = sample_material(material, options.flags, base_color_tex, normal_tex, metallic_roughness_tex, occlusion_tex, emissive_tex,
                            base_color_sampler, normal_sampler, metallic_roughness_sampler, occlusion_sampler, emissive_sampler,
                            in.uv, in.normal, in.tangent, front, vertex_color(in.has_colors, in.color));
    if alpha_cut(material, m.base.a) {
        discard;
    }
    var out: GBufferOut;
    out.albedo = vec4<f32>(m.base.rgb, m.ao);
    out.normal = vec4<f32>(m.n, 1.0);
    out.material = vec4<f32>(m.roughness, m.metalness, m.mapped, 1.0);
    out.emissive = vec4<f32>(m.emissive, 1.0);
    return out;
}
