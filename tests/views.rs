//! Views own what carries between frames: two views of one renderer never disturb each other,
//! and the same preset in two views gives the same frames.

mod common;

use pavilion::render::{Renderer, View};
use pavilion::scene::{self, Preset};

fn setup(rel: &str) -> (Renderer, scene::LoadedPreset, pavilion::render::scene_gpu::GpuScene) {
    let r = Renderer::new(common::gpu(), &common::shaders()).expect("renderer");
    let lp = Preset::load(common::repo().join(rel)).expect("preset");
    let s = r.upload_scene(&scene::load_assets(&lp).expect("assets"), &lp.preset);
    (r, lp, s)
}

/// Clouds with temporal accumulation and the environment: everything a view carries.
fn temporal(lp: &scene::LoadedPreset) -> Preset {
    let mut p = lp.preset.clone();
    (p.passes.clouds.enabled, p.passes.clouds.temporal, p.passes.environment.enabled) = (true, true, true);
    p
}

#[test]
fn two_views_of_one_preset_render_the_same_frames() {
    let (mut r, lp, s) = setup("scenes/tests/clouds_only.ron");
    let p = temporal(&lp);
    let (mut a, mut b) = (View::new(), View::new());
    let captures = r.passes.environment.captures;
    for frame in 0..4 {
        r.render_frame(&mut a, &s, &p, 64, 36);
        let img_a = r.final_image().expect("a").rgba;
        r.render_frame(&mut b, &s, &p, 64, 36);
        let img_b = r.final_image().expect("b").rgba;
        assert!(img_a == img_b, "frame {frame}: A and B of the same preset differ");
    }
    assert_eq!((a.frame_index(), b.frame_index()), (Some(3), Some(3)), "each view numbers its own frames");
    // A still sky: each view captured its environment once, not once or twice a frame.
    assert_eq!(r.passes.environment.captures - captures, 2);
}

#[test]
fn a_second_view_does_not_disturb_the_first_ones_history() {
    let (mut r, lp, s) = setup("scenes/tests/clouds_only.ron");
    let p = temporal(&lp);
    let mut other = p.clone();
    other.camera.position = [-30.0, 4.0, 25.0];
    other.time.hour -= 2.0;
    // A alone for five frames...
    let mut alone = View::new();
    for _ in 0..5 {
        r.render_frame(&mut alone, &s, &p, 64, 36);
    }
    let expect = r.final_image().expect("alone").rgba;
    // The same five frames with another camera and hour rendered in a second view between them.
    let (mut a, mut b) = (View::new(), View::new());
    let mut interleaved = Vec::new();
    for _ in 0..5 {
        r.render_frame(&mut a, &s, &p, 64, 36);
        interleaved = r.final_image().expect("a").rgba;
        r.render_frame(&mut b, &s, &other, 64, 36);
        assert!(r.final_image().expect("b").rgba != interleaved, "the second view shows another picture");
    }
    assert!(interleaved == expect, "the clouds' history of A was disturbed by B's frames");
}

#[test]
fn restarting_a_view_repeats_its_first_frame() {
    let (mut r, lp, s) = setup("scenes/tests/clouds_only.ron");
    let p = temporal(&lp);
    let mut v = View::new();
    r.render_frame(&mut v, &s, &p, 64, 36);
    let first = r.final_image().expect("first").rgba;
    for _ in 0..3 {
        r.render_frame(&mut v, &s, &p, 64, 36);
    }
    v.restart();
    assert_eq!(v.frame_index(), None);
    r.render_frame(&mut v, &s, &p, 64, 36);
    assert!(r.final_image().expect("restarted").rgba == first, "a restarted view starts its sequence again");
}

/// The sun's cascades are drawn again only when what they show changes: a still frame reuses
/// them and is the same image as one that drew them; moving the camera or the sun, or changing
/// a shadow setting, draws them again.
#[test]
fn still_frames_reuse_the_sun_cascades_and_look_the_same() {
    let (mut r, lp, s) = setup("scenes/tests/pavilion_afternoon.ron");
    let mut p = lp.preset.clone();
    let ran = |r: &mut Renderer, p: &Preset| r.render_frame(&mut View::new(), &s, p, 96, 54).ran().contains(&"shadows");
    assert!(ran(&mut r, &p), "the first frame draws the cascades");
    let drawn = r.final_image().expect("image").rgba;
    assert!(!ran(&mut r, &p), "a still frame reuses them");
    assert!(r.final_image().expect("image").rgba == drawn, "the reused maps give the same image");
    r.passes.shadows.reuse = false;
    assert!(ran(&mut r, &p), "without reuse every frame draws them");
    r.passes.shadows.reuse = true;
    p.camera.position[0] += 1.0;
    assert!(ran(&mut r, &p), "the camera moved: the cascades follow it");
    p.time.hour += 0.1;
    assert!(ran(&mut r, &p), "the sun moved");
    p.passes.shadows.resolution = 512;
    assert!(ran(&mut r, &p), "another resolution");
    p.passes.shadows.evsm_exponent += 1.0;
    assert!(ran(&mut r, &p), "another filter setting");
    assert!(!ran(&mut r, &p), "and still again: reused");
}

