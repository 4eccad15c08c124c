// shadows masked: depth of the alpha-tested casters (alphaMode MASK at its cutoff, BLEND at
// 0.5) from the sun's cascades and the lanterns' cube faces; opaque casters use shadows.wgsl.
// Reads: scene geometry, material base colour. Writes: shadows.map / lanterns.shadow (depth).
#import pavilion::scene::{OrientationIn, PlacementIn, VertexIn, object_of}
#import pavilion::scene::Material
#import pavilion::material::{SurfaceVertex, surface_vertex, vertex_color}

struct CascadeView {
    light_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> cascade: CascadeView;
// The material's bind group as the G-buffer binds it (lib/material.wgsl); only the base colour
// is read, but the layout is the whole group's.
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

@vertex
fn vs_main(v: VertexIn, p: PlacementIn, o: OrientationIn) -> SurfaceVertex {
    var out = surface_vertex(v, object_of(p, o), cascade.light_from_world);
    // Casters in front of the near plane still cast: clamp them onto it ("pancaking").
    out.clip.z = max(out.clip.z, 0.0);
    return out;
}

@fragment
fn fs_main(in: SurfaceVertex) {
    let alpha = textureSample(base_color_tex, base_color_sampler, in.uv).a * material.base_color.a * vertex_color(in.has_colors, in.color).a;
    // A blended surface casts where it is more than half opaque.
    let cutoff = select(material.params.w, 0.5, material.params.z > 1.5);
    if alpha < cutoff {
        discard;
    }
}
