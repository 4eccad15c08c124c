//! `pavilion watch`: hot reload headless. A broken shader gives located errors and leaves the
//! image alone; the fix writes a new image; a shared-module edit rebuilds only its dependents;
//! preset edits reload the same way; end of input stops it cleanly.

mod common;

use std::io::{BufRead, BufReader};
use std::process::Stdio;
use std::sync::mpsc::{channel, Receiver};
use std::time::{Duration, SystemTime};

fn next_line(rx: &Receiver<String>) -> serde_json::Value {
    let line = rx.recv_timeout(Duration::from_secs(60)).expect("a JSON line from watch within 60 s");
    serde_json::from_str(&line).unwrap_or_else(|e| panic!("not JSON ({e}): {line}"))
}

fn modified(p: &std::path::Path) -> SystemTime {
    std::fs::metadata(p).and_then(|m| m.modified()).expect("image exists")
}

/// Rewrites a file the way many editors save: a temporary file renamed over the original.
fn save_by_rename(path: &std::path::Path, text: &str) {
    let tmp = path.with_extension("swp");
    std::fs::write(&tmp, text).expect("write");
    std::fs::rename(&tmp, path).expect("rename");
}

/// Starts `watch` on a preset with a shader folder, writing `out`; returns once it is watching,
/// with its JSON lines.
fn spawn_watch(preset: &std::path::Path, shaders: &std::path::Path, out: &std::path::Path, args: &[&str]) -> (std::process::Child, Receiver<String>) {
    let mut child = common::pavilion()
        .arg("watch")
        .arg(preset)
        .arg("--shaders")
        .arg(shaders)
        .arg("--out")
        .arg(out)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn watch");
    let (tx, rx) = channel();
    let stdout = child.stdout.take().expect("stdout");
    std::thread::spawn(move || {
        for line in BufReader::new(stdout).lines().map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let (err_tx, err_rx) = channel();
    let stderr = child.stderr.take().expect("stderr");
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            let _ = err_tx.send(line);
        }
    });
    // Wait until it is watching (the first image is written before the watcher starts).
    loop {
        let line = err_rx.recv_timeout(Duration::from_secs(60)).expect("watch starts within 60 s");
        if line.starts_with("watching") {
            break;
        }
    }
    (child, rx)
}

/// With a budget the frame cannot meet, the first pixels after an edit are a smaller frame
/// scaled up to the output size; the full-size frame follows and is the one left on disk.
/// Without one, every frame is full size. An edit that leaves every pipeline's code as it was
/// (a comment) renders nothing: the image on disk is its frame already.
#[test]
fn watch_shows_an_edit_first_at_the_budget_then_refines() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let preset = common::repo().join("scenes/tests/sky_only.ron");
    // A pass before the display passes: a tone-map edit would only run those again.
    let sky = shaders.path().join("passes/sky.wgsl");
    let good = std::fs::read_to_string(&sky).expect("read");
    for (budget, previews) in [("0.001", true), ("0", false)] {
        let out = dir.path().join(format!("frame{budget}.png"));
        let (mut child, rx) = spawn_watch(&preset, shaders.path(), &out, &["--size", "96x54", "--budget", budget]);
        let full = image::open(&out).expect("first image").to_rgba8();
        // A function nothing calls: new code to build, the same image.
        let unused = format!("{good}\nfn unused_by_budget() -> f32 {{ return {budget}; }}\n");
        save_by_rename(&sky, &unused);
        let r = next_line(&rx);
        assert_eq!(r["ok"], true, "{r}");
        let latency = r["latency_ms"].as_f64().expect("latency");
        if previews {
            let scale = r["preview_scale"].as_f64().expect("a preview under a budget nothing meets");
            assert!((0.1..1.0).contains(&scale), "{r}");
            assert!(r["refined_latency_ms"].as_f64().is_some_and(|t| t >= latency), "{r}");
            // The preview against the frame after it: what the budget learns from.
            let flip = r["preview_flip"].as_f64().expect("the preview's FLIP against the refined frame");
            assert!((0.0..=1.0).contains(&flip), "{r}");
        } else {
            assert!(r.get("preview_scale").is_none() && r.get("refined_latency_ms").is_none() && r.get("preview_flip").is_none(), "{r}");
        }
        let after = image::open(&out).expect("image").to_rgba8();
        assert_eq!((after.width(), after.height()), (96, 54));
        assert_eq!(after.as_raw(), full.as_raw(), "a function nothing calls changes nothing in the refined frame");
        let written = modified(&out);
        save_by_rename(&sky, &format!("{unused}// a comment\n"));
        let r = next_line(&rx);
        assert_eq!((r["ok"].clone(), r["pipelines_rebuilt"].clone()), (true.into(), 0.into()), "{r}");
        assert!(r.get("preview_scale").is_none() && r.get("refined_latency_ms").is_none(), "no preview of the same frame: {r}");
        assert_eq!(r["diff"]["changed_fraction"], 0.0, "{r}");
        assert_eq!(modified(&out), written, "the image is not written again");
        drop(child.stdin.take());
        assert!(child.wait().expect("wait").success());
    }
}

