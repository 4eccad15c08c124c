// particles sim: snow (or rain) and flames integrated on the GPU with a fixed time step, several steps
// per dispatch (the warm-up of a new sequence is one dispatch). Every random number comes
// from (seed, particle, respawn count), so a seed gives the same particles on every run.
//   snow: falls at its terminal speed with the wind and a per-flake sway, wraps around the
//     camera's box sideways and respawns at the top when it reaches the water or the bottom;
//     rain the same, at a drop's terminal speed and without the sway.
//   fire: born in a small disc at a lantern, rises with buoyancy, is drawn to the flame's
//     axis and dies after its lifetime.
//   spray: waits for a breaking crest: each step it picks a point of the sea around the camera
//     and is torn from it with the chance of the foam cover there (times how far the wind is
//     past the onset), so the sea's own whitecaps decide where and how much spray flies. In
//     flight its velocity relaxes to the wind at its height above the water (the sea's log profile) with the
//     time constant terminal speed / g, under gravity; it waits again when it falls back into
//     the water or leaves the square around the camera.
// Reads: ocean.displacement/derivatives. Reads/writes: the particle buffer.
#import pavilion::particles::{Particle, ParticleSim, particle_random}
#import pavilion::math::{PI, saturate}
#import pavilion::ocean::cascade_uv

@group(0) @binding(0) var<uniform> sim: ParticleSim;
@group(0) @binding(1) var<storage, read_write> particles: array<Particle>;
@group(0) @binding(2) var displacement: texture_2d_array<f32>;
@group(0) @binding(3) var derivatives: texture_2d_array<f32>;
@group(0) @binding(4) var ocean_sampler: sampler;

const GRAVITY: f32 = 9.80665;

// The sea at undisplaced point xz: x the foam cover as the water shades it (the three cascades'
// mean), yzw the displacement (x, height, z).
fn sea_at(xz: vec2<f32>) -> vec4<f32> {
    var foam = 0.0;
    var d = vec3<f32>(0.0);
    for (var c = 0; c < 3; c++) {
        let uv = cascade_uv(xz, sim.ocean[c], sim.ocean.w);
        foam += textureSampleLevel(derivatives, ocean_sampler, uv, c, 0.0).w / 3.0;
        d += textureSampleLevel(displacement, ocean_sampler, uv, c, 0.0).xyz;
    }
    return vec4<f32>(foam, d);
}

// A spray particle waiting for a crest: far below, still.
fn waiting_spray(respawn: u32) -> Particle {
    var p: Particle;
    p.pos = vec4<f32>(sim.camera.x, -1e4, sim.camera.z, 0.0);
    p.vel = vec4<f32>(0.0);
    p.info = vec4<u32>(respawn, 3u, 0u, 0u);
    return p;
}

// One try at tearing a particle from the sea: a random point of the square around the camera,
// taken with the chance of the foam there and of the wind past the onset.
fn try_spray(i: u32, respawn: u32) -> Particle {
    let s = sim.counts.w;
    let r = sim.spray_drop.z;
    let xz = sim.camera.xz + (vec2<f32>(particle_random(s, i, respawn, 0u), particle_random(s, i, respawn, 1u)) * 2.0 - 1.0) * r;
    let u10 = sim.spray.x;
    let onset = max(sim.spray.w, 0.1);
    let gust = saturate((u10 - onset) / onset);
    let sea = sea_at(xz);
    if particle_random(s, i, respawn, 2u) >= sea.x * gust {
        return waiting_spray(respawn + 1u);
    }
    var p: Particle;
    p.pos = vec4<f32>(xz.x + sea.y, sea.z + 0.05, xz.y + sea.w, 0.0);
    // Thrown up off the crest, and already moving with it at a part of the wind.
    let up = mix(0.5, 2.5, particle_random(s, i, respawn, 3u));
    let along = mix(0.2, 0.6, particle_random(s, i, respawn, 4u)) * u10;
    p.vel = vec4<f32>(sim.spray.y * along, up, sim.spray.z * along, 0.0);
    p.info = vec4<u32>(respawn + 1u, 3u, 0u, 1u);
    return p;
}

// The wind at height z above the water (m): the sea's log profile through U10.
fn wind_at(z: f32) -> vec3<f32> {
    let z0 = max(sim.spray_drop.w, 1e-6);
    let u = sim.spray.x * log(max(z, 2.0 * z0) / z0) / log(10.0 / z0);
    return vec3<f32>(sim.spray.y * u, 0.0, sim.spray.z * u);
}

fn step_spray(p_in: Particle, i: u32, dt: f32) -> Particle {
    var p = p_in;
    if p.info.w == 0u {
        return try_spray(i, p.info.x);
    }
    // The wind's profile starts at the water under the drop (first order: the height of the
    // undisplaced point below it). Exact for a wind that holds over the step: v relaxes to the
    // wind less the terminal fall.
    let water = sea_at(p.pos.xz).z;
    let tau = max(sim.spray_drop.x / GRAVITY, 1e-4);
    let target_v = wind_at(p.pos.y - water) - vec3<f32>(0.0, sim.spray_drop.x, 0.0);
    let v = target_v + (p.vel.xyz - target_v) * exp(-dt / tau);
    p.pos = vec4<f32>(p.pos.xyz + v * dt, p.pos.w + dt);
    p.vel = vec4<f32>(v, 0.0);
    let d = abs(p.pos.xz - sim.camera.xz);
    if p.pos.y < water || max(d.x, d.y) > sim.spray_drop.z || p.pos.w > 30.0 {
        return waiting_spray(p.info.x);
    }
    return p;
}

