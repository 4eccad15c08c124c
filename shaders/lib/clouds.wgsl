// The cloud model shared by the clouds pass and the environment capture: a volumetric layer
// on the spherical planet between two altitudes, density from a 3D Perlin-Worley shape
// texture eroded by a Worley detail texture, coverage and cloud type from a weather map
// (Schneider 2015, "The Real-time Volumetric Cloudscapes of Horizon: Zero Dawn"); light
// marched towards the sun (or moon) with Beer's law, a powder term and a dual-lobe
// Henyey-Greenstein phase, multiple scattering by Wrenninge's octaves; a thin 2D layer above.
// World units are metres.
#define_import_path pavilion::clouds

#import pavilion::view::View
#import pavilion::math::{PI, saturate}
#import pavilion::atmosphere::{Atmosphere, hg_phase, light_transmittance}

struct CloudParams {
    // x bottom altitude (m), y top altitude (m), z coverage 0-1, w cloud type 0-1 (stratus..cumulus).
    layer: vec4<f32>,
    // x extinction per metre at density 1, y detail erosion 0-1, z shape texture period (m), w detail period (m).
    shape: vec4<f32>,
    // xy wind offset (m), z 2D layer opacity, w 2D layer altitude (m).
    wind: vec4<f32>,
    // x forward g, y backward g, z forward-lobe weight, w powder strength.
    phase: vec4<f32>,
    // x ambient multiplier, y light steps, z 1 = volumetric layer on, w weather-map period (m).
    light: vec4<f32>,
    // xyz unit direction to the light that lights the clouds (sun, or moon at night); w unused.
    light_dir: vec4<f32>,
    // rgb that light's illuminance above the atmosphere (lux, pre-exposed); w unused.
    light_e: vec4<f32>,
    // rgb sky radiance lighting the clouds from above (pre-exposed); w max march distance (m).
    ambient_top: vec4<f32>,
    // rgb light from below (pre-exposed); w the average transmittance of direct light through
    // the layer, which the directional light's illuminance already includes.
    ambient_bottom: vec4<f32>,
};

fn remap(x: f32, a: f32, b: f32, c: f32, d: f32) -> f32 {
    return c + (x - a) / max(b - a, 1e-5) * (d - c);
}

// Altitude (m) of the point at distance t along a ray from the eye, over a spherical planet.
fn altitude_along(eye_y: f32, dir_y: f32, t: f32, planet_r: f32) -> f32 {
    return eye_y + t * dir_y + t * t * (1.0 - dir_y * dir_y) / (2.0 * planet_r);
}

// Distances along a ray where it crosses the sphere at `alt` above the ground; computed from
// the altitude difference so the planet's radius does not cost precision. x near, y far;
// negative when absent.
fn shell_hits(eye_y: f32, dir_y: f32, alt: f32, planet_r: f32) -> vec2<f32> {
    let r0 = planet_r + eye_y;
    let b = r0 * dir_y;
    let c = (eye_y - alt) * (2.0 * planet_r + eye_y + alt);
    let disc = b * b - c;
    if disc < 0.0 {
        return vec2<f32>(-1.0);
    }
    let s = sqrt(disc);
    // Stable roots: q = -(b + sign(b) s), t = q and c / q.
    let q = -(b + select(-s, s, b >= 0.0));
    var t0 = q;
    var t1 = c / select(q, -1e-9, abs(q) < 1e-9);
    if t0 > t1 {
        let tmp = t0;
        t0 = t1;
        t1 = tmp;
    }
    return vec2<f32>(t0, t1);
}

fn height_fraction(c: CloudParams, alt: f32) -> f32 {
    return (alt - c.layer.x) / max(c.layer.y - c.layer.x, 1.0);
}

