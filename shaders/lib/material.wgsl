// A glTF metallic-roughness material evaluated at a surface point: what the G-buffer stores,
// and what the transparent pass shades (the masked shadow casters use its vertex). Its
// bindings are group 1 of those pipelines: the Material uniform, the base colour, normal,
// metallic-roughness, occlusion and emissive textures, then a sampler for each
// (MATERIAL_GROUP in src/render/passes/gbuffer.rs; values from src/render/scene_gpu.rs).
#define_import_path pavilion::material

#import pavilion::scene::{Object, Material, VertexIn}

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

// A scene vertex as the material passes interpolate it.
struct SurfaceVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) tangent: vec4<f32>,
    @location(3) uv: vec2<f32>,
    @location(4) color: vec4<f32>,
    @location(5) @interpolate(flat) has_colors: f32,
};

// A scene vertex placed by its object and projected by `clip_from_world`.
fn surface_vertex(v: VertexIn, obj: Object, clip_from_world: mat4x4<f32>) -> SurfaceVertex {
    let world = obj.world_from_local * vec4<f32>(v.position, 1.0);
    var out: SurfaceVertex;
    out.clip = clip_from_world * world;
    out.world_pos = world.xyz;
    out.normal = (obj.normal_from_local * vec4<f32>(v.normal, 0.0)).xyz;
    out.tangent = vec4<f32>((obj.world_from_local * vec4<f32>(v.tangent.xyz, 0.0)).xyz, v.tangent.w);
    out.uv = v.uv;
    out.color = v.color;
    out.has_colors = obj.flags.x;
    return out;
}

struct MaterialSample {
    // Linear albedo and alpha (texture × factor × vertex colour).
    base: vec4<f32>,
    // Shading normal (normal map applied, facing the viewer's side).
    n: vec3<f32>,
    roughness: f32,
    metalness: f32,
    // Material ambient occlusion (1 without a map).
    ao: f32,
    emissive: vec3<f32>,
    // 1 where the normal map was applied.
    mapped: f32,
};

// The vertex colour, or white where the mesh has none (so an uncoloured mesh multiplies by
// exactly 1, not by an interpolated 1).
fn vertex_color(has_colors: f32, color: vec4<f32>) -> vec4<f32> {
    return select(vec4<f32>(1.0), color, has_colors > 0.5);
}

// Whether a fragment of this material is cut away: MASK below its cutoff. One condition with
// `&`, not `&&`: a branch on the material's uniforms alone would make lavapipe compile the
// shader again for every material drawn (lib/math.wgsl, "Branches on uniforms").
fn alpha_cut(alpha: f32) -> bool {
    return (material.params.z > 0.5) & (material.params.z < 1.5) & (alpha < material.params.w);
}

// What a material is evaluated from: the interpolated attributes it reads, the vertex colour
// resolved (white where the mesh has none).
struct MaterialInput {
    normal: vec3<f32>,
    tangent: vec4<f32>,
    uv: vec2<f32>,
    color: vec4<f32>,
};

fn material_input(in: SurfaceVertex) -> MaterialInput {
    return MaterialInput(in.normal, in.tangent, in.uv, vertex_color(in.has_colors, in.color));
}

// flags: x normal maps, y roughness/metalness maps, z occlusion maps (1/0 each).
fn sample_material(flags: vec4<f32>, in: SurfaceVertex, front: bool) -> MaterialSample {
    return sample_material_of(flags, material_input(in), front, false);
}

// `sample_material` for a material whose occlusion is the red of its metallic-roughness
// texture (glTF's packed ORM: the same texture and sampler) and which has no emissive texture
// (its factor times white): two samples fewer, the same values.
fn sample_material_packed(flags: vec4<f32>, in: SurfaceVertex, front: bool) -> MaterialSample {
    return sample_material_of(flags, material_input(in), front, true);
}

// A constant `packed` at each call: a driver that inlines the call drops the samples it skips.
fn sample_material_of(flags: vec4<f32>, in: MaterialInput, front: bool, packed: bool) -> MaterialSample {
    let uv = in.uv;
    let color = in.color;
    let base = textureSample(base_color_tex, base_color_sampler, uv);
    let mr = textureSample(metallic_roughness_tex, metallic_roughness_sampler, uv);
    var occ = mr.r;
    var em = vec3<f32>(1.0);
    if !packed {
        occ = textureSample(occlusion_tex, occlusion_sampler, uv).r;
        em = textureSample(emissive_tex, emissive_sampler, uv).rgb;
    }
    let nt = textureSample(normal_tex, normal_sampler, uv).xyz * 2.0 - 1.0;

    // Double-sided: a back face shades with the flipped normal.
    let side = select(-1.0, 1.0, front);
    var n = normalize(in.normal) * side;
    let t_raw = in.tangent.xyz - n * dot(n, in.tangent.xyz);
    let use_normal_map = (flags.x > 0.5) & (dot(t_raw, t_raw) > 1e-10);
    if use_normal_map {
        let t = normalize(t_raw);
        let b = cross(n, t) * in.tangent.w * side;
        let scale = material.params.y;
        let ts = normalize(vec3<f32>(nt.xy * scale, max(nt.z, 1e-3)));
        n = normalize(t * ts.x + b * ts.y + n * ts.z);
    }

    // Selected, not branched on: the flag is a uniform (see alpha_cut).
    let maps = select(vec2<f32>(1.0), mr.gb, flags.y > 0.5);
    let roughness = material.emissive_roughness.w * maps.x;
    let metalness = material.params.x * maps.y;
    var out: MaterialSample;
    out.base = vec4<f32>(base.rgb * material.base_color.rgb * color.rgb, base.a * material.base_color.a * color.a);
    out.n = n;
    out.roughness = clamp(roughness, 0.0, 1.0);
    out.metalness = clamp(metalness, 0.0, 1.0);
    out.ao = select(1.0, occ, flags.z > 0.5);
    out.emissive = material.emissive_roughness.rgb * em;
    out.mapped = select(0.0, 1.0, use_normal_map);
    return out;
}
