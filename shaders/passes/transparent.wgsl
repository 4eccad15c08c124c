// transparent: the glTF files' blended surfaces (alphaMode BLEND), drawn forward over the lit
// opaque scene, the water, the sky and the clouds, farthest first, tested against the scene's depth without writing
// it. Each is shaded as the lighting pass shades the G-buffer (the directional light through the
// cascades, the image-based light, emission) plus the lanterns' and the files' point and spot
// lights (pavilion::forward), and composited by its alpha as coverage (premultiplied, "over").
// Reads: scene geometry, materials, gbuffer.depth, shadows.map, lanterns.shadow, environment.*,
// lighting.brdf_lut. Writes: lighting.hdr (blended).
#import pavilion::math::finite_rgb
#import pavilion::scene::{OrientationIn, PlacementIn, VertexIn, object_of}
#import pavilion::material::{SurfaceVertex, surface_vertex, sample_material}
#import pavilion::forward::{view, options, shade_forward}

@vertex
fn vs_main(v: VertexIn, p: PlacementIn, o: OrientationIn) -> SurfaceVertex {
    return surface_vertex(v, object_of(p, o), view.clip_from_world);
}

@fragment
fn fs_main(in: SurfaceVertex, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return shade(in, front, false);
}

// The variance shadow filters' pipeline (see pavilion::forward's shade_forward).
@fragment
fn fs_variance(in: SurfaceVertex, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return shade(in, front, true);
}

fn shade(in: SurfaceVertex, front: bool, variance: bool) -> vec4<f32> {
    let m = sample_material(options.flags, in, front);
    let alpha = clamp(m.base.a, 0.0, 1.0);
    let color = shade_forward(m, in.world_pos, variance);
    // Alpha is coverage: the surface's light over what is behind it, premultiplied.
    return vec4<f32>(finite_rgb(color) * alpha, alpha);
}