// Cloud density (0..1 before the extinction scale) at a world point at altitude `alt`.
fn cloud_density(c: CloudParams, shape_tex: texture_3d<f32>, detail_tex: texture_3d<f32>, weather_tex: texture_2d<f32>, samp: sampler, tlut: texture_2d<f32>, lut_samp: sampler, p: vec3<f32>, alt: f32, detail: bool) -> f32 {
    let h = height_fraction(c, alt);
    if h <= 0.0 || h >= 1.0 {
        return 0.0;
    }
    let wind = vec3<f32>(c.wind.x, 0.0, c.wind.y);
    let weather = textureSampleLevel(weather_tex, samp, (p.xz + c.wind.xy) / c.light.w, 0.0);
    let coverage = c.layer.z;
    // Where the weather map exceeds 1 - coverage the layer fills in over a band of 0.3.
    var cov = saturate((weather.r - (1.0 - coverage)) / 0.3) * step(1e-3, coverage);
    cov = mix(cov, 1.0, smoothstep(0.85, 1.0, coverage));
    if cov <= 0.0 {
        return 0.0;
    }
    let kind = saturate(c.layer.w + (weather.g - 0.5) * 0.4);
    let rise = mix(0.1, 0.15, kind);
    let fall_start = mix(0.2, 0.6, kind);
    let fall_end = mix(0.35, 1.0, kind);
    let gradient = smoothstep(0.0, rise, h) * (1.0 - smoothstep(fall_start, fall_end, h));
    let s = textureSampleLevel(shape_tex, samp, (p + wind) / c.shape.z, 0.0);
    let fbm = s.g * 0.625 + s.b * 0.25 + s.a * 0.125;
    let base = remap(s.r, fbm - 1.0, 1.0, 0.0, 1.0);
    var d = saturate(remap(base * gradient, 1.0 - cov, 1.0, 0.0, 1.0)) * cov;
    if detail && d > 0.0 {
        let q = textureSampleLevel(detail_tex, samp, (p + wind * 1.5) / c.shape.w, 0.0);
        let dfbm = q.r * 0.625 + q.g * 0.25 + q.b * 0.125;
        // Wispy at the base, billowy at the top.
        let modifier = mix(dfbm, 1.0 - dfbm, saturate(h * 5.0));
        d = saturate(remap(d, modifier * c.shape.y * 0.35, 1.0, 0.0, 1.0));
    }
    return d;
}

// Optical depth towards the light from a point, over `steps` growing steps.
fn light_optical_depth(c: CloudParams, shape_tex: texture_3d<f32>, detail_tex: texture_3d<f32>, weather_tex: texture_2d<f32>, samp: sampler, tlut: texture_2d<f32>, lut_samp: sampler, p: vec3<f32>, alt: f32, steps: u32) -> f32 {
    let l = c.light_dir.xyz;
    let thickness = c.layer.y - c.layer.x;
    var tau = 0.0;
    var dist = 0.0;
    for (var i = 0u; i < steps; i++) {
        let ds = thickness * 0.08 * (f32(i) + 0.5);
        dist += ds;
        let q = p + l * dist;
        tau += cloud_density(c, shape_tex, detail_tex, weather_tex, samp, tlut, lut_samp, q, alt + l.y * dist, i < 2u) * c.shape.x * ds;
    }
    return tau;
}

fn phase_dual(c: CloudParams, cos_theta: f32, scale: f32) -> f32 {
    return mix(hg_phase(c.phase.y * scale, cos_theta), hg_phase(c.phase.x * scale, cos_theta), c.phase.z);
}

// Steps of the march whose densities are found before their light is marched.
const CLOUD_BLOCK: u32 = 16u;

// rgb in-scattered luminance (pre-exposed), a transmittance of the march.
struct CloudSample {
    rgb: vec3<f32>,
    a: f32,
    // Optical depth along the ray and the transmittance-weighted distance (m) of the clouds.
    tau: f32,
    depth: f32,
};

