// shadows masked: depth of the alpha-tested casters (alphaMode MASK at its cutoff, BLEND at
// 0.5) from the sun's cascades and the lanterns' cube faces; opaque casters use shadows.wgsl.
// Reads: scene geometry, material base colour. Writes: shadows.map / lanterns.shadow (depth).
#import pavilion::scene::{OrientationIn, PlacementIn, VertexIn, object_of}
#import pavilion::scene::Material
#import pavilion::material::{surface_vertex, vertex_color}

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

// Only what the cut reads: each interpolated attribute costs a rasteriser's setup of every
// triangle (4 floats against the material library's SurfaceVertex's 17).
struct MaskedVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    @location(1) alpha: f32,
    @location(2) @interpolate(flat) has_colors: f32,
};

@vertex
fn vs_main(v: VertexIn, p: PlacementIn, o: OrientationIn) -> MaskedVertex {
    let s = surface_vertex(v, object_of(p, o), cascade.light_from_world);
    // Casters in front of the near plane still cast: clamp them onto it ("pancaking").
    let clip = vec4<f32>(s.clip.xy, max(s.clip.z, 0.0), s.clip.w);
    return MaskedVertex(clip, s.uv, s.color.a, s.has_colors);
}

@fragment
fn fs_main(in: MaskedVertex) {
    let vertex_alpha = vertex_color(in.has_colors, vec4<f32>(1.0, 1.0, 1.0, in.alpha)).a;
    let alpha = textureSample(base_color_tex, base_color_sampler, in.uv).a * material.base_color.a * vertex_alpha;
    // A blended surface casts where it is more than half opaque.
    let cutoff = select(material.params.w, 0.5, material.params.z > 1.5);
    if alpha < cutoff {
        discard;
    }
}
