// clouds (noise): the textures the cloud model samples, generated once on the GPU, all
// tileable: shape 64^3 (r Perlin-Worley, gba Worley fBm at 4, 8, 16 cells), detail 32^3
// (rgb Worley at 8, 16, 32 cells) and the weather map 256^2 (r coverage, g cloud type,
// b the 2D layer's pattern).
// Writes: clouds.shape, clouds.detail, clouds.weather.
#import pavilion::noise::{perlin3, worley3}

@group(0) @binding(0) var out_shape: texture_storage_3d<rgba8unorm, write>;
@group(0) @binding(1) var out_detail: texture_storage_3d<rgba8unorm, write>;
@group(0) @binding(2) var out_weather: texture_storage_2d<rgba8unorm, write>;

fn worley_fbm(p: vec3<f32>, cells: i32) -> f32 {
    let f = f32(cells);
    return worley3(p * f, cells) * 0.625 + worley3(p * f * 2.0, cells * 2) * 0.25 + worley3(p * f * 4.0, cells * 4) * 0.125;
}

fn perlin_fbm(p: vec3<f32>, cells: i32, octaves: i32) -> f32 {
    var sum = 0.0;
    var amp = 0.5;
    var norm = 0.0;
    var c = cells;
    for (var o = 0; o < octaves; o++) {
        sum += amp * perlin3(p * f32(c), c);
        norm += amp;
        amp *= 0.5;
        c *= 2;
    }
    return clamp(sum / norm * 0.5 + 0.5, 0.0, 1.0);
}

@compute @workgroup_size(4, 4, 4)
fn cs_shape(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id >= vec3<u32>(64u)) {
        return;
    }
    let p = (vec3<f32>(id) + 0.5) / 64.0;
    let perlin = perlin_fbm(p, 4, 4);
    let worley = worley_fbm(p, 4);
    // Perlin-Worley: Perlin remapped by Worley so the billows are round (Schneider 2015).
    let pw = clamp((perlin - (1.0 - worley)) / max(worley, 1e-3) * 0.5 + 0.5 * worley, 0.0, 1.0);
    let w1 = worley_fbm(p, 4);
    let w2 = worley_fbm(p, 8);
    let w3 = worley_fbm(p, 16);
    textureStore(out_shape, vec3<i32>(id), vec4<f32>(pw, w1, w2, w3));
}

@compute @workgroup_size(4, 4, 4)
fn cs_detail(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id >= vec3<u32>(32u)) {
        return;
    }
    let p = (vec3<f32>(id) + 0.5) / 32.0;
    textureStore(out_detail, vec3<i32>(id), vec4<f32>(worley_fbm(p, 4), worley_fbm(p, 8), worley_fbm(p, 16), 1.0));
}

@compute @workgroup_size(8, 8, 1)
fn cs_weather(@builtin(global_invocation_id) id: vec3<u32>) {
    if any(id.xy >= vec2<u32>(256u)) {
        return;
    }
    let p = vec3<f32>((vec2<f32>(id.xy) + 0.5) / 256.0, 0.0);
    // fBm clusters around 0.5; stretch it so coverage thresholds spread over the whole range.
    let stretch = 2.8;
    let coverage = clamp((perlin_fbm(p + vec3<f32>(0.0, 0.0, 0.25), 4, 5) - 0.5) * stretch + 0.5, 0.0, 1.0);
    let kind = clamp((perlin_fbm(p + vec3<f32>(0.0, 0.0, 0.5), 2, 3) - 0.5) * stretch + 0.5, 0.0, 1.0);
    let streaks = clamp((perlin_fbm(vec3<f32>(p.x, p.y * 0.25, 0.75), 8, 4) - 0.5) * stretch + 0.5, 0.0, 1.0);
    textureStore(out_weather, vec2<i32>(id.xy), vec4<f32>(coverage, kind, streaks, 1.0));
}