// Marches the cloud layer along `dir` from `eye` up to `t_limit` (m) in `steps` steps;
// `jitter` in [0, 1) offsets the first sample.
fn march_clouds_full(view: View, atm: Atmosphere, c: CloudParams, shape_tex: texture_3d<f32>, detail_tex: texture_3d<f32>, weather_tex: texture_2d<f32>, samp: sampler, tlut: texture_2d<f32>, lut_samp: sampler, eye: vec3<f32>, dir: vec3<f32>,
                     t_limit: f32, steps: u32, light_steps: u32, jitter: f32) -> CloudSample {
    var out: CloudSample;
    out.rgb = vec3<f32>(0.0);
    out.a = 1.0;
    out.tau = 0.0;
    out.depth = 0.0;
    let planet_r = atm.radii.x * 1000.0;
    // 2D layer first (it is above the volumetric one and composited behind it).
    var behind = vec4<f32>(0.0, 0.0, 0.0, 1.0);
    if c.wind.z > 0.0 && dir.y > 0.0 && eye.y < c.wind.w {
        let hit = shell_hits(eye.y, dir.y, c.wind.w, planet_r).y;
        if hit > 0.0 && hit < t_limit {
            let q = eye + dir * hit;
            let w = textureSampleLevel(weather_tex, samp, (q.xz + c.wind.xy * 2.0) / (c.light.w * 0.7), 0.0).b;
            let thick = saturate((w - 0.45 + 0.3 * c.layer.z) * 2.5) * c.wind.z;
            let cos_l = dot(dir, c.light_dir.xyz);
            let tl = light_transmittance(atm, tlut, lut_samp, atm.radii.x + c.wind.w * 0.001, c.light_dir.y);
            let lit = c.light_e.rgb * tl * hg_phase(0.6, cos_l) * 0.6 + c.ambient_top.rgb * c.light.x;
            behind = vec4<f32>(lit * thick, 1.0 - thick * 0.9);
        }
    }
    if c.light.z > 0.5 && c.layer.z > 0.0 {
        let bottom = shell_hits(eye.y, dir.y, c.layer.x, planet_r);
        let top = shell_hits(eye.y, dir.y, c.layer.y, planet_r);
        var t0 = 0.0;
        var t1 = 0.0;
        if eye.y < c.layer.x {
            // Below: from the bottom shell up to the top shell.
            t0 = bottom.y;
            t1 = top.y;
            if dir.y < 0.0 && bottom.x < 0.0 { t0 = -1.0; }
        } else if eye.y > c.layer.y {
            t0 = top.x;
            t1 = select(top.y, bottom.x, bottom.x > 0.0);
        } else {
            t1 = select(top.y, bottom.x, bottom.x > 0.0);
        }
        t1 = min(min(t1, t_limit), t0 + c.ambient_top.w);
        if t0 >= 0.0 && t1 > t0 {
            let n = max(steps, 1u);
            let dt = (t1 - t0) / f32(n);
            let cos_l = dot(dir, c.light_dir.xyz);
            // Limb darkening of a layer's diffuse light: the radiance leaving a thick
            // plane-parallel scattering layer goes as 2/3 + mu (Eddington), mu the cosine to the
            // layer's normal; stratus is a layer, towering cumulus has no one normal.
            let limb = mix((2.0 / 3.0 + abs(dir.y)) / (5.0 / 3.0), 1.0, c.layer.w);
            var trans = 1.0;
            var weighted = 0.0;
            var wsum = 0.0;
            // In blocks of steps: first every step's density, then the light for only those
            // that hold cloud, in order. A driver that runs both sides of a branch (lavapipe
            // masks its SIMD lanes) would otherwise march towards the light at every step.
            var done = false;
            for (var b0 = 0u; b0 < n && !done; b0 += CLOUD_BLOCK) {
                var cloudy: array<u32, CLOUD_BLOCK>;
                var densities: array<f32, CLOUD_BLOCK>;
                var count = 0u;
                for (var i = b0; i < min(b0 + CLOUD_BLOCK, n); i++) {
                    let tt = t0 + (f32(i) + jitter) * dt;
                    let p = eye + dir * tt;
                    let alt = altitude_along(eye.y, dir.y, tt, planet_r);
                    let d = cloud_density(c, shape_tex, detail_tex, weather_tex, samp, tlut, lut_samp, p, alt, true);
                    // Not `d > 0.0`: a NaN density is lit, as it always was.
                    if !(d <= 0.0) {
                        cloudy[count] = i;
                        densities[count] = d;
                        count++;
                    }
                }
                for (var k = 0u; k < count; k++) {
                    let i = cloudy[k];
                    let d = densities[k];
                    let tt = t0 + (f32(i) + jitter) * dt;
                    let p = eye + dir * tt;
                    let alt = altitude_along(eye.y, dir.y, tt, planet_r);
                    let sigma = d * c.shape.x;
                    let tau_l = light_optical_depth(c, shape_tex, detail_tex, weather_tex, samp, tlut, lut_samp, p, alt, light_steps);
                    let tl = light_transmittance(atm, tlut, lut_samp, atm.radii.x + alt * 0.001, c.light_dir.y);
                    // Multiple scattering: octaves with weaker extinction, contribution and anisotropy.
                    var ms = 0.0;
                    var a = 1.0;
                    var b = 1.0;
                    var g = 1.0;
                    for (var o = 0; o < 3; o++) {
                        ms += b * phase_dual(c, cos_l, g) * exp(-tau_l * a);
                        a *= 0.5;
                        b *= 0.5;
                        g *= 0.5;
                    }
                    // Light that diffused through a thick layer: the diffusion limit, ~1 / (1 + 0.15 tau).
                    let diffuse = 0.5 / (4.0 * PI) / (1.0 + 0.15 * tau_l) * limb;
                    let powder = mix(1.0, 1.0 - exp(-2.0 * sigma * 60.0), c.phase.w * saturate(0.5 - 0.5 * cos_l) * 2.0);
                    let h = height_fraction(c, alt);
                    let ambient = mix(c.ambient_bottom.rgb, c.ambient_top.rgb, h) * c.light.x * limb;
                    let s = sigma * (c.light_e.rgb * tl * (ms + diffuse) * powder + ambient);
                    let step_t = exp(-sigma * dt);
                    out.rgb += trans * (s - s * step_t) / max(sigma, 1e-9);
                    weighted += (trans - trans * step_t) * tt;
                    wsum += trans - trans * step_t;
                    trans *= step_t;
                    out.tau += sigma * dt;
                    if trans < 0.005 {
                        // The rest of the ray is not marched: count it opaque, or the sun's disc
                        // behind a thick deck would shine through the remainder.
                        trans = 0.0;
                        done = true;
                        break;
                    }
                }
            }
            out.a = trans;
            out.depth = select(t1, weighted / wsum, wsum > 1e-5);
        }
    }
    // Volumetric layer over the 2D layer.
    out.rgb = out.rgb + behind.rgb * out.a;
    out.a = out.a * behind.a;
    return out;
}

