//! The `pavilion` command line.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{anyhow, bail, Context, Result};
use clap::{Parser, Subcommand};

use pavilion::capture;
use pavilion::gpu::Gpu;
use pavilion::render::Renderer;
use pavilion::scene::{self, preset, Preset};

#[derive(Parser)]
#[command(name = "pavilion", version, about = "A shader lab for natural outdoor scenes on wgpu")]
struct Cli {
    /// Adapter to use: a backend (vulkan, gl) or part of the adapter's name. Default: the
    /// first GPU, else the first software adapter. Same as PAVILION_ADAPTER.
    #[arg(long, global = true)]
    adapter: Option<String>,
    /// Shader folder (default ./shaders, else the shaders built into pavilion).
    #[arg(long, global = true)]
    shaders: Option<PathBuf>,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Open the workbench window on a preset (the default command, on scenes/lakeside.ron).
    Open {
        /// Preset file (RON).
        #[arg(default_value = "scenes/lakeside.ron")]
        scene: PathBuf,
        /// Save a screenshot of the window after the first full-resolution frame, then exit.
        #[arg(long)]
        screenshot: Option<PathBuf>,
        /// When the window closes or on Ctrl-C / SIGTERM, write JSON with every UI frame's,
        /// render's and edit-to-pixels duration (ms) to this file.
        #[arg(long)]
        stats: Option<PathBuf>,
    },
    /// Render a preset headless: the final PNG, the HDR EXR, and any taps.
    Render {
        /// Preset file (RON), e.g. scenes/lakeside.ron (not with --from-pack).
        #[arg(required_unless_present = "from_pack", conflicts_with = "from_pack")]
        scene: Option<PathBuf>,
        /// Output size WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720")]
        size: Size,
        /// Time of day HH:MM, overriding the preset's time.hour.
        #[arg(long)]
        time: Option<Hour>,
        /// Look through a camera of the scene's glTF files (its name, else its node's),
        /// overriding the preset's camera; an unknown name lists the cameras there are.
        #[arg(long)]
        camera: Option<String>,
        /// A tap to write as well (repeatable), e.g. gbuffer.normal, shadows.cascade0.
        #[arg(long = "tap")]
        taps: Vec<String>,
        /// Output folder.
        #[arg(long, default_value = "captures/out")]
        out: PathBuf,
        /// List the passes that ran and why the others were skipped.
        #[arg(long)]
        explain: bool,
        /// Render this many frames and report each pass's median GPU time (the first frame
        /// includes one-off costs such as the driver compiling shaders).
        #[arg(long, default_value_t = 1)]
        frames: u32,
        /// Write N frames across 24 hours (00:00, 24/N h, ...) as SCENE.timelapse.NNN.png
        /// plus a contact sheet SCENE.timelapse.png, instead of one frame.
        #[arg(long, conflicts_with_all = ["time", "taps", "frames", "explain", "probe", "pack"])]
        timelapse: Option<u32>,
        /// Show a named `let` or `var` of a pass shader over the whole screen, written as
        /// SCENE.probe.exr and .png: SHADER:NAME, SHADER:FUNCTION/NAME or SHADER:LINE, e.g.
        /// passes/lighting.wgsl:n_dot_l. The probed frame ends after the shader's pass.
        #[arg(long)]
        probe: Option<String>,
        /// Also write DIR/SCENE.layers.exr: the HDR image (R, G, B, A), Z as linear view depth
        /// in metres, and each --tap as a layer of its name (gbuffer.normal.R ...); half floats
        /// where the values fit, ZIP, the EV100, the camera and the preset in the header.
        #[arg(long)]
        layers: bool,
        /// Render the frame an interactive budget of MS GPU milliseconds chooses (cheaper
        /// settings and a smaller size, found by rendering) instead of the preset's own.
        #[arg(long, value_name = "MS", conflicts_with_all = ["timelapse", "from_pack"])]
        budget: Option<f64>,
        /// Also write a repro pack of the frame into DIR: every tap as EXR, the final PNG, the
        /// preset and its assets, the shader sources and each pipeline's composed WGSL with
        /// hashes, per-pass timings, the adapter and driver, and the command.
        #[arg(long, value_name = "DIR")]
        pack: Option<PathBuf>,
        /// Render a repro pack again (its preset, shaders, size and frames) and say whether
        /// the image is bit for bit the pack's; exits 1 when it is not.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["time", "camera", "timelapse", "probe", "pack", "size", "frames"])]
        from_pack: Option<PathBuf>,
    },
    /// Per-pass GPU time (median and spread over N frames after warm-up), CPU frame time and
    /// render-target memory.
    Bench {
        /// Preset file (RON), e.g. scenes/lakeside.ron.
        scene: PathBuf,
        /// Output size WIDTHxHEIGHT.
        #[arg(long, default_value = "1280x720")]
        size: Size,
        /// Measured frames.
        #[arg(long, default_value_t = 20)]
        frames: u32,
        /// Frames rendered before measuring.
        #[arg(long, default_value_t = 3)]
        warmup: u32,
        /// Also write the report as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Also find the frame an interactive budget of MS GPU milliseconds chooses (cheaper
        /// levels and a smaller size), time it and give its FLIP against this frame.
        #[arg(long, value_name = "MS")]
        budget: Option<f64>,
    },
    /// Time against error for every quality level of every pass that has levels.
    Tradeoff {
        /// Preset file (RON), e.g. scenes/lakeside.ron.
        scene: PathBuf,
        /// Only these passes (repeatable); default: every pass with quality levels.
        #[arg(long = "pass")]
        passes: Vec<String>,
        /// Output size WIDTHxHEIGHT.
        #[arg(long, default_value = "640x360")]
        size: Size,
        /// Measured frames per variant in each of the three timing rounds (the variants are timed in turn, each keeping its fastest round).
        #[arg(long, default_value_t = 5)]
        frames: u32,
        /// Output folder: the CSV, the plot and each variant's numbers.
        #[arg(long, default_value = "captures/out/tradeoff")]
        out: PathBuf,
        /// Also check that each reference is converged: render it at twice the size each way,
        /// average it down, and report its error against the reference at the size measured (it
        /// should be smaller than the levels' errors against the reference).
        #[arg(long)]
        converge: bool,
    },
    /// The FFT ocean, GPU against the rustfft CPU path, at every FFT size: the ocean pass with
    /// its transform on the GPU and on the CPU, the inverse FFTs of one cascade and the whole
    /// ocean step on the CPU (three cascades: evolve, 4 complex 2D FFTs, resolve).
    OceanBench {
        /// The preset whose `passes.ocean` is measured (default: the lakeside's).
        #[arg(default_value = "scenes/lakeside.ron")]
        scene: PathBuf,
        /// Measured steps per size.
        #[arg(long, default_value_t = 5)]
        frames: u32,
    },
    /// The simulated sea against the observed laws: significant wave height (Pierson–Moskowitz,
    /// JONSWAP), total mean square slope (Cox–Munk) and whitecap coverage (Monahan), measured
    /// from the ocean pass's fields (the textures the water samples) over simulated time.
    OceanStats {
        /// The preset whose `passes.ocean` (and water roughness) is measured.
        #[arg(default_value = "scenes/lakeside.ron")]
        scene: PathBuf,
        /// Wind speed at 10 m (m/s), overriding the preset's.
        #[arg(long)]
        wind: Option<f32>,
        /// Winds to sweep (m/s, comma-separated), e.g. 4,8,12,16,20; overrides --wind.
        #[arg(long)]
        winds: Option<String>,
        /// Fetch (km), overriding the preset's; 10000 is a fully developed sea.
        #[arg(long)]
        fetch: Option<f32>,
        /// Swell strength, overriding the preset's (0: the wind sea alone, as the laws describe).
        #[arg(long)]
        swell: Option<f32>,
        /// FFT size level (low, medium, high, reference), overriding the preset's.
        #[arg(long)]
        quality: Option<String>,
        /// Simulated seconds averaged over.
        #[arg(long, default_value_t = 60.0)]
        seconds: f32,
        /// Simulated seconds before the average starts, for the foam to come to its balance.
        #[arg(long, default_value_t = 20.0)]
        settle: f32,
        /// Also write the measurement as JSON (one object; with --winds, {"runs": [...]}).
        #[arg(long)]
        json: Option<PathBuf>,
        /// Also plot Hs, mss and whitecap coverage against wind beside the laws (PNG; with --winds).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// The rendered sky's relative luminance (L / L_zenith in 15 directions, a 4° camera at the
    /// origin, manual exposure) against a CIE standard sky, at each sun elevation.
    SkyCompare {
        /// The preset whose atmosphere, date and place are measured.
        #[arg(default_value = "scenes/tests/sky_only.ron")]
        scene: PathBuf,
        /// Sun elevations in degrees, comma-separated.
        #[arg(long, default_value = "20,45,70")]
        elevations: String,
        /// CIE standard sky: 12 (clear), 13 (clear, turbid) or 0 (the traditional overcast sky).
        #[arg(long, default_value_t = 12)]
        cie: u32,
        /// Also write the comparison as JSON.
        #[arg(long)]
        json: Option<PathBuf>,
        /// Also plot L/L_zenith rendered against the standard's curves, one panel per elevation (PNG).
        #[arg(long)]
        plot: Option<PathBuf>,
    },
    /// Render every numeric setting at both ends of its documented range; fail on any NaN/Inf.
    Extremes {
        /// Preset file (RON), e.g. scenes/lakeside.ron.
        scene: PathBuf,
        /// Output size WIDTHxHEIGHT.
        #[arg(long, default_value = "64x36")]
        size: Size,
    },
    /// Hot reload headless: re-render on every shader or preset change, write the image, and
    /// print one JSON line per reload. Stops on Ctrl-C or at the end of standard input.
    Watch {
        /// Preset file (RON), e.g. scenes/lakeside.ron.
        scene: PathBuf,
        /// The image rewritten after every successful reload.
        #[arg(long, default_value = "captures/out/watch.png")]
        out: PathBuf,
        /// Output size WIDTHxHEIGHT.
        #[arg(long, default_value = "640x360")]
        size: Size,
        /// GPU time the first frame after a good edit may take (ms; 0: every frame at full size).
        /// That frame is rendered small enough to fit, by the GPU time measured of the frames
        /// before, and written scaled up; the full-size frame follows and replaces it.
        #[arg(long, default_value_t = 100.0)]
        budget: f64,
    },
    /// Validate every shader and every preset; exit non-zero on any error.
    Check {
        /// Preset folder to check.
        #[arg(long, default_value = "scenes")]
        scenes: PathBuf,
        /// Print one JSON document of every error (path, line, col, message) instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Render the test presets and compare them with the golden images (FLIP).
    Golden {
        /// Folder of test presets.
        #[arg(long, default_value = "scenes/tests")]
        scenes: PathBuf,
        /// Folder of golden PNGs.
        #[arg(long, default_value = "captures/golden")]
        golden: PathBuf,
        /// Accept the current renders as the new goldens (same as PAVILION_UPDATE_GOLDEN=1).
        #[arg(long)]
        update: bool,
        /// Also write the results as a JUnit XML report (one test case per preset).
        #[arg(long, value_name = "FILE")]
        junit: Option<PathBuf>,
    },
    /// Bake assets and textures.
    Bake {
        #[command(subcommand)]
        what: Bake,
    },
}

#[derive(Subcommand)]
enum Bake {
    /// Generate the procedural pavilion, island, rocks, sea, material spheres and mirror board as glTF 2.0 (.glb).
    Assets {
        /// Folder the .glb files are written to.
        #[arg(long, default_value = "scenes/assets")]
        out: PathBuf,
    },
    /// A tangent-space normal map (glTF convention, +Y up) from a height map.
    Normals {
        /// The height map (a greyscale PNG or JPEG).
        height: PathBuf,
        /// The PNG written.
        #[arg(short, long)]
        out: PathBuf,
        /// Height range of the map in texels: larger is bumpier.
        #[arg(long, default_value_t = 8.0)]
        strength: f32,
    },
    /// The preset's physical sky (atmosphere, sun, moon, stars and clouds, at its time and
    /// place, seen from its camera's position) as a lat-long OpenEXR map in cd/m^2, for
    /// Blender, Unreal or `passes.sky.hdri`.
    Sky {
        /// The preset (.ron) whose sky is baked.
        scene: PathBuf,
        /// The OpenEXR file written (full float RGB, ZIP).
        #[arg(short, long)]
        out: PathBuf,
        /// The map's size, WIDTHxHEIGHT (2:1 for a lat-long map).
        #[arg(long, default_value = "2048x1024")]
        size: Size,
        /// Frames rendered per view, so the clouds' temporal accumulation converges.
        #[arg(long, default_value_t = 4)]
        frames: u32,
    },
    /// A packed occlusion/roughness/metalness map (glTF ORM) from a height map.
    Roughness {
        /// The height map (a greyscale PNG or JPEG).
        height: PathBuf,
        /// The PNG written.
        #[arg(short, long)]
        out: PathBuf,
        /// Roughness of flat, mid-height areas (0-1).
        #[arg(long, default_value_t = 0.5)]
        base: f32,
        /// Extra roughness in crevices (0-1).
        #[arg(long, default_value_t = 0.35)]
        crevice: f32,
        /// Constant metalness (0-1).
        #[arg(long, default_value_t = 0.0)]
        metalness: f32,
    },
}

/// Exit codes: 0 success, 1 a validation or render failure, 2 a usage error (clap), 3 no
/// adapter to render on.
fn main() -> ExitCode {
    // RUST_LOG=wgpu_core=info,naga=debug and the like shows the libraries' own messages.
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("off")).init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            let no_adapter = e.chain().any(|c| matches!(c.downcast_ref::<pavilion::gpu::GpuError>(), Some(pavilion::gpu::GpuError::NoAdapter { .. })));
            if no_adapter { ExitCode::from(3) } else { ExitCode::FAILURE }
        }
    }
}

