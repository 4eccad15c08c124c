// water: the ocean surface, drawn forward over the lit scene. A polar grid around the camera
// reaches the horizon (its far vertices are clamped to the far plane rather than clipped; the
// CPU leaves out the chunks of its wedges wholly out of view),
// displaced by the three FFT cascades; per pixel: normals from the cascades' slopes, each
// cascade fading out where it is finer than the pixel and its slope variance moving into the
// glint's roughness (no shimmer at distance); the dielectric Fresnel of water; reflection of
// the scene mirrored about the water (the reflection pass) where the sea is calm, else by a
// screen-space march, with the environment map behind both; refraction of the scene below with Beer
// absorption and in-scattering by depth; the sun's (or moon's) glint with Beckmann's lobe; foam; and the
// Frostbite fast translucency term (Barre-Brisebois & Bouchard 2011) for subsurface glow.
// Reads: ocean.displacement/derivatives, lighting.hdr (copy), gbuffer.depth (copy), shadows.map,
// environment.*, reflection.color and its depth. Writes: lighting.hdr, gbuffer.depth.
// Taps: lighting.hdr.
#import pavilion::view::{View, world_from_pixel}
#import pavilion::math::{PI, finite_rgb, saturate}
#import pavilion::brdf::{d_beckmann, v_smith_ggx_correlated}
#import pavilion::shadow::{Cascades, shadow_visibility}
#import pavilion::noise::perlin3
#import pavilion::ocean::{cascade_uv, normal_cdf}

struct WaterParams {
    // x rings, y segments, z max radius (m), w reflections: 0 environment only, 1 screen-space
    // march, 2 the mirrored scene (reflection pass).
    grid: vec4<f32>,
    // Patch length of each cascade (m); w the wind's direction on the water (rad from +x to +z).
    lengths: vec4<f32>,
    // Slope variance of each cascade; w base roughness.
    slope_variance: vec4<f32>,
    // rgb absorption (1/m), w refraction strength.
    absorption: vec4<f32>,
    // rgb scattering colour (albedo of the water body), w scattering coefficient (1/m).
    scattering: vec4<f32>,
    // x SSS distortion, y power, z scale, w ambient.
    sss: vec4<f32>,
    // rgb SSS colour, w SSS thickness.
    sss_color: vec4<f32>,
    // x foam intensity, y SSR steps, z SSR max distance (m), w slope variance below the grids.
    misc: vec4<f32>,
    // xyz the shortest wave each cascade holds (m), w how much longer foam streaks are along the wind.
    shortest: vec4<f32>,
    // x how far above the mean level the waves reach (m, half the significant height), y the
    // width of the foam line where the water meets what stands in it (m), zw unused.
    shore: vec4<f32>,
    // xyz the slope variance bilinear filtering takes from each cascade's texels, w the FFT
    // size (texels a side).
    filtered_out: vec4<f32>,
};

@group(0) @binding(0) var<uniform> view: View;
@group(0) @binding(1) var<uniform> water: WaterParams;
@group(0) @binding(2) var<uniform> cascades: Cascades;
@group(1) @binding(0) var displacement: texture_2d_array<f32>;
@group(1) @binding(1) var derivatives: texture_2d_array<f32>;
@group(1) @binding(2) var ocean_sampler: sampler;
@group(1) @binding(3) var scene_color: texture_2d<f32>;
@group(1) @binding(4) var scene_depth: texture_depth_2d;
@group(1) @binding(5) var linear_sampler: sampler;
@group(1) @binding(6) var shadow_map: texture_depth_2d_array;
@group(1) @binding(7) var shadow_sampler: sampler_comparison;
@group(1) @binding(8) var mirrored_color: texture_2d<f32>;
@group(1) @binding(9) var mirrored_depth: texture_depth_2d;
@group(2) @binding(0) var env_irradiance: texture_cube<f32>;
@group(2) @binding(1) var env_specular: texture_cube<f32>;
@group(2) @binding(2) var env_sampler: sampler;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) base_xz: vec2<f32>,
    @location(2) height: f32,
};

fn ring_radius(i: f32) -> f32 {
    let t = i / water.grid.x;
    return 0.25 * i + water.grid.z * t * t * t * t;
}

