// shadows: depth of the scene seen from the sun, one orthographic view per cascade.
// Reads: scene geometry. Writes: shadows.map (Depth32Float array). Taps: shadows.cascade0..3.
#import pavilion::scene::{PlacementIn, world_from_local}

struct CascadeView {
    light_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> cascade: CascadeView;

@vertex
fn vs_main(@location(0) position: vec3<f32>, o: PlacementIn) -> @builtin(position) vec4<f32> {
    let world = world_from_local(o) * vec4<f32>(position, 1.0);
    var clip = cascade.light_from_world * world;
    // Casters in front of the near plane still cast: clamp them onto it ("pancaking").
    clip.z = max(clip.z, 0.0);
    return clip;
}
