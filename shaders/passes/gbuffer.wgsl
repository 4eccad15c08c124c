// gbuffer: rasterise the scene's materials into the G-buffer (layout in lib/gbuffer.wgsl).
// Reads: scene geometry, material textures. Writes: gbuffer.*. Taps: gbuffer.albedo,
// gbuffer.normal, gbuffer.roughness, gbuffer.metalness, gbuffer.ao, gbuffer.emissive, gbuffer.depth.
#import pavilion::view::View
#import pavilion::scene::{Object, Material, VertexIn}
#import pavilion::gbuffer::GBufferOut

struct GBufferOptions {
    // x 1 = use normal maps, y 1 = use roughness/metalness maps, z 1 = use occlusion maps, w unused.
    flags: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<storage, read> objects: array<Object>;
@group(0) @binding(2) var<uniform> options: GBufferOptions;

@group(1) @binding(0) var<uniform> material: Material;
@group(1) @binding(1) var base_color_tex: texture_2d<f32>;
@group(1) @binding(2) var normal_tex: texture_2d<f32>;
@group(1) @binding(3) var metallic_roughness_tex: texture_2d<f32>;
@group(1) @binding(4) var occlusion_tex: texture_2d<f32>;
@group(1) @binding(5) var material_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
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
    return out;
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let base = textureSample(base_color_tex, material_sampler, in.uv);
    let mr = textureSample(metallic_roughness_tex, material_sampler, in.uv);
    let occ = textureSample(occlusion_tex, material_sampler, in.uv).r;
    let nt = textureSample(normal_tex, material_sampler, in.uv).xyz * 2.0 - 1.0;

    // Double-sided: a back face shades with the flipped normal.
    let side = select(-1.0, 1.0, front);
    var n = normalize(in.normal) * side;
    let t_raw = in.tangent.xyz - n * dot(n, in.tangent.xyz);
    let use_normal_map = options.flags.x > 0.5 && dot(t_raw, t_raw) > 1e-10;
    if use_normal_map {
        let t = normalize(t_raw);
        let b = cross(n, t) * in.tangent.w * side;
        let scale = material.params.y;
        let ts = normalize(vec3<f32>(nt.xy * scale, max(nt.z, 1e-3)));
        n = normalize(t * ts.x + b * ts.y + n * ts.z);
    }

    var roughness = material.emissive_roughness.w;
    var metalness = material.params.x;
    if options.flags.y > 0.5 {
        roughness *= mr.g;
        metalness *= mr.b;
    }
    let ao = select(1.0, occ, options.flags.z > 0.5);

    var out: GBufferOut;
    out.albedo = vec4<f32>(base.rgb * material.base_color.rgb, ao);
    out.normal = vec4<f32>(n, 1.0);
    out.material = vec4<f32>(clamp(roughness, 0.0, 1.0), clamp(metalness, 0.0, 1.0), select(0.0, 1.0, use_normal_map), 1.0);
    out.emissive = vec4<f32>(material.emissive_roughness.rgb, 1.0);
    return out;
}
