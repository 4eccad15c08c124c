//! The workbench driven as a user would, in egui_kittest's headless harness (the renderer runs
//! on the test GPU): open a preset, select a tap, change a setting and see the render change,
//! save and reload, and see a broken shader's error in the console.

mod common;

use std::time::Duration;

use egui_kittest::kittest::Queryable;
use egui_kittest::Harness;
use pavilion::app::Workbench;
use pavilion::live::Live;
use pavilion::scene::Preset;
use pavilion::shader::watcher::Watcher;

/// Steps the UI `n` times, then until the render thread has answered everything asked of it.
fn steps(h: &mut Harness<'_, Workbench>, n: usize) {
    for _ in 0..n {
        h.step();
    }
    settle(h);
}

/// Steps until the workbench is idle (the frame and its refinement rendered, reloads answered).
fn settle(h: &mut Harness<'_, Workbench>) {
    let started = std::time::Instant::now();
    while !h.state().idle() {
        assert!(started.elapsed() < Duration::from_secs(180), "the workbench never settled");
        std::thread::sleep(Duration::from_millis(5));
        h.step();
    }
}

#[test]
fn a_user_tunes_saves_and_sees_shader_errors() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let preset_path = dir.path().join("afternoon.ron");
    let text = std::fs::read_to_string(common::repo().join("scenes/tests/pavilion_afternoon.ron")).expect("preset");
    let assets = common::repo().join("scenes/assets");
    std::fs::write(&preset_path, text.replace("../assets", &assets.display().to_string())).expect("write");

    let live = Live::new(common::gpu(), shaders.path(), &preset_path).expect("live scene");
    let watcher = Watcher::new(shaders.path(), Some(&preset_path)).expect("watcher");
    let app = Workbench::new(live, watcher, preset_path.clone(), None);
    let mut h = Harness::builder().with_size(egui::vec2(1400.0, 900.0)).build_eframe(|_cc| app);
    steps(&mut h, 4);
    let (shown, first) = h.state().shown();
    assert_eq!(shown, Some("tonemap.ldr"), "the final image is shown first");
    let first = first.to_vec();
    assert!(!first.is_empty());

    // Select a tap: the viewport shows it.
    h.get_by_label_contains("gbuffer.normal").click();
    steps(&mut h, 3);
    assert_eq!(h.state().shown().0, Some("gbuffer.normal"));
    h.get_by_label("final image").click();
    steps(&mut h, 3);

    // Change a setting: turning the sky off changes the picture and marks the preset dirty.
    h.get_by_label("sky").click();
    steps(&mut h, 2);
    h.get_by_label("enabled").click();
    steps(&mut h, 3);
    assert!(!h.state().preset().passes.sky.enabled);
    assert!(h.state().dirty());
    assert_ne!(h.state().shown().1, &first[..], "the render changed");

    // Save: the file now holds the change, parses, and the dirty marker is gone.
    h.get_by_label("Save").click();
    steps(&mut h, 3);
    assert!(!h.state().dirty());
    let saved = Preset::load(&preset_path).expect("the saved preset parses");
    assert!(!saved.preset.passes.sky.enabled);
    assert_eq!(saved.preset.assets, h.state().preset().assets, "nothing the file had is lost");
    let saved_text = std::fs::read_to_string(&preset_path).expect("read");
    assert!(saved_text.starts_with("// The pavilion alone"), "comments and layout survive a save:\n{saved_text}");
    assert!(saved_text.lines().count() <= text.lines().count() + 1, "only the change was written:\n{saved_text}");

    // Edited on disk with no unsaved UI edits: the workbench reloads it.
    let on_disk = std::fs::read_to_string(&preset_path).expect("read").replace("enabled: false", "enabled: true");
    std::fs::write(&preset_path, on_disk).expect("write");
    let mut reloaded = false;
    for _ in 0..100 {
        std::thread::sleep(Duration::from_millis(30));
        h.step();
        if h.state().preset().passes.sky.enabled {
            reloaded = true;
            break;
        }
    }
    assert!(reloaded, "the preset reloads from disk: {:?}", h.state().console());
    assert!(!h.state().dirty());

    // Break a shader on disk: its located error reaches the console; the frame still renders.
    let sky = shaders.path().join("passes/sky.wgsl");
    let good = std::fs::read_to_string(&sky).expect("read");
    std::fs::write(&sky, good.replace("var l: vec3<f32>;", "var l: f32;")).expect("write");
    // The reload is answered by the render thread after the frame it is rendering (the preset
    // reload's, with its refinement): give it a minute on a loaded machine.
    let mut found = false;
    for _ in 0..2000 {
        std::thread::sleep(Duration::from_millis(30));
        h.step();
        if h.state().console().iter().any(|l| l.contains("passes/sky.wgsl:") && l.contains("var l")) || h.state().console().iter().any(|l| l.contains("sky.wgsl:")) {
            found = true;
            break;
        }
    }
    assert!(found, "console: {:?}", h.state().console());
}

fn workbench_on(rel: &str, dir: &std::path::Path, shaders: &std::path::Path) -> (Harness<'static, Workbench>, std::path::PathBuf) {
    workbench_with(rel, dir, shaders, |t| t)
}