fn spawn_snow(i: u32, respawn: u32, anywhere: bool) -> Particle {
    let s = sim.counts.w;
    let r = sim.camera.w;
    let top = max(sim.camera.y, 0.0) + sim.snow.z;
    let x = sim.camera.x + (particle_random(s, i, respawn, 0u) * 2.0 - 1.0) * r;
    let z = sim.camera.z + (particle_random(s, i, respawn, 1u) * 2.0 - 1.0) * r;
    var y = top + particle_random(s, i, respawn, 2u) * 2.0;
    if anywhere {
        y = mix(-0.5, top, particle_random(s, i, respawn, 2u));
    }
    var p: Particle;
    p.pos = vec4<f32>(x, y, z, 0.0);
    p.vel = vec4<f32>(sim.wind.xyz - vec3<f32>(0.0, sim.snow.x, 0.0), 0.0);
    // Snow, or rain: the same fall, straight and faster.
    p.info = vec4<u32>(respawn, select(0u, 2u, sim.blur.z > 0.5), 0u, 0u);
    return p;
}

fn spawn_fire(i: u32, emitter: u32, respawn: u32, spread_age: bool) -> Particle {
    let s = sim.counts.w;
    let a = particle_random(s, i, respawn, 0u) * 2.0 * PI;
    let rr = sqrt(particle_random(s, i, respawn, 1u)) * 0.05;
    let base = sim.emitters[emitter].xyz;
    let rise = sim.fire.x * mix(0.6, 1.0, particle_random(s, i, respawn, 2u));
    let life = max(sim.fire.y / max(sim.fire.x, 1e-3), 0.05) * mix(0.6, 1.1, particle_random(s, i, respawn, 3u));
    var p: Particle;
    p.pos = vec4<f32>(base + vec3<f32>(cos(a) * rr, 0.0, sin(a) * rr), 0.0);
    p.vel = vec4<f32>(vec3<f32>(cos(a), 0.0, sin(a)) * 0.05, life);
    p.vel.y = rise;
    if spread_age {
        p.pos.w = particle_random(s, i, respawn, 4u) * life;
        p.pos.y += rise * p.pos.w;
    }
    p.info = vec4<u32>(respawn, 1u, emitter, 0u);
    return p;
}

fn step_snow(p_in: Particle, i: u32, t: f32, dt: f32) -> Particle {
    var p = p_in;
    let s = sim.counts.w;
    let ph = particle_random(s, i, 0u, 7u) * 2.0 * PI;
    let sway = vec3<f32>(sin(t * 1.3 + ph), 0.0, cos(t * 0.9 + 1.7 * ph)) * sim.snow.w;
    p.vel = vec4<f32>(sim.wind.xyz + sway - vec3<f32>(0.0, sim.snow.x, 0.0), 0.0);
    p.pos = vec4<f32>(p.pos.xyz + p.vel.xyz * dt, p.pos.w + dt);
    // Keep the box around the camera: wrap sideways.
    let r = sim.camera.w;
    let d = p.pos.xz - sim.camera.xz;
    p.pos.x -= select(0.0, 2.0 * r * sign(d.x), abs(d.x) > r);
    p.pos.z -= select(0.0, 2.0 * r * sign(d.y), abs(d.y) > r);
    if p.pos.y < -0.5 || p.pos.y < sim.camera.y - sim.snow.z {
        return spawn_snow(i, p.info.x + 1u, false);
    }
    return p;
}

fn step_fire(p_in: Particle, i: u32, dt: f32) -> Particle {
    var p = p_in;
    let age = p.pos.w + dt;
    if age >= p.vel.w {
        return spawn_fire(i, p.info.z, p.info.x + 1u, false);
    }
    let axis = sim.emitters[p.info.z].xz;
    var v = p.vel.xyz;
    v.y += 1.5 * dt;
    v = vec3<f32>(v.x + ((axis.x - p.pos.x) * 6.0 + sim.wind.x * 0.3) * dt, v.y, v.z + ((axis.y - p.pos.z) * 6.0 + sim.wind.z * 0.3) * dt);
    v *= 1.0 - min(1.5 * dt, 0.5);
    p.vel = vec4<f32>(v, p.vel.w);
    p.pos = vec4<f32>(p.pos.xyz + v * dt, age);
    return p;
}

@compute @workgroup_size(64)
fn cs_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    let snow = sim.counts.x;
    let fire = sim.counts.y * sim.counts.z;
    if i >= snow + fire + sim.spray_count.x {
        return;
    }
    var p: Particle;
    if sim.step.z < 0.5 {
        if i < snow {
            p = spawn_snow(i, 0u, true);
        } else if i < snow + fire {
            p = spawn_fire(i, (i - snow) / max(sim.counts.y, 1u), 0u, true);
        } else {
            p = waiting_spray(0u);
        }
    } else {
        p = particles[i];
    }
    let dt = sim.step.x;
    let steps = u32(sim.step.y);
    for (var k = 0u; k < steps; k += 1u) {
        let t = sim.step.w + f32(k) * dt;
        if i < snow {
            p = step_snow(p, i, t, dt);
        } else if i < snow + fire {
            p = step_fire(p, i, dt);
        } else {
            p = step_spray(p, i, dt);
        }
    }
    particles[i] = p;
}