// Fade of a cascade's displacement with distance, so far geometry does not alias: full out to
// twelve patch lengths, gone at twenty-four.
fn geometry_fade(c: i32, dist: f32) -> f32 {
    return saturate(2.0 - dist / (water.lengths[c] * 12.0));
}

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> VertexOut {
    // Vertex seg * (rings + 1) + ring of the grid (the index buffer names each quad's corners).
    let rings = u32(water.grid.x);
    let segments = u32(water.grid.y);
    let ring = index % (rings + 1u);
    let seg = index / (rings + 1u);
    let r = ring_radius(f32(ring));
    let a = f32(seg) / f32(segments) * 2.0 * PI;
    // Snap the grid's centre so it does not slide under the camera.
    let step = 0.25;
    let centre = floor(view.camera_pos.xz / step) * step;
    let base = centre + vec2<f32>(cos(a), sin(a)) * r;
    let dist = r;
    var d = vec3<f32>(0.0);
    for (var c = 0; c < 3; c++) {
        let uv = cascade_uv(base, water.lengths[c], water.filtered_out.w);
        d += textureSampleLevel(displacement, ocean_sampler, uv, c, 0.0).xyz * geometry_fade(c, dist);
    }
    let world = vec3<f32>(base.x + d.x, d.y, base.y + d.z);
    var out: VertexOut;
    var clip = view.clip_from_world * vec4<f32>(world, 1.0);
    // Beyond the far plane: keep the surface at the far plane instead of clipping it.
    clip.z = max(clip.z, 1e-6 * clip.w);
    out.clip = clip;
    out.world = world;
    out.base_xz = base;
    out.height = d.y;
    return out;
}

// Refractive index of water against air (fresh to sea water, visible light: 1.333-1.34).
const WATER_IOR: f32 = 1.333;

// Unpolarised Fresnel reflectance of the air-water interface for light arriving at
// cos_theta to the normal (the full dielectric equations: Schlick's fit is 15 % high at 80°,
// where calm water is watched most).
fn fresnel_water(cos_theta: f32) -> f32 {
    let ci = saturate(cos_theta);
    let st2 = (1.0 - ci * ci) / (WATER_IOR * WATER_IOR);
    let ct = sqrt(max(1.0 - st2, 0.0));
    let rs = (ci - WATER_IOR * ct) / (ci + WATER_IOR * ct);
    let rp = (WATER_IOR * ci - ct) / (WATER_IOR * ci + ct);
    return 0.5 * (rs * rs + rp * rp);
}

// The water's mean level, the mirror plane of the reflection pass.
const MIRROR_LEVEL_M: f32 = 0.0;

// Where on screen the mirrored scene shows the point q (the frame's view sees q mirrored).
fn mirrored_uv(q: vec3<f32>) -> vec2<f32> {
    let clip = view.clip_from_world * vec4<f32>(q.x, 2.0 * MIRROR_LEVEL_M - q.y, q.z, 1.0);
    let ndc = clip.xy / max(clip.w, 1e-6);
    return clamp(vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5), vec2<f32>(0.0), vec2<f32>(1.0));
}

// How far the reflected ray travels from the water point before it meets what the mirrored
// scene holds at `uv` (m), or `none` where the mirror shows only sky there.
fn mirrored_distance(uv: vec2<f32>, from_eye: f32, none: f32) -> f32 {
    let size = vec2<f32>(textureDimensions(mirrored_depth));
    let depth = textureLoad(mirrored_depth, vec2<i32>(min(uv * size, size - 1.0)), 0);
    if depth <= 0.0 {
        return none;
    }
    // The frame's view unprojects the mirrored image to the mirrored point: the eye's path to it
    // is the reflected path, eye to water to the surface.
    let q = world_from_pixel(view, uv * view.viewport.xy, depth);
    return max(length(q - view.camera_pos.xyz) - from_eye, 0.05);
}

