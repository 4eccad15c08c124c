//! The module directions of DESIGN.md, read from the source: every `crate::<module>` path in
//! a module's files (in `use` lines and inline) must point where that module may look.

use std::path::Path;

/// What each top-level module must never use.
const FORBIDDEN: &[(&str, &[&str])] = &[
    ("util", &["settings", "gpu", "shader", "scene", "render", "capture", "measure", "check", "live", "app"]),
    ("settings", &["gpu", "shader", "scene", "render", "capture", "measure", "check", "live", "app"]),
    ("gpu", &["settings", "shader", "scene", "render", "capture", "measure", "check", "live", "app"]),
    ("shader", &["settings", "gpu", "scene", "render", "capture", "measure", "check", "live", "app"]),
    ("scene", &["render", "capture", "measure", "check", "live", "app"]),
    ("render", &["capture", "measure", "check", "live", "app"]),
    ("capture", &["measure", "check", "live", "app"]),
    ("measure", &["check", "live", "app"]),
    ("check", &["measure", "live", "app"]),
    ("live", &["app", "measure", "check"]),
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).expect("read src").flatten() {
        let p = e.path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file of `src/` belongs to.
fn module_of(src: &Path, file: &Path) -> Option<String> {
    let rel = file.strip_prefix(src).ok()?;
    let first = rel.components().next()?.as_os_str().to_string_lossy().into_owned();
    Some(first.trim_end_matches(".rs").to_owned())
}

/// Every module named after `crate::` in the code (comments and strings skipped), with its line.
fn crate_paths(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let code = line.split("//").next().unwrap_or_default();
        let mut rest = code;
        while let Some(i) = rest.find("crate::") {
            // `$crate::` inside macros names the crate root the same way.
            let tail = &rest[i + "crate::".len()..];
            let name: String = tail.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
            if !name.is_empty() {
                out.push((n + 1, name.clone()));
            }
            // `use crate::{a, b}` lists several.
            if let Some(list) = tail.strip_prefix('{') {
                let list = list.split('}').next().unwrap_or_default();
                for item in list.split(',') {
                    let m: String = item.trim().chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                    if !m.is_empty() {
                        out.push((n + 1, m));
                    }
                }
            }
            rest = tail;
        }
    }
    out
}

#[test]
fn modules_use_only_what_is_below_them() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut bad = Vec::new();
    let mut checked = 0;
    for f in &files {
        let Some(module) = module_of(&src, f) else { continue };
        let Some((_, forbidden)) = FORBIDDEN.iter().find(|(m, _)| *m == module) else { continue };
        let text = std::fs::read_to_string(f).expect("read");
        for (line, used) in crate_paths(&text) {
            checked += 1;
            if forbidden.contains(&used.as_str()) {
                bad.push(format!("{}:{line}: `{module}` uses `crate::{used}`", f.display()));
            }
        }
    }
    assert!(checked > 100, "found only {checked} crate paths: the scan is broken");
    assert!(bad.is_empty(), "forbidden module directions (DESIGN.md):\n{}", bad.join("\n"));
}

#[test]
fn the_scan_finds_a_forbidden_use() {
    let paths = crate_paths("use crate::render::Renderer;\nlet x = crate::capture::write_png(); // crate::app\nuse crate::{scene, measure::bench};");
    let names: Vec<&str> = paths.iter().map(|(_, n)| n.as_str()).collect();
    assert_eq!(names, ["render", "capture", "scene", "measure"]);
}
