//! Format-preserving preset saves: the values that changed are rewritten in place in the
//! user's text, keeping comments, order and layout, so a saved preset diffs cleanly in git.
//! Fields the file did not have are inserted into their parent. The result must parse back to
//! exactly the preset being saved; otherwise the caller falls back to a full rewrite.

use super::ron_locate::{key_spans, split_path, KeySpan};

/// The value text after `key:` up to the end of the key's span, without a trailing comment.
fn value_range(src: &str, k: &KeySpan) -> Option<(usize, usize)> {
    let colon = k.key_offset + src[k.key_offset..].find(':')?;
    let mut start = colon + 1;
    let mut end = k.end_offset.min(src.len());
    let text = &src[start..end];
    if let Some(c) = text.find("//").or_else(|| text.find("/*")) {
        end = start + c;
    }
    while start < end && src.as_bytes()[start].is_ascii_whitespace() {
        start += 1;
    }
    while end > start && src.as_bytes()[end - 1].is_ascii_whitespace() {
        end -= 1;
    }
    Some((start, end))
}

fn same_value(a: &str, b: &str) -> bool {
    let squash = |s: &str| s.chars().filter(|c| !c.is_whitespace()).collect::<String>();
    if squash(a) == squash(b) {
        return true;
    }
    matches!((a.trim().parse::<f64>(), b.trim().parse::<f64>()), (Ok(x), Ok(y)) if x == y)
}

/// Leaf keys (no key inside their value) with their value text.
fn leaves(src: &str) -> Vec<(KeySpan, String)> {
    let keys = key_spans(src);
    keys.iter()
        .filter(|k| !keys.iter().any(|o| o.key_offset > k.key_offset && o.key_offset < k.end_offset))
        .filter_map(|k| value_range(src, k).map(|(a, b)| (k.clone(), src[a..b].to_owned())))
        .collect()
}

/// Keys to add under one place of the file that exists.
#[derive(Default)]
struct Missing {
    value: Option<String>,
    /// `{` for a map (material overrides), `(` for a struct.
    brace: bool,
    children: std::collections::BTreeMap<String, Missing>,
}

impl Missing {
    fn render(&self) -> String {
        self.children
            .iter()
            .map(|(k, c)| match &c.value {
                Some(v) => format!("{k}: {v}, "),
                None if c.brace => format!("{k}: {{{}}}, ", c.render().trim_end_matches([',', ' '])),
                None => format!("{k}: ({}), ", c.render().trim_end_matches([',', ' '])),
            })
            .collect()
    }
}

/// Patches `old` (the user's file) so that it holds the values of `new`, where `new` and
/// `old_canonical` are the canonical texts of the preset being saved and of the file as it was.
/// Only values that differ between the two canonical texts are touched; a changed value the
/// file does not have is added under the nearest enclosing section the file does have.
/// Returns `None` when the file's structure cannot take the change.
pub fn patch(old: &str, old_canonical: &str, new: &str) -> Option<String> {
    let old_keys = key_spans(old);
    let new_keys = key_spans(new);
    let before = leaves(old_canonical);
    let mut edits: Vec<(usize, usize, String)> = Vec::new();
    let mut missing: std::collections::BTreeMap<String, Missing> = Default::default();
    for (nk, value) in leaves(new) {
        if before.iter().any(|(k, v)| k.path == nk.path && same_value(v, &value)) {
            continue;
        }
        if let Some(ok) = old_keys.iter().find(|o| o.path == nk.path) {
            let (os, oe) = value_range(old, ok)?;
            edits.push((os, oe - os, value));
            continue;
        }
        if nk.path.contains('[') {
            return None;
        }
        let segs: Vec<&str> = split_path(&nk.path);
        let anchor_len = (0..segs.len()).rev().find(|&n| n == 0 || old_keys.iter().any(|o| o.path == segs[..n].join(".")))?;
        let mut node = missing.entry(segs[..anchor_len].join(".")).or_default();
        for (n, seg) in segs.iter().enumerate().skip(anchor_len) {
            // Map keys (material names) were quoted in the canonical text; keep them quoted.
            let key = if seg.starts_with('"') || !new.contains(&format!("\"{seg}\":")) { (*seg).to_owned() } else { format!("\"{seg}\"") };
            let prefix = segs[..=n].join(".");
            let brace = new_keys.iter().find(|k| k.path == prefix).and_then(|k| value_range(new, k)).is_some_and(|(a, _)| new.as_bytes().get(a) == Some(&b'{'));
            node = node.children.entry(key).or_default();
            node.brace = brace;
        }
        node.value = Some(value);
    }
    for (anchor, node) in &missing {
        let at = if anchor.is_empty() {
            old.find('(')? + 1
        } else {
            let pk = old_keys.iter().find(|o| &o.path == anchor)?;
            let (ps, _) = value_range(old, pk)?;
            if !matches!(old.as_bytes().get(ps), Some(b'(') | Some(b'{')) {
                return None;
            }
            ps + 1
        };
        edits.push((at, 0, node.render()));
    }
    edits.sort_by_key(|e| std::cmp::Reverse(e.0));
    let mut out = old.to_owned();
    for (at, len, text) in edits {
        out.replace_range(at..at + len, &text);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn changes_values_in_place_and_keeps_comments() {
        let old = "// my preset\n(\n    time: (hour: 16.5), // late\n    camera: (fov_deg: 45.0),\n)\n";
        let old_canonical = "(time: (hour: 16.5, day_of_year: 172), camera: (fov_deg: 45.0), sun: (tint: (1.0, 1.0, 1.0)))";
        let new = "(time: (hour: 18.0, day_of_year: 200), camera: (fov_deg: 45.0), sun: (tint: (1.0, 1.0, 1.0)))";
        let p = patch(old, old_canonical, new).unwrap_or_default();
        assert_eq!(p, "// my preset\n(\n    time: (day_of_year: 200, hour: 18.0), // late\n    camera: (fov_deg: 45.0),\n)\n");
        // A changed value whose section is not in the file goes into the nearest one that is.
        let new = "(time: (hour: 16.5, day_of_year: 172), camera: (fov_deg: 45.0), sun: (tint: (2.0, 1.0, 1.0)))";
        let p = patch(old, old_canonical, new).unwrap_or_default();
        assert_eq!(p, "// my preset\n(sun: (tint: (2.0, 1.0, 1.0)), \n    time: (hour: 16.5), // late\n    camera: (fov_deg: 45.0),\n)\n");
        // A new material override goes in as a map.
        let old = "(\n    name: \"x\",\n)\n";
        let new = "(name: \"x\", materials: {\"roof\": (roughness_factor: Some(0.5))})";
        let p = patch(old, "(name: \"x\", materials: {})", new).unwrap_or_default();
        assert_eq!(p, "(materials: {\"roof\": (roughness_factor: Some(0.5))}, \n    name: \"x\",\n)\n");
    }
}
