// The particles' state and simulation parameters, shared by the simulation and the drawing.
// Rust side: src/render/passes/particles.rs (ParticleSimGpu).
#define_import_path pavilion::particles

struct Particle {
    // xyz position (m), w age (s).
    pos: vec4<f32>,
    // xyz velocity (m/s), w lifetime (s; fire only).
    vel: vec4<f32>,
    // x respawn count, y kind (0 snow, 1 fire, 2 rain, 3 spray), z emitter, w 1 while a spray
    // particle is airborne (0: waiting for a breaking crest).
    info: vec4<u32>,
};

struct ParticleSim {
    // x falling (snow or rain) count, y fire particles per lantern, z lanterns, w seed.
    counts: vec4<u32>,
    // x time step (s), y steps this dispatch, z mode (0 initialise, 1 step), w time at the first step (s).
    step: vec4<f32>,
    // xyz camera position (m), w half-width of the snow box around it (m).
    camera: vec4<f32>,
    // x fall speed (m/s), y flake (or drop) radius (m), z box height (m), w turbulence (m/s).
    snow: vec4<f32>,
    // xyz wind (m/s), w sky luminance for the flakes (cd/m^2).
    wind: vec4<f32>,
    // x rise speed (m/s), y flame height (m), z flame particle size (m), w flame luminance (cd/m^2).
    fire: vec4<f32>,
    // xyz lantern position (m), w flame strength now (flicker, around 1).
    emitters: array<vec4<f32>, 8>,
    // The depth of field's lens (see dof_coc.wgsl): focal length, aperture, focus (m), sensor px/m.
    lens: vec4<f32>,
    // x largest CoC radius (px), y 1 when the depth of field is on, z 1 when it rains, w unused.
    blur: vec4<f32>,
    // x spray particles, yzw unused.
    spray_count: vec4<u32>,
    // x wind at 10 m over the sea (m/s; 0 without the ocean), yz the direction it blows towards
    // (x, z), w the wind above which crests give spray (m/s).
    spray: vec4<f32>,
    // x drop terminal speed (m/s), y puff radius (m), z half-width of the square spray is born in (m), w the sea's roughness length (m).
    spray_drop: vec4<f32>,
    // xyz the ocean cascades' patch lengths (m), w their FFT size.
    ocean: vec4<f32>,
};

// A uniform number in [0, 1) from (seed, particle, respawn, slot): the same for the same inputs.
fn particle_random(seed: u32, index: u32, respawn: u32, slot: u32) -> f32 {
    var x = seed * 0x9E3779B9u ^ index * 0x85EBCA6Bu ^ respawn * 0xC2B2AE35u ^ slot * 0x27D4EB2Fu;
    x ^= x >> 16u;
    x *= 0x7FEB352Du;
    x ^= x >> 15u;
    x *= 0x846CA68Bu;
    x ^= x >> 16u;
    return f32(x >> 8u) / 16777216.0;
}
