// flare: lens ghosts and a halo from the bright sources in view — the sun (or the moon) and
// the lanterns. Each source's visibility is the fraction of a small disc of depth samples
// around it that is not covered (by geometry; for the sun also by the clouds' transmittance),
// so the flare fades as the sun slips behind a roof or a cloud. Ghosts sit on the line from
// the source through the image centre; their brightness is the source's illuminance at the
// lens times a small reflectance, with a tint per ghost for the coatings' colour.
// Reads: gbuffer.depth, clouds' march, lanterns. Writes: lighting.hdr (added).
#import pavilion::view::View
#import pavilion::math::{saturate, fullscreen_position, finite_rgb}
#import pavilion::lanterns::{Lanterns, spot_cone}

struct FlareParams {
    // x intensity, y ghost count, z halo strength, w occlusion samples.
    params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> flare: FlareParams;
@group(0) @binding(2) var<uniform> lanterns: Lanterns;
@group(1) @binding(0) var scene_depth: texture_depth_2d;
@group(1) @binding(1) var clouds: texture_2d<f32>;
@group(1) @binding(2) var clouds_sampler: sampler;


// Scale along the centre line, radius (fraction of the image height) and tint of each ghost.
const GHOSTS: array<vec4<f32>, 8> = array<vec4<f32>, 8>(
    vec4<f32>(-0.45, 0.060, 0.0, 0.0),
    vec4<f32>(-0.25, 0.030, 0.0, 0.0),
    vec4<f32>(-0.85, 0.120, 0.0, 0.0),
    vec4<f32>(0.35, 0.025, 0.0, 0.0),
    vec4<f32>(-1.30, 0.180, 0.0, 0.0),
    vec4<f32>(0.62, 0.045, 0.0, 0.0),
    vec4<f32>(-0.10, 0.015, 0.0, 0.0),
    vec4<f32>(1.40, 0.080, 0.0, 0.0),
);
const TINTS: array<vec3<f32>, 8> = array<vec3<f32>, 8>(
    vec3<f32>(0.9, 0.6, 0.3), vec3<f32>(0.4, 0.8, 0.5), vec3<f32>(0.3, 0.4, 1.0), vec3<f32>(1.0, 0.5, 0.7),
    vec3<f32>(0.5, 0.7, 1.0), vec3<f32>(0.9, 0.9, 0.4), vec3<f32>(1.0, 0.7, 0.5), vec3<f32>(0.4, 0.5, 0.9),
);

struct Source {
    // Position in aspect-corrected image units: x in [-aspect, aspect], y in [-1, 1], y up.
    q: vec2<f32>,
    uv: vec2<f32>,
    // Device depth of the source (0 for the sun at infinity).
    depth: f32,
    ok: bool,
};

fn project(p: vec4<f32>) -> Source {
    var s: Source;
    let c = view.clip_from_world * p;
    s.ok = c.w > 1e-4;
    let ndc = c.xyz / max(c.w, 1e-4);
    s.q = vec2<f32>(ndc.x * view.viewport.x * view.viewport.w, ndc.y);
    s.uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    s.depth = ndc.z;
    return s;
}

// Fraction of a disc of `radius_px` around the source that shows it.
fn visibility(s: Source, radius_px: f32, sun: bool) -> f32 {
    if !s.ok || any(s.uv < vec2<f32>(0.0)) || any(s.uv > vec2<f32>(1.0)) {
        return 0.0;
    }
    let n = max(u32(flare.params.w), 1u);
    let size = vec2<i32>(textureDimensions(scene_depth));
    var seen = 0.0;
    for (var i = 0u; i < n; i++) {
        let a = f32(i) * 2.39996;
        let r = radius_px * sqrt((f32(i) + 0.5) / f32(n));
        let px = s.uv * view.viewport.xy + vec2<f32>(cos(a), sin(a)) * r;
        let q = clamp(vec2<i32>(px), vec2<i32>(0), size - 1);
        let d = textureLoad(scene_depth, q, 0);
        if sun {
            // Only the sky shows the sun, through the clouds' transmittance.
            if d <= 0.0 {
                seen += textureSampleLevel(clouds, clouds_sampler, px * view.viewport.zw, 0.0).a;
            }
        } else if d <= s.depth {
            seen += 1.0;
        }
    }
    // Fade out at the image's border rather than pop.
    let edge = saturate(min(min(s.uv.x, 1.0 - s.uv.x), min(s.uv.y, 1.0 - s.uv.y)) * 10.0);
    return seen / f32(n) * edge;
}

fn ghosts(q: vec2<f32>, src: vec2<f32>) -> vec3<f32> {
    var sum = vec3<f32>(0.0);
    let count = u32(flare.params.y);
    for (var k = 0u; k < count; k++) {
        let g = GHOSTS[k];
        let d = distance(q, src * g.x) / g.y;
        // A soft-edged aperture image whose brightness spreads over its area.
        let disc = smoothstep(1.0, 0.8, d) * (0.6 + 0.4 * d * d) * 0.02 / (g.y * g.y * 200.0);
        sum += TINTS[k] * disc;
    }
    let len = length(q);
    let ring = exp(-pow((len - 0.62) / 0.03, 2.0));
    let towards = pow(saturate(dot(q / max(len, 1e-4), src / max(length(src), 1e-4))), 3.0);
    sum += vec3<f32>(0.8, 0.85, 1.0) * ring * towards * flare.params.z * 0.004;
    return sum;
}

struct VsOut {
    @builtin(position) clip: vec4<f32>,
    // Visibility of the directional light (x of the first) and the eight lanterns.
    @location(0) @interpolate(flat) vis_a: vec4<f32>,
    @location(1) @interpolate(flat) vis_b: vec4<f32>,
    @location(2) @interpolate(flat) vis_c: vec4<f32>,
};

fn sun_source() -> Source {
    return project(vec4<f32>(view.light_dir.xyz, 0.0));
}

fn lantern_source(i: u32) -> Source {
    return project(vec4<f32>(lanterns.lights[i].xyz, 1.0));
}

// The sources' visibility is the same for every pixel: measured once per vertex of the
// full-screen triangle, not per pixel.
@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VsOut {
    var out: VsOut;
    out.clip = fullscreen_position(index);
    var vis = array<f32, 12>();
    if view.light_dir.w > 0.5 {
        let radius_px = max(view.dir_to_sun.w / max(view.sky.y, 1e-6), 2.0);
        vis[0] = visibility(sun_source(), radius_px, true);
    }
    for (var i = 0u; i < u32(lanterns.params.x); i++) {
        vis[i + 1u] = visibility(lantern_source(i), 2.0, false);
    }
    out.vis_a = vec4<f32>(vis[0], vis[1], vis[2], vis[3]);
    out.vis_b = vec4<f32>(vis[4], vis[5], vis[6], vis[7]);
    out.vis_c = vec4<f32>(vis[8], 0.0, 0.0, 0.0);
    return out;
}

@fragment
fn fs_main(in: VsOut) -> @location(0) vec4<f32> {
    let aspect = view.viewport.x * view.viewport.w;
    let uv = in.clip.xy * view.viewport.zw;
    let q = vec2<f32>((uv.x * 2.0 - 1.0) * aspect, 1.0 - uv.y * 2.0);
    let vis = array<f32, 9>(in.vis_a.x, in.vis_a.y, in.vis_a.z, in.vis_a.w, in.vis_b.x, in.vis_b.y, in.vis_b.z, in.vis_b.w, in.vis_c.x);
    var color = vec3<f32>(0.0);
    if vis[0] > 0.0 {
        color += ghosts(q, sun_source().q) * view.light_illuminance.rgb * vis[0];
    }
    for (var i = 0u; i < u32(lanterns.params.x); i++) {
        if vis[i + 1u] > 0.0 {
            let to_camera = view.camera_pos.xyz - lanterns.lights[i].xyz;
            let d = length(to_camera);
            // A spot light flares only for a camera inside its cone.
            let cone = spot_cone(lanterns.cones[i], lanterns.spots[i].xyz, to_camera / max(d, 1e-4));
            color += ghosts(q, lantern_source(i).q) * lanterns.colors[i].rgb / max(d * d, 1e-2) * vis[i + 1u] * cone;
        }
    }
    return vec4<f32>(finite_rgb(color * flare.params.x * view.camera_pos.w), 1.0);
}
