// particles: camera-facing quads pulled from the particle buffer. Snow flakes are lit by the
// directional light, the sky and the lanterns and blended over; raindrops and puffs of spray
// are streaks along their flight, lit by the light and the sky; flames are emissive and
// added (premultiplied alpha does both in one blend: flames have alpha 0). Each fragment
// fades against the scene's depth (soft particles) and is fogged for its own distance:
// the fog's transmittance and in-scattering to the scene behind the pixel are scaled to the
// particle's distance, so a flake in front of distant fog is not fogged like the distance.
// Out of focus (with the depth of field on, which runs before and cannot see them), a sprite
// grows to its circle of confusion with its light spread over it: a bokeh disc.
// The light at each particle and the lens's focus come from particles_light.wgsl.
// Reads: the particle buffer and its light, gbuffer.depth, volumetrics' march. Writes: lighting.hdr.
#import pavilion::view::{View, world_from_pixel}
#import pavilion::math::{PI, saturate, finite_rgb}
#import pavilion::particles::{Particle, ParticleSim, particle_random}
#import pavilion::lanterns::{Lanterns, point_falloff, spot_cone}

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> sim: ParticleSim;
@group(0) @binding(2) var<storage, read> particles: array<Particle>;
@group(0) @binding(3) var<uniform> lanterns: Lanterns;
// Per particle: x the directional light's visibility, y the lens's focus distance (m).
@group(0) @binding(4) var<storage, read> lit: array<vec2<f32>>;
@group(1) @binding(0) var scene_depth: texture_depth_2d;
@group(1) @binding(1) var fog: texture_2d<f32>;
@group(1) @binding(2) var fog_sampler: sampler;

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) uv: vec2<f32>,
    // rgb radiance (pre-exposed), a opacity (0 for flames: added).
    @location(1) color: vec4<f32>,
    @location(2) view_z: f32,
};

fn flame_color(x: f32) -> vec3<f32> {
    // Young: white-yellow core; then orange; then a dull red as it cools.
    let a = mix(vec3<f32>(1.0, 0.62, 0.22), vec3<f32>(1.0, 0.3, 0.04), saturate(x * 2.0));
    return mix(a, vec3<f32>(0.55, 0.08, 0.01), saturate(x * 2.0 - 1.0));
}

