//! The workbench in a real window: under Xvfb (installed by .ci/run) it opens on a preset,
//! renders, and its own screenshot shows the panels and the rendered sky. Without a display it
//! says how to run headless.

mod common;

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

struct Xvfb(Child);

impl Drop for Xvfb {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts Xvfb on a display it picks itself (-displayfd), so tests running side by side never
/// share one server (and lose it when the other test's Xvfb stops).
fn xvfb() -> (Xvfb, String) {
    use std::io::BufRead;
    let mut child = Command::new("Xvfb")
        .args(["-displayfd", "1", "-screen", "0", "1400x900x24", "-nolisten", "tcp"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("Xvfb is installed (Debian's xvfb; .ci/run installs it)");
    let stdout = child.stdout.take().expect("Xvfb's stdout");
    let guard = Xvfb(child);
    // Xvfb writes the display number once it accepts connections.
    let mut line = String::new();
    std::io::BufReader::new(stdout).read_line(&mut line).expect("Xvfb's display number");
    let n: u32 = line.trim().parse().unwrap_or_else(|_| panic!("Xvfb did not start (it said {line:?})"));
    (guard, format!(":{n}"))
}

/// Starts `command` on the X display `display` (and not on any Wayland one), output captured.
fn on_display(command: &mut Command, display: &str) -> Child {
    command.env("DISPLAY", display).env_remove("WAYLAND_DISPLAY").stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("spawn")
}

#[test]
fn the_workbench_opens_in_a_real_window_and_shows_the_render() {
    let (_x, display) = xvfb();
    let dir = tempfile::tempdir().expect("tmp");
    let shot = dir.path().join("workbench.png");
    let mut child = on_display(common::pavilion().args(["open", "scenes/tests/sky_only.ron", "--screenshot"]).arg(&shot), &display);
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > Duration::from_secs(180) {
            let _ = child.kill();
            panic!("the workbench did not take its screenshot within 180 s");
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    let out = child.wait_with_output().expect("output");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    // The status says how it ended (a code, or the signal that killed it) where the output may not.
    assert!(status.success(), "{status}: {text}");
    let img = image::open(&shot).unwrap_or_else(|e| panic!("screenshot: {e}\n{text}")).to_rgba8();
    assert!(img.width() >= 800 && img.height() >= 500, "{}x{}", img.width(), img.height());
    // The dark panels of the UI and the bright sky of the render are both there: looking
    // towards the morning sun, the day's haze makes it a pale blue-white (no warmer than it is
    // blue) above a beige horizon.
    let px: Vec<[u8; 4]> = img.pixels().map(|p| p.0).collect();
    let dark = px.iter().filter(|p| p[0] < 40 && p[1] < 40 && p[2] < 40).count() as f32 / px.len() as f32;
    let sky = px.iter().filter(|p| p[2] >= p[0] && p[2] > 90).count() as f32 / px.len() as f32;
    assert!(dark > 0.1, "UI panels visible ({dark:.2} dark)");
    assert!(sky > 0.15, "the rendered sky fills the viewport ({sky:.2} bright and cool)");
}

#[test]
fn without_a_display_it_says_how_to_run_headless() {
    let out = common::pavilion()
        .args(["open", "scenes/tests/sky_only.ron"])
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("run");
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(text.contains("no display") && text.contains("pavilion render") && text.contains("xvfb-run"), "{text}");
}

/// Stops the workbench with SIGTERM; its `--stats` record and what it printed.
fn stop_for_stats(mut child: Child, stats: &std::path::Path) -> (serde_json::Value, String) {
    let killed = Command::new("kill").args(["-TERM", &child.id().to_string()]).status().expect("kill");
    assert!(killed.success());
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        assert!(start.elapsed() < Duration::from_secs(30), "the workbench did not stop on SIGTERM");
        std::thread::sleep(Duration::from_millis(100));
    }
    let out = child.wait_with_output().expect("output");
    let text = format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    let v = serde_json::from_str(&std::fs::read_to_string(stats).unwrap_or_else(|e| panic!("stats: {e}\n{text}"))).expect("json");
    (v, text)
}

/// `open --stats`: a SIGTERM writes what the session measured — every UI frame, every render
/// and the time from a shader saved on disk to the first render after its reload.
/// Saves `count` edits of the tone mapper in `shaders`, five seconds apart.
fn save_tonemap_edits(shaders: &std::path::Path, count: usize) {
    let tonemap = shaders.join("passes/tonemap.wgsl");
    for i in 0..count {
        let mut text = std::fs::read_to_string(&tonemap).expect("tonemap.wgsl");
        text.push_str(&format!("// edit {i}\n"));
        std::fs::write(&tonemap, text).expect("write");
        std::thread::sleep(Duration::from_secs(5));
    }
}

#[test]
fn the_workbench_writes_its_responsiveness_on_sigterm() {
    let (_x, display) = xvfb();
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let stats = dir.path().join("stats.json");
    let child = on_display(common::pavilion().arg("--shaders").arg(shaders.path()).args(["open", "scenes/tests/sky_only.ron", "--stats"]).arg(&stats), &display);
    // Edits every few seconds, so one lands once the window is up whatever this machine's speed.
    std::thread::sleep(Duration::from_secs(10));
    save_tonemap_edits(shaders.path(), 6);
    let (v, text) = stop_for_stats(child, &stats);
    let list = |k: &str| v[k].as_array().unwrap_or_else(|| panic!("{k} in {v}")).iter().map(|x| x.as_f64().expect("number")).collect::<Vec<f64>>();
    let (ui, render, edit) = (list("ui_frame_ms"), list("render_ms"), list("edit_to_pixels_ms"));
    assert!(ui.len() >= 2 && render.len() >= 2, "{v}");
    assert!(!edit.is_empty(), "a saved shader reached the screen: {v}\n{text}");
    assert!(ui.iter().chain(&render).chain(&edit).all(|x| x.is_finite() && *x >= 0.0), "{v}");
    assert_eq!(v["summary"]["render_ms"]["count"].as_u64(), Some(render.len() as u64));
}

/// `lose-device` on standard input destroys the device under the open window, as a driver
/// reset would lose it: the workbench says so, opens its window again on a new device, renders
/// there and goes on reloading saved shaders; `--stats` records the loss.
#[test]
fn the_workbench_survives_losing_the_device_in_a_real_window() {
    use std::io::Write;
    let (_x, display) = xvfb();
    let shaders = common::shader_copy();
    let dir = tempfile::tempdir().expect("tmp");
    let stats = dir.path().join("stats.json");
    let mut command = common::pavilion();
    command.arg("--shaders").arg(shaders.path()).args(["open", "scenes/tests/sky_only.ron", "--stats"]).arg(&stats).stdin(Stdio::piped());
    let mut child = on_display(&mut command, &display);
    std::thread::sleep(Duration::from_secs(10));
    let mut stdin = child.stdin.take().expect("stdin");
    writeln!(stdin, "lose-device").expect("write to the workbench");
    stdin.flush().expect("flush");
    std::thread::sleep(Duration::from_secs(10));
    // Shader edits after the loss: only the new device can show them.
    save_tonemap_edits(shaders.path(), 5);
    let (v, text) = stop_for_stats(child, &stats);
    assert!(text.contains("the device was lost") && text.contains("recovered on a new device"), "{text}");
    let loss = &v["device_lost"][0];
    assert_eq!(loss["recovered"].as_bool(), Some(true), "{v}\n{text}");
    let before = loss["renders_before"].as_u64().expect("renders_before") as usize;
    let renders = v["render_ms"].as_array().expect("render_ms").len();
    assert!(renders > before, "frames rendered on the new device: {renders} in all, {before} before the loss\n{text}");
    assert!(!v["edit_to_pixels_ms"].as_array().expect("edit_to_pixels_ms").is_empty(), "an edit saved after the loss reached the screen: {v}\n{text}");
}