/// `--shaders`, else ./shaders, else the shaders built into this binary (written to the user's
/// cache folder), so an installed `pavilion` runs anywhere.
fn shader_root(flag: Option<PathBuf>) -> PathBuf {
    if let Some(f) = flag {
        return f;
    }
    let local = PathBuf::from("shaders");
    if local.is_dir() {
        return local;
    }
    let cache = std::env::var_os("XDG_CACHE_HOME")
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))
        .unwrap_or_else(std::env::temp_dir)
        .join("pavilion");
    match pavilion::shader::embedded::extract(&cache) {
        Ok(dir) => {
            eprintln!("no ./shaders here: using the shaders built into pavilion ({}); --shaders DIR for your own", dir.display());
            dir
        }
        Err(e) => {
            eprintln!("no ./shaders here, and the built-in shaders could not be written to {}: {e}", cache.display());
            local
        }
    }
}

/// An output size WIDTHxHEIGHT, each side 1-16384 (a malformed one is a usage error).
#[derive(Clone, Copy, Debug)]
struct Size(u32, u32);

impl std::str::FromStr for Size {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Size, String> {
        parse_size(s).map(|(w, h)| Size(w, h)).map_err(|e| format!("{e} (expected WIDTHxHEIGHT, e.g. 1280x720)"))
    }
}

/// A time of day HH:MM, 00:00-24:00 (a malformed one is a usage error).
#[derive(Clone, Copy, Debug)]
struct Hour(f32);

impl std::str::FromStr for Hour {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Hour, String> {
        preset::parse_hhmm(s).map(Hour).ok_or_else(|| format!("'{s}' is not a time of day (expected HH:MM from 00:00 to 24:00, e.g. 16:30)"))
    }
}

fn parse_size(s: &str) -> Result<(u32, u32)> {
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(|| anyhow!("--size must look like 1280x720, got '{s}'"))?;
    let (w, h): (u32, u32) = (w.trim().parse()?, h.trim().parse()?);
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        bail!("--size {w}x{h}: each side must be 1-16384");
    }
    Ok((w, h))
}

