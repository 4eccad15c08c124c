// particles light: what every vertex of a particle's quad shares, worked out once per particle
// after the simulation step: the directional light's visibility through the cascaded shadow
// map (snow, rain and spray) and the lens's focus distance (with the depth of field on). The
// vertex stage read them six times a particle; on a CPU adapter that was most of the pass.
// Reads: the particle buffer, shadows.map, gbuffer.depth. Writes: the particles' light buffer.
#import pavilion::view::{View, lens_focus}
#import pavilion::particles::{Particle, ParticleSim}
#import pavilion::shadow::{Cascades, shadow_visibility}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> sim: ParticleSim;
@group(0) @binding(2) var<storage, read> particles: array<Particle>;
@group(0) @binding(3) var<uniform> cascades: Cascades;
@group(0) @binding(4) var<storage, read_write> lit: array<vec2<f32>>;
@group(1) @binding(0) var scene_depth: texture_depth_2d;
@group(1) @binding(1) var shadow_map: texture_depth_2d_array;
@group(1) @binding(2) var shadow_sampler: sampler_comparison;

@compute @workgroup_size(64, 1, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.x;
    if i >= arrayLength(&particles) || i >= arrayLength(&lit) {
        return;
    }
    let p = particles[i];
    // Flames are emissive: no light to look up.
    var sun = 1.0;
    if p.info.y != 1u {
        let view_dist = -(view.view_from_world * vec4<f32>(p.pos.xyz, 1.0)).z;
        sun = shadow_visibility(cascades, shadow_map, shadow_sampler, p.pos.xyz, view.light_dir.xyz, 1.0, view_dist);
    }
    var focus = 0.0;
    if sim.blur.y > 0.5 {
        focus = lens_focus(sim.lens.z, scene_depth, view.world_from_clip, view.view_from_world, view.near_far.y);
    }
    lit[i] = vec2<f32>(sun, focus);
}