/// [`workbench_on`] with the preset's text changed by `edit` first.
fn workbench_with(rel: &str, dir: &std::path::Path, shaders: &std::path::Path, edit: impl Fn(String) -> String) -> (Harness<'static, Workbench>, std::path::PathBuf) {
    let preset_path = dir.join("edited.ron");
    let text = edit(std::fs::read_to_string(common::repo().join(rel)).expect("preset"));
    let assets = common::repo().join("scenes/assets");
    std::fs::write(&preset_path, text.replace("../assets", &assets.display().to_string())).expect("write");
    let live = Live::new(common::gpu(), shaders, &preset_path).expect("live scene");
    let watcher = Watcher::new(shaders, Some(&preset_path)).expect("watcher");
    let app = Workbench::new(live, watcher, preset_path.clone(), None);
    // Tall enough that an open pass section near the end of the list is on screen.
    let h = Harness::builder().with_size(egui::vec2(1500.0, 1100.0)).build_eframe(|_cc| app);
    (h, preset_path)
}

/// Steps until `done` holds (file events arrive asynchronously), at most 200 times (six seconds
/// and the steps' own time).
fn step_until(h: &mut Harness<'_, Workbench>, done: impl Fn(&Workbench) -> bool) -> bool {
    step_within(h, 200, done)
}

/// Steps the UI (30 ms apart) until `done` holds, at most `steps` times: a wait, not a
/// timing, so what comes at the end may take a loaded machine long.
fn step_within(h: &mut Harness<'_, Workbench>, steps: u32, done: impl Fn(&Workbench) -> bool) -> bool {
    for _ in 0..steps {
        std::thread::sleep(Duration::from_millis(30));
        h.step();
        if done(h.state()) {
            return true;
        }
    }
    false
}

#[test]
fn settings_the_old_list_missed_have_controls_and_save_as_follows_the_new_file() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, old_path) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    // In the default window the view controls are on screen, however many taps the list has.
    let window = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(1500.0, 900.0));
    for label in ["false colour", "highlight NaN / Inf", "auto range"] {
        let r = h.get_by_label(label).rect();
        assert!(window.contains_rect(r), "{label} at {r:?}, outside the window");
    }
    // `tonemap.dither` had no control: its pass's section has a checkbox with its doc.
    assert!(h.state().preset().passes.tonemap.dither);
    h.get_by_label("tonemap").click();
    steps(&mut h, 2);
    h.get_by_label("dither").click();
    steps(&mut h, 2);
    assert!(!h.state().preset().passes.tonemap.dither, "the dither checkbox turns it off");
    assert!(h.state().dirty());

    // Save as: the new file is the one written, watched and reloaded from.
    let new_path = dir.path().join("copy.ron");
    h.state_mut().save_to(&new_path);
    steps(&mut h, 2);
    assert_eq!(h.state().preset_path(), new_path.as_path());
    assert!(!h.state().dirty());
    assert!(!Preset::load(&new_path).expect("saved").preset.passes.tonemap.dither);
    // An edit of the old file is not loaded over the work...
    let old = std::fs::read_to_string(&old_path).expect("read");
    std::fs::write(&old_path, old.replace("hour: 17.3", "hour: 9.0")).expect("write");
    let hour = h.state().preset().time.hour;
    assert!(!step_until(&mut h, |w| w.preset().time.hour != hour), "an edit of the old file reloaded over the new one");
    // ... and an edit of the new one is.
    let new = std::fs::read_to_string(&new_path).expect("read");
    assert!(new.contains("hour: 17.3"), "{new}");
    std::fs::write(&new_path, new.replace("hour: 17.3", "hour: 10.0")).expect("write");
    assert!(step_until(&mut h, |w| w.preset().time.hour == 10.0), "the new file reloads: {:?}", h.state().console());
}

#[test]
fn a_b_of_identical_presets_shows_identical_halves_and_inspects_each_half() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/clouds_only.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    h.state_mut().set_ab(Some(0.5));
    for _ in 0..4 {
        // Each refresh renders A and B: with no edits they are the same preset.
        h.state_mut().request_frame();
        steps(&mut h, 2);
        let (a, b) = (h.state().shown().1.to_vec(), h.state().shown_b().to_vec());
        assert!(!a.is_empty() && a == b, "A and B of the same preset differ");
    }
    // The inspector reads the half under the cursor: one texel, read back asynchronously.
    let mut read = |u: f32| {
        for _ in 0..200 {
            if let Some(t) = h.state_mut().inspect(u, 0.5) {
                return t;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        panic!("no value under {u}");
    };
    let (left, right) = (read(0.25), read(0.75));
    assert!(left.starts_with("A ") && right.starts_with("B "), "{left} / {right}");
}

/// The viewport renders in physical pixels: at two pixels per point the frame has four times
/// the pixels of the same window at one.
#[test]
fn the_viewport_renders_in_physical_pixels() {
    let shaders = common::shader_copy();
    let mut sizes = Vec::new();
    for ppp in [1.0f32, 2.0] {
        let dir = tempfile::tempdir().expect("tmp");
        let preset_path = dir.path().join("sky.ron");
        std::fs::copy(common::repo().join("scenes/tests/sky_only.ron"), &preset_path).expect("copy");
        let live = Live::new(common::gpu(), shaders.path(), &preset_path).expect("live scene");
        let watcher = Watcher::new(shaders.path(), Some(&preset_path)).expect("watcher");
        let app = Workbench::new(live, watcher, preset_path.clone(), None);
        let mut h = Harness::builder().with_size(egui::vec2(1000.0, 700.0)).with_pixels_per_point(ppp).build_eframe(|_cc| app);
        h.state_mut().request_frame();
        steps(&mut h, 2);
        sizes.push(h.state().shown().1.len() as f64);
    }
    let ratio = sizes[1] / sizes[0].max(1.0);
    assert!((ratio - 4.0).abs() < 0.2, "pixels at 2 and 1 pixels per point: {sizes:?}");
}

/// The renderer runs on its own thread: a saved shader edit is built there and shown, and the
/// version before it is one click away — rebuilt from memory, the file on disk left as it is.
#[test]
fn a_shader_edit_can_be_gone_back_on_without_touching_the_file() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let before = h.state().shown().1.to_vec();
    let tonemap = shaders.path().join("passes/tonemap.wgsl");
    let good = std::fs::read_to_string(&tonemap).expect("read");
    let edited = good.replace("    return vec4<f32>(m, 1.0);", "    return vec4<f32>(m.bgr, 1.0);");
    assert_ne!(edited, good, "the tone mapper's last line moved; update this test");
    std::fs::write(&tonemap, &edited).expect("write");
    assert!(step_until(&mut h, |w| w.console().iter().any(|l| l.starts_with("reloaded"))), "the edit reloaded: {:?}", h.state().console());
    settle(&mut h);
    assert!(h.state().shown().1 != before, "the edit reached the screen: {:?}", h.state().console());
    h.get_by_label_contains("use the previous passes/tonemap.wgsl").click();
    steps(&mut h, 2);
    assert!(h.state().shown().1 == before, "back to the picture before the edit: {:?}", h.state().console());
    assert_eq!(std::fs::read_to_string(&tonemap).expect("read"), edited, "the file on disk is the user's");
}

