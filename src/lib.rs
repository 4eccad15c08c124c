//! Pavilion: a hot-reloading shader lab for natural outdoor scenes, on wgpu.
//!
//! The map, from the bottom up:
//! - [`util`]: atomic writes, sRGB, text positions, and `uniform!` structs with their layouts.
//! - [`settings`]: every pass's tunables, the preset schema and THE PASS REGISTRY
//!   (`for_each_pass!`), which both `scene` and `render` read; it depends on nothing above `util`.
//! - [`gpu`]: the wgpu device (headless or shared with a window), readback, timestamp timers.
//! - [`shader`]: the WGSL library on disk, imports composed with naga_oil, located errors,
//!   and the Rust-declared pipeline layouts that shaders are checked against.
//! - [`scene`]: loading presets (strict, located errors), glTF loading and writing, the camera,
//!   the sun and moon ephemerides, the CPU atmosphere model, the ocean spectrum with its
//!   rustfft reference, and the procedural pavilion, island and rocks.
//! - [`render`]: `Renderer::render_frame` — the frame recipe, rendered in a caller-owned
//!   `View` — its passes under `render/passes/` (typed outputs, their own taps and knobs), the
//!   pipeline cache (stable IDs, last good pipeline kept) and debug taps.
//! - [`live`]: a scene with hot reload of shaders and presets (`watch`, the workbench).
//! - [`capture`]: PNG/EXR output and golden comparison with FLIP.
//! - [`check`]: validation of every shader and preset, as `pavilion check` runs it.
//! - [`measure`]: `bench` (per-pass timings), `tradeoff` (quality levels: time against error)
//!   and the sweep of every setting's extremes.
//!
//! - [`app`]: the egui workbench — the only module that uses egui.
//!
//! The renderer never knows about a UI: headless commands and tests use it directly.

pub mod app;
pub mod capture;
pub mod check;
pub mod gpu;
pub mod live;
pub mod measure;
pub mod render;
pub mod scene;
pub mod settings;
pub mod shader;
pub mod util;
