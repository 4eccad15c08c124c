// sky (multiple-scattering LUT): Hillaire 2020 section 5.2. For a point at altitude h with
// the light at zenith cosine mu_s, second-order scattered light L2 and the transfer f_ms are
// gathered over 64 directions with an isotropic phase; infinite orders sum to
// Psi_ms = L2 / (1 - f_ms). 32x32, recomputed only when the atmosphere changes.
// Reads: sky.transmittance. Writes: sky.multiscatter. Taps: sky.multiscatter.
#import pavilion::math::PI
#import pavilion::atmosphere::{Atmosphere, MULTISCATTER_SIZE, medium_at, light_transmittance,
    distance_to_sphere, hits_ground, distance_to_ground}

@group(0) @binding(0) var<uniform> atmosphere: Atmosphere;
@group(0) @binding(1) var transmittance_lut: texture_2d<f32>;
@group(0) @binding(2) var lut_sampler: sampler;
@group(0) @binding(3) var out_lut: texture_storage_2d<rgba16float, write>;

const DIRECTIONS: u32 = 64u;
const STEPS: u32 = 20u;

@compute @workgroup_size(8, 8, 1)
fn cs_main(@builtin(global_invocation_id) id: vec3<u32>) {
    if f32(id.x) >= MULTISCATTER_SIZE || f32(id.y) >= MULTISCATTER_SIZE {
        return;
    }
    let a = atmosphere;
    let uv = (vec2<f32>(id.xy) + 0.5) / MULTISCATTER_SIZE;
    let mu_s = uv.x * 2.0 - 1.0;
    let r = a.radii.x + clamp(uv.y, 0.0, 1.0) * (a.radii.y - a.radii.x) + 1e-3;
    let origin = vec3<f32>(0.0, r, 0.0);
    let sun = vec3<f32>(sqrt(max(1.0 - mu_s * mu_s, 0.0)), mu_s, 0.0);
    let iso = 1.0 / (4.0 * PI);
    var l2 = vec3<f32>(0.0);
    var f_ms = vec3<f32>(0.0);
    for (var k = 0u; k < DIRECTIONS; k++) {
        // A Fibonacci sphere: even coverage with no preferred axis.
        let z = 1.0 - (f32(k) + 0.5) * 2.0 / f32(DIRECTIONS);
        let phi = f32(k) * 2.39996323;
        let s = sqrt(max(1.0 - z * z, 0.0));
        let dir = vec3<f32>(s * cos(phi), z, s * sin(phi));
        let mu = dir.y;
        let ground = hits_ground(a, r, mu);
        var t_end = max(distance_to_sphere(r, mu, a.radii.y), 0.0);
        if ground {
            t_end = distance_to_ground(a, r, mu);
        }
        let dt = t_end / f32(STEPS);
        var trans = vec3<f32>(1.0);
        var lum = vec3<f32>(0.0);
        var transfer = vec3<f32>(0.0);
        for (var i = 0u; i < STEPS; i++) {
            let p = origin + dir * ((f32(i) + 0.5) * dt);
            let pr = length(p);
            let m = medium_at(a, pr - a.radii.x);
            let scat = m.rayleigh + m.mie;
            let ext = max(m.extinction, vec3<f32>(1e-9));
            let step_t = exp(-m.extinction * dt);
            let integral = (vec3<f32>(1.0) - step_t) / ext;
            let t_sun = light_transmittance(a, transmittance_lut, lut_sampler, pr, dot(p, sun) / pr);
            lum += trans * scat * t_sun * iso * integral;
            transfer += trans * scat * integral;
            trans *= step_t;
        }
        if ground {
            let p = origin + dir * t_end;
            let up = normalize(p);
            let t_sun = light_transmittance(a, transmittance_lut, lut_sampler, length(p), dot(up, sun));
            lum += trans * t_sun * max(dot(up, sun), 0.0) * a.radii.w / PI;
        }
        l2 += lum;
        f_ms += transfer * iso;
    }
    // Average over directions of (L' with isotropic phase); f_ms likewise with 4 pi / N.
    let l2_avg = l2 / f32(DIRECTIONS);
    let f = min(f_ms * 4.0 * PI / f32(DIRECTIONS), vec3<f32>(0.999));
    let psi = l2_avg / (vec3<f32>(1.0) - f);
    textureStore(out_lut, vec2<i32>(id.xy), vec4<f32>(psi, 1.0));
}