/// The interactive budget: previews shrink until they take the budget's time, as measured on
/// this machine; off, they render at the render scale.
#[test]
fn previews_shrink_to_fit_the_interactive_budget() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let start = h.state().preview_scale();
    // Ten microseconds: no frame anywhere renders and comes back that fast.
    h.state_mut().set_interactive_budget(0.01);
    for _ in 0..6 {
        h.state_mut().request_frame();
        steps(&mut h, 2);
    }
    let shrunk = h.state().preview_scale();
    assert!(shrunk < start * 0.5, "the preview scale went from {start} to {shrunk}");
    h.state_mut().set_interactive_budget(0.0);
    assert_eq!(h.state().preview_scale(), 0.5, "off: the render scale");
}

/// Under a budget no frame meets, previews first lower the settings that cost least error per
/// millisecond by the tradeoff tables (the water's grid here) and the toolbar says which; the
/// ocean, whose still clock lets every frame reuse its fields, costs nothing and is left as it
/// is; once the refined frame follows, the preview's FLIP against it is known.
#[test]
fn the_budget_lowers_settings_and_measures_their_error() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_with("scenes/tests/ocean_breeze.ron", dir.path(), shaders.path(), |t| t.replace("quality: Low", "quality: High"));
    steps(&mut h, 3);
    h.state_mut().set_interactive_budget(0.01);
    for _ in 0..3 {
        h.state_mut().request_frame();
        steps(&mut h, 2);
    }
    // The preview's FLIP is worked out off the render thread once the refined frame is shown.
    assert!(step_until(&mut h, |w| w.budget_shown().1.is_some()), "the refined frame followed the preview and its FLIP came");
    let (choice, flip) = h.state().budget_shown();
    assert!(choice.lowered.iter().any(|l| l.pass == "water"), "{choice:?}");
    assert!(!choice.lowered.iter().any(|l| l.pass == "ocean"), "the reused ocean costs nothing: {choice:?}");
    assert!(choice.scale < 0.5, "then the scale: {choice:?}");
    let flip = flip.expect("the refined frame followed the preview");
    assert!(flip > 0.0 && flip < 0.5, "FLIP {flip}");
    h.get_by_label_contains("lowered, FLIP");
}

#[test]
fn a_constant_added_to_a_shader_becomes_a_control_that_saves() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, path) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let (_, before) = h.state().shown();
    // The developer declares a constant in the tone mapper and saves: no Rust change.
    let tonemap = shaders.path().join("passes/tonemap.wgsl");
    let src = std::fs::read_to_string(&tonemap).expect("tonemap");
    let src = src
        .replacen("@fragment", "/// Shows the frame in negative.\noverride negative: bool = false;\n\n@fragment", 1)
        .replacen("return vec4<f32>(m, 1.0);", "return vec4<f32>(select(m, vec3<f32>(1.0) - m, negative), 1.0);", 1);
    std::fs::write(&tonemap, src).expect("write");
    assert!(step_until(&mut h, |w| w.console().iter().any(|l| l.contains("reloaded") && l.contains("tonemap"))), "{:?}", h.state().console());
    steps(&mut h, 2);
    // The artist finds it under its pass and turns it on.
    h.get_by_label("tonemap").click();
    steps(&mut h, 2);
    h.get_by_label("negative").click();
    steps(&mut h, 3);
    let set = h.state().preset().shader_params.get("passes/tonemap.wgsl").and_then(|m| m.get("negative")).copied();
    assert_eq!(set, Some(pavilion::scene::preset::ShaderValue::Bool(true)));
    let (_, after) = h.state().shown();
    // The tone mapper writes linear values that the sRGB target encodes: compare in linear.
    let linear = |v: u8| {
        let c = v as f64 / 255.0;
        if c <= 0.04045 { c / 12.92 } else { ((c + 0.055) / 1.055).powf(2.4) }
    };
    let mean = |px: &[u8]| px.chunks(4).map(|p| linear(p[0])).sum::<f64>() / (px.len() / 4).max(1) as f64;
    assert!((mean(&after) - (1.0 - mean(&before))).abs() < 0.02, "a negative frame: {} then {}", mean(&before), mean(&after));
    // Saved into the file, the value survives a reload of the preset.
    h.state_mut().save_to(&path);
    steps(&mut h, 2);
    let saved = Preset::load(&path).expect("saved");
    assert_eq!(saved.preset.shader_params, h.state().preset().shader_params);
}

