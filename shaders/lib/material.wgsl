// A glTF metallic-roughness material evaluated at a surface point: what the G-buffer stores
// and what the transparent pass shades. Bindings (group 1 of both): the Material uniform, the
// base colour, normal, metallic-roughness, occlusion and emissive textures, then a sampler
// for each. Rust side: src/render/scene_gpu.rs.
#define_import_path pavilion::material

#import pavilion::scene::Material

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

// Whether a fragment of this material is cut away: MASK below its cutoff.
fn alpha_cut(material: Material, alpha: f32) -> bool {
    return material.params.z > 0.5 && material.params.z < 1.5 && alpha < material.params.w;
}

// flags: x normal maps, y roughness/metalness maps, z occlusion maps (1/0 each).
fn sample_material(material: Material, flags: vec4<f32>,
                   base_tex: texture_2d<f32>, normal_tex: texture_2d<f32>, mr_tex: texture_2d<f32>,
                   occ_tex: texture_2d<f32>, em_tex: texture_2d<f32>,
                   base_s: sampler, normal_s: sampler, mr_s: sampler, occ_s: sampler, em_s: sampler,
                   uv: vec2<f32>, normal: vec3<f32>, tangent: vec4<f32>, front: bool, color: vec4<f32>) -> MaterialSample {
    let base = textureSample(base_tex, base_s, uv);
    let mr = textureSample(mr_tex, mr_s, uv);
    let occ = textureSample(occ_tex, occ_s, uv).r;
    let nt = textureSample(normal_tex, normal_s, uv).xyz * 2.0 - 1.0;
    let em = textureSample(em_tex, em_s, uv).rgb;

    // Double-sided: a back face shades with the flipped normal.
    let side = select(-1.0, 1.0, front);
    var n = normalize(normal) * side;
    let t_raw = tangent.xyz - n * dot(n, tangent.xyz);
    let use_normal_map = flags.x > 0.5 && dot(t_raw, t_raw) > 1e-10;
    if use_normal_map {
        let t = normalize(t_raw);
        let b = cross(n, t) * tangent.w * side;
        let scale = material.params.y;
        let ts = normalize(vec3<f32>(nt.xy * scale, max(nt.z, 1e-3)));
        n = normalize(t * ts.x + b * ts.y + n * ts.z);
    }

    var roughness = material.emissive_roughness.w;
    var metalness = material.params.x;
    if flags.y > 0.5 {
        roughness *= mr.g;
        metalness *= mr.b;
    }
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