/// Under a budget the preview first lowers what costs least error per millisecond saved (the
/// ocean's FFT size here), by the tradeoff tables, and says so; the refined frame keeps the
/// preset's own settings.
#[test]
fn watch_lowers_settings_for_the_preview() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let preset = dir.path().join("sea.ron");
    let sea = std::fs::read_to_string(common::repo().join("scenes/tests/ocean_breeze.ron")).expect("read");
    std::fs::write(&preset, sea.replace("quality: Low", "quality: High")).expect("write");
    // A pass before the display passes: a tone-map edit would only run those again.
    let sky = shaders.path().join("passes/sky.wgsl");
    let good = std::fs::read_to_string(&sky).expect("read");
    let out = dir.path().join("frame.png");
    let (mut child, rx) = spawn_watch(&preset, shaders.path(), &out, &["--size", "96x54", "--budget", "0.001"]);
    let full = image::open(&out).expect("first image").to_rgba8();
    save_by_rename(&sky, &format!("{good}\nfn unused_by_the_preview() -> f32 {{ return 0.0; }}\n"));
    let r = next_line(&rx);
    assert_eq!(r["ok"], true, "{r}");
    let lowered = r["preview_lowered"].as_array().expect("settings lowered for the preview");
    assert!(lowered.iter().any(|l| l["pass"] == "ocean" && l["knob"] == "quality" && l["from"] == "High" && l["to"] == "Low"), "{r}");
    let after = image::open(&out).expect("image").to_rgba8();
    assert_eq!(after.as_raw(), full.as_raw(), "the refined frame is the preset's own");
    drop(child.stdin.take());
    assert!(child.wait().expect("wait").success());
}