fn run(cli: Cli) -> Result<ExitCode> {
    let shaders = shader_root(cli.shaders);
    let command = cli.command.unwrap_or(Command::Open { scene: PathBuf::from("scenes/lakeside.ron"), screenshot: None, stats: None });
    match command {
        Command::Open { scene, screenshot, stats } => {
            pavilion::app::open(pavilion::app::OpenOptions { adapter: cli.adapter, shaders, preset: scene, screenshot, stats })?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { scenes, json } => Ok(check(&shaders, &scenes, json)),
        Command::Render { scene, size, time, camera, taps, out, explain, frames, timelapse, probe, layers, pack, from_pack, budget } => {
            if let Some(dir) = from_pack {
                return render_from_pack(cli.adapter.as_deref(), &dir, &out);
            }
            let scene = scene.ok_or_else(|| anyhow!("render needs a SCENE (or --from-pack DIR)"))?;
            let probe = probe.map(|p| p.parse::<pavilion::shader::probe::ProbeSpec>()).transpose().map_err(|e| anyhow!("--probe: {e}"))?;
            let Size(w, h) = size;
            let mut lp = load_preset(&scene)?;
            if let Some(name) = &camera {
                let assets = scene::load_assets(&lp).map_err(|e| anyhow!("{e}"))?;
                assets.look_through(name, &mut lp.preset.camera).map_err(|e| anyhow!("--camera: {e}"))?;
            }
            if let Some(n) = timelapse {
                return render_timelapse(cli.adapter.as_deref(), &shaders, &lp, (w, h), &out, n);
            }
            if let Some(Hour(t)) = time {
                lp.preset.time.hour = t;
            }
            render(cli.adapter.as_deref(), &shaders, &lp, (w, h), &taps, &out, explain, frames.max(1), probe, layers, pack.as_deref(), budget)
        }
        Command::Golden { scenes, golden, update, junit } => {
            if update {
                // SAFETY: single-threaded at this point; the variable is read by the golden module.
                unsafe { std::env::set_var(capture::golden::UPDATE_ENV, "1") };
            }
            let gpu = Gpu::headless(cli.adapter.as_deref())?;
            let started = std::time::Instant::now();
            let results = pavilion::capture::golden::run_all(&gpu, &shaders, &scenes, &golden, Path::new("captures/out"))?;
            if let Some(path) = junit {
                capture::write_atomic(&path, junit_report(&results, started.elapsed().as_secs_f64()).as_bytes())?;
            }
            let mut failed = 0;
            for (name, r) in &results {
                match r {
                    Ok(c) => println!("ok    {name}: FLIP mean {:.4}, failing {:.3}%", c.mean, c.failing_fraction * 100.0),
                    Err(e) => {
                        failed += 1;
                        println!("FAIL  {name}: {e}");
                    }
                }
            }
            println!("{} passed, {failed} failed", results.len() - failed);
            Ok(if failed == 0 { ExitCode::SUCCESS } else { ExitCode::FAILURE })
        }
        Command::Bake { what } => bake(what, cli.adapter.as_deref(), &shaders),
        Command::Bench { scene, size, frames, warmup, json, budget } => {
            let lp = load_preset(&scene)?;
            let (gpu, mut renderer, gpu_scene) = setup(cli.adapter.as_deref(), &shaders, &lp)?;
            let name = scene.display().to_string();
            let mut report = pavilion::measure::bench::run(&mut renderer, &gpu_scene, &lp.preset, &name, gpu.describe(), (size.0, size.1), warmup, frames);
            if let Some(ms) = budget.filter(|ms| *ms > 0.0) {
                let b = pavilion::measure::bench::run_budget(&mut renderer, &gpu_scene, &lp.preset, (size.0, size.1), ms, warmup, frames).map_err(|e| anyhow!("--budget: {e}"))?;
                report.budget = Some(b);
            }
            print!("{}", report.table());
            if let Some(path) = json {
                capture::write_atomic(&path, serde_json::to_string_pretty(&report)?.as_bytes())?;
                println!("wrote {}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Tradeoff { scene, passes, size, frames, out, converge } => {
            use pavilion::measure::{plot, tradeoff};
            let lp = load_preset(&scene)?;
            let size = (size.0, size.1);
            let passes = if passes.is_empty() { tradeoff::passes_with_levels().iter().map(|s| s.to_string()).collect() } else { passes };
            let knobs: Vec<_> = passes
                .iter()
                .map(|p| {
                    tradeoff::knobs(&lp.preset, p).ok_or_else(|| {
                        anyhow!("pass '{p}' has no quality levels; passes with levels: {}", tradeoff::passes_with_levels().join(", "))
                    })
                })
                .collect::<Result<_>>()?;
            let (_gpu, mut renderer, gpu_scene) = setup(cli.adapter.as_deref(), &shaders, &lp)?;
            let total: u64 = knobs.iter().map(|k| k.variants.len() as u64 + 1 + tradeoff::ROUNDS as u64 + converge as u64).sum();
            let bar = indicatif::ProgressBar::new(total);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {msg} [{elapsed}, ~{eta} left]")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            // Through the bar, so lines and the bar do not overwrite each other on a terminal.
            let say = |line: String| bar.suspend(|| println!("{line}"));
            for k in &knobs {
                let rows = tradeoff::run(&mut renderer, &gpu_scene, k, size, frames, |what| {
                    bar.set_message(format!("{}: {what}", k.pass));
                    bar.inc(1);
                })
                .map_err(|e| anyhow!(e))?;
                let csv = out.join(format!("{}.csv", k.pass));
                capture::write_atomic(&csv, tradeoff::to_csv(&rows).as_bytes())?;
                let png = out.join(format!("{}.png", k.pass));
                let img = plot::tradeoff_plot(k.pass, k.cost, &rows, 900, 600).map_err(|e| anyhow!(e))?;
                capture::write_png(&png, 900, 600, &img)?;
                say(format!("{}: wrote {} and {}", k.pass, csv.display(), png.display()));
                say(format!("{:<11} {:<10} {:>9} {:>10} {:>9}  pareto   (time: {})", "knob", "value", "GPU ms", "FLIP mean", "PSNR dB", k.cost.join(" + ")));
                for r in &rows {
                    let each = if r.cost_ms.len() > 1 {
                        format!("   ({})", r.cost_ms.iter().map(|(name, ms)| format!("{name} {ms:.1}")).collect::<Vec<_>>().join(" + "))
                    } else {
                        String::new()
                    };
                    say(format!("{:<11} {:<10} {:>9.3} {:>10.5} {:>9.2}  {:<6}{each}", r.knob, r.value, r.pass_ms, r.flip_mean, r.psnr_db, if r.pareto { "*" } else { "" }));
                }
                say(format!("recommended per time budget of {}:", k.cost.join(" + ")));
                for (budget, what) in tradeoff::recommend(&rows) {
                    say(format!("  <= {budget:>8.3} ms: {what}"));
                }
                if converge {
                    let c = tradeoff::reference_convergence(&mut renderer, &gpu_scene, k, size).map_err(|e| anyhow!(e))?;
                    bar.inc(1);
                    let best = rows.iter().map(|r| r.flip_mean).filter(|e| *e > 0.0).fold(f64::INFINITY, f64::min);
                    say(format!(
                        "reference against {}: FLIP {:.5}, {:.1} dB ({} the closest level's FLIP {:.5})",
                        c.2,
                        c.0,
                        c.1,
                        if c.0 < best { "converged: below" } else { "NOT converged: not below" },
                        best
                    ));
                }
            }
            bar.finish_and_clear();
            Ok(ExitCode::SUCCESS)
        }
        Command::Watch { scene, out, size, budget } => watch(cli.adapter.as_deref(), &shaders, &scene, &out, (size.0, size.1), budget),
        Command::OceanBench { scene, frames } => ocean_bench(cli.adapter.as_deref(), &shaders, &scene, frames.max(1)),
        Command::OceanStats { scene, wind, winds, fetch, swell, quality, seconds, settle, json, plot } => {
            ocean_stats(cli.adapter.as_deref(), &shaders, &scene, OceanStatsArgs { wind, winds, fetch, swell, quality, seconds, settle, json, plot })
        }
        Command::SkyCompare { scene, elevations, cie, json, plot } => {
            use pavilion::measure::cie;
            let sky = cie::CieSky::by_kind(cie).ok_or_else(|| anyhow!("--cie {cie}: the standard skies compared are 12, 13 and 0 (overcast)"))?;
            let elevations: Vec<f64> = elevations
                .split(',')
                .map(|e| e.trim().parse::<f64>().map_err(|_| anyhow!("--elevations: '{e}' is not a number of degrees")))
                .collect::<Result<_>>()?;
            let mut lp = load_preset(&scene)?;
            // The sky alone: the scene's geometry would stand in the 4° views from the origin.
            lp.preset.assets.clear();
            let (_gpu, mut renderer, gpu_scene) = setup(cli.adapter.as_deref(), &shaders, &lp)?;
            let mut all = Vec::new();
            for e in elevations {
                let c = cie::compare(&mut renderer, &gpu_scene, &lp.preset, e, sky).map_err(|e| anyhow!(e))?;
                println!("{}", c.table());
                all.push(c);
            }
            if let Some(path) = json {
                capture::write_atomic(&path, serde_json::to_string_pretty(&all)?.as_bytes())?;
                println!("wrote {}", path.display());
            }
            if let Some(path) = plot {
                let (w, h) = (420 * all.len().max(1) as u32, 420);
                let title = format!("{}: rendered sky against {}", lp.preset.name, if cie == 0 { "the CIE overcast sky".to_owned() } else { format!("CIE standard sky type {cie}") });
                let img = pavilion::measure::plot::sky_plot(&title, &all, w, h).map_err(|e| anyhow!(e))?;
                capture::write_png(&path, w, h, &img)?;
                println!("wrote {}", path.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Extremes { scene, size } => {
            let lp = load_preset(&scene)?;
            let size = (size.0, size.1);
            let (_gpu, mut renderer, _) = setup(cli.adapter.as_deref(), &shaders, &lp)?;
            let assets = scene::load_assets(&lp).map_err(|e| anyhow!("{e}"))?;
            let mut cases = pavilion::measure::extremes::cases(&lp.preset);
            cases.extend(pavilion::measure::extremes::shader_param_cases(&lp.preset, &renderer.cache.shader_params()));
            let mut failed = 0;
            for (what, p) in &cases {
                match pavilion::measure::extremes::check(&mut renderer, &assets, p, size) {
                    Ok(()) => println!("ok    {what}"),
                    Err(e) => {
                        failed += 1;
                        println!("FAIL  {what}: {e}");
                    }
                }
            }
            println!("{} passed, {failed} failed", cases.len() - failed);
            Ok(if failed == 0 { ExitCode::SUCCESS } else { ExitCode::FAILURE })
        }
    }
}

fn load_preset(path: &Path) -> Result<scene::LoadedPreset> {
    Preset::load(path).map_err(|errs| {
        let text: Vec<String> = errs.iter().map(|e| e.to_string()).collect();
        anyhow!("invalid preset:\n{}", text.join("\n"))
    })
}

fn watch(adapter: Option<&str>, shaders: &Path, scene: &Path, out: &Path, (w, h): (u32, u32), budget_ms: f64) -> Result<ExitCode> {
    use std::io::{BufRead, Write};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    use pavilion::shader::watcher::{Change, Watcher};

    let mut gpu = Gpu::headless(adapter)?;
    let mut live = pavilion::live::Live::new(&gpu, shaders, scene).map_err(|e| anyhow!(e))?;
    // Its lines carry no image health: a frame need not wait for it.
    live.renderer.measure_health = false;
    for (label, errs) in live.renderer.pipeline_errors() {
        for e in errs {
            eprintln!("pipeline {label}: {e}\n");
        }
    }
    // Every frame starts a fresh sequence, so each one is what `render` writes and the one
    // before an edit differs from the one after only by the edit. The budget's preview is
    // rendered at its lowered settings and scale, and written scaled up to the output size.
    use pavilion::render::budget::{Choice, FrameBudget};
    let mut budget = FrameBudget::default();
    let write = |live: &mut pavilion::live::Live, budget: &mut FrameBudget, choice: &Choice| -> Result<pavilion::capture::diff::Snapshot> {
        let (pw, ph) = pavilion::render::budget::scaled((w, h), choice.scale);
        let preset = choice.apply(&live.preset.preset);
        let (report, snap) = live.render_snapshot_of(&preset, pw, ph).map_err(|e| anyhow!(e))?;
        budget.measured(&preset, pw as f32 / w as f32, &report);
        match (pw, ph) == (w, h) {
            true => capture::write_png(out, w, h, &snap.rgba)?,
            false => capture::write_png(out, w, h, &pavilion::capture::diff::scale_rgba8(&snap.rgba, (pw, ph), (w, h)))?,
        }
        Ok(snap)
    };
    let mut last_good = write(&mut live, &mut budget, &Choice::none())?;
    // A second frame shows the budget what a still frame costs: the sun's shadow maps are
    // kept while the light, the camera and the casters hold, so lowering them would only cost
    // the refined frame a redraw.
    // The scale's error as this scene shows it, measured again when the preset changes.
    let scale_errors = |budget: &mut FrameBudget, snap: &pavilion::capture::diff::Snapshot| {
        budget.set_scale_errors(pavilion::capture::diff::scale_errors(&snap.rgba, (snap.width, snap.height), 1.0));
    };
    if budget_ms > 0.0 {
        last_good = write(&mut live, &mut budget, &Choice::none())?;
        scale_errors(&mut budget, &last_good);
    }
    // Whether the image written is the last good frame at full size with the pipelines as
    // they are (not a preview, nor a frame of pipelines a failed edit built).
    let mut on_disk_current = true;
    let watcher = Watcher::new(shaders, Some(scene)).map_err(|e| anyhow!(e))?;
    eprintln!("watching {} and {}; writing {} (Ctrl-C or end of input stops)", shaders.display(), scene.display(), out.display());

    let stop = Arc::new(AtomicBool::new(false));
    let on_signal = stop.clone();
    ctrlc::set_handler(move || on_signal.store(true, Ordering::SeqCst)).map_err(|e| anyhow!("cannot handle Ctrl-C: {e}"))?;
    let on_eof = stop.clone();
    // `lose-device` on standard input destroys the device, as a driver reset would lose it.
    let lose = Arc::new(AtomicBool::new(false));
    let on_lose = lose.clone();
    std::thread::spawn(move || {
        for line in std::io::stdin().lock().lines() {
            match line {
                Ok(l) if l.trim() == "lose-device" => on_lose.store(true, Ordering::SeqCst),
                Ok(_) => {}
                Err(_) => break,
            }
        }
        on_eof.store(true, Ordering::SeqCst);
    });
    let stdout = std::io::stdout();
    while !stop.load(Ordering::SeqCst) {
        if lose.swap(false, Ordering::SeqCst) {
            gpu.device.destroy();
        }
        // Polling runs the device-lost callback of a device that is gone.
        let _ = gpu.device.poll(wgpu::PollType::Poll);
        if let Some(why) = gpu.lost() {
            // A new device, the pipelines from the last good shaders, the scene again, the
            // preset as it was; then the frame as it stands.
            let at = std::time::Instant::now();
            eprintln!("the device was lost ({why}); making a new one");
            let recovered = Gpu::headless(adapter).map_err(|e| e.to_string()).and_then(|g| {
                live.rebuild(&g)?;
                gpu = g;
                budget = FrameBudget::default();
                let snap = write(&mut live, &mut budget, &Choice::none()).map_err(|e| e.to_string())?;
                if budget_ms > 0.0 {
                    scale_errors(&mut budget, &snap);
                }
                Ok(snap)
            });
            let line = match recovered {
                Ok(snap) => {
                    last_good = snap;
                    on_disk_current = true;
                    serde_json::json!({"device_lost": why, "recovered": true, "pipeline_errors": live.renderer.cache.error_lines(), "latency_ms": at.elapsed().as_secs_f64() * 1e3})
                }
                Err(e) => {
                    on_disk_current = false;
                    eprintln!("no new device yet: {e}");
                    std::thread::sleep(std::time::Duration::from_secs(1));
                    serde_json::json!({"device_lost": why, "recovered": false, "error": e})
                }
            };
            let mut lock = stdout.lock();
            writeln!(lock, "{line}")?;
            lock.flush()?;
            continue;
        }
        let changes = watcher.poll(std::time::Duration::from_millis(50)).map_err(|e| anyhow!(e))?;
        for c in changes {
            let builds = live.renderer.cache.builds();
            let mut report = match &c.change {
                // With a budget the pipelines the frame runs are built first, the preview
                // rendered with them, then the others built before the full-size frame.
                Change::Shader(rel) if budget_ms > 0.0 => live.reload_shader_needed_first(rel),
                Change::Shader(rel) => live.reload_shader(rel),
                Change::Preset => live.reload_preset(),
            };
            let mut first_pixels = None;
            let mut preview = None;
            // Every pipeline the frame runs came out with its running code (a comment, a
            // function none of them calls): the image written is the edit's already, and a
            // render would only hold up the next edit (and show a preview of the same frame).
            let same_frame = report.ok && on_disk_current && matches!(c.change, Change::Shader(_)) && live.renderer.cache.builds() == builds;
            // A tone-map or FXAA edit runs those passes again over the last frame's HDR image:
            // the frame a whole render would give, so no preview comes first.
            let mut shown = None;
            // When the edit's full-size image was on disk (or known to be there already): what
            // the latency is measured to, not the comparison with the frame before that follows.
            let mut written_at = None;
            if same_frame {
                shown = Some(last_good.clone());
            } else if report.ok && matches!(c.change, Change::Shader(_)) {
                match live.rerender_display_snapshot(w, h) {
                    Some(Ok((_, snap))) => match capture::write_png(out, w, h, &snap.rgba) {
                        Ok(()) => {
                            shown = Some(snap);
                            written_at = Some(c.at.elapsed());
                        }
                        Err(e) => eprintln!("the display passes' frame could not be written: {e}"),
                    },
                    Some(Err(e)) => eprintln!("the display passes' frame failed: {e}"),
                    None => {}
                }
            }
            if report.ok && shown.is_none() {
                let choice = budget.choose(&live.preset.preset, budget_ms, 1.0);
                if !choice.is_full() {
                    match write(&mut live, &mut budget, &choice) {
                        Ok(snap) => {
                            on_disk_current = false;
                            report.preview_scale = Some(choice.scale);
                            report.preview_lowered = choice.lowered.clone();
                            first_pixels = Some(c.at.elapsed().as_secs_f64() * 1e3);
                            preview = Some((choice, snap));
                        }
                        Err(e) => eprintln!("the budget's preview frame failed: {e}"),
                    }
                }
            }
            live.finish_reload(&mut report);
            if same_frame {
                written_at = Some(c.at.elapsed());
            }
            if !report.ok {
                // Then the latency is to the error known, after the other pipelines' builds.
                written_at = None;
            }
            if let Some(snap) = shown.take().filter(|_| report.ok) {
                report.diff = pavilion::capture::diff::diff(&last_good, &snap);
                last_good = snap;
                on_disk_current = true;
            } else if report.ok {
                match write(&mut live, &mut budget, &Choice::none()) {
                    Ok(snap) => {
                        written_at = Some(c.at.elapsed());
                        report.diff = pavilion::capture::diff::diff(&last_good, &snap);
                        last_good = snap;
                        on_disk_current = true;
                    }
                    Err(e) => {
                        report.ok = false;
                        report.errors.push(pavilion::live::ErrorLoc { path: out.display().to_string(), line: 0, col: 0, message: e.to_string() });
                    }
                }
            }
            if !report.ok && live.renderer.cache.builds() != builds {
                // Some pipelines took the failed edit's code: the next edit's frame is new.
                on_disk_current = false;
            }
            let done = written_at.unwrap_or_else(|| c.at.elapsed()).as_secs_f64() * 1e3;
            report.latency_ms = first_pixels.unwrap_or(done);
            report.refined_latency_ms = first_pixels.map(|_| done);
            // The preview against the full-size frame that followed it, as written: the error
            // the budget's choice really cost here, which it learns from.
            if let (Some((choice, small)), true) = (preview, report.ok && on_disk_current) {
                let up = pavilion::capture::diff::scale_rgba8(&small.rgba, (small.width, small.height), (w, h));
                let (cmp, _) = capture::golden::flip_compare(w, h, &last_good.rgba, &up, capture::golden::Tolerance::default());
                report.preview_flip = Some(cmp.mean as f64);
                budget.observed_flip(&choice, cmp.mean as f64);
            }
            let mut lock = stdout.lock();
            writeln!(lock, "{}", serde_json::to_string(&report)?)?;
            lock.flush()?;
            drop(lock);
            // After the line: the new preset's scale errors delay no latency.
            if report.ok && budget_ms > 0.0 && matches!(c.change, Change::Preset) {
                scale_errors(&mut budget, &last_good);
            }
        }
    }
    // Whoever reads our stderr may be gone already; that is no reason to fail.
    let _ = writeln!(std::io::stderr(), "stopped");
    Ok(ExitCode::SUCCESS)
}

/// The device, a renderer with every pipeline reported, and the preset's scene on the GPU.
fn setup(adapter: Option<&str>, shaders: &Path, lp: &scene::LoadedPreset) -> Result<(Gpu, Renderer, pavilion::render::scene_gpu::GpuScene)> {
    let gpu = Gpu::headless(adapter)?;
    let renderer = Renderer::new(&gpu, shaders).map_err(|e| anyhow!("{e}"))?;
    for (label, errs) in renderer.pipeline_errors() {
        for e in errs {
            eprintln!("pipeline {label}: {e}\n");
        }
    }
    let param_errors = renderer.shader_param_errors(lp);
    if !param_errors.is_empty() {
        let text: Vec<String> = param_errors.iter().map(|e| e.to_string()).collect();
        bail!("invalid preset:\n{}", text.join("\n"));
    }
    let assets = scene::load_assets(lp).map_err(|e| anyhow!("{e}"))?;
    let gpu_scene = renderer.upload_scene(&assets, &lp.preset);
    Ok((gpu, renderer, gpu_scene))
}

fn check(shaders: &Path, scenes: &Path, json: bool) -> ExitCode {
    let s = pavilion::check::check_shaders(shaders);
    let p = pavilion::check::check_presets_against(scenes, Some(shaders));
    let ok = s.errors.is_empty() && p.errors.is_empty();
    if json {
        let error = |kind: &str, path: &str, line: usize, col: usize, message: &str| serde_json::json!({"kind": kind, "path": path, "line": line, "col": col, "message": message});
        let mut errors: Vec<serde_json::Value> = s.errors.iter().map(|e| error("shader", &e.path, e.line, e.col, &e.message)).collect();
        errors.extend(p.errors.iter().map(|e| {
            let message = e.field.as_ref().map_or(e.message.clone(), |f| format!("field `{f}`: {}", e.message));
            error("preset", &e.path, e.line, e.col, &message)
        }));
        let doc = serde_json::json!({
            "ok": ok,
            "shader_files": s.files,
            "preset_files": p.files,
            "errors": errors,
            "unused_shaders": s.unused,
        });
        println!("{}", serde_json::to_string_pretty(&doc).unwrap_or_default());
        return if ok { ExitCode::SUCCESS } else { ExitCode::FAILURE };
    }
    for e in &s.errors {
        eprintln!("{e}\n");
    }
    for u in &s.unused {
        eprintln!("warning: {u}: no pipeline uses this shader");
    }
    for e in &p.errors {
        eprintln!("{e}");
    }
    println!(
        "checked {} shader files ({} errors) and {} presets ({} errors)",
        s.files,
        s.errors.len(),
        p.files,
        p.errors.len()
    );
    if ok { ExitCode::SUCCESS } else { ExitCode::FAILURE }
}

/// A JUnit XML report of the golden comparisons, for CI dashboards.
fn junit_report(results: &[(String, std::result::Result<capture::golden::Comparison, String>)], seconds: f64) -> String {
    let esc = |t: &str| t.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;");
    let failures = results.iter().filter(|(_, r)| r.is_err()).count();
    let mut out = format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuite name=\"golden\" tests=\"{}\" failures=\"{failures}\" errors=\"0\" time=\"{seconds:.3}\">\n", results.len());
    for (name, r) in results {
        match r {
            Ok(c) => out.push_str(&format!(
                "  <testcase classname=\"golden\" name=\"{}\"><system-out>FLIP mean {:.4}, max {:.4}, failing {:.3}%</system-out></testcase>\n",
                esc(name),
                c.mean,
                c.max,
                c.failing_fraction * 100.0
            )),
            Err(e) => out.push_str(&format!("  <testcase classname=\"golden\" name=\"{}\"><failure message=\"{}\"/></testcase>\n", esc(name), esc(e))),
        }
    }
    out.push_str("</testsuite>\n");
    out
}

#[allow(clippy::too_many_arguments)]
fn render(
    adapter: Option<&str>,
    shaders: &Path,
    lp: &scene::LoadedPreset,
    (w, h): (u32, u32),
    taps: &[String],
    out: &Path,
    explain: bool,
    frames: u32,
    probe: Option<pavilion::shader::probe::ProbeSpec>,
    layers: bool,
    pack: Option<&Path>,
    budget: Option<f64>,
) -> Result<ExitCode> {
    let t = std::time::Instant::now();
    let (gpu, mut renderer, gpu_scene) = setup(adapter, shaders, lp)?;
    println!("adapter: {}", gpu.describe());
    println!("scene: {} draws, {} triangles, ready in {:.0} ms", gpu_scene.draws.len(), gpu_scene.triangles, t.elapsed().as_secs_f64() * 1e3);
    let mut lowered = lp.clone();
    let (mut w, mut h) = (w, h);
    if let Some(ms) = budget.filter(|ms| *ms > 0.0) {
        let choice = pavilion::measure::bench::find_budget(&mut renderer, &gpu_scene, &lp.preset, (w, h), ms);
        (w, h) = pavilion::render::budget::scaled((w, h), choice.scale);
        println!("budget {ms} ms: {} ({w}x{h}), predicted {:.1} ms", choice.describe(), choice.predicted_ms);
        lowered.preset = choice.apply(&lp.preset);
    }
    let lp = &lowered;
    if let (Some(g), Some(h)) = (&gpu_scene.hdri, &lp.preset.passes.sky.hdri) {
        println!("{}", g.map.describe(h));
    }
    let mut view = pavilion::render::View::new();
    let mut reports: Vec<_> = (0..frames).map(|_| renderer.render_frame(&mut view, &gpu_scene, &lp.preset, w, h)).collect();
    let mut report = reports.pop().ok_or_else(|| anyhow!("no frame rendered"))?;
    reports.push(report.clone());
    for p in report.passes.iter_mut() {
        let mut ms: Vec<f64> = reports.iter().filter_map(|r| r.passes.iter().find(|q| q.name == p.name).and_then(|q| q.gpu_ms)).collect();
        ms.sort_by(f64::total_cmp);
        p.gpu_ms = ms.get(ms.len() / 2).copied();
    }
    let stem = lp.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "frame".into());
    let fin = renderer.final_image().map_err(|e| anyhow!(e))?;
    let png = out.join(format!("{stem}.png"));
    capture::write_png(&png, fin.width, fin.height, &fin.to_rgba8())?;
    let hdr = renderer.read_tap("lighting.hdr").map_err(|e| anyhow!(e))?;
    let exr = out.join(format!("{stem}.exr"));
    capture::write_exr(&exr, hdr.width, hdr.height, &hdr.rgba)?;
    println!("wrote {} and {} (HDR, pre-exposed at EV100 {:.2})", png.display(), exr.display(), report.ev100);
    for name in taps {
        let tap = renderer.read_tap(name).map_err(|e| anyhow!(e))?;
        let p = out.join(format!("{stem}.{name}.png"));
        let e = out.join(format!("{stem}.{name}.exr"));
        capture::write_png(&p, tap.width, tap.height, &tap.to_rgba8())?;
        capture::write_exr(&e, tap.width, tap.height, &tap.rgba).with_context(|| format!("tap {name}"))?;
        println!("wrote {} and {}", p.display(), e.display());
    }
    if layers {
        let mut tap_images = Vec::new();
        for name in taps {
            tap_images.push(renderer.read_tap(name).map_err(|e| anyhow!(e))?);
        }
        let depth = renderer.read_tap("gbuffer.depth").ok();
        let c = &lp.preset.camera;
        let info = capture::layers::FrameInfo {
            preset: &lp.preset.name,
            ev100: report.ev100,
            camera_position: c.position,
            camera_target: c.target,
            fov_deg: c.fov_deg,
            near_m: c.near_m,
            far_m: c.far_m,
        };
        let path = out.join(format!("{stem}.layers.exr"));
        let left_out = capture::layers::write(&path, &hdr, depth.as_ref(), &tap_images, &info)?;
        println!("wrote {} (R G B A{}{})", path.display(), if depth.is_some() { " Z" } else { "" }, taps.iter().map(|t| format!(" {t}.*")).collect::<String>());
        if !left_out.is_empty() {
            eprintln!("warning: not in the layered EXR (a size other than the frame's; written on their own): {}", left_out.join(", "));
        }
    }
    if let Some(dir) = pack {
        let input = capture::pack::PackInput { renderer: &renderer, loaded: lp, preset: &lp.preset, report: &report, frames, command: command_line() };
        let m = capture::pack::write(dir, input)?;
        println!("wrote the repro pack {} ({} taps, {} pipelines); again with: {}", dir.display(), m.taps.len(), m.pipelines.len(), m.reproduce);
    }
    if let Some(spec) = probe {
        // The probed frame is rendered like the first one, from a view of its own.
        renderer.set_probe(Some(spec.clone())).map_err(|e| anyhow!("--probe {spec}: {e}"))?;
        renderer.render_frame(&mut pavilion::render::View::new(), &gpu_scene, &lp.preset, w, h);
        let tap = renderer.read_tap("probe").map_err(|e| anyhow!("--probe {spec}: {e}"))?;
        let p = out.join(format!("{stem}.probe.png"));
        let e = out.join(format!("{stem}.probe.exr"));
        capture::write_png(&p, tap.width, tap.height, &tap.to_rgba8())?;
        capture::write_exr(&e, tap.width, tap.height, &tap.rgba).context("probe")?;
        let finite: Vec<f32> = tap.rgba.chunks(4).map(|c| c[0]).filter(|v| v.is_finite()).collect();
        let (lo, hi) = finite.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
        let bad = tap.rgba.len() / 4 - finite.len();
        println!("wrote {} and {} (probe {spec} in {}: r from {lo} to {hi}, {bad} NaN/Inf pixels)", p.display(), e.display(), tap.name);
    }
    println!("sun elevation {:.1} deg; frame {}x{}, CPU {:.1} ms", report.sun_elevation_deg, report.width, report.height, report.cpu_ms);
    let label = if frames > 1 { format!("GPU ms (median of {frames})") } else { "GPU ms".to_owned() };
    println!("{:<10} {:>10}  {}", "pass", label, if explain { "why" } else { "" });
    for p in &report.passes {
        let ms = p.gpu_ms.map_or_else(|| if p.ran { "n/a".to_owned() } else { "-".to_owned() }, |m| format!("{m:.3}"));
        let why = if explain { format!("{}: {}", if p.ran { "ran" } else { "skipped" }, p.reason) } else if p.ran { String::new() } else { format!("skipped: {}", p.reason) };
        println!("{:<10} {:>10}  {why}", p.name, ms);
    }
    if let Some(h) = &report.health {
        println!("image health: {}", h.summary());
        if let Some(m) = h.metered_ev100(report.ev100) {
            println!("exposure: EV100 {:.2} used; {m:.2} metered from this frame's histogram", report.ev100);
        }
    }
    // A frame the device rejected part of is not a good render, whatever was written.
    let errors = gpu.uncaptured_errors();
    if !errors.is_empty() {
        eprintln!("error: the GPU reported {} error(s) while rendering; the images above may be wrong:", errors.len());
        for e in errors.iter().take(5) {
            eprintln!("  {}", e.lines().filter(|l| !l.trim().is_empty()).collect::<Vec<_>>().join(" / "));
        }
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// The command line this process was started with, quoted where a word needs it.
fn command_line() -> String {
    std::env::args()
        .map(|a| if a.is_empty() || a.contains(|c: char| c.is_whitespace() || "'\"$`\\".contains(c)) { format!("'{}'", a.replace('\'', "'\\''")) } else { a })
        .collect::<Vec<_>>()
        .join(" ")
}

/// `render --from-pack DIR`: the pack's preset, shaders, size and frames rendered again and
/// compared with its image.
fn render_from_pack(adapter: Option<&str>, dir: &Path, out: &Path) -> Result<ExitCode> {
    let pack = capture::pack::Pack::open(dir)?;
    let m = &pack.manifest;
    let changed = pack.changed_shaders();
    if !changed.is_empty() {
        eprintln!("warning: shader files changed since the pack was written: {}", changed.join(", "));
    }
    let lp = load_preset(&pack.preset())?;
    let (_gpu, mut renderer, gpu_scene) = setup(adapter, &pack.shaders(), &lp)?;
    let here = capture::pack::AdapterRecord::of(&renderer.adapter);
    if here != m.adapter {
        eprintln!("warning: the pack was rendered on {} ({}), this is {} ({}): only the same adapter and driver reproduce it bit for bit", m.adapter.name, m.adapter.driver_info, here.name, here.driver_info);
    }
    let mut view = pavilion::render::View::new();
    for _ in 0..m.frames.max(1) {
        renderer.render_frame(&mut view, &gpu_scene, &lp.preset, m.width, m.height);
    }
    let fin = renderer.final_image().map_err(|e| anyhow!(e))?;
    let rgba = fin.to_rgba8();
    let stem = m.preset_name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' }).collect::<String>();
    let png = out.join(format!("{}.from-pack.png", if stem.is_empty() { "pack" } else { &stem }));
    capture::write_png(&png, fin.width, fin.height, &rgba)?;
    let (w, h, packed) = pack.final_rgba()?;
    if (w, h) == (fin.width, fin.height) && packed == rgba {
        println!("wrote {}: bit for bit the pack's image ({}x{}, hash {})", png.display(), w, h, capture::pack::fnv1a64(&rgba));
        return Ok(ExitCode::SUCCESS);
    }
    if (w, h) != (fin.width, fin.height) {
        println!("wrote {}: {}x{}, the pack's image is {w}x{h}", png.display(), fin.width, fin.height);
    } else {
        let (c, _) = capture::golden::flip_compare(w, h, &packed, &rgba, Default::default());
        let differ = packed.chunks(4).zip(rgba.chunks(4)).filter(|(a, b)| a != b).count();
        println!("wrote {}: differs from the pack's image in {differ} of {} pixels (FLIP mean {:.4}, max {:.3})", png.display(), w * h, c.mean, c.max);
    }
    Ok(ExitCode::FAILURE)
}

/// `render --timelapse N`: the preset at N evenly spaced hours of its day, one PNG each and a
/// contact sheet; the clouds drift and the exposure follows as they would in a real day.
fn render_timelapse(adapter: Option<&str>, shaders: &Path, lp: &scene::LoadedPreset, (w, h): (u32, u32), out: &Path, n: u32) -> Result<ExitCode> {
    if n == 0 || n > 1440 {
        bail!("--timelapse needs 1 to 1440 frames, got {n}");
    }
    let (_gpu, mut renderer, gpu_scene) = setup(adapter, shaders, lp)?;
    let stem = lp.path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "frame".into());
    let cols = (n as f64).sqrt().ceil() as u32;
    let rows = n.div_ceil(cols);
    let mut sheet = image::RgbaImage::new(cols * w, rows * h);
    let mut view = pavilion::render::View::new();
    for i in 0..n {
        let mut p = lp.preset.clone();
        p.time.hour = 24.0 * i as f32 / n as f32;
        let report = renderer.render_frame(&mut view, &gpu_scene, &p, w, h);
        let fin = renderer.final_image().map_err(|e| anyhow!(e))?;
        let rgba = fin.to_rgba8();
        let path = out.join(format!("{stem}.timelapse.{i:03}.png"));
        capture::write_png(&path, fin.width, fin.height, &rgba)?;
        let hh = p.time.hour.floor() as u32;
        let mm = ((p.time.hour - hh as f32) * 60.0).round() as u32;
        println!("{} {hh:02}:{mm:02} sun {:+.1} deg, light {:?}, EV100 {:.2}", path.display(), report.sun_elevation_deg, report.light, report.ev100);
        if let Some(img) = image::RgbaImage::from_raw(fin.width, fin.height, rgba) {
            image::imageops::overlay(&mut sheet, &img, ((i % cols) * w) as i64, ((i / cols) * h) as i64);
        }
    }
    let sheet_path = out.join(format!("{stem}.timelapse.png"));
    capture::write_png(&sheet_path, sheet.width(), sheet.height(), sheet.as_raw())?;
    println!("wrote {} ({cols}x{rows} contact sheet)", sheet_path.display());
    Ok(ExitCode::SUCCESS)
}

/// `pavilion ocean-bench`: GPU and CPU time of the ocean at each FFT size, in one run.
fn ocean_bench(adapter: Option<&str>, shaders: &Path, scene: &Path, frames: u32) -> Result<ExitCode> {
    use pavilion::measure::Stats;
    use pavilion::scene::ocean;
    let lp = load_preset(scene)?;
    let gpu = Gpu::headless(adapter)?;
    let mut renderer = Renderer::new(&gpu, shaders).map_err(|e| anyhow!("{e}"))?;
    let default_on_cpu = renderer.passes.ocean.transform_on_cpu;
    println!("ocean on {} ({frames} steps per size, medians; CPU: rustfft on this machine's cores, one thread)", gpu.describe());
    println!("the ocean pass transforms on the {} on this adapter (PAVILION_OCEAN_FFT=cpu|gpu chooses)", if default_on_cpu { "CPU" } else { "GPU" });
    println!("{:>5} {:>16} {:>22} {:>18} {:>16} {:>18}", "N", "GPU ocean ms", "pass, CPU transform", "CPU ocean ms", "CPU 1 FFT ms", "GPU/CPU speed-up");
    for q in pavilion::scene::Quality::ALL {
        let mut p = lp.preset.passes.ocean.clone();
        p.quality = q;
        p.enabled = true;
        let n = pavilion::render::passes::ocean::fft_size(q);
        // The pass both ways: the compute passes, then the transform on the CPU (its CPU time,
        // the upload and the resolve pass).
        let mut pass_ms = [Vec::new(), Vec::new()];
        for (on_cpu, times) in [false, true].into_iter().zip(pass_ms.iter_mut()) {
            renderer.passes.ocean.transform_on_cpu = on_cpu;
            // Warm-up: uploads the spectrum and compiles the driver's shaders.
            let mut view = pavilion::render::View::new();
            renderer.ocean_step(&mut view, &p, 0.0).map_err(|e| anyhow!(e))?;
            for i in 0..frames {
                if let Some(ms) = renderer.ocean_step(&mut view, &p, 0.1 * (i + 1) as f32).map_err(|e| anyhow!(e))? {
                    times.push(ms);
                }
            }
        }
        renderer.passes.ocean.transform_on_cpu = default_on_cpu;
        let [gpu_ms, cpu_pass_ms] = pass_ms;
        let cascades: Vec<ocean::Cascade> = (0..ocean::PATCH_LENGTHS.len()).map(|i| ocean::Cascade::new(&p, i, n)).collect();
        let mut cpu_ms = Vec::new();
        let mut fft_ms = Vec::new();
        for i in 0..frames {
            let t0 = std::time::Instant::now();
            for c in &cascades {
                std::hint::black_box(ocean::reference_fields(c, 0.1 * (i + 1) as f32, p.choppiness));
            }
            cpu_ms.push(t0.elapsed().as_secs_f64() * 1e3);
            let [mut data, ..] = ocean::packed_spectra(&cascades[0], 0.1, p.choppiness);
            let t1 = std::time::Instant::now();
            ocean::inverse_fft_2d(&mut data, n);
            fft_ms.push(t1.elapsed().as_secs_f64() * 1e3);
        }
        let med = |v: &[f64]| Stats::of(v).map_or(f64::NAN, |s| s.median);
        let g = med(&gpu_ms);
        let c = med(&cpu_ms);
        let shown = |v: f64| if v.is_finite() { format!("{v:.3}") } else { "n/a".into() };
        println!("{n:>5} {:>16} {:>22} {c:>18.3} {:>16.3} {:>17.1}x", shown(g), shown(med(&cpu_pass_ms)), med(&fft_ms), c / g);
    }
    Ok(ExitCode::SUCCESS)
}

struct OceanStatsArgs {
    wind: Option<f32>,
    winds: Option<String>,
    fetch: Option<f32>,
    swell: Option<f32>,
    quality: Option<String>,
    seconds: f32,
    settle: f32,
    json: Option<PathBuf>,
    plot: Option<PathBuf>,
}

/// `pavilion ocean-stats`: the preset's sea (or a sweep of winds) measured against the laws.
fn ocean_stats(adapter: Option<&str>, shaders: &Path, scene: &Path, a: OceanStatsArgs) -> Result<ExitCode> {
    use pavilion::measure::sea;
    let lp = load_preset(scene)?;
    let mut p = lp.preset.passes.ocean.clone();
    let range = |name: &str, v: f32, lo: f32, hi: f32| -> Result<f32> {
        if v.is_finite() && (lo..=hi).contains(&v) {
            Ok(v)
        } else {
            Err(anyhow!("--{name} {v}: the range is {lo} to {hi}"))
        }
    };
    if let Some(f) = a.fetch {
        p.fetch_km = range("fetch", f, 0.1, 10000.0)?;
    }
    if let Some(s) = a.swell {
        p.swell = range("swell", s, 0.0, 4.0)?;
    }
    if let Some(q) = &a.quality {
        p.quality = pavilion::scene::Quality::ALL
            .into_iter()
            .find(|l| format!("{l:?}").eq_ignore_ascii_case(q))
            .ok_or_else(|| anyhow!("--quality {q}: one of low, medium, high, reference"))?;
    }
    let winds: Vec<f32> = match (&a.winds, a.wind) {
        (Some(list), _) => list
            .split(',')
            .map(|w| w.trim().parse::<f32>().map_err(|_| anyhow!("--winds: '{w}' is not a speed in m/s")).and_then(|u| range("winds", u, 0.0, 50.0)))
            .collect::<Result<_>>()?,
        (None, Some(u)) => vec![range("wind", u, 0.0, 50.0)?],
        (None, None) => vec![p.wind_speed],
    };
    if !(a.seconds.is_finite() && a.seconds >= 1.0) {
        return Err(anyhow!("--seconds {}: at least 1 simulated second", a.seconds));
    }
    let gpu = Gpu::headless(adapter)?;
    let mut renderer = Renderer::new(&gpu, shaders).map_err(|e| anyhow!("{e}"))?;
    if !(a.settle.is_finite() && a.settle >= 0.0) {
        return Err(anyhow!("--settle {}: seconds, 0 or more", a.settle));
    }
    let run = sea::Run { seconds: a.seconds, settle_s: a.settle, ..Default::default() };
    println!(
        "{} on {}: {} FFT, swell {}, {:.0} s simulated at {:.0} Hz after {:.0} s to settle; Hs against JONSWAP (Pierson–Moskowitz when fully developed)",
        lp.preset.name,
        gpu.describe(),
        pavilion::render::passes::ocean::fft_size_of(&p),
        p.swell,
        run.seconds,
        1.0 / run.dt,
        run.settle_s
    );
    println!("{}", sea::SeaStats::table_header());
    let mut runs = Vec::new();
    for u in &winds {
        let s = sea::measure(&mut renderer, &pavilion::render::passes::OceanParams { wind_speed: *u, ..p.clone() }, lp.preset.passes.water.roughness, run).map_err(|e| anyhow!(e))?;
        println!("{}", s.table_row());
        runs.push(s);
    }
    if let Some(path) = &a.json {
        let text = if a.winds.is_some() { serde_json::to_string_pretty(&serde_json::json!({ "runs": runs }))? } else { serde_json::to_string_pretty(&runs[0])? };
        capture::write_atomic(path, text.as_bytes())?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &a.plot {
        let (w, h) = (1350, 450);
        let title = format!("{}: simulated sea against the laws (fetch {} km, swell {}, FFT {})", lp.preset.name, p.fetch_km, p.swell, pavilion::render::passes::ocean::fft_size_of(&p));
        let img = pavilion::measure::plot::sea_plot(&title, &runs, w, h).map_err(|e| anyhow!(e))?;
        capture::write_png(path, w, h, &img)?;
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}

fn bake_sky(adapter: Option<&str>, shaders: &Path, scene_path: &Path, out: &Path, size: Size, frames: u32) -> Result<ExitCode> {
    let lp = load_preset(scene_path)?;
    let (_gpu, mut renderer, _) = setup(adapter, shaders, &lp)?;
    let sky = capture::sky_bake::bake(&mut renderer, &lp.preset, size.0, size.1, frames).map_err(|e| anyhow!(e))?;
    let d = sky.dir_to_sun;
    let attrs = [
        ("preset", lp.preset.name.clone()),
        ("software", format!("pavilion {} bake sky", env!("CARGO_PKG_VERSION"))),
        ("units", "cd/m^2; map centre towards -Z, +X at u = 0.75, zenith on top".to_owned()),
        ("dirToSun", format!("{:.6} {:.6} {:.6}", d.x, d.y, d.z)),
    ];
    pavilion::scene::hdri::write_exr(out, sky.width, sky.height, &sky.pixels, &attrs).map_err(|e| anyhow!(e))?;
    let lum = sky.sun_lux.dot(glam::Vec3::new(0.2126, 0.7152, 0.0722));
    println!(
        "wrote {} ({}x{}, cd/m^2): sun at elevation {:.1} deg giving {:.0} lux at the scene, views rendered at EV100 {:.2}",
        out.display(),
        sky.width,
        sky.height,
        d.y.clamp(-1.0, 1.0).asin().to_degrees(),
        lum,
        sky.ev100
    );
    Ok(ExitCode::SUCCESS)
}

fn bake(what: Bake, adapter: Option<&str>, shaders: &Path) -> Result<ExitCode> {
    use pavilion::scene::bake::{height_to_normal, height_to_orm, HeightMap, OrmParams};
    match what {
        Bake::Assets { out } => {
            for (name, asset) in scene::procedural::all() {
                let path = out.join(name);
                scene::glb_write::write_glb(&asset, &path).map_err(|e| anyhow!(e))?;
                println!("wrote {} ({} triangles, {} materials)", path.display(), asset.triangle_count(), asset.materials.len());
            }
        }
        Bake::Normals { height, out, strength } => {
            let img = image::open(&height).with_context(|| format!("reading height map {}", height.display()))?;
            let h = HeightMap::from_image(&img);
            capture::write_png(&out, h.width, h.height, &height_to_normal(&h, strength))?;
            println!("wrote {}", out.display());
        }
        Bake::Sky { scene, out, size, frames } => return bake_sky(adapter, shaders, &scene, &out, size, frames),
        Bake::Roughness { height, out, base, crevice, metalness } => {
            let img = image::open(&height).with_context(|| format!("reading height map {}", height.display()))?;
            let h = HeightMap::from_image(&img);
            let p = OrmParams { base_roughness: base, crevice_roughness: crevice, metalness, ..Default::default() };
            capture::write_png(&out, h.width, h.height, &height_to_orm(&h, p))?;
            println!("wrote {}", out.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}