// rgb luminance and a transmittance only (the environment capture).
fn march_clouds(view: View, atm: Atmosphere, c: CloudParams, shape_tex: texture_3d<f32>, detail_tex: texture_3d<f32>, weather_tex: texture_2d<f32>, samp: sampler, tlut: texture_2d<f32>, lut_samp: sampler, eye: vec3<f32>, dir: vec3<f32>,
                t_limit: f32, steps: u32, light_steps: u32, jitter: f32) -> vec4<f32> {
    let s = march_clouds_full(view, atm, c, shape_tex, detail_tex, weather_tex, samp, tlut, lut_samp, eye, dir, t_limit, steps, light_steps, jitter);
    return vec4<f32>(s.rgb, s.a);
}


// The clouds' shadow on a point of the scene, relative to the average dimming already in the
// light's illuminance: the weather map's coverage where the ray towards the light crosses the
// middle of the layer, and the layer's optical depth along that slant. Above 1 in the gaps.
fn cloud_shadow(c: CloudParams, weather_tex: texture_2d<f32>, samp: sampler, p: vec3<f32>, l: vec3<f32>) -> f32 {
    if c.light.z < 0.5 || c.layer.z <= 0.0 || l.y <= 0.0 {
        return 1.0;
    }
    let mid = 0.5 * (c.layer.x + c.layer.y);
    let q = p + l * ((mid - p.y) / max(l.y, 0.05));
    let weather = textureSampleLevel(weather_tex, samp, (q.xz + c.wind.xy) / c.light.w, 0.0);
    var cov = saturate((weather.r - (1.0 - c.layer.z)) / 0.3);
    cov = mix(cov, 1.0, smoothstep(0.85, 1.0, c.layer.z));
    let tau = c.shape.x * (c.layer.y - c.layer.x) * 0.25 / max(l.y, 0.1);
    let local = 1.0 - cov * (1.0 - exp(-tau));
    return local / max(c.ambient_bottom.w, 1e-3);
}
