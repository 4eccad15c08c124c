//! `bench`, `tradeoff` and `extremes` as commands: they produce complete, finite reports.
//! (Timings are printed and written, never compared against thresholds.)

mod common;

use common::pavilion;

fn run(c: &mut std::process::Command) -> String {
    let (ok, text) = common::output(c);
    assert!(ok, "{text}");
    text
}

#[test]
fn bench_writes_a_table_and_json_for_every_pass() {
    let dir = tempfile::tempdir().expect("tmp");
    let json = dir.path().join("bench.json");
    let text = run(pavilion().args(["bench", "scenes/tests/pavilion_afternoon.ron", "--size", "96x54", "--frames", "3", "--warmup", "1", "--json"]).arg(&json));
    for pass in ["shadows", "gbuffer", "lighting", "sky", "tonemap", "total", "CPU frame", "MiB"] {
        assert!(text.contains(pass), "{pass} in:\n{text}");
    }
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).expect("json")).expect("valid json");
    let passes = v["passes"].as_array().expect("passes");
    assert_eq!(passes.len(), pavilion::render::passes::PASSES.len());
    for p in passes {
        // The preset has no clouds or fog; the environment is captured once and then reused.
        let always = ["shadows", "gbuffer", "lighting", "sky", "tonemap"].contains(&p["name"].as_str().unwrap_or_default());
        if always {
            assert_eq!(p["frames_run"], 3, "{p}");
        }
        if let Some(m) = p["gpu_ms"]["median"].as_f64() {
            assert!(m.is_finite() && m >= 0.0);
        }
    }
    assert!(v["target_bytes"].as_u64().unwrap_or(0) > 96 * 54 * 40);
    // The floor, timed in the same run: a full-screen copy costs less than the lit frame's
    // heaviest passes, and the table quotes them as its multiples.
    if v["passes"].as_array().is_some_and(|ps| ps.iter().any(|p| p["gpu_ms"]["median"].is_f64())) {
        let floor = v["floor_ms"].as_f64().expect("floor_ms with timestamp queries");
        let total = v["gpu_total_ms"].as_f64().expect("total");
        assert!(floor > 0.0 && floor < total, "floor {floor} ms, frame {total} ms");
        assert!(text.contains("× floor") && text.lines().any(|l| l.starts_with("floor")), "{text}");
    }
}

#[test]
fn tradeoff_writes_csv_plot_and_recommendations() {
    let dir = tempfile::tempdir().expect("tmp");
    let text = run(pavilion().args(["tradeoff", "scenes/tests/pavilion_afternoon.ron", "--size", "64x36", "--frames", "1", "--out"]).arg(dir.path()));
    assert!(text.contains("recommended per time budget"), "{text}");
    let csv = std::fs::read_to_string(dir.path().join("shadows.csv")).expect("csv");
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 21, "4 quality levels, 4 resolutions, 4 cascade counts, 2 variance filters, 7 casters' levels of detail:\n{csv}");
    let pareto = |r: &str| r.split(',').nth(7) == Some("true");
    assert!(rows.iter().any(|r| pareto(r)), "a Pareto front:\n{csv}");
    for r in &rows {
        let cols: Vec<&str> = r.split(',').collect();
        for c in &cols[3..7] {
            let v: f64 = c.parse().expect("number");
            assert!(v.is_finite() && v >= 0.0, "{r}");
        }
        // The shadow maps' and the lighting's own times, which add up to the pass's.
        let each: Vec<(&str, f64)> = cols[8].split(';').map(|e| e.split_once('=').map(|(n, ms)| (n, ms.parse().expect("ms"))).expect("name=ms")).collect();
        assert_eq!(each.iter().map(|e| e.0).collect::<Vec<_>>(), ["shadows", "lighting"], "{r}");
        let sum: f64 = each.iter().map(|e| e.1).sum();
        let total: f64 = cols[3].parse().expect("number");
        assert!((sum - total).abs() < 1e-3 && each.iter().all(|e| e.1.is_finite() && e.1 >= 0.0), "{r}");
    }
    for pass in ["gbuffer", "sky", "ocean", "clouds", "volumetrics", "bloom", "ssao", "dof", "lanterns", "flare", "fxaa"] {
        let csv = std::fs::read_to_string(dir.path().join(format!("{pass}.csv"))).unwrap_or_else(|e| panic!("{pass}.csv: {e}"));
        assert!(csv.lines().count() > 4 && csv.lines().skip(1).any(|r| pareto(r)), "{pass}:\n{csv}");
    }
    let plot = image::open(dir.path().join("shadows.png")).expect("plot").to_rgba8();
    let dark = plot.pixels().filter(|p| p.0[0] < 100).count();
    assert!(dark > 2000, "the plot has axes, points and text");
    let out = pavilion().args(["tradeoff", "scenes/tests/sky_only.ron", "--pass", "tonemap"]).output().expect("run");
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("no quality levels"));
}

#[test]
fn extremes_command_sweeps_a_users_preset() {
    let text = run(pavilion().args(["extremes", "scenes/tests/sky_only.ron", "--size", "32x18"]));
    assert!(text.contains("passes.shadows.resolution = 4096") && text.contains("sun on the horizon"), "{text}");
    assert!(text.trim_end().ends_with("0 failed"), "{text}");
}

#[test]
fn ocean_bench_times_gpu_and_cpu_at_every_size() {
    let text = run(pavilion().args(["ocean-bench", "scenes/tests/ocean_breeze.ron", "--frames", "1"]));
    for n in ["64", "128", "256", "512"] {
        let line = text.lines().find(|l| l.trim_start().starts_with(n)).unwrap_or_else(|| panic!("no row for N = {n}:\n{text}"));
        let cols: Vec<&str> = line.split_whitespace().collect();
        // The pass with its transform on the CPU, and the CPU's reference fields.
        for col in [2, 3] {
            let ms: f64 = cols[col].parse().expect("ms");
            assert!(ms.is_finite() && ms > 0.0, "{line}");
        }
    }
}
