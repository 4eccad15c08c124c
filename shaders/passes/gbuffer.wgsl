// gbuffer: rasterise the scene's materials into the G-buffer (layout in lib/gbuffer.wgsl).
// Reads: scene geometry, material textures. Writes: gbuffer.*. Taps: gbuffer.albedo,
// gbuffer.normal, gbuffer.roughness, gbuffer.metalness, gbuffer.ao, gbuffer.emissive, gbuffer.depth.
#import pavilion::view::View
#import pavilion::scene::{OrientationIn, PlacementIn, VertexIn, object_of}
#import pavilion::gbuffer::{GBufferOut, GBufferOptions}
#import pavilion::material::{MaterialSample, SurfaceVertex, surface_vertex, sample_material, sample_material_packed, alpha_cut}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> options: GBufferOptions;

@vertex
fn vs_main(v: VertexIn, p: PlacementIn, o: OrientationIn) -> SurfaceVertex {
    return surface_vertex(v, object_of(p, o), view.clip_from_world);
}

@fragment
fn fs_main(in: SurfaceVertex, @builtin(front_facing) front: bool) -> GBufferOut {
    return gbuffer_out(sample_material(options.flags, in, front));
}

// The materials with a packed occlusion-roughness-metalness texture and no emissive texture
// (most glTF materials): their own pipeline, sampling three textures rather than five.
@fragment
fn fs_packed(in: SurfaceVertex, @builtin(front_facing) front: bool) -> GBufferOut {
    return gbuffer_out(sample_material_packed(options.flags, in, front));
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