// The scene's reflection along r from the water point p (the eye `from_eye` metres away),
// over `behind` (the sky) where the mirror holds nothing. On still water r points where the
// mirror image of this very pixel lies; waves move it: the ray's end is estimated from the
// mirrored depth (twice, from the still guess and from where the first guess landed) and
// looked up in the mirrored image.
fn planar_reflection(p: vec3<f32>, r: vec3<f32>, from_eye: f32, uv: vec2<f32>, behind: vec3<f32>) -> vec3<f32> {
    var d = mirrored_distance(uv, from_eye, 1000.0);
    var at = mirrored_uv(p + r * d);
    d = mirrored_distance(at, from_eye, d);
    at = mirrored_uv(p + r * d);
    // Colour with coverage: its filtering blends a silhouette with the sky behind it.
    let m = textureSampleLevel(mirrored_color, linear_sampler, at, 0.0);
    return m.rgb + behind * (1.0 - m.a);
}

// Screen-space reflection: march the reflected ray against the opaque depth; a = confidence.
fn screen_reflection(origin: vec3<f32>, dir: vec3<f32>) -> vec4<f32> {
    let steps = u32(water.misc.y);
    if water.grid.w < 0.5 || water.grid.w > 1.5 || steps == 0u {
        return vec4<f32>(0.0);
    }
    let max_d = water.misc.z;
    // The ray in clip space: projection is linear in homogeneous coordinates, so a point t
    // along the ray is clip0 + t dclip, with no matrix product per step.
    let clip0 = view.clip_from_world * vec4<f32>(origin, 1.0);
    let dclip = view.clip_from_world * vec4<f32>(dir, 0.0);
    // Steps grow with the square of their index: fine near the water, coarse far out.
    let step = 1.0 / f32(steps);
    // The march only finds the first step behind the opaque depth; what is done with it comes
    // after the loop (a driver that runs both sides of a branch runs that once, not per step).
    var found = false;
    var hit_uv = vec2<f32>(0.0);
    var hit_depth = 0.0;
    var hit_t = 0.0;
    for (var i = 1u; i <= steps; i++) {
        let s = f32(i) * step;
        let t = max_d * s * s;
        let clip = clip0 + dclip * t;
        if clip.w <= 0.0 {
            break;
        }
        let ndc = clip.xyz * (1.0 / clip.w);
        let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
        if any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) {
            break;
        }
        let scene = textureLoad(scene_depth, vec2<i32>(uv * view.viewport.xy), 0);
        // Reverse-Z: the ray is behind the opaque surface when its depth is smaller.
        if scene > 0.0 && ndc.z < scene {
            found = true;
            hit_uv = uv;
            hit_depth = scene;
            hit_t = t;
            break;
        }
    }
    if !found {
        return vec4<f32>(0.0);
    }
    let hit = world_from_pixel(view, hit_uv * view.viewport.xy, hit_depth);
    // Reject hits far from the ray (the surface is in front of, not at, the ray).
    if !(length(hit - (origin + dir * hit_t)) < hit_t * 0.25 + 0.5) {
        return vec4<f32>(0.0);
    }
    let edge = saturate(min(min(hit_uv.x, 1.0 - hit_uv.x), min(hit_uv.y, 1.0 - hit_uv.y)) * 10.0);
    return vec4<f32>(textureSampleLevel(scene_color, linear_sampler, hit_uv, 0.0).rgb, edge);
}

/// Width of a whitecap patch across the wind, metres (default 1.5). Along the wind patches are
/// 1 + U/8 times longer. Where a pixel spans half a patch the water shows the cover as a film.
/// @range(0.25, 8)
override foam_patch_m: f32 = 1.5;