/// Under a budget, a tone-map edit's first frame is already the refined one (the display
/// passes run again over the last frame, no preview); a module edit builds what the frame ran,
/// shows it, then builds the other pipelines that import it, and an error among those is
/// reported with its file.
#[test]
fn edits_reach_the_screen_by_the_shortest_way_and_the_rest_builds_after() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    h.state_mut().set_interactive_budget(0.01);
    steps(&mut h, 3);
    let before = h.state().shown().1.to_vec();
    assert!(!h.state().shown_display_rerun());
    let edit = |rel: &str, from: &str, to: &str| common::edit(shaders.path(), rel, from, to);
    edit("passes/tonemap.wgsl", "    return vec4<f32>(m, 1.0);", "    return vec4<f32>(m * 0.5, 1.0);");
    assert!(step_until(&mut h, |w| w.console().iter().any(|l| l.starts_with("reloaded"))), "{:?}", h.state().console());
    settle(&mut h);
    assert!(h.state().shown_display_rerun(), "the edit's frame is the refined one, no preview first");
    let rerun = h.state().shown().1.to_vec();
    assert!(rerun != before, "the edit shows");
    // The next frame renders whole, and gives the same picture.
    h.state_mut().set_interactive_budget(0.0);
    h.state_mut().request_frame();
    steps(&mut h, 2);
    assert!(!h.state().shown_display_rerun());
    assert!(h.state().shown().1 == rerun, "the display passes alone gave the whole frame's image");

    // A change to a function the sky calls: the sky's pipelines first, the others after.
    h.state_mut().set_interactive_budget(0.01);
    edit("lib/view.wgsl", "return normalize(world_from_pixel(view, pixel, 0.5)", "return normalize(world_from_pixel(view, pixel, 0.25)");
    assert!(step_until(&mut h, |w| w.console().iter().any(|l| l.contains("other pipelines of") && l.contains("view.wgsl"))), "{:?}", h.state().console());
    // Compared with the frame before it, rendered after the edit's first frame with the
    // pipelines the reload replaced put back.
    let compared = |w: &Workbench| w.console().iter().any(|l| l.starts_with("edit:") && l.contains("view.wgsl"));
    assert!(step_until(&mut h, compared), "{:?}", h.state().console());
    let d = h.state().edit_diff().cloned().expect("diff");
    assert!(d.changed_fraction > 0.0 && d.flip_mean > 0.0, "the sky's rays moved: {d:?}");
    settle(&mut h);
    assert!(h.state().console().iter().rev().take(4).all(|l| !l.contains(": error")), "{:?}", h.state().console());

    // A module only passes this preset does not run import: nothing to build before the frame;
    // its error comes after it, with its file and line.
    edit("lib/particles.wgsl", "fn particle_random(", "fn particle_random_renamed(");
    let failed = |w: &Workbench| w.console().iter().any(|l| l.contains("no frame had used, some failed"));
    assert!(step_until(&mut h, failed), "{:?}", h.state().console());
    assert!(h.state().console().iter().any(|l| l.contains("lib/particles.wgsl:") || l.contains("particle_random")), "{:?}", h.state().console());
    settle(&mut h);
}

#[test]
fn a_saved_shader_asks_for_its_frame_at_once_and_a_broken_one_renders_nothing() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    h.state_mut().set_interactive_budget(0.01);
    steps(&mut h, 3);
    let edit = |from: &str, to: &str| common::edit(shaders.path(), "passes/tonemap.wgsl", from, to);
    let reloaded = |w: &Workbench, from: usize| w.console()[from..].iter().any(|l| l.starts_with("reloaded"));

    // A good edit: the UI frame that sends the reload asks for the edit's frame behind it,
    // before the reload is answered (not once the answer has waited for another UI frame).
    let ((asked, shown), lines, before) = (h.state().frame_counts(), h.state().console().len(), h.state().shown().1);
    edit("    return vec4<f32>(m, 1.0);", "    return vec4<f32>(m * 0.5, 1.0);");
    assert!(step_until(&mut h, |w| w.frame_counts().0 > asked), "{:?}", h.state().console());
    assert!(!reloaded(h.state(), lines), "asked for after the reload's answer: {:?}", h.state().console());
    settle(&mut h);
    assert!(reloaded(h.state(), lines), "{:?}", h.state().console());
    let edited = h.state().shown().1;
    assert!(edited != before, "the edit shows");
    // One frame for it (the display passes run again over the refined frame), not a second
    // asked for when the reload's answer came.
    assert_eq!(h.state().frame_counts(), (asked + 1, shown + 1));

    // A comment: every pipeline keeps its code, so the refined frame on screen is the edit's
    // and no preview of it is rendered.
    let lines = h.state().console().len();
    edit("    return vec4<f32>(m * 0.5, 1.0);", "    return vec4<f32>(m * 0.5, 1.0); // halved");
    assert!(step_until(&mut h, |w| reloaded(w, lines)), "{:?}", h.state().console());
    settle(&mut h);
    assert_eq!(h.state().frame_counts(), (asked + 2, shown + 1), "{:?}", h.state().console());
    assert!(h.state().shown().1 == edited && h.state().shown_refined());

    // A broken save: its error is reported, and no frame is rendered (it would be the same).
    let lines = h.state().console().len();
    edit("    return vec4<f32>(m * 0.5, 1.0); // halved", "    return vec4<f32>(m * 0.5, 1.0;");
    let failed = |w: &Workbench| w.console()[lines..].iter().any(|l| l.contains("passes/tonemap.wgsl:"));
    assert!(step_until(&mut h, failed), "{:?}", h.state().console());
    settle(&mut h);
    assert_eq!(h.state().frame_counts(), (asked + 3, shown + 1), "{:?}", h.state().console());
    assert!(h.state().shown().1 == edited, "the last good frame stays on screen");
    // Its fix renders again.
    edit("    return vec4<f32>(m * 0.5, 1.0;", "    return vec4<f32>(m * 0.25, 1.0);");
    assert!(step_until(&mut h, |w| w.frame_counts().1 > shown + 1), "{:?}", h.state().console());
    settle(&mut h);
    assert!(h.state().shown().1 != edited, "the fix shows");

    // A broken save while a preview is on its way: the frame it skips leaves the preview on
    // screen, and the refined frame still follows.
    // (Without a budget a preview is the render scale's, rendered whole: no display re-run.)
    assert!(h.state().shown_refined());
    h.state_mut().set_interactive_budget(0.0);
    h.state_mut().request_frame();
    h.step();
    edit("    return vec4<f32>(m * 0.25, 1.0);", "    return vec4<f32>(m * 0.25, 1.0;");
    let lines = h.state().console().len();
    assert!(step_until(&mut h, |w| w.console()[lines..].iter().any(|l| l.contains("passes/tonemap.wgsl:"))), "{:?}", h.state().console());
    settle(&mut h);
    assert!(h.state().shown_refined(), "the preview was refined");
}