/// The workbench submits a frame pass by pass (so its UI's paint waits behind one pass, not a
/// frame): the pictures are the same as from one submission, for every pass the presets run.
#[test]
fn a_frame_submitted_pass_by_pass_is_the_same_picture() {
    for rel in ["scenes/lakeside.ron", "scenes/night_lanterns.ron", "scenes/snow.ron"] {
        let (mut r, lp, s) = setup(rel);
        let mut frames = Vec::new();
        for sliced in [false, true] {
            r.slice_submissions = sliced;
            let mut v = View::new();
            let mut last = Vec::new();
            for _ in 0..2 {
                r.render_frame(&mut v, &s, &lp.preset, 96, 54);
                last = r.final_image().expect("image").rgba;
            }
            frames.push(last);
        }
        assert!(frames[0] == frames[1], "{rel}: submitted pass by pass, the frame differs");
    }
}


fn viewport_draw(r: &Renderer, tap: pavilion::render::viewport::TapTexture, s: &pavilion::render::viewport::ViewSettings) -> (Vec<u8>, pavilion::render::viewport::RangeStats) {
    let pass = pavilion::render::viewport::ViewportPass::new(&r.device, r.cache.library().clone());
    let (display, stats) = pass.draw(&r.device, &r.queue, &tap, s).expect("draw");
    (pavilion::gpu::read_texture_rgba8(&r.device, &r.queue, &display.texture).expect("read"), stats)
}

/// The workbench's viewport draws a tap on the GPU: in each tap's own display encoding it is
/// the CPU's encoding (what `render --tap` writes), and the range it finds is the image's.
#[test]
fn the_viewport_shows_each_kind_of_tap_as_the_cpu_encodes_it() {
    let (mut r, lp, s) = setup("scenes/tests/pavilion_afternoon.ron");
    r.render_frame(&mut View::new(), &s, &lp.preset, 96, 54);
    for name in ["tonemap.ldr", "gbuffer.normal", "gbuffer.depth", "lighting.hdr", "gbuffer.roughness", "shadows.cascade0"] {
        let cpu = r.read_tap(name).expect("tap");
        let (shown, stats) = viewport_draw(&r, r.tap_texture(name).expect("tap texture"), &Default::default());
        let expect = cpu.to_rgba8();
        let worst = shown.iter().zip(&expect).map(|(a, b)| (*a as i32 - *b as i32).abs()).max().unwrap_or(255);
        assert_eq!(shown.len(), expect.len(), "{name}");
        assert!(worst <= 1, "{name}: the viewport differs from the CPU encoding by {worst}/255");
        let rgb = cpu.rgba.chunks_exact(4).flat_map(|c| c[..3].to_vec());
        let (lo, hi) = rgb.fold((f32::INFINITY, f32::NEG_INFINITY), |(l, h), v| (l.min(v), h.max(v)));
        assert_eq!(stats.range, (lo, hi), "{name}: the range");
        assert_eq!(stats.non_finite, 0, "{name}");
    }
}

/// NaN shows magenta and ±Inf cyan, are counted, and stay out of the range; a manual range
/// maps lo..hi to black..white.
#[test]
fn the_viewport_highlights_and_counts_non_finite_values() {
    use pavilion::render::taps::TapKind;
    use pavilion::render::viewport::{TapTexture, ViewSettings};
    let (r, _, _) = setup("scenes/tests/sky_only.ron");
    let values: [[f32; 4]; 4] = [[f32::NAN, 0.0, 0.0, 1.0], [f32::INFINITY, 0.0, 0.0, 1.0], [0.25; 4], [-2.0, 4.0, 0.5, 1.0]];
    let texture = r.device.create_texture(&wgpu::TextureDescriptor {
        label: Some("test::tap"),
        size: wgpu::Extent3d { width: 4, height: 1, depth_or_array_layers: 1 },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Float,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST | wgpu::TextureUsages::COPY_SRC,
        view_formats: &[],
    });
    r.queue.write_texture(
        wgpu::TexelCopyTextureInfo { texture: &texture, mip_level: 0, origin: wgpu::Origin3d::ZERO, aspect: wgpu::TextureAspect::All },
        bytemuck::cast_slice(&values),
        wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(64), rows_per_image: Some(1) },
        wgpu::Extent3d { width: 4, height: 1, depth_or_array_layers: 1 },
    );
    let tap = TapTexture { name: "test".into(), kind: TapKind::Data, texture };
    let (px, stats) = viewport_draw(&r, tap.clone(), &ViewSettings::default());
    assert_eq!(&px[0..3], &[255, 0, 255], "NaN is magenta");
    assert_eq!(&px[4..7], &[0, 255, 255], "Inf is cyan");
    assert_eq!(stats.non_finite, 2, "one NaN and one Inf among the shown channels");
    assert_eq!(stats.range, (-2.0, 4.0), "the finite range");
    // Red alone, manual range 0..0.5: 0.25 is mid grey, -2 black.
    let red = ViewSettings { channel: 1, auto_range: false, lo: 0.0, hi: 0.5, ..ViewSettings::default() };
    let (px, stats) = viewport_draw(&r, tap.clone(), &red);
    assert!((px[8] as i32 - 128).abs() <= 1 && px[8] == px[9] && px[9] == px[10], "{:?}", &px[8..12]);
    assert_eq!(&px[12..15], &[0, 0, 0]);
    assert_eq!(stats.range, (-2.0, 0.25), "the red channel's range");
    let texel = pavilion::render::viewport::read_texel(&r.device, &r.queue, &tap, (3, 0)).expect("texel");
    assert_eq!(texel, [-2.0, 4.0, 0.5, 1.0], "the inspector's texel is the raw value");
}