@vertex
fn vs_main(@builtin(vertex_index) v: u32) -> VsOut {
    // Six vertices a particle in one draw, not an instance a particle: a driver that shades
    // vertices eight at a time fills its lanes, and sets up one draw, not one per instance.
    let ii = v / 6u;
    let vi = v % 6u;
    let p = particles[ii];
    let sun = lit[ii].x;
    let corner = array<vec2<f32>, 6>(vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, -1.0), vec2(1.0, 1.0), vec2(-1.0, 1.0))[vi];
    let right = vec3<f32>(view.view_from_world[0].x, view.view_from_world[1].x, view.view_from_world[2].x);
    let up = vec3<f32>(view.view_from_world[0].y, view.view_from_world[1].y, view.view_from_world[2].y);
    var out: VsOut;
    var size = 0.0;
    var color = vec4<f32>(0.0);
    // A raindrop is a streak: the distance it falls while the shutter is open (1/60 s).
    var streak = vec3<f32>(0.0);
    let streaked = p.info.y == 2u || p.info.y == 3u;
    if p.info.y == 3u {
        // Spray waiting for a crest draws nothing.
        if p.info.w == 0u {
            out.clip = vec4<f32>(0.0, 0.0, -1.0, 1.0);
            return out;
        }
        size = sim.spray_drop.y;
        streak = p.vel.xyz * (0.5 / 60.0);
        // A puff of drops scatters the light and the sky about evenly, white (albedo near 1),
        // and thins as it spreads.
        let e = view.light_illuminance.rgb * sun + vec3<f32>(PI * sim.wind.w);
        color = vec4<f32>(0.9 / PI * e * view.camera_pos.w, 0.25);
    } else if p.info.y == 2u {
        size = sim.snow.y;
        streak = p.vel.xyz * (0.5 / 60.0);
        // A drop refracts the sky around it into the eye and glints: about the sky's own
        // radiance, a little of the light's, mostly clear.
        let e = view.light_illuminance.rgb * sun * 0.15 + vec3<f32>(PI * sim.wind.w);
        color = vec4<f32>(e / PI * view.camera_pos.w, 0.35);
    } else if p.info.y == 0u {
        size = sim.snow.y * mix(0.6, 1.4, particle_random(sim.counts.w, ii, 0u, 9u));
        // The directional light through the cascaded shadow map (flakes under the roof are in
        // its shadow), the sky, and the lanterns.
        var e = view.light_illuminance.rgb * sun + vec3<f32>(PI * sim.wind.w);
        for (var i = 0u; i < u32(lanterns.params.x); i++) {
            let to_flake = p.pos.xyz - lanterns.lights[i].xyz;
            let d = length(to_flake);
            let cone = spot_cone(lanterns.cones[i], lanterns.spots[i].xyz, to_flake / max(d, 1e-4));
            e += lanterns.colors[i].rgb * point_falloff(d, lanterns.lights[i].w, lanterns.colors[i].w) * cone;
        }
        // A flake: albedo 0.9, lit from all sides about equally.
        color = vec4<f32>(0.9 / PI * e * view.camera_pos.w, 0.85);
    } else {
        let x = saturate(p.pos.w / max(p.vel.w, 1e-3));
        size = sim.fire.z * mix(1.0, 0.35, x);
        let strength = sim.emitters[p.info.z].w;
        color = vec4<f32>(flame_color(x) * sim.fire.w * strength * pow(1.0 - x, 1.5) * view.camera_pos.w, 0.0);
    }
    // Smaller than a pixel: draw a pixel-sized quad with the opacity (or light) spread over it,
    // so distant flakes neither vanish nor alias.
    let dist = max(-(view.view_from_world * vec4<f32>(p.pos.xyz, 1.0)).z, 1e-3);
    var min_px = 0.75;
    if sim.blur.y > 0.5 {
        // Out of focus: a disc of the thin lens's circle of confusion (radius in pixels).
        let f = sim.lens.x;
        let s = max(lit[ii].y, f * 1.001);
        let coc = abs(sim.lens.y * f * (dist - s) / (dist * (s - f))) * 0.5 * sim.lens.w;
        min_px = max(min_px, min(coc, sim.blur.x));
    }
    let min_size = min_px * dist * view.sky.y;
    // A dot covers its share of the pixel in both directions, a streak (as long as it is) across only.
    let coverage = pow(min(size / max(min_size, 1e-9), 1.0), select(2.0, 1.0, streaked));
    size = max(size, min_size);
    color = vec4<f32>(color.rgb * select(1.0, coverage, color.a == 0.0), color.a * coverage);
    var world = p.pos.xyz + (right * corner.x + up * corner.y) * size;
    if streaked {
        // Across the streak its width, along it its length (at least the width).
        let to_eye = normalize(view.camera_pos.xyz - p.pos.xyz);
        let across = normalize(cross(streak, to_eye) + vec3<f32>(1e-6, 0.0, 0.0));
        let along = streak * max(1.0, size / max(length(streak), 1e-6));
        world = p.pos.xyz + across * corner.x * size + along * corner.y;
    }
    out.clip = view.clip_from_world * vec4<f32>(world, 1.0);
    out.uv = corner;
    out.color = color;
    out.view_z = -(view.view_from_world * vec4<f32>(world, 1.0)).z;
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let r2 = dot(in.uv, in.uv);
    if r2 >= 1.0 {
        discard;
    }
    let shape = (1.0 - r2) * (1.0 - r2);
    let pixel = vec2<i32>(in.clip.xy);
    let depth = textureLoad(scene_depth, pixel, 0);
    var scene_z = 1e9;
    if depth > 0.0 {
        scene_z = -(view.view_from_world * vec4<f32>(world_from_pixel(view, in.clip.xy, depth), 1.0)).z;
    }
    // Soft against the scene: fade over the last 15 cm in front of it.
    let soft = saturate((scene_z - in.view_z) / 0.15);
    if soft <= 0.0 {
        discard;
    }
    let uv = in.clip.xy * view.viewport.zw;
    let f = textureSampleLevel(fog, fog_sampler, uv, 0.0);
    let frac = saturate(in.view_z / min(scene_z, view.near_far.y));
    let t_front = pow(max(f.a, 1e-6), frac);
    let s_front = f.rgb * (1.0 - t_front) / max(1.0 - f.a, 1e-4);
    let a = in.color.a * shape * soft;
    if in.color.a > 0.0 {
        return vec4<f32>(finite_rgb(a * (t_front * in.color.rgb + s_front)), a);
    }
    return vec4<f32>(finite_rgb(t_front * in.color.rgb * shape * soft), 0.0);
}