#[test]
fn each_good_reload_is_compared_with_the_frame_before_it() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let tonemap = shaders.path().join("passes/tonemap.wgsl");
    let good = std::fs::read_to_string(&tonemap).expect("tonemap");
    // An edit that changes nothing reports nothing changed.
    std::fs::write(&tonemap, format!("{good}\n// a comment\n")).expect("write");
    assert!(step_until(&mut h, |w| w.edit_diff().is_some()), "{:?}", h.state().console());
    let d = h.state().edit_diff().cloned().expect("diff");
    assert_eq!((d.flip_mean, d.flip_max, d.changed_fraction), (0.0, 0.0, 0.0), "{d:?}");
    assert!(d.gpu_ms_delta.contains_key("tonemap") || d.gpu_ms_delta.is_empty(), "{d:?}");
    // A visible one says how much.
    settle(&mut h);
    std::fs::write(&tonemap, good.replacen("return vec4<f32>(m, 1.0);", "return vec4<f32>(m * 0.5, 1.0);", 1)).expect("write");
    assert!(step_until(&mut h, |w| w.edit_diff().is_some_and(|d| d.changed_fraction > 0.0)), "{:?}", h.state().console());
    let d = h.state().edit_diff().cloned().expect("diff");
    assert!(d.flip_mean > 0.01 && d.changed_fraction > 0.5, "{d:?}");
    assert!(h.state().console().iter().any(|l| l.starts_with("edit: FLIP mean")), "{:?}", h.state().console());
    // Before | after is one click.
    settle(&mut h);
    h.get_by_label("before | after").click();
    steps(&mut h, 3);
}

#[test]
fn an_expression_picked_from_the_outline_is_shown_over_the_screen() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/spheres_noon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    h.get_by_label("expression probe").click();
    steps(&mut h, 2);
    h.get_by_label("shader").click();
    steps(&mut h, 2);
    h.get_by_label("passes/lighting.wgsl").click();
    steps(&mut h, 2);
    h.get_by_label("shade").click();
    steps(&mut h, 2);
    h.get_by_label("n_dot_l").click();
    assert!(step_until(&mut h, |w| w.probe().is_some()), "{:?}", h.state().console());
    steps(&mut h, 3);
    let (tap, px) = h.state().shown();
    assert_eq!(tap, Some("probe"));
    assert!(px.chunks(4).any(|p| p[0] > 100) && px.chunks(4).any(|p| p[0] < 20), "N·L shows light and dark");
    h.get_by_label("stop").click();
    assert!(step_until(&mut h, |w| w.probe().is_none()));
}

#[test]
fn the_workbench_writes_a_repro_pack_that_renders_again() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    settle(&mut h);
    let pack = dir.path().join("pack");
    h.state_mut().write_pack_to(&pack);
    // Rendering and writing every tap takes a while on a CPU rasteriser.
    let started = std::time::Instant::now();
    while !h.state().console().iter().any(|l| l.contains("render it again with") || l.starts_with("repro pack:")) {
        assert!(started.elapsed() < Duration::from_secs(120), "no pack after 120 s: {:?}", h.state().console());
        std::thread::sleep(Duration::from_millis(30));
        h.step();
    }
    assert!(h.state().console().iter().any(|l| l.contains("render it again with")), "{:?}", h.state().console());
    let (ok, text) = common::output(common::pavilion().arg("render").arg("--from-pack").arg(&pack).arg("--out").arg(dir.path()));
    assert!(ok && text.contains("bit for bit"), "{text}");
}

