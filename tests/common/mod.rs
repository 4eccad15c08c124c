//! Shared test helpers: repository paths and one headless GPU per test binary.
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::OnceLock;

use pavilion::gpu::Gpu;

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn shaders() -> PathBuf {
    repo().join("shaders")
}

/// The headless device every GPU test in this binary shares (lavapipe on CI).
pub fn gpu() -> &'static Gpu {
    static GPU: OnceLock<Gpu> = OnceLock::new();
    GPU.get_or_init(|| {
        if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
            let dir = std::env::temp_dir().join("pavilion-xdg");
            let _ = std::fs::create_dir_all(&dir);
            // SAFETY: set once, before any other thread of this binary reads the environment.
            unsafe { std::env::set_var("XDG_RUNTIME_DIR", dir) };
        }
        match Gpu::headless(None) {
            Ok(g) => g,
            Err(e) => panic!("GPU tests need an adapter: {e}"),
        }
    })
}

/// Copies the repository's shader folder into a temporary one that a test may break.
pub fn shader_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    copy_dir(&shaders(), dir.path());
    dir
}

/// Replaces the first `from` in shader file `rel` under `dir` with `to` (it must be there).
pub fn edit(dir: &std::path::Path, rel: &str, from: &str, to: &str) {
    let path = dir.join(rel);
    let src = std::fs::read_to_string(&path).expect("read");
    assert!(src.contains(from), "{rel} holds {from}");
    std::fs::write(&path, src.replacen(from, to, 1)).expect("write");
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).expect("mkdir");
    for e in std::fs::read_dir(from).expect("read_dir").flatten() {
        let p = e.path();
        let t = to.join(e.file_name());
        if p.is_dir() {
            copy_dir(&p, &t);
        } else {
            std::fs::copy(&p, &t).expect("copy");
        }
    }
}

/// The `pavilion` binary, run from the repository root.
pub fn pavilion() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_pavilion"));
    c.current_dir(repo());
    // The workbench remembers its view between sessions: tests start from none of the user's.
    c.env("XDG_DATA_HOME", std::env::temp_dir().join("pavilion-test-data"));
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        let dir = std::env::temp_dir().join("pavilion-xdg");
        let _ = std::fs::create_dir_all(&dir);
        c.env("XDG_RUNTIME_DIR", dir);
    }
    c
}

/// Runs a command; (succeeded, stdout + stderr).
pub fn output(c: &mut std::process::Command) -> (bool, String) {
    let out = c.output().expect("run pavilion");
    (out.status.success(), format!("{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)))
}
