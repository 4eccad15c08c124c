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