#[test]
fn edits_undo_and_redo_with_the_keyboard_and_files_drop_in() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, path) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let cmd = egui::Modifiers::COMMAND;
    h.get_by_label("tonemap").click();
    steps(&mut h, 2);
    h.get_by_label("dither").click();
    steps(&mut h, 2);
    assert!(!h.state().preset().passes.tonemap.dither);
    // Ctrl+Z undoes, Ctrl+Shift+Z redoes.
    h.key_press_modifiers(cmd, egui::Key::Z);
    steps(&mut h, 2);
    assert!(h.state().preset().passes.tonemap.dither, "undone");
    h.key_press_modifiers(cmd | egui::Modifiers::SHIFT, egui::Key::Z);
    steps(&mut h, 2);
    assert!(!h.state().preset().passes.tonemap.dither, "redone");
    // Ctrl+S saves where the preset came from.
    h.key_press_modifiers(cmd, egui::Key::S);
    steps(&mut h, 2);
    assert!(!h.state().dirty());
    assert!(!Preset::load(&path).expect("saved").preset.passes.tonemap.dither);
    // A glTF dropped on the window joins the scene (and undoes like any edit).
    let n = h.state().preset().assets.len();
    h.state_mut().drop_file(&common::repo().join("scenes/assets/spheres.glb"));
    steps(&mut h, 3);
    assert_eq!(h.state().preset().assets.len(), n + 1, "{:?}", h.state().console());
    assert!(h.state_mut().undo());
    assert_eq!(h.state().preset().assets.len(), n);
    // An HDRI dropped on the window lights the scene (and undoes like any edit).
    h.state_mut().drop_file(&common::repo().join("scenes/hdri/forest.exr"));
    steps(&mut h, 3);
    let hdri = h.state().preset().passes.sky.hdri.clone();
    assert!(hdri.is_some_and(|x| x.path.ends_with("forest.exr")), "{:?}", h.state().console());
    assert!(h.state().console().iter().any(|l| l.contains("hdri: ") && l.contains("forest.exr")), "{:?}", h.state().console());
    assert!(h.state_mut().undo());
    assert!(h.state().preset().passes.sky.hdri.is_none());
    // Something else is refused with a word.
    h.state_mut().drop_file(std::path::Path::new("/tmp/notes.txt"));
    assert!(h.state().console().iter().any(|l| l.contains("drop a preset")));
}

/// eframe's storage, in memory.
#[derive(Default)]
struct MemoryStorage(std::collections::HashMap<String, String>);

impl eframe::Storage for MemoryStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn the_next_session_remembers_the_view_and_the_last_preset() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, path) = workbench_on("scenes/tests/sky_only.ron", dir.path(), shaders.path());
    steps(&mut h, 2);
    h.get_by_label("false colour").click();
    steps(&mut h, 2);
    let mut storage = MemoryStorage::default();
    eframe::App::save(h.state_mut(), &mut storage);
    let remembered = h.state().remembered();
    assert!(remembered.view.false_colour && remembered.last_preset.as_deref() == Some(path.as_path()));
    drop(h);
    // Another preset opened next time: the view comes back and the last preset is one key away.
    let other = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/sky_only.ron", other.path(), shaders.path());
    h.state_mut().restore(&storage);
    steps(&mut h, 2);
    assert!(h.state().remembered().view.false_colour);
    assert!(h.state().console().iter().any(|l| l.contains(&path.display().to_string()) && l.contains("Ctrl+O")), "{:?}", h.state().console());
}

/// The cameras of the scene's glTF files are offered in the camera section: picking one
/// looks through it (and undoes like any edit).
#[test]
fn a_files_camera_is_picked_from_the_camera_section() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    h.state_mut().drop_file(std::path::Path::new("/usr/share/assimp/models/glTF2/cameras/Cameras.gltf"));
    steps(&mut h, 3);
    let before = h.state().preset().camera.clone();
    h.get_by_label("camera").click();
    // The scene with the file's cameras arrives from the render thread.
    let mut offered = false;
    for _ in 0..200 {
        std::thread::sleep(Duration::from_millis(30));
        h.step();
        if h.query_by_label("look through").is_some() {
            offered = true;
            break;
        }
    }
    assert!(offered, "no camera picker: {:?}", h.state().console());
    h.get_by_label("look through").click();
    steps(&mut h, 2);
    h.get_by_label("camera0").click();
    steps(&mut h, 2);
    let cam = h.state().preset().camera.clone();
    assert_ne!(cam, before, "{:?}", h.state().console());
    assert!((cam.fov_deg - 0.7f32.to_degrees()).abs() < 1e-3, "the file camera's field of view: {}", cam.fov_deg);
    assert!(h.state_mut().undo());
    assert_eq!(h.state().preset().camera, before, "undone");
}

/// Every shown frame's GPU time per pass is kept, and the bottom panel plots it.
#[test]
fn the_gpu_time_of_each_pass_is_plotted_over_the_frames() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    // A setting changed twice: two more frames (a preview and its refinement each).
    for _ in 0..2 {
        h.get_by_label("tonemap").click();
        steps(&mut h, 2);
        h.get_by_label("dither").click();
        steps(&mut h, 3);
        h.get_by_label("tonemap").click();
        steps(&mut h, 1);
    }
    h.get_by_label("GPU time").click();
    steps(&mut h, 2);
    let history = h.state().gpu_history();
    if history.is_empty() {
        return; // an adapter without timestamp queries times nothing
    }
    assert!(history.len() >= 3, "{} frames", history.len());
    assert!(history.windows(2).all(|w| w[0].0 < w[1].0), "frames in order");
    let last = &history[history.len() - 1].1;
    for pass in ["gbuffer", "lighting", "tonemap"] {
        assert!(last.iter().any(|(p, ms)| *p == pass && ms.is_finite() && *ms >= 0.0), "{pass} in {last:?}");
    }
    assert!(h.query_by_label("total").is_some(), "the plot's legend shows the total");
}

