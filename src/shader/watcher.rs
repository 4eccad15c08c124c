//! File watching for hot reload: notify, debounced, on the shader folder and a preset file.
//! Watching folders (not files) keeps working with editors that save by writing a temporary
//! file and renaming it over the original.

use std::path::{Path, PathBuf};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use notify::{EventKind, RecursiveMode};
use notify_debouncer_full::{new_debouncer, DebounceEventResult, Debouncer, RecommendedCache};

/// What changed on disk.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Change {
    /// A WGSL file, relative to the shader root (`passes/sky.wgsl`).
    Shader(String),
    /// The watched preset.
    Preset,
}

/// A change with the time the first event for it arrived (for edit-to-pixels latency).
#[derive(Clone, Debug)]
pub struct Changed {
    pub change: Change,
    pub at: Instant,
}

pub struct Watcher {
    _debouncer: Debouncer<notify::RecommendedWatcher, RecommendedCache>,
    rx: Receiver<DebounceEventResult>,
    shader_root: PathBuf,
    preset: Option<PathBuf>,
    wake: Wake,
}

/// Called from the watcher's thread when events arrive (the workbench repaints on it).
type Wake = Arc<Mutex<Option<Box<dyn Fn() + Send>>>>;

/// Debounce window: editors write a file in several steps within a few milliseconds.
pub const DEBOUNCE: Duration = Duration::from_millis(15);

impl Watcher {
    pub fn new(shader_root: &Path, preset: Option<&Path>) -> Result<Watcher, String> {
        let (tx, rx) = channel();
        let wake: Wake = Arc::default();
        let waker = wake.clone();
        let handler = move |events: DebounceEventResult| {
            let _ = tx.send(events);
            if let Some(f) = waker.lock().ok().as_deref().and_then(Option::as_ref) {
                f();
            }
        };
        let mut debouncer = new_debouncer(DEBOUNCE, Some(Duration::from_millis(5)), handler).map_err(|e| format!("cannot start the file watcher: {e}"))?;
        let shader_root = shader_root.canonicalize().map_err(|e| format!("{}: {e}", shader_root.display()))?;
        debouncer.watch(&shader_root, RecursiveMode::Recursive).map_err(|e| format!("cannot watch {}: {e}", shader_root.display()))?;
        let preset = match preset {
            Some(p) => {
                let p = p.canonicalize().map_err(|e| format!("{}: {e}", p.display()))?;
                let dir = p.parent().unwrap_or(Path::new("/")).to_path_buf();
                if !dir.starts_with(&shader_root) {
                    debouncer.watch(&dir, RecursiveMode::NonRecursive).map_err(|e| format!("cannot watch {}: {e}", dir.display()))?;
                }
                Some(p)
            }
            None => None,
        };
        Ok(Watcher { _debouncer: debouncer, rx, shader_root, preset, wake })
    }

    /// Calls `f` (from another thread) whenever events arrive, so a UI that sleeps until it is
    /// woken need not poll.
    pub fn on_change(&self, f: impl Fn() + Send + 'static) {
        if let Ok(mut w) = self.wake.lock() {
            *w = Some(Box::new(f));
        }
    }

    /// Waits up to `timeout` for changes; returns each changed file once, in arrival order.
    pub fn poll(&self, timeout: Duration) -> Result<Vec<Changed>, String> {
        let mut out: Vec<Changed> = Vec::new();
        let mut wait = timeout;
        loop {
            match self.rx.recv_timeout(wait) {
                Ok(Ok(events)) => {
                    for ev in events {
                        if matches!(ev.event.kind, EventKind::Access(_) | EventKind::Other) {
                            continue;
                        }
                        for p in &ev.event.paths {
                            if let Some(change) = self.classify(p)
                                && !out.iter().any(|c| c.change == change)
                            {
                                out.push(Changed { change, at: ev.time });
                            }
                        }
                    }
                }
                Ok(Err(errors)) => {
                    let text: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
                    return Err(text.join("; "));
                }
                Err(RecvTimeoutError::Timeout) => return Ok(out),
                Err(RecvTimeoutError::Disconnected) => return Err("the file watcher stopped".into()),
            }
            // Drain whatever else is already queued, without waiting again.
            wait = Duration::ZERO;
        }
    }

    fn classify(&self, p: &Path) -> Option<Change> {
        // Deleted files cannot be canonicalised; fall back to the path as reported.
        let p = p.canonicalize().unwrap_or_else(|_| p.to_path_buf());
        if self.preset.as_deref() == Some(p.as_path()) {
            return Some(Change::Preset);
        }
        let rel = p.strip_prefix(&self.shader_root).ok()?;
        (p.extension().is_some_and(|e| e == "wgsl")).then(|| Change::Shader(rel.to_string_lossy().replace('\\', "/")))
    }
}
