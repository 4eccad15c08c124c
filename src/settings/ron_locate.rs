//! Finds where a field sits in RON text, so range errors found after parsing point at the
//! right line and column, and parse errors name the field they happened in.

/// One `key: value` occurrence.
#[derive(Clone, Debug)]
pub struct KeySpan {
    /// Dotted path of keys from the root (`passes.shadows.cascades`); list elements are `[i]`.
    pub path: String,
    /// Byte offset of the key.
    pub key_offset: usize,
    /// Byte offset where the value ends (the next `,` or closing bracket).
    pub end_offset: usize,
}

struct Frame {
    prefix: String,
    list: bool,
    index: usize,
    key: Option<(String, usize)>,
}

/// Every key in `src`, in document order.
pub fn key_spans(src: &str) -> Vec<KeySpan> {
    let b = src.as_bytes();
    let mut out: Vec<KeySpan> = Vec::new();
    let mut open: Vec<usize> = Vec::new(); // indices into `out` not yet closed, per frame
    let mut stack: Vec<Frame> = vec![Frame { prefix: String::new(), list: false, index: 0, key: None }];
    let mut i = 0;
    let close_key = |stack: &mut Vec<Frame>, open: &mut Vec<usize>, out: &mut Vec<KeySpan>, at: usize| {
        if let Some(f) = stack.last_mut()
            && f.key.take().is_some()
            && let Some(k) = open.pop()
        {
            out[k].end_offset = at;
        }
    };
    while i < b.len() {
        let c = b[i];
        match c {
            b'/' if b.get(i + 1) == Some(&b'/') => {
                while i < b.len() && b[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'/' if b.get(i + 1) == Some(&b'*') => {
                let mut depth = 0;
                while i < b.len() {
                    if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
                        depth += 1;
                        i += 2;
                    } else if b[i] == b'*' && b.get(i + 1) == Some(&b'/') {
                        depth -= 1;
                        i += 2;
                        if depth == 0 {
                            break;
                        }
                    } else {
                        i += 1;
                    }
                }
                continue;
            }
            b'"' => {
                let start = i;
                i += 1;
                while i < b.len() && b[i] != b'"' {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
                i += 1;
                let text = src.get(start + 1..i.saturating_sub(1).max(start + 1)).unwrap_or("").to_owned();
                if followed_by_colon(b, i) {
                    start_key(&mut stack, &mut open, &mut out, key_segment(&text), start);
                }
                continue;
            }
            b'(' | b'[' | b'{' => {
                let parent = stack.last().map(|f| {
                    let mut p = f.prefix.clone();
                    match (&f.key, f.list) {
                        (Some((k, _)), _) => push_seg(&mut p, k),
                        (None, true) => p.push_str(&format!("[{}]", f.index)),
                        _ => {}
                    }
                    p
                });
                stack.push(Frame { prefix: parent.unwrap_or_default(), list: c == b'[', index: 0, key: None });
            }
            b')' | b']' | b'}' => {
                close_key(&mut stack, &mut open, &mut out, i);
                if stack.len() > 1 {
                    stack.pop();
                }
            }
            b',' => {
                close_key(&mut stack, &mut open, &mut out, i);
                if let Some(f) = stack.last_mut() {
                    f.index += 1;
                }
            }
            c if c.is_ascii_alphabetic() || c == b'_' => {
                let start = i;
                while i < b.len() && (b[i].is_ascii_alphanumeric() || b[i] == b'_') {
                    i += 1;
                }
                let in_key_slot = stack.last().is_some_and(|f| f.key.is_none() && !f.list);
                if in_key_slot && followed_by_colon(b, i) {
                    start_key(&mut stack, &mut open, &mut out, src[start..i].to_owned(), start);
                }
                continue;
            }
            _ => {}
        }
        i += 1;
    }
    let end = src.len();
    for k in open {
        out[k].end_offset = end;
    }
    out
}

/// A map key as a segment of a dotted path: quoted when it holds a dot itself
/// (`shader_params."passes/water.wgsl".foam_gain`).
pub fn key_segment(key: &str) -> String {
    if key.contains('.') { format!("\"{key}\"") } else { key.to_owned() }
}

/// The segments of a dotted path, a quoted segment kept whole (with its quotes).
pub fn split_path(path: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let (mut start, mut quoted) = (0, false);
    for (i, c) in path.char_indices() {
        match c {
            '"' => quoted = !quoted,
            '.' if !quoted => {
                out.push(&path[start..i]);
                start = i + 1;
            }
            _ => {}
        }
    }
    out.push(&path[start..]);
    out
}

fn push_seg(p: &mut String, k: &str) {
    if !p.is_empty() {
        p.push('.');
    }
    p.push_str(k);
}

fn followed_by_colon(b: &[u8], mut i: usize) -> bool {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    b.get(i) == Some(&b':') && b.get(i + 1) != Some(&b':')
}

fn start_key(stack: &mut [Frame], open: &mut Vec<usize>, out: &mut Vec<KeySpan>, key: String, at: usize) {
    let Some(f) = stack.last_mut() else { return };
    let mut path = f.prefix.clone();
    push_seg(&mut path, &key);
    f.key = Some((key, at));
    open.push(out.len());
    out.push(KeySpan { path, key_offset: at, end_offset: usize::MAX });
}

/// Byte offset of the key at `path`, if the text has it.
pub fn find_key(src: &str, path: &str) -> Option<usize> {
    key_spans(src).into_iter().find(|k| k.path == path).map(|k| k.key_offset)
}

/// The innermost key whose value contains byte `offset`.
pub fn key_at(src: &str, offset: usize) -> Option<String> {
    key_spans(src)
        .into_iter()
        .filter(|k| k.key_offset <= offset && offset <= k.end_offset)
        .max_by_key(|k| k.key_offset)
        .map(|k| k.path)
}

/// Byte offset of 1-based (line, col).
pub fn offset_of(src: &str, line: usize, col: usize) -> usize {
    let mut off = 0;
    for (n, l) in src.split_inclusive('\n').enumerate() {
        if n + 1 == line {
            return off + l.char_indices().nth(col.saturating_sub(1)).map_or(l.len(), |(i, _)| i);
        }
        off += l.len();
    }
    src.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_nested_keys() {
        let src = "(\n  name: \"a\",\n  passes: (\n    shadows: (cascades: 9, // c\n    ),\n  ),\n  materials: { \"roof\": (roughness_factor: Some(2.0)) },\n  assets: [ (path: \"x\"), (path: \"y\") ],\n)";
        let at = |p| find_key(src, p).map(|o| &src[o..o + 4]);
        assert_eq!(at("passes.shadows.cascades"), Some("casc"));
        assert_eq!(at("materials.roof.roughness_factor"), Some("roug"));
        assert_eq!(at("assets[1].path"), Some("path"));
        let dotted = "(shader_params: {\"passes/water.wgsl\": {\"foam\": 1.0}})";
        assert_eq!(find_key(dotted, "shader_params.\"passes/water.wgsl\".foam").map(|o| &dotted[o..o + 5]), Some("\"foam"));
        assert_eq!(split_path("a.\"b.c\".d"), ["a", "\"b.c\"", "d"]);
        let o = src.find("9,").unwrap_or(0);
        assert_eq!(key_at(src, o).as_deref(), Some("passes.shadows.cascades"));
    }
}