/// The hovered pixel's values go to the clipboard with a right click (or Ctrl+C).
#[test]
fn the_hovered_pixels_values_are_copied() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let at = egui::pos2(750.0, 400.0);
    let mut copied = None;
    for _ in 0..200 {
        h.input_mut().events.push(egui::Event::PointerMoved(at));
        h.step();
        std::thread::sleep(Duration::from_millis(20));
        h.input_mut().events.push(egui::Event::PointerButton { pos: at, button: egui::PointerButton::Secondary, pressed: true, modifiers: Default::default() });
        h.step();
        h.input_mut().events.push(egui::Event::PointerButton { pos: at, button: egui::PointerButton::Secondary, pressed: false, modifiers: Default::default() });
        h.step();
        copied = h.state().console().iter().find(|l| l.starts_with("copied ")).cloned();
        if copied.is_some() {
            break;
        }
    }
    let line = copied.unwrap_or_else(|| panic!("nothing copied: {:?}", h.state().console()));
    // "copied tonemap.ldr (x, y): r g b a": the tap, the texel and four numbers.
    let values: Vec<f32> = line.rsplit(": ").next().unwrap_or("").split_whitespace().filter_map(|v| v.parse().ok()).collect();
    assert_eq!(values.len(), 4, "{line}");
}

/// Open… and Save as… are file dialogs in the window: Ctrl+O lists what can be opened and a
/// pick opens it; Ctrl+Shift+S saves where the dialog says.
#[test]
fn the_file_dialogs_open_and_save_presets() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, path) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let other = dir.path().join("other.ron");
    std::fs::copy(&path, &other).expect("copy");
    std::fs::write(&other, std::fs::read_to_string(&path).expect("read").replace("hour: 17.3", "hour: 8.5")).expect("write");
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    steps(&mut h, 2);
    assert!(h.state_mut().file_dialog_mut().is_some(), "Ctrl+O opens the dialog");
    // The folder's presets are listed; picking one and pressing Open opens it.
    h.get_by_label("other.ron").click();
    steps(&mut h, 1);
    h.get_by_label("Open").click();
    steps(&mut h, 3);
    assert!(h.state_mut().file_dialog_mut().is_none());
    assert_eq!(h.state().preset_path(), other.as_path(), "{:?}", h.state().console());
    assert_eq!(h.state().preset().time.hour, 8.5);
    // Save as: a new name in the same folder.
    h.key_press_modifiers(egui::Modifiers::COMMAND | egui::Modifiers::SHIFT, egui::Key::S);
    steps(&mut h, 2);
    h.state_mut().file_dialog_mut().expect("save dialog").set_name("third");
    steps(&mut h, 1);
    h.get_by_label("Save as").click();
    steps(&mut h, 3);
    let third = dir.path().join("third.ron");
    assert!(third.is_file(), "{:?}", h.state().console());
    assert_eq!(h.state().preset_path().file_name(), third.file_name());
    // Cancel leaves everything as it was.
    h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
    steps(&mut h, 2);
    h.get_by_label("Cancel").click();
    steps(&mut h, 2);
    assert!(h.state_mut().file_dialog_mut().is_none());
    assert_eq!(h.state().preset_path().file_name(), third.file_name());
}

/// Two viewports side by side show two taps of the same frame.
#[test]
fn two_viewports_show_two_taps_of_one_frame() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    h.get_by_label("two viewports").click();
    steps(&mut h, 3);
    h.state_mut().set_side_tap(Some(Some("gbuffer.normal")));
    steps(&mut h, 4);
    let (tap, side) = h.state().shown_side();
    assert_eq!(tap, Some("gbuffer.normal"), "{:?}", h.state().console());
    let (main_tap, main) = h.state().shown();
    assert!(matches!(main_tap, Some("tonemap.ldr") | Some("fxaa.ldr")), "the first viewport keeps the final image: {main_tap:?}");
    assert!(!side.is_empty() && side.len() == main.len(), "both halves the same size: {} and {} bytes", side.len(), main.len());
    let differ = side.chunks_exact(4).zip(main.chunks_exact(4)).filter(|(a, b)| a != b).count();
    assert!(differ * 4 > side.len() / 4, "the normals are not the final image ({differ} pixels differ)");
    h.get_by_label("two viewports").click();
    steps(&mut h, 2);
    assert_eq!(h.state_mut().shown_side().0, Some("gbuffer.normal"), "the side view is kept, but hidden");
}

/// The panels dock left, right or below the viewport, or hide, and the layout is remembered.
#[test]
fn panels_dock_where_they_are_put_and_the_layout_is_remembered() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let (mut h, _) = workbench_on("scenes/tests/pavilion_afternoon.ron", dir.path(), shaders.path());
    steps(&mut h, 3);
    let left_of = |h: &Harness<'_, Workbench>, label: &str| h.get_by_label(label).rect().left();
    // By default the passes are left of the viewport and the settings right of it.
    assert!(left_of(&h, "final image") < 300.0 && left_of(&h, "Scene") > 1000.0);
    h.get_by_label("Layout").click();
    steps(&mut h, 2);
    // Swap them through the layout.
    h.state_mut().layout.passes = pavilion::app::Dock::Right;
    h.state_mut().layout.settings = pavilion::app::Dock::Left;
    steps(&mut h, 3);
    assert!(left_of(&h, "final image") > 1000.0 && left_of(&h, "Scene") < 400.0, "swapped");
    // Hidden: gone from the window.
    h.state_mut().layout.console = pavilion::app::Dock::Hidden;
    steps(&mut h, 3);
    assert!(h.query_by_label("Shader console").is_none());
    let remembered = h.state().remembered();
    assert_eq!(remembered.layout.passes, pavilion::app::Dock::Right);
    assert_eq!(remembered.layout.console, pavilion::app::Dock::Hidden);
}

