// shadows masked: depth of the alpha-tested casters (alphaMode MASK at its cutoff, BLEND at
// 0.5) from the sun's cascades and the lanterns' cube faces; opaque casters use shadows.wgsl.
// Reads: scene geometry, material base colour. Writes: shadows.map / lanterns.shadow (depth).
#import pavilion::scene::{Object, Material, VertexIn}
#import pavilion::material::vertex_color

struct CascadeView {
    light_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> cascade: CascadeView;
@group(0) @binding(1) var<storage, read> objects: array<Object>;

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
    @location(0) uv: vec2<f32>,
    @location(1) color: vec4<f32>,
    @location(2) @interpolate(flat) has_colors: f32,
};

@vertex
fn vs_main(v: VertexIn, @builtin(instance_index) instance: u32) -> VertexOut {
    let obj = objects[instance];
    var out: VertexOut;
    out.clip = cascade.light_from_world * (obj.world_from_local * vec4<f32>(v.position, 1.0));
    // Casters in front of the near plane still cast: clamp them onto it ("pancaking").
    out.clip.z = max(out.clip.z, 0.0);
    out.uv = v.uv;
    out.color = v.color;
    out.has_colors = obj.flags.x;
    return out;
}

@fragment
fn fs_main(in: VertexOut) {
    let alpha = textureSample(base_color_tex, base_color_sampler, in.uv).a * material.base_color.a * vertex_color(in.has_colors, in.color).a;
    // A blended surface casts where it is more than half opaque.
    let cutoff = select(material.params.w, 0.5, material.params.z > 1.5);
    if alpha < cutoff {
        discard;
    }
}
