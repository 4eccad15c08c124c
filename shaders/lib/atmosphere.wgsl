// The physical atmosphere (Hillaire 2020, "A Scalable and Production Ready Sky and Atmosphere
// Rendering Technique"): Rayleigh and Mie layers with exponential density, an ozone tent,
// a spherical ground. Lengths in km, coefficients in 1/km, the planet's centre at the origin
// and the camera above the north pole: atmosphere position = (0, ground radius + altitude, 0)
// + world offset / 1000. CPU mirror: src/scene/atmosphere.rs.
#define_import_path pavilion::atmosphere

#import pavilion::math::PI

struct Atmosphere {
    // rgb Rayleigh scattering (1/km), w Rayleigh scale height (km).
    rayleigh: vec4<f32>,
    // rgb Mie (aerosol) scattering (1/km), w Mie scale height (km).
    mie_scattering: vec4<f32>,
    // rgb Mie extinction (1/km), w Mie Cornette-Shanks g.
    mie_extinction: vec4<f32>,
    // rgb ozone absorption at its peak (1/km), w peak altitude (km).
    ozone: vec4<f32>,
    // x ground radius, y top radius (km), z ozone tent half width (km), w ground albedo.
    radii: vec4<f32>,
    // x multiple scattering on (1/0), y/z/w unused.
    misc: vec4<f32>,
};

// Lookup-table sizes (Hillaire's): keep in step with src/render/passes/sky.rs.
const TRANSMITTANCE_SIZE: vec2<f32> = vec2<f32>(256.0, 64.0);
const MULTISCATTER_SIZE: f32 = 32.0;
const SKY_VIEW_SIZE: vec2<f32> = vec2<f32>(192.0, 108.0);
const AERIAL_SLICES: f32 = 32.0;
// Aerial-perspective slice i ends at AERIAL_MAX_KM * ((i + 1) / AERIAL_SLICES)^2.
const AERIAL_MAX_KM: f32 = 32.0;

struct Medium {
    rayleigh: vec3<f32>,
    mie: vec3<f32>,
    extinction: vec3<f32>,
};

fn medium_at(a: Atmosphere, altitude: f32) -> Medium {
    let h = max(altitude, 0.0);
    let dr = exp(-h / a.rayleigh.w);
    let dm = exp(-h / a.mie_scattering.w);
    let dozone = max(0.0, 1.0 - abs(h - a.ozone.w) / a.radii.z);
    var m: Medium;
    m.rayleigh = a.rayleigh.rgb * dr;
    m.mie = a.mie_scattering.rgb * dm;
    m.extinction = m.rayleigh + a.mie_extinction.rgb * dm + a.ozone.rgb * dozone;
    return m;
}

fn rayleigh_phase(c: f32) -> f32 {
    return 3.0 / (16.0 * PI) * (1.0 + c * c);
}

// 1 + g^2 - 2 g c as a sum of non-negative terms: no cancellation at the peak for |g| -> 1.
fn phase_denominator(g: f32, c: f32) -> f32 {
    var d = (1.0 - g) * (1.0 - g) + 2.0 * g * (1.0 - c);
    if g < 0.0 {
        d = (1.0 + g) * (1.0 + g) - 2.0 * g * (1.0 + c);
    }
    return max(d, 1e-12);
}

// Henyey-Greenstein, normalised over the sphere: (1 - g^2) / (4 pi (1 + g^2 - 2 g c)^1.5).
fn hg_phase(g: f32, c: f32) -> f32 {
    let d = phase_denominator(g, c);
    return (1.0 - g * g) / (4.0 * PI * d * sqrt(d));
}

fn cornette_shanks_phase(g: f32, c: f32) -> f32 {
    let k = 3.0 / (8.0 * PI) * (1.0 - g * g) / (2.0 + g * g);
    let d = phase_denominator(g, c);
    return k * (1.0 + c * c) / (d * sqrt(d));
}

// Distance along a ray from radius r with zenith cosine mu to the sphere of `radius`
// (the far intersection); negative if there is none.
fn distance_to_sphere(r: f32, mu: f32, radius: f32) -> f32 {
    let disc = r * r * (mu * mu - 1.0) + radius * radius;
    if disc < 0.0 {
        return -1.0;
    }
    return -r * mu + sqrt(disc);
}

