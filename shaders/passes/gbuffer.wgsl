// gbuffer: rasterise the scene's materials into the G-buffer (layout in lib/gbuffer.wgsl).
// Reads: scene geometry, material textures. Writes: gbuffer.*. Taps: gbuffer.albedo,
// gbuffer.normal, gbuffer.roughness, gbuffer.metalness, gbuffer.ao, gbuffer.emissive, gbuffer.depth.
#import pavilion::view::View
#import pavilion::scene::{OrientationIn, PlacementIn, VertexIn, object_of}
#import pavilion::gbuffer::{GBufferOut, GBufferOptions}
#import pavilion::material::{MaterialInput, MaterialSample, surface_vertex, sample_material_of, alpha_cut}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> options: GBufferOptions;

// The G-buffer's vertex: only what the materials read. Each interpolated attribute costs a
// rasteriser's setup of every triangle and interpolation at every pixel (on lavapipe these 9
// floats, against the 17 of lib/material.wgsl's SurfaceVertex, take about 30 % off the pass),
// so the world position is left out, and the vertex colour is only in the meshes' that have one.
struct GBufferVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) tangent: vec4<f32>,
    @location(2) uv: vec2<f32>,
};

// The same for the meshes with vertex colours (COLOR_0), their own pipelines.
struct ColoredVertex {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) tangent: vec4<f32>,
    @location(2) uv: vec2<f32>,
    @location(3) color: vec4<f32>,
};

@vertex
fn vs_main(v: VertexIn, p: PlacementIn, o: OrientationIn) -> GBufferVertex {
    let s = surface_vertex(v, object_of(p, o), view.clip_from_world);
    return GBufferVertex(s.clip, s.normal, s.tangent, s.uv);
}

@vertex
fn vs_colored(v: VertexIn, p: PlacementIn, o: OrientationIn) -> ColoredVertex {
    let s = surface_vertex(v, object_of(p, o), view.clip_from_world);
    return ColoredVertex(s.clip, s.normal, s.tangent, s.uv, s.color);
}

@fragment
fn fs_main(in: GBufferVertex, @builtin(front_facing) front: bool) -> GBufferOut {
    return gbuffer_out(sample_material_of(options.flags, plain(in), front, false));
}

// The materials with a packed occlusion-roughness-metalness texture and no emissive texture
// (most glTF materials): their own pipeline, sampling three textures rather than five.
@fragment
fn fs_packed(in: GBufferVertex, @builtin(front_facing) front: bool) -> GBufferOut {
    return gbuffer_out(sample_material_of(options.flags, plain(in), front, true));
}

@fragment
fn fs_colored(in: ColoredVertex, @builtin(front_facing) front: bool) -> GBufferOut {
    return gbuffer_out(sample_material_of(options.flags, colored(in), front, false));
}

@fragment
fn fs_packed_colored(in: ColoredVertex, @builtin(front_facing) front: bool) -> GBufferOut {
    return gbuffer_out(sample_material_of(options.flags, colored(in), front, true));
}

// White, as a mesh without colours multiplies by.
fn plain(in: GBufferVertex) -> MaterialInput {
    return MaterialInput(in.normal, in.tangent, in.uv, vec4<f32>(1.0));
}

fn colored(in: ColoredVertex) -> MaterialInput {
    return MaterialInput(in.normal, in.tangent, in.uv, in.color);
}

fn gbuffer_out(m: MaterialSample) -> GBufferOut {
    if alpha_cut(m.base.a) {
        discard;
    }
    var out: GBufferOut;
    out.albedo = vec4<f32>(m.base.rgb, m.ao);
    out.normal = vec4<f32>(m.n, 1.0);
    out.material = vec4<f32>(m.roughness, m.metalness, m.mapped, 1.0);
    out.emissive = vec4<f32>(m.emissive, 1.0);
    return out;
}
