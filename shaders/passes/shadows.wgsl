// shadows: depth of the scene seen from the sun, one orthographic view per cascade.
// Reads: scene geometry. Writes: shadows.map (Depth32Float array). Taps: shadows.cascade0..3.
#import pavilion::scene::Object

struct CascadeView {
    light_from_world: mat4x4<f32>,
};

@group(0) @binding(0) var<uniform> cascade: CascadeView;
@group(0) @binding(1) var<storage, read> objects: array<Object>;

@vertex
fn vs_main(@location(0) position: vec3<f32>, @builtin(instance_index) instance: u32) -> @builtin(position) vec4<f32> {
    let world = objects[instance].world_from_local * vec4<f32>(position, 1.0);
    var clip = cascade.light_from_world * world;
    // Casters in front of the near plane still cast: clamp them onto it ("pancaking").
    clip.z = max(clip.z, 0.0);
    return clip;
}