fn hits_ground(a: Atmosphere, r: f32, mu: f32) -> bool {
    return mu < 0.0 && r * r * (mu * mu - 1.0) + a.radii.x * a.radii.x >= 0.0;
}

fn distance_to_ground(a: Atmosphere, r: f32, mu: f32) -> f32 {
    let disc = r * r * (mu * mu - 1.0) + a.radii.x * a.radii.x;
    return max(-r * mu - sqrt(max(disc, 0.0)), 0.0);
}

// Bruneton's transmittance parametrisation: uv from (r, mu) and back.
fn transmittance_uv(a: Atmosphere, r: f32, mu: f32) -> vec2<f32> {
    let rg = a.radii.x;
    let rt = a.radii.y;
    let big_h = sqrt(max(rt * rt - rg * rg, 0.0));
    let rho = sqrt(max(r * r - rg * rg, 0.0));
    let d = max(distance_to_sphere(r, mu, rt), 0.0);
    let d_min = rt - r;
    let d_max = rho + big_h;
    let x_mu = (d - d_min) / max(d_max - d_min, 1e-6);
    let x_r = rho / max(big_h, 1e-6);
    // Texel centres at the ends, so the LUT's edges are exact.
    let uv = vec2<f32>(x_mu, x_r);
    return (uv * (TRANSMITTANCE_SIZE - 1.0) + 0.5) / TRANSMITTANCE_SIZE;
}

fn transmittance_r_mu(a: Atmosphere, uv_in: vec2<f32>) -> vec2<f32> {
    let uv = (uv_in * TRANSMITTANCE_SIZE - 0.5) / (TRANSMITTANCE_SIZE - 1.0);
    let rg = a.radii.x;
    let rt = a.radii.y;
    let big_h = sqrt(max(rt * rt - rg * rg, 0.0));
    let rho = big_h * clamp(uv.y, 0.0, 1.0);
    let r = sqrt(rho * rho + rg * rg);
    let d_min = rt - r;
    let d_max = rho + big_h;
    let d = d_min + clamp(uv.x, 0.0, 1.0) * (d_max - d_min);
    var mu = 1.0;
    if d > 0.0 {
        mu = clamp((big_h * big_h - rho * rho - d * d) / (2.0 * r * d), -1.0, 1.0);
    }
    return vec2<f32>(r, mu);
}

// Optical depth from (r, mu) to the top of the atmosphere by a midpoint sum.
fn optical_depth(a: Atmosphere, r: f32, mu: f32, steps: u32) -> vec3<f32> {
    let len = max(distance_to_sphere(r, mu, a.radii.y), 0.0);
    let dt = len / f32(steps);
    var depth = vec3<f32>(0.0);
    for (var i = 0u; i < steps; i++) {
        let t = (f32(i) + 0.5) * dt;
        let h = sqrt(max(r * r + t * t + 2.0 * r * mu * t, 0.0)) - a.radii.x;
        depth += medium_at(a, h).extinction * dt;
    }
    return depth;
}

// Transmittance to the sun (or moon) from (r, mu): the LUT, zero behind the planet.
fn light_transmittance(a: Atmosphere, lut: texture_2d<f32>, samp: sampler, r: f32, mu: f32) -> vec3<f32> {
    if hits_ground(a, r, mu) {
        return vec3<f32>(0.0);
    }
    return textureSampleLevel(lut, samp, transmittance_uv(a, r, mu), 0.0).rgb;
}

// The same, integrated directly: the reference path.
fn light_transmittance_exact(a: Atmosphere, r: f32, mu: f32) -> vec3<f32> {
    if hits_ground(a, r, mu) {
        return vec3<f32>(0.0);
    }
    return exp(-optical_depth(a, r, mu, 64u));
}

fn multiscatter_uv(a: Atmosphere, r: f32, mu_s: f32) -> vec2<f32> {
    let uv = clamp(vec2<f32>(mu_s * 0.5 + 0.5, (r - a.radii.x) / (a.radii.y - a.radii.x)), vec2<f32>(0.0), vec2<f32>(1.0));
    return (uv * (MULTISCATTER_SIZE - 1.0) + 0.5) / MULTISCATTER_SIZE;
}

