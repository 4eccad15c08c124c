// dof: depth of field from the circle of confusion.
//   method 0 — the seed's depth-band box blur: a 5x5 box scaled to the pixel's own CoC that
//     only takes samples of a similar band, so sharp things do not smear into blurred ones.
//   method 1 — gather bokeh (scatter-as-gather, after Gustafsson 2018): samples on a Vogel
//     disc out to the neighbourhood's largest CoC; a sample counts where its own CoC reaches
//     this pixel, and samples behind the pixel spread no further than the pixel's own CoC, so
//     an in-focus foreground never takes on the blurred background. Samples that do not
//     count repeat the running average, so they change nothing.
// A pixel whose neighbourhood is in focus (CoC under half a pixel) is returned unchanged.
// Reads: lighting.hdr, dof.coc, dof tiles. Writes: lighting.hdr (through a copy).
#import pavilion::math::{PI, fullscreen_position, finite_rgb}

struct DofParams {
    lens: vec4<f32>,
    // x largest CoC radius (px), y samples, z method (0 box bands, 1 gather), w tile size (px).
    gather: vec4<f32>,
};

@group(0) @binding(0) var<uniform> dof: DofParams;
@group(0) @binding(1) var hdr: texture_2d<f32>;
@group(0) @binding(2) var coc: texture_2d<f32>;
@group(0) @binding(3) var tile_max: texture_2d<f32>;

@vertex
fn vs_main(@builtin(vertex_index) index: u32) -> @builtin(position) vec4<f32> {
    return fullscreen_position(index);
}

fn load(q: vec2<i32>) -> vec4<f32> {
    let size = vec2<i32>(textureDimensions(hdr));
    let c = clamp(q, vec2<i32>(0), size - 1);
    return vec4<f32>(textureLoad(hdr, c, 0).rgb, textureLoad(coc, c, 0).r);
}

fn neighbourhood_max(pixel: vec2<i32>) -> f32 {
    let n = i32(dof.gather.w);
    let tiles = vec2<i32>(textureDimensions(tile_max));
    let t = pixel / n;
    // Enough tiles around this one to reach the largest CoC allowed.
    let reach = max(i32(ceil(dof.gather.x / dof.gather.w)), 1);
    var m = 0.0;
    for (var y = -reach; y <= reach; y += 1) {
        for (var x = -reach; x <= reach; x += 1) {
            let q = clamp(t + vec2<i32>(x, y), vec2<i32>(0), tiles - 1);
            m = max(m, textureLoad(tile_max, q, 0).r);
        }
    }
    return m;
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> @location(0) vec4<f32> {
    let pixel = vec2<i32>(frag.xy);
    let centre = load(pixel);
    let own = abs(centre.a);
    if dof.gather.z < 0.5 {
        if own < 0.5 {
            return vec4<f32>(centre.rgb, 1.0);
        }
        var sum = vec3<f32>(0.0);
        var weight = 0.0;
        for (var y = -2; y <= 2; y += 1) {
            for (var x = -2; x <= 2; x += 1) {
                let o = vec2<f32>(f32(x), f32(y)) * (own * 0.5);
                let s = load(pixel + vec2<i32>(round(o)));
                // Same band: in front stays in front, behind stays behind, sharp stays out.
                let w = select(0.0, 1.0, abs(s.a) >= 0.5 * own && sign(s.a) == sign(centre.a));
                sum += s.rgb * w;
                weight += w;
            }
        }
        return vec4<f32>(finite_rgb(select(centre.rgb, sum / weight, weight > 0.0)), 1.0);
    }
    let radius = max(own, neighbourhood_max(pixel));
    if radius < 0.5 {
        return vec4<f32>(centre.rgb, 1.0);
    }
    let n = u32(dof.gather.y);
    var color = centre.rgb;
    var total = 1.0;
    let golden = PI * (3.0 - sqrt(5.0));
    for (var i = 0u; i < n; i += 1u) {
        let r = radius * sqrt((f32(i) + 0.5) / f32(n));
        let a = f32(i) * golden;
        // The texel actually read, and its true distance: a sub-pixel radius rounds to a
        // neighbour a whole pixel away, which must not count as closer than it is.
        let off = round(vec2<f32>(cos(a), sin(a)) * r);
        let d = length(off);
        let s = load(pixel + vec2<i32>(off));
        var size = abs(s.a);
        // Behind this pixel (larger signed CoC): spread no further than this pixel's blur.
        if s.a > centre.a {
            size = min(size, max(own, 0.0) * 2.0);
        }
        let m = smoothstep(d - 0.5, d + 0.5, size);
        color += mix(color / total, s.rgb, m);
        total += 1.0;
    }
    return vec4<f32>(finite_rgb(color / total), 1.0);
}