/// The device is lost (destroyed here, as a driver reset loses it) and the workbench carries
/// on: a new device runs the last good shaders, not the broken file now on disk, and the
/// preset as edited, unsaved, with its undo history, is still there.
#[test]
fn the_workbench_survives_losing_the_device() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let preset_path = dir.path().join("sky.ron");
    std::fs::copy(common::repo().join("scenes/tests/sky_only.ron"), &preset_path).expect("copy");
    // A device of its own: losing the tests' shared one would take the other tests with it.
    let gpu = pavilion::gpu::Gpu::headless(None).expect("a device");
    let live = Live::new(&gpu, shaders.path(), &preset_path).expect("live scene");
    let watcher = Watcher::new(shaders.path(), Some(&preset_path)).expect("watcher");
    let mut app = Workbench::new(live, watcher, preset_path.clone(), None);
    app.keep_device(gpu, None);
    let mut h = Harness::builder().with_size(egui::vec2(1500.0, 1100.0)).build_eframe(|_cc| app);
    steps(&mut h, 3);
    // An unsaved edit, one undo step.
    h.get_by_label("tonemap").click();
    steps(&mut h, 2);
    h.get_by_label("dither").click();
    steps(&mut h, 2);
    assert!(!h.state().preset().passes.tonemap.dither && h.state().dirty());
    // A good shader edit (red and blue swapped), then a broken one the pipelines do not take.
    let tonemap = shaders.path().join("passes/tonemap.wgsl");
    let original = std::fs::read_to_string(&tonemap).expect("read");
    let swapped = original.replace("    return vec4<f32>(m, 1.0);", "    return vec4<f32>(m.bgr, 1.0);");
    assert_ne!(swapped, original, "the tone mapper's last line moved; update this test");
    let warmth = |px: &[u8]| {
        let n = (px.len() / 4).max(1) as f64;
        let (r, b) = px.chunks_exact(4).fold((0.0, 0.0), |(r, b), p| (r + p[0] as f64, b + p[2] as f64));
        (r - b) / n
    };
    // Swapping red and blue turns the picture's balance of the two the other way.
    let before = warmth(&h.state().shown().1);
    assert!(before.abs() > 2.0, "the picture leans to red or to blue ({before})");
    let swapped_shown = |px: &[u8]| warmth(px) * before.signum() < -2.0;
    std::fs::write(&tonemap, &swapped).expect("write");
    assert!(step_until(&mut h, |w| w.console().iter().any(|l| l.starts_with("reloaded"))), "{:?}", h.state().console());
    settle(&mut h);
    assert!(swapped_shown(&h.state().shown().1), "the swap reached the screen");
    std::fs::write(&tonemap, format!("{swapped}\nfn broken( {{\n")).expect("write");
    assert!(step_until(&mut h, |w| w.console().iter().any(|l| l.contains("tonemap.wgsl:") && !l.starts_with("reloaded"))), "{:?}", h.state().console());
    settle(&mut h);

    assert!(h.state_mut().lose_device());
    // A new device compiles every pipeline again: under a full parallel test run on two cores
    // that has taken longer than the other waits allow.
    let renewed = |w: &Workbench| w.console().iter().any(|l| l.starts_with("a new device"));
    assert!(step_within(&mut h, 2000, renewed), "{:?}", h.state().console());
    h.state_mut().request_frame();
    settle(&mut h);
    assert!(h.state().device_lost().is_none(), "the new device is not lost");
    let shown = h.state().shown().1;
    assert!(!shown.is_empty() && swapped_shown(&shown), "the new device runs the good edit, not the broken file: {:?}", h.state().console());
    assert!(!h.state().preset().passes.tonemap.dither && h.state().dirty(), "the unsaved edit survived");
    assert!(h.state_mut().undo());
    assert!(h.state().preset().passes.tonemap.dither, "and so did its undo step");
    // The new device reloads as the old one did.
    std::fs::write(&tonemap, &original).expect("write");
    let reloads = h.state().console().iter().filter(|l| l.starts_with("reloaded")).count();
    assert!(step_until(&mut h, |w| w.console().iter().filter(|l| l.starts_with("reloaded")).count() > reloads), "{:?}", h.state().console());
    settle(&mut h);
    assert!(warmth(&h.state().shown().1) * before.signum() > 2.0, "the file's own version on the new device");

    // A save whose reload the renderer has not answered when the device goes: the new device
    // reads the file again, whatever the old renderer did with it.
    let reloaded = |w: &Workbench| w.console().iter().filter(|l| l.starts_with("reloaded")).count();
    let before_loss = reloaded(h.state());
    std::fs::write(&tonemap, &swapped).expect("write");
    // The step that sends the reload; then, before another step can take its answer, the
    // device goes and the workbench recovers.
    assert!(step_until(&mut h, |w| w.reloads_waiting() > 0), "{:?}", h.state().console());
    assert!(h.state_mut().lose_device());
    assert!(h.state_mut().recover(), "{:?}", h.state().console());
    assert!(h.state().console().iter().any(|l| l.starts_with("reloading passes/tonemap.wgsl again")), "{:?}", h.state().console());
    // Answered by the new renderer (the old one's answer, if it gave one, was not taken).
    assert!(step_within(&mut h, 2000, |w| reloaded(w) > before_loss), "{:?}", h.state().console());
    settle(&mut h);
    assert!(swapped_shown(&h.state().shown().1), "the save made while the device went reached the screen: {:?}", h.state().console());
}