fn multiscatter(a: Atmosphere, lut: texture_2d<f32>, samp: sampler, r: f32, mu_s: f32) -> vec3<f32> {
    if a.misc.x < 0.5 {
        return vec3<f32>(0.0);
    }
    return textureSampleLevel(lut, samp, multiscatter_uv(a, r, mu_s), 0.0).rgb;
}

// The sky-view LUT's parametrisation (Hillaire 2020 section 5.3): u is the world azimuth of
// the view direction, v its zenith angle with texels packed towards the horizon.
fn sky_view_uv(a: Atmosphere, r: f32, dir: vec3<f32>) -> vec2<f32> {
    let horizon = sqrt(max(r * r - a.radii.x * a.radii.x, 0.0));
    let beta = acos(clamp(horizon / r, -1.0, 1.0));
    let zenith_horizon = PI - beta;
    let theta = acos(clamp(dir.y, -1.0, 1.0));
    var v: f32;
    if theta < zenith_horizon {
        let c = 1.0 - sqrt(max(1.0 - theta / zenith_horizon, 0.0));
        v = c * 0.5;
    } else {
        let c = sqrt(clamp((theta - zenith_horizon) / max(beta, 1e-6), 0.0, 1.0));
        v = 0.5 + c * 0.5;
    }
    let u = fract(atan2(dir.z, dir.x) / (2.0 * PI) + 1.0);
    // Half-texel clamp in v so the horizon row is not blended with the ground rows.
    let vt = (v * (SKY_VIEW_SIZE.y - 1.0) + 0.5) / SKY_VIEW_SIZE.y;
    return vec2<f32>(u, vt);
}

fn sky_view_dir(a: Atmosphere, r: f32, uv: vec2<f32>) -> vec3<f32> {
    let horizon = sqrt(max(r * r - a.radii.x * a.radii.x, 0.0));
    let beta = acos(clamp(horizon / r, -1.0, 1.0));
    let zenith_horizon = PI - beta;
    let v = clamp((uv.y * SKY_VIEW_SIZE.y - 0.5) / (SKY_VIEW_SIZE.y - 1.0), 0.0, 1.0);
    var theta: f32;
    if v < 0.5 {
        let c = 1.0 - 2.0 * v;
        theta = zenith_horizon * (1.0 - c * c);
    } else {
        let c = v * 2.0 - 1.0;
        theta = zenith_horizon + beta * c * c;
    }
    let phi = uv.x * 2.0 * PI;
    let s = sin(theta);
    return vec3<f32>(s * cos(phi), cos(theta), s * sin(phi));
}

// Two lights, the sun and the moon: direction and illuminance above the atmosphere (lux).
struct Lights {
    sun_dir: vec3<f32>,
    sun_e: vec3<f32>,
    moon_dir: vec3<f32>,
    moon_e: vec3<f32>,
};

struct Scattered {
    luminance: vec3<f32>,
    transmittance: vec3<f32>,
};

// In-scattered light towards `dir` from one light at a point.
fn light_scattering(a: Atmosphere, tlut: texture_2d<f32>, mslut: texture_2d<f32>, samp: sampler,
                    p: vec3<f32>, dir: vec3<f32>, m: Medium, light: vec3<f32>, e: vec3<f32>, exact: bool) -> vec3<f32> {
    if max(max(e.r, e.g), e.b) <= 0.0 {
        return vec3<f32>(0.0);
    }
    let r = length(p);
    let mu_l = dot(p, light) / r;
    var t_light: vec3<f32>;
    if exact {
        t_light = light_transmittance_exact(a, r, mu_l);
    } else {
        t_light = light_transmittance(a, tlut, samp, r, mu_l);
    }
    let c = dot(dir, light);
    let single = t_light * (m.rayleigh * rayleigh_phase(c) + m.mie * cornette_shanks_phase(a.mie_extinction.w, c));
    let ms = multiscatter(a, mslut, samp, r, mu_l) * (m.rayleigh + m.mie);
    return e * (single + ms);
}