// Whitecaps from the foam's cover fraction: white where a near-uniform noise in the water's own
// coordinates lies below the cover (two octaves of gradient noise, std 0.166, through the normal
// CDF), so patches keep the cover's area on average, drawn out along the wind; where a pixel
// spans the patches, or the cover is sparse, the fraction itself.
fn foam_patches(xz: vec2<f32>, cover: f32, footprint: f32) -> f32 {
    // Where the patches weigh nothing (no cover, or a pixel as wide as a patch) the fraction is
    // all there is: the noise is not evaluated.
    let patchy = saturate(2.0 - footprint / (0.5 * foam_patch_m)) * saturate(cover / 0.04);
    if patchy <= 0.0 {
        return cover;
    }
    let along = vec2<f32>(cos(water.lengths.w), sin(water.lengths.w));
    let local = vec2<f32>(dot(xz, along) / max(water.shortest.w, 1.0), dot(xz, vec2<f32>(-along.y, along.x)));
    let q = vec3<f32>(local / foam_patch_m, 0.0);
    let n = (perlin3(q, 0) + 0.5 * perlin3(q * 2.03 + vec3<f32>(17.1, 3.7, 9.2), 0)) / 1.5;
    let u = normal_cdf(n / 0.166);
    // A soft edge no wider than twice the cover (or what is left of it) keeps the mean exact.
    let edge = max(min(0.25, 2.0 * min(cover, 1.0 - cover)), 1e-4);
    let white = saturate((cover - u) / edge + 0.5);
    // Sparse cover (light winds) stays a faint film rather than lone white discs; both keep the mean.
    return mix(cover, white, patchy);
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    let to_cam = view.camera_pos.xyz - in.world;
    let dist = length(to_cam);
    let v = to_cam / max(dist, 1e-4);
    // Footprint of a pixel on the water (m), larger at grazing angles.
    let footprint = dist * view.sky.y / max(abs(v.y), 0.05);
    var slope = vec2<f32>(0.0);
    var unresolved = 0.0;
    var foam = 0.0;
    for (var c = 0; c < 3; c++) {
        // Fade a cascade out once a pixel is as big as its shortest waves (the same at every FFT
        // size but for the finest cascade's, so the levels differ only in what is visible).
        let fade = saturate(2.0 - footprint / water.shortest[c]);
        let s = textureSample(derivatives, ocean_sampler, cascade_uv(in.base_xz, water.lengths[c], water.filtered_out.w), c);
        slope += s.xy * fade;
        // Each cascade's foam is the whole sea's breaking probability as that cascade sees it.
        foam += s.w * fade / 3.0;
        // What the pixel cannot resolve, and what the texels' filtering smooths away of what it can.
        unresolved += water.slope_variance[c] * (1.0 - fade) + water.filtered_out[c] * fade;
    }
    let n = normalize(vec3<f32>(-slope.x, 1.0, -slope.y));
    let n_dot_v = max(dot(n, v), 1e-3);
    // Roughness from the unresolved slopes, the waves below every grid and those of the cascades
    // the pixel cannot resolve: Beckmann's alpha^2 is the total mean square slope, 2 sigma^2 per
    // axis (Bruneton 2010), on top of the still surface's own micro-roughness.
    let alpha = sqrt(water.slope_variance.w * water.slope_variance.w + water.misc.w + unresolved);
    let pre = view.camera_pos.w;
    let pixel = in.clip.xy;
    let uv = pixel * view.viewport.zw;

    // Reflection: the scene where the screen has it, else the sky from the environment.
    let r = reflect(-v, n);
    var r_dir = r;
    r_dir.y = abs(r_dir.y);
    let mips = f32(textureNumLevels(env_specular));
    let sky = textureSampleLevel(env_specular, env_sampler, r_dir, saturate(sqrt(alpha)) * (mips - 1.0)).rgb;
    var reflected = sky;
    if water.grid.w > 1.5 {
        reflected = planar_reflection(in.world, r, dist, uv, sky);
    } else {
        let ssr = screen_reflection(in.world, r);
        reflected = mix(sky, ssr.rgb, ssr.a);
    }

    // Refraction: the scene below, offset by the normal, absorbed and scattered by depth.
    let offset = n.xz * water.absorption.w / max(dist * 0.05, 1.0);
    var ruv = clamp(uv + offset, vec2<f32>(0.0), vec2<f32>(1.0));
    var below_depth = textureLoad(scene_depth, vec2<i32>(ruv * view.viewport.xy), 0);
    let own_depth = in.clip.z;
    if below_depth >= own_depth {
        // The offset sample is in front of the water: use the straight one.
        ruv = uv;
        below_depth = textureLoad(scene_depth, vec2<i32>(pixel), 0);
    }
    // Beer-Lambert per channel over the light's real path under water: down from the surface
    // to what lies below (it was lit as if in air) and back up to the eye.
    let l = view.light_dir.xyz;
    var thickness = 200.0;
    var down = 200.0;
    if below_depth > 0.0 {
        let below = world_from_pixel(view, ruv * view.viewport.xy, below_depth);
        thickness = clamp(length(below - in.world), 0.0, 200.0);
        // Refracted into the water, light runs at most 48.6° from the vertical.
        let cos_down = sqrt(1.0 - (1.0 - saturate(l.y * l.y)) / (WATER_IOR * WATER_IOR));
        down = clamp((in.world.y - below.y) / cos_down, 0.0, 200.0);
    }
    let scene_below = textureSampleLevel(scene_color, linear_sampler, ruv, 0.0).rgb;
    // Radiance over n² is what crosses the surface: light that left a surface under water
    // reaches the eye spread over a wider cone, 1/n² as bright as had it been in air.
    let transmit = exp(-water.absorption.rgb * (thickness + down)) / (WATER_IOR * WATER_IOR);
    let irradiance = textureSampleLevel(env_irradiance, env_sampler, vec3<f32>(0.0, 1.0, 0.0), 0.0).rgb;
    // The pavilion and the island shadow the glint, the foam and the light in the water.
    let view_dist = -(view.view_from_world * vec4<f32>(in.world, 1.0)).z;
    let vis = shadow_visibility(cascades, shadow_map, shadow_sampler, in.world, n, max(dot(n, l), 0.05), view_dist);
    let e = view.light_illuminance.rgb * pre * vis;
    let body_light = irradiance + e * max(l.y, 0.0) / PI;
    let scatter = water.scattering.rgb * body_light * (1.0 - exp(-water.scattering.w * thickness));
    let refracted = scene_below * transmit + scatter;

    let f = fresnel_water(n_dot_v);
    var color = mix(refracted, reflected, f);

    // Glint of the directional light.
    let n_dot_l = dot(n, l);
    var glint = vec3<f32>(0.0);
    if n_dot_l > 0.0 {
        let h = normalize(v + l);
        let a = clamp(alpha, 0.002, 1.0);
        // The unresolved slopes are Gaussian (Cox-Munk), so the glint's lobe is Beckmann's.
        let spec = d_beckmann(max(dot(n, h), 0.0), a) * v_smith_ggx_correlated(n_dot_v, n_dot_l, a) * fresnel_water(max(dot(v, h), 0.0));
        glint = e * spec * n_dot_l;
    }
    color += glint;

    // Subsurface glow (Frostbite fast translucency): light through the thin wave crests.
    let lt = normalize(l + n * water.sss.x);
    let i_sss = pow(saturate(dot(v, -lt)), water.sss.y) * water.sss.z;
    let crest = saturate(0.5 + in.height * 0.5);
    let translucency = (i_sss + water.sss.w) * water.sss_color.w * crest;
    color += water.sss_color.rgb * (e * max(l.y + 0.2, 0.0) + irradiance) * translucency * (1.0 - f);

    // The waterline: the water thins to nothing where it meets what stands in it (a soft edge
    // over the last few centimetres of water in front of it), and a broken line of foam washes
    // against it, moving as the waves rise and fall on it; still water has none.
    let straight_depth = textureLoad(scene_depth, vec2<i32>(pixel), 0);
    var foam_line = 0.0;
    if straight_depth > 0.0 {
        let behind = world_from_pixel(view, pixel, straight_depth);
        let gap = length(behind - in.world);
        let seen = textureSampleLevel(scene_color, linear_sampler, uv, 0.0).rgb;
        color = mix(seen, color, smoothstep(0.0, 0.06, gap));
        // Beyond the line's width (most of the water, over a deep bed) there is no line to wash.
        if gap < water.shore.y {
            let wash = perlin3(vec3<f32>(in.base_xz * 2.5, view.near_far.z * 0.6), 0) * 0.5 + 0.5;
            foam_line = (1.0 - smoothstep(0.0, water.shore.y, gap)) * smoothstep(0.3, 0.55, wash) * saturate(water.shore.x * 20.0);
        }
    }

    // Foam: a rough white diffuse layer.
    let foam_amount = saturate(max(foam_patches(in.base_xz, saturate(foam), footprint) * water.misc.x, foam_line));
    let foam_light = 0.8 * (e * max(n_dot_l, 0.0) / PI + irradiance);
    color = mix(color, foam_light, foam_amount);
    return vec4<f32>(finite_rgb(color), 1.0);
}