#[test]
fn watch_reloads_shaders_and_presets_and_keeps_the_last_good_image() {
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let preset = dir.path().join("p.ron");
    let preset_text = std::fs::read_to_string(common::repo().join("scenes/tests/sky_only.ron")).expect("preset");
    std::fs::write(&preset, &preset_text).expect("write");
    let out = dir.path().join("frame.png");
    let (mut child, rx) = spawn_watch(&preset, shaders.path(), &out, &["--size", "48x27"]);
    let first = std::fs::read(&out).expect("first image");
    let t0 = modified(&out);

    // 1. Break the tonemap shader: a located error, one pipeline, the image untouched.
    let tonemap = shaders.path().join("passes/tonemap.wgsl");
    let good = std::fs::read_to_string(&tonemap).expect("read");
    let broken = good.replace("fn agx(c: vec3<f32>) -> vec3<f32> {", "fn agx(c: vec3<f32>) -> vec3<f32> {\n    let oops: u32 = 1.5;");
    let line = broken.lines().position(|l| l.contains("oops")).map(|i| i + 1).expect("line");
    save_by_rename(&tonemap, &broken);
    let r = next_line(&rx);
    assert_eq!(r["ok"], false, "{r}");
    assert_eq!(r["pipelines_rebuilt"], 1, "{r}");
    let e = &r["errors"][0];
    assert!(e["path"].as_str().unwrap_or("").ends_with("passes/tonemap.wgsl") && e["line"] == line, "{r}");
    assert!(r["latency_ms"].as_f64().is_some_and(|l| l >= 0.0));
    assert_eq!(std::fs::read(&out).expect("image"), first, "a broken shader leaves the image as it was");
    assert_eq!(modified(&out), t0);

    // 2. Fix it: the running pipeline is the good one still, so the image on disk is the
    // fix's frame already and is not written again.
    save_by_rename(&tonemap, &good);
    let r = next_line(&rx);
    assert_eq!(r["ok"], true, "{r}");
    assert_eq!(modified(&out), t0, "nothing the frame runs changed");
    assert_eq!(std::fs::read(&out).expect("image"), first);
    // Against the last good frame (the one before the break) nothing changed.
    let d = &r["diff"];
    assert_eq!((d["flip_mean"].as_f64(), d["flip_max"].as_f64(), d["changed_fraction"].as_f64()), (Some(0.0), Some(0.0), Some(0.0)), "{r}");
    assert!(d["gpu_ms_delta"].as_object().is_some_and(|m| m.contains_key("tonemap")), "{r}");

    // 2b. A visible edit: the diff says how much and where the time went.
    let brighter = good.replacen("return vec4<f32>(m, 1.0);", "return vec4<f32>(m * 1.5, 1.0);", 1);
    assert_ne!(brighter, good);
    save_by_rename(&tonemap, &brighter);
    let r = next_line(&rx);
    let d = &r["diff"];
    assert!(d["flip_mean"].as_f64().is_some_and(|f| f > 0.01) && d["changed_fraction"].as_f64().is_some_and(|c| c > 0.5), "{r}");
    assert!(d["flip_max"].as_f64() >= d["flip_mean"].as_f64(), "{r}");
    save_by_rename(&tonemap, &good);
    let r = next_line(&rx);
    assert!(r["diff"]["changed_fraction"].as_f64().is_some_and(|c| c > 0.5), "back again changes it back: {r}");
    assert_eq!(std::fs::read(&out).expect("image"), first);

    // 3. A shared module, saved in place: exactly the pipelines that import it.
    let view = shaders.path().join("lib/view.wgsl");
    let text = std::fs::read_to_string(&view).expect("read");
    std::fs::write(&view, format!("{text}\n// touched\n")).expect("write");
    let r = next_line(&rx);
    // Counted per built pipeline, as the renderer builds them (the G-buffer's shader is built
    // double- and single-sided).
    let renderer = pavilion::render::Renderer::new(common::gpu(), shaders.path()).expect("renderer");
    let dependents = renderer.cache.library().dependents("lib/view.wgsl");
    let importers = renderer.cache.composed_wgsl().iter().filter(|(_, shader, _)| dependents.iter().any(|x| x == shader)).count();
    // A comment: each of them composed and validated, none with new code to build.
    assert_eq!((r["ok"].clone(), r["pipelines_rebuilt"].clone(), r["pipelines_unchanged"].clone()), (true.into(), 0.into(), importers.into()), "exactly the pipelines that import view.wgsl: {r}");

    // 4. The preset: a valid edit changes the image, an invalid one is located and ignored.
    save_by_rename(&preset, &preset_text.replace("hour: 7.0", "hour: 10.0"));
    let r = next_line(&rx);
    assert_eq!(r["ok"], true, "{r}");
    let later = std::fs::read(&out).expect("image");
    assert_ne!(later, first, "a new sun position changes the sky");
    save_by_rename(&preset, &preset_text.replace("hour: 7.0", "hour: 31.0"));
    let r = next_line(&rx);
    assert_eq!(r["ok"], false, "{r}");
    assert!(r["errors"][0]["message"].as_str().unwrap_or("").contains("time.hour"), "{r}");
    assert_eq!(std::fs::read(&out).expect("image"), later);

    // 5. End of input stops it cleanly.
    drop(child.stdin.take());
    let status = child.wait().expect("wait");
    assert!(status.success(), "{status}");
}

/// A lost device (destroyed here, as a driver reset would lose it) is said so; watch makes a
/// new one, builds every pipeline from the last good shaders — not the broken edit on disk —
/// draws the same frame again and goes on reloading.
#[test]
fn watch_survives_losing_the_device() {
    use std::io::Write;
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let preset = common::repo().join("scenes/tests/sky_only.ron");
    let tonemap = shaders.path().join("passes/tonemap.wgsl");
    let good = std::fs::read_to_string(&tonemap).expect("read");
    let out = dir.path().join("frame.png");
    let (mut child, rx) = spawn_watch(&preset, shaders.path(), &out, &["--size", "96x54"]);
    let first = image::open(&out).expect("first image").to_rgba8();
    save_by_rename(&tonemap, &format!("{good}\nfn broken( {{\n"));
    assert_eq!(next_line(&rx)["ok"], false);
    let mut stdin = child.stdin.take().expect("stdin");
    writeln!(stdin, "lose-device").expect("write");
    stdin.flush().expect("flush");
    let r = next_line(&rx);
    assert!(r["device_lost"].as_str().is_some_and(|s| !s.is_empty()), "{r}");
    assert_eq!(r["recovered"], true, "{r}");
    assert_eq!(r["pipeline_errors"].as_array().map(Vec::len), Some(0), "the last good shaders, not the file on disk: {r}");
    let again = image::open(&out).expect("image").to_rgba8();
    assert_eq!(again.as_raw(), first.as_raw(), "the same frame on the new device");
    let edited = good.replace("    return vec4<f32>(m, 1.0);", "    return vec4<f32>(m.bgr, 1.0);");
    assert_ne!(edited, good, "the tone mapper's last line moved; update this test");
    save_by_rename(&tonemap, &edited);
    let r = next_line(&rx);
    assert_eq!(r["ok"], true, "{r}");
    assert_ne!(image::open(&out).expect("image").to_rgba8().as_raw(), first.as_raw(), "reloads go on after the loss");
    drop(stdin);
    assert!(child.wait().expect("wait").success());
}