// Integrates luminance and transmittance along a ray from `origin` (atmosphere space, km)
// over [0, t_max] in `steps` samples spaced quadratically (dense near the eye). `exact`
// integrates the light's transmittance directly instead of reading the LUT.
fn integrate_scattering(a: Atmosphere, tlut: texture_2d<f32>, mslut: texture_2d<f32>, samp: sampler,
                        origin: vec3<f32>, dir: vec3<f32>, t_max_in: f32, steps: u32, lights: Lights,
                        exact: bool, ground: bool) -> Scattered {
    var out: Scattered;
    out.luminance = vec3<f32>(0.0);
    out.transmittance = vec3<f32>(1.0);
    let r0 = length(origin);
    let mu0 = dot(origin, dir) / r0;
    // Start at the top of the atmosphere when above it.
    var start = 0.0;
    if r0 > a.radii.y {
        let disc = r0 * r0 * (mu0 * mu0 - 1.0) + a.radii.y * a.radii.y;
        if mu0 > 0.0 || disc < 0.0 {
            return out;
        }
        start = -r0 * mu0 - sqrt(disc);
    }
    let to_ground = hits_ground(a, r0, mu0);
    var t_end = max(distance_to_sphere(r0, mu0, a.radii.y), 0.0);
    if to_ground {
        t_end = distance_to_ground(a, r0, mu0);
    }
    t_end = min(t_end, t_max_in);
    let len = max(t_end - start, 0.0);
    var prev = 0.0;
    for (var i = 0u; i < steps; i++) {
        let x = (f32(i) + 1.0) / f32(steps);
        let t_next = len * x * x;
        let dt = t_next - prev;
        let t = start + prev + 0.3 * dt;
        prev = t_next;
        let p = origin + dir * t;
        let h = length(p) - a.radii.x;
        let m = medium_at(a, h);
        let s = light_scattering(a, tlut, mslut, samp, p, dir, m, lights.sun_dir, lights.sun_e, exact)
              + light_scattering(a, tlut, mslut, samp, p, dir, m, lights.moon_dir, lights.moon_e, exact);
        let step_t = exp(-m.extinction * dt);
        // Energy-conserving integration of constant scattering over the step (Hillaire 2015).
        let ext = max(m.extinction, vec3<f32>(1e-9));
        out.luminance += out.transmittance * (s - s * step_t) / ext;
        out.transmittance *= step_t;
    }
    if ground && to_ground && t_max_in >= t_end {
        // Light bounced off the (Lambertian) ground where the ray ends.
        let p = origin + dir * t_end;
        let up = normalize(p);
        let r = length(p);
        var bounce = vec3<f32>(0.0);
        for (var k = 0; k < 2; k++) {
            let l = select(lights.moon_dir, lights.sun_dir, k == 0);
            let e = select(lights.moon_e, lights.sun_e, k == 0);
            let mu_l = dot(up, l);
            var tl: vec3<f32>;
            if exact { tl = light_transmittance_exact(a, r, mu_l); } else { tl = light_transmittance(a, tlut, samp, r, mu_l); }
            bounce += e * tl * max(mu_l, 0.0);
        }
        out.luminance += out.transmittance * bounce * a.radii.w / PI;
    }
    return out;
}

// Where a world point is in atmosphere space: above the north pole at its world altitude
// (the scene is small next to the planet, so horizontal offsets are dropped for the eye).
fn atmosphere_origin(a: Atmosphere, world_pos: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(0.0, a.radii.x + max(world_pos.y * 0.001, 0.0005), 0.0);
}

fn lights_of(sun_dir: vec3<f32>, sun_e: vec3<f32>, moon_dir: vec3<f32>, moon_e: vec3<f32>) -> Lights {
    var l: Lights;
    l.sun_dir = sun_dir;
    l.sun_e = sun_e;
    l.moon_dir = moon_dir;
    l.moon_e = moon_e;
    return l;
}

// Aerial-perspective slice coordinate (0 at the eye, 1..32 at the slice ends) of a distance.
fn aerial_slice(distance_km: f32) -> f32 {
    return sqrt(max(distance_km, 0.0) / AERIAL_MAX_KM) * AERIAL_SLICES;
}
