// reflection: the scene mirrored about the mean water level, for the water's reflection of
// what stands in it. The view bound here is the frame's camera with the world mirrored about
// the plane y = level (clip_from_world = camera × mirror; camera_pos the mirrored eye), so a
// pixel of this target shows what a still water surface at that pixel of the frame reflects.
// Each surface is shaded forward by every light of the frame (pavilion::forward) at its true
// position, seen from the mirrored eye; what lies below the water is cut. Alpha is coverage (0
// where only the sky is reflected); the depth, unprojected by the frame's own view, is the
// mirrored point, so the water finds how far each reflected ray travels.
// Reads: scene geometry, materials, shadows.map, lanterns.shadow, environment.*,
// lighting.brdf_lut. Writes: reflection.color, reflection.depth. Taps: reflection.color.
#import pavilion::math::finite_rgb
#import pavilion::scene::{OrientationIn, PlacementIn, VertexIn, object_of}
#import pavilion::material::{SurfaceVertex, surface_vertex, sample_material, alpha_cut}
#import pavilion::forward::{view, options, shade_forward}

// The water's mean level (the ocean's surface is displaced about y = 0; the mirror in
// src/render/passes/reflection.rs is the same plane).
const MIRROR_LEVEL_M: f32 = 0.0;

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
    // Mirroring reverses the winding: a face the real eye sees front-on is back-facing here.
    let m = sample_material(options.flags, in, !front);
    if alpha_cut(m.base.a) || in.world_pos.y < MIRROR_LEVEL_M {
        discard;
    }
    let color = shade_forward(m, in.world_pos, variance);
    return vec4<f32>(finite_rgb(color), 1.0);
}
