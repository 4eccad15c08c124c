//! A view: everything that carries from one frame to the next for one viewer — the frame
//! index and previous clip matrix (jitter, reprojection), the animation clock, the clouds'
//! temporal history, the captured environment and its key, the particle simulation and the
//! ocean's foam. The caller owns it and passes it to every frame, so two views (the
//! workbench's A and B, a benchmark beside a golden) never disturb each other.

use super::frame::FrameSetup;
use super::passes::{clouds, environment, ocean, particles};
use crate::settings::preset::Preset;

pub struct View {
    /// The last frame's setup: the next frame's index and previous clip matrix follow from it.
    last: Option<FrameSetup>,
    /// Seconds of animation since the sequence started (particles, flicker): 1/60 s per step.
    pub anim_time_s: f32,
    /// Simulation steps of 1/60 s each frame advances (default 1, so frame N is the same on
    /// every machine; the workbench sets it from the wall time between frames, 0 freezes).
    pub anim_steps: u32,
    pub(crate) clouds: clouds::CloudHistory,
    pub(crate) environment: environment::EnvironmentCache,
    pub(crate) particles: particles::ParticleState,
    pub(crate) ocean: ocean::OceanHistory,
}

impl Default for View {
    fn default() -> Self {
        View::new()
    }
}

impl View {
    /// A view at the start of a sequence: frame 0, no history.
    pub fn new() -> View {
        View {
            last: None,
            anim_time_s: 0.0,
            anim_steps: 1,
            clouds: Default::default(),
            environment: Default::default(),
            particles: Default::default(),
            ocean: Default::default(),
        }
    }

    /// Starts a new frame sequence: frame index 0 and no temporal history, so the next frame
    /// is the same for the same settings whatever was rendered before (jitter is per frame).
    /// The captured environment is kept: it depends only on what it saw, not on history.
    pub fn restart(&mut self) {
        self.last = None;
        self.anim_time_s = 0.0;
        self.clouds.reset();
        self.particles.reset();
        self.ocean.reset();
    }

    /// This frame's setup, numbered after the last one.
    pub(crate) fn begin(&self, preset: &Preset, width: u32, height: u32, hdri: Option<&crate::scene::hdri::HdriMap>, lights: &[crate::scene::mesh::LightData]) -> FrameSetup {
        let mut frame = FrameSetup::lit_by(preset, width, height, hdri);
        frame.meter_scene_lights(preset, lights);
        if let Some(last) = &self.last {
            frame.frame_index = last.frame_index.wrapping_add(1);
            frame.prev_clip_from_world = last.clip_from_world();
        }
        frame
    }

    /// Closes the frame: it becomes the last one, and the clock advances.
    pub(crate) fn end(&mut self, frame: FrameSetup) {
        self.last = Some(frame);
        self.anim_time_s += particles::FRAME_DT * self.anim_steps as f32;
    }

    /// The index of the last frame rendered in this view (None before the first).
    pub fn frame_index(&self) -> Option<u32> {
        self.last.as_ref().map(|f| f.frame_index)
    }
}