/// A tone-map edit runs only the display passes again over the last frame's HDR image, and
/// that is the frame a whole render gives with the edit; an edit of an earlier pass, another
/// preset or another scene renders the frame.
#[test]
fn a_display_pass_edit_reruns_only_the_display_passes() {
    let shaders = common::shader_copy();
    let preset_path = common::repo().join("scenes/tests/spheres_noon.ron");
    let mut live = pavilion::live::Live::new(common::gpu(), shaders.path(), &preset_path).expect("live");
    let (w, h) = (96, 54);
    let (_, before) = live.render_snapshot(w, h).expect("frame");
    // Nothing was built since: a whole frame is needed to know.
    assert!(live.rerender_display_snapshot(w, h).is_none());
    let edit = |rel: &str, from: &str, to: &str| common::edit(shaders.path(), rel, from, to);
    edit("passes/tonemap.wgsl", "    return vec4<f32>(m, 1.0);", "    return vec4<f32>(m * 0.5, 1.0);");
    assert!(live.reload_shader("passes/tonemap.wgsl").ok);
    let (report, display) = live.rerender_display_snapshot(w, h).expect("only the display passes").expect("frame");
    assert!(report.passes.iter().any(|p| p.name == "lighting" && p.ran), "the report keeps the frame's other passes");
    assert!(display.rgba != before.rgba, "the edit shows");
    let (_, whole) = live.render_snapshot(w, h).expect("frame");
    assert!(display.rgba == whole.rgba, "the display passes alone give the whole frame's image");
    // An edit of a pass before them renders the whole frame.
    edit("passes/lighting.wgsl", "let n_dot_v = max(dot(n, v), 1e-4);", "let n_dot_v = max(dot(n, v), 2e-4);");
    assert!(live.reload_shader("passes/lighting.wgsl").ok);
    assert!(live.rerender_display_snapshot(w, h).is_none());
    // As does another preset, after a tone-map edit.
    live.render_snapshot(w, h).expect("frame");
    edit("passes/tonemap.wgsl", "    return vec4<f32>(m * 0.5, 1.0);", "    return vec4<f32>(m * 0.25, 1.0);");
    assert!(live.reload_shader("passes/tonemap.wgsl").ok);
    live.preset.preset.exposure.compensation_ev += 1.0;
    assert!(live.rerender_display_snapshot(w, h).is_none());
    // And another size.
    live.preset.preset.exposure.compensation_ev -= 1.0;
    assert!(live.rerender_display_snapshot(w + 2, h).is_none());
    assert!(live.rerender_display_snapshot(w, h).is_some());
}

/// After an edit whose pipelines no frame had used wait (a needed-first reload), a frame that
/// needs one of them does not run its version from before the edit: they are built and the
/// frame rendered again, and the reload's report counts them.
#[test]
fn a_frame_that_needs_a_waiting_pipeline_runs_the_edit() {
    let shaders = common::shader_copy();
    let preset_path = common::repo().join("scenes/tests/spheres_noon.ron");
    let mut live = pavilion::live::Live::new(common::gpu(), shaders.path(), &preset_path).expect("live");
    let (w, h) = (96, 54);
    assert_eq!(live.preset.preset.passes.shadows.filter, pavilion::settings::passes::shadows::ShadowFilter::Pcf);
    live.render_snapshot(w, h).expect("frame");
    // Darken what the lighting returns: both its entry points call `shade`.
    common::edit(shaders.path(), "passes/lighting.wgsl", "    return shade(frag, true);", "    return shade(frag, true) * vec4<f32>(0.5, 0.5, 0.5, 1.0);");
    let mut report = live.reload_shader_needed_first("passes/lighting.wgsl");
    assert!(report.ok, "{:?}", report.errors);
    assert!(report.pipelines_after_preview >= 1, "the variance pipeline waits: no frame used it");
    // The VSM pipeline is what this frame needs.
    let mut vsm = live.preset.preset.clone();
    vsm.passes.shadows.filter = pavilion::settings::passes::shadows::ShadowFilter::Vsm;
    let (_, shown) = live.render_snapshot_of(&vsm, w, h).expect("frame");
    assert!(!live.renderer.cache.has_pending(), "built for the frame that needed it");
    live.finish_reload(&mut report);
    assert!(report.ok && report.errors.is_empty(), "{:?}", report.errors);
    // The same frame from a renderer that never ran the old version.
    let mut fresh = pavilion::live::Live::new(common::gpu(), shaders.path(), &preset_path).expect("live");
    let (_, expected) = fresh.render_snapshot_of(&vsm, w, h).expect("frame");
    assert!(shown.rgba == expected.rgba, "the frame shows the edit");
}
