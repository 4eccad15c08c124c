//! The shader folder as it was when this binary was built, for when no `shaders/` folder is
//! at hand (an installed `pavilion`). It is written out to a folder of its own to be used like
//! any other shader folder.

use std::path::{Path, PathBuf};

include!(concat!(env!("OUT_DIR"), "/embedded_shaders.rs"));

/// Writes the embedded shaders under `parent` (in a folder named by their content, so a
/// newer binary never reads an older copy) and returns that folder.
pub fn extract(parent: &Path) -> std::io::Result<PathBuf> {
    let h = crate::util::fnv1a64(FILES.iter().flat_map(|(rel, text)| [rel.as_bytes(), text.as_bytes()]));
    let dir = parent.join(format!("shaders-{h:016x}"));
    for (rel, text) in FILES {
        let path = dir.join(rel);
        if std::fs::read_to_string(&path).is_ok_and(|t| t == *text) {
            continue;
        }
        if let Some(p) = path.parent() {
            std::fs::create_dir_all(p)?;
        }
        crate::util::write_atomic(&path, text.as_bytes())?;
    }
    Ok(dir)
}
