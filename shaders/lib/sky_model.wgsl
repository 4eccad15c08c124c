// What the sky pass draws on top of the atmosphere: the sun disc with limb darkening, the
// moon with its phase and a procedural surface, and the stars fixed in the celestial frame.
// Radiance in cd/m^2 before pre-exposure; the caller applies the atmosphere's transmittance.
#define_import_path pavilion::sky_model

#import pavilion::view::View
#import pavilion::math::PI
#import pavilion::noise::{hash3, hash3f, fbm3, worley3}

// Sun disc radiance along `dir` (limb darkening after Neckel & Labs, u = 0.6), normalised so
// the disc integrates to the sun's illuminance at any drawn size.
fn sun_disc(view: View, dir: vec3<f32>) -> vec3<f32> {
    let radius = view.dir_to_sun.w;
    let cos_angle = dot(dir, view.dir_to_sun.xyz);
    if cos_angle < cos(radius) {
        return vec3<f32>(0.0);
    }
    let angle = acos(clamp(cos_angle, -1.0, 1.0));
    let r = angle / radius;
    let mu = sqrt(max(1.0 - r * r, 0.0));
    let limb = 1.0 - 0.6 * (1.0 - mu);
    let solid_angle = 2.0 * PI * (1.0 - cos(radius));
    return view.sun_top.rgb / solid_angle * limb / 0.8;
}

// Albedo of the moon's surface at a point of the unit sphere in the moon's frame: dark maria
// from low-frequency noise, crater rims and floors from cellular noise.
fn moon_albedo(view: View, p: vec3<f32>) -> f32 {
    let maria = smoothstep(0.45, 0.62, fbm3(p * 1.6 + vec3<f32>(3.1, 0.4, 7.7), 4));
    let craters = worley3(p * 7.0, 0);
    let rims = smoothstep(0.78, 0.92, craters) * 0.25;
    let fine = fbm3(p * 18.0, 3) * 0.2;
    return view.sky.z * (1.15 - 0.55 * maria + rims - 0.1 + fine);
}

// Moon radiance along `dir`: the sunlit part of a Lambertian sphere (the phase follows from
// where the sun is), plus faint earthshine on the dark side.
fn moon_disc(view: View, dir: vec3<f32>) -> vec3<f32> {
    let w = view.dir_to_moon.xyz;
    let radius = view.dir_to_moon.w;
    let c = dot(dir, w);
    if c < cos(radius) {
        return vec3<f32>(0.0);
    }
    // Disc coordinates: the moon's frame with "up" towards the zenith.
    var right = cross(w, vec3<f32>(0.0, 1.0, 0.0));
    if dot(right, right) < 1e-8 {
        right = vec3<f32>(1.0, 0.0, 0.0);
    }
    right = normalize(right);
    let up = cross(right, w);
    let x = dot(dir, right) / sin(radius);
    let y = dot(dir, up) / sin(radius);
    let rr = x * x + y * y;
    if rr > 1.0 {
        return vec3<f32>(0.0);
    }
    let z = sqrt(1.0 - rr);
    let n = normalize(x * right + y * up - z * w);
    let lit = max(dot(n, view.dir_to_sun.xyz), 0.0);
    let albedo = moon_albedo(view, vec3<f32>(x, y, z));
    // Sunlight at the moon is the sun's illuminance above our atmosphere.
    return view.sun_top.rgb * albedo / PI * (lit + 2e-4);
}

// Stars: one candidate per cell of a grid on the celestial sphere, magnitudes distributed
// like the real sky's (N(<m) ~ 10^(m/2)), each drawn as a Gaussian about one pixel wide whose
// integral is its illuminance (2.08e-6 lux at magnitude 0).
fn stars(view: View, dir: vec3<f32>, search: bool) -> vec3<f32> {
    if view.sky.x <= 0.0 {
        return vec3<f32>(0.0);
    }
    let d = (view.celestial_from_world * vec4<f32>(dir, 0.0)).xyz;
    let cells = 70.0;
    let p = d * cells;
    // The 2x2x2 cells nearest the point: every star within half a cell of it.
    let base = vec3<i32>(floor(p - 0.5));
    let sigma = max(view.sky.y * 0.8, 1e-5);
    var sum = vec3<f32>(0.0);
    // No cells searched where no star can show: the loop's count, not a branch around it,
    // since a driver that runs both sides of a branch would search them anyway.
    let cells_searched = select(0, 8, search);
    for (var k = 0; k < cells_searched; k++) {
        let c = base + vec3<i32>(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        let h = hash3(c);
        if (h & 7u) != 0u {
            continue;
        }
        let jitter = vec3<f32>(hash3f(c + vec3<i32>(1, 0, 0)), hash3f(c + vec3<i32>(0, 1, 0)), hash3f(c + vec3<i32>(0, 0, 1)));
        let star = normalize((vec3<f32>(c) + jitter) / cells);
        let ang = acos(clamp(dot(star, d), -1.0, 1.0));
        if ang > sigma * 4.0 {
            continue;
        }
        let u = max(hash3f(c + vec3<i32>(7, 3, 1)), 1e-4);
        let mag = max(6.5 + 2.0 * log(u) / log(10.0), -1.5);
        let e = 2.08e-6 * pow(10.0, -0.4 * mag);
        let temp = hash3f(c + vec3<i32>(2, 9, 4));
        let tint = mix(vec3<f32>(0.75, 0.85, 1.2), vec3<f32>(1.2, 0.95, 0.7), temp);
        sum += tint * e / (2.0 * PI * sigma * sigma) * exp(-0.5 * ang * ang / (sigma * sigma));
    }
    return sum * view.sky.x;
}
