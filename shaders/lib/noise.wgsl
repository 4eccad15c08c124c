// Hash and gradient noise shared by the sky (moon surface, stars) and the clouds.
#define_import_path pavilion::noise

fn hash_u32(x_in: u32) -> u32 {
    // Integer hash (lowbias32, Wellons).
    var x = x_in;
    x ^= x >> 16u;
    x *= 0x7feb352du;
    x ^= x >> 15u;
    x *= 0x846ca68bu;
    x ^= x >> 16u;
    return x;
}

fn hash3(p: vec3<i32>) -> u32 {
    let u = bitcast<vec3<u32>>(p);
    return hash_u32(u.x ^ hash_u32(u.y ^ hash_u32(u.z)));
}

fn hash3f(p: vec3<i32>) -> f32 {
    return f32(hash3(p) >> 8u) / 16777216.0;
}

fn grad3(p: vec3<i32>, f: vec3<f32>) -> f32 {
    let h = hash3(p);
    let g = vec3<f32>(f32(h & 255u), f32((h >> 8u) & 255u), f32((h >> 16u) & 255u)) / 127.5 - 1.0;
    return dot(normalize(g + vec3<f32>(1e-4)), f);
}

// Gradient (Perlin) noise in about [-1, 1], periodic with `period` cells when period > 0.
fn perlin3(p: vec3<f32>, period: i32) -> f32 {
    let i = vec3<i32>(floor(p));
    let f = fract(p);
    let u = f * f * f * (f * (f * 6.0 - 15.0) + 10.0);
    var acc = array<f32, 8>();
    for (var k = 0; k < 8; k++) {
        let o = vec3<i32>(k & 1, (k >> 1) & 1, (k >> 2) & 1);
        var c = i + o;
        if period > 0 {
            c = ((c % period) + period) % period;
        }
        acc[k] = grad3(c, f - vec3<f32>(o));
    }
    let x0 = mix(mix(acc[0], acc[1], u.x), mix(acc[2], acc[3], u.x), u.y);
    let x1 = mix(mix(acc[4], acc[5], u.x), mix(acc[6], acc[7], u.x), u.y);
    return mix(x0, x1, u.z) * 1.15;
}

// Worley (cellular) noise: 1 - distance to the nearest feature point, periodic with `period`.
fn worley3(p: vec3<f32>, period: i32) -> f32 {
    let i = vec3<i32>(floor(p));
    let f = fract(p);
    var best = 1e9;
    for (var z = -1; z <= 1; z++) {
        for (var y = -1; y <= 1; y++) {
            for (var x = -1; x <= 1; x++) {
                let o = vec3<i32>(x, y, z);
                var c = i + o;
                if period > 0 {
                    c = ((c % period) + period) % period;
                }
                let h = hash3(c);
                let jitter = vec3<f32>(f32(h & 1023u), f32((h >> 10u) & 1023u), f32((h >> 20u) & 1023u)) / 1023.0;
                let d = vec3<f32>(o) + jitter - f;
                best = min(best, dot(d, d));
            }
        }
    }
    return clamp(1.0 - sqrt(best), 0.0, 1.0);
}

// Value-free fBm of gradient noise, 0..1.
fn fbm3(p: vec3<f32>, octaves: i32) -> f32 {
    var sum = 0.0;
    var amp = 0.5;
    var q = p;
    var norm = 0.0;
    for (var o = 0; o < octaves; o++) {
        sum += amp * perlin3(q, 0);
        norm += amp;
        amp *= 0.5;
        q = q * 2.03 + vec3<f32>(17.1, 3.7, 9.2);
    }
    return clamp(sum / norm * 0.5 + 0.5, 0.0, 1.0);
}

// Interleaved gradient noise (Jimenez 2014) with a per-frame offset: cheap per-pixel jitter.
fn pixel_jitter(pixel: vec2<f32>, frame: f32) -> f32 {
    let p = pixel + 5.588238 * frame;
    return fract(52.9829189 * fract(dot(p, vec2<f32>(0.06711056, 0.00583715))));
}
