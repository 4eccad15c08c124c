//! Composition of an entry file with its imports through naga_oil, validated by naga, with
//! errors mapped back to the file (module or entry) and line they come from.

use naga_oil::compose::{
    ComposableModuleDescriptor, Composer, ComposerError, ComposerErrorInner, NagaModuleDescriptor,
};

use super::{ShaderError, ShaderLibrary};

/// naga_oil keeps the module index in the span's high bits; the low bits are the offset.
const SPAN_SHIFT: usize = 21;

/// Composes and validates `entry_rel` (e.g. `passes/gbuffer.wgsl`) into one naga module.
/// A panic inside the compiler on strange input becomes an error on the file, not a crash.
pub fn compose(lib: &ShaderLibrary, entry_rel: &str) -> Result<naga::Module, ShaderError> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| compose_inner(lib, entry_rel))).unwrap_or_else(|panic| {
        let why = panic.downcast_ref::<String>().cloned().or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string())).unwrap_or_default();
        Err(ShaderError::unlocated(lib.root().join(entry_rel).display().to_string(), format!("the shader compiler failed on this file: {why}")))
    })
}

thread_local! {
    /// This thread's composer between compositions, with the modules it was given: making a
    /// composer compiles naga_oil's two dozen regular expressions, and adding a module parses
    /// it, most of what a composition took (a module edit composes every pipeline that
    /// imports it, each importing half a dozen modules).
    static COMPOSER: std::cell::RefCell<Option<Kept>> = const { std::cell::RefCell::new(None) };
}

/// A composer and, by module name, the (display path, source) of each module added to it.
struct Kept {
    composer: Composer,
    added: std::collections::HashMap<String, (String, String)>,
}

impl Kept {
    fn new() -> Kept {
        let mut composer = Composer::default();
        composer.capabilities = naga::valid::Capabilities::all();
        Kept { composer, added: Default::default() }
    }

    fn clear(&mut self) {
        self.composer.module_sets.clear();
        self.composer.module_index.clear();
        self.added.clear();
    }

    /// Makes the composer hold exactly these versions of `modules` (and perhaps others no
    /// import reaches). naga_oil numbers modules by how many it holds and would reuse a number
    /// after a removal (its spans locate errors by that number), so a changed module empties
    /// the composer instead of being replaced in it.
    fn hold(&mut self, modules: &[&super::library::ShaderFile]) -> Result<(), ShaderError> {
        let same = |k: &Kept, m: &super::library::ShaderFile| {
            m.module_name.as_ref().and_then(|n| k.added.get(n)).is_some_and(|(d, s)| *d == m.display && *s == m.source)
        };
        let stale = modules.iter().any(|m| m.module_name.as_ref().is_some_and(|n| self.added.contains_key(n)) && !same(self, m));
        if stale || self.added.keys().any(|n| !self.composer.contains_module(n)) {
            self.clear();
        }
        for module in modules.iter().copied() {
            if same(self, module) {
                continue;
            }
            let added = self.composer.add_composable_module(ComposableModuleDescriptor {
                source: &module.source,
                file_path: &module.display,
                ..Default::default()
            });
            match added {
                Ok(def) => {
                    let name = def.name.clone();
                    self.added.insert(name, (module.display.clone(), module.source.clone()));
                }
                Err(e) => {
                    let error = locate(&self.composer, &e);
                    self.clear();
                    return Err(error);
                }
            }
        }
        Ok(())
    }
}

fn compose_inner(lib: &ShaderLibrary, entry_rel: &str) -> Result<naga::Module, ShaderError> {
    let entry = lib
        .file(entry_rel)
        .ok_or_else(|| ShaderError::unlocated(lib.root().join(entry_rel).display().to_string(), "shader file not found"))?;
    let modules = lib.import_closure(entry)?;
    // naga_oil numbers automatic bindings across a composer's life: a fresh one for those.
    let auto = std::iter::once(&entry.source).chain(modules.iter().map(|m| &m.source)).any(|s| s.contains("binding(auto"));
    let kept = if auto { None } else { COMPOSER.with(|c| c.borrow_mut().take()) };
    let mut kept = kept.unwrap_or_else(Kept::new);
    // A module checked on its own is composed as a top-level shader: with no earlier version
    // of itself beside it.
    if entry.module_name.is_some() {
        kept.clear();
    }
    let made = kept.hold(&modules).and_then(|()| compose_with(&mut kept.composer, entry));
    if entry.module_name.is_some() {
        kept.clear();
    }
    // Put back only after a composition that returned: one that panicked may have left it half-way.
    if !auto {
        COMPOSER.with(|c| *c.borrow_mut() = Some(kept));
    }
    made
}

fn compose_with(composer: &mut Composer, entry: &super::library::ShaderFile) -> Result<naga::Module, ShaderError> {
    if entry.module_name.is_some() {
        // An import-only module checked on its own: naga_oil builds imported items lazily, so
        // compose the module's own text as a top-level shader to parse and validate all of it.
        let made = composer.make_naga_module(NagaModuleDescriptor { source: &entry.source, file_path: &entry.display, ..Default::default() });
        return made.map(|_| naga::Module::default()).map_err(|e| locate(composer, &e));
    }
    let made = composer.make_naga_module(NagaModuleDescriptor {
        source: &entry.source,
        file_path: &entry.display,
        ..Default::default()
    });
    made.map_err(|e| locate(composer, &e))
}

/// Maps a naga_oil error to the file and line it points at.
fn locate(composer: &Composer, err: &ComposerError) -> ShaderError {
    let path = err.source.path(composer).clone();
    let source = err.source.source(composer).into_owned();
    let base = err.source.offset();
    let map = |start: usize| (start & ((1 << SPAN_SHIFT) - 1)).saturating_sub(base);
    let (offset, message) = match &err.inner {
        ComposerErrorInner::WgslParseError(e) => {
            let off = e.labels().next().and_then(|(s, _)| s.to_range()).map(|r| map(r.start));
            let label = e.labels().next().map(|(_, m)| m.to_string()).filter(|m| !m.is_empty());
            let msg = match label {
                Some(l) if l != e.message() => format!("{} ({l})", e.message()),
                _ => e.message().to_owned(),
            };
            (off, msg)
        }
        ComposerErrorInner::ShaderValidationError(v) | ComposerErrorInner::HeaderValidationError(v) => {
            let off = v.spans().last().and_then(|(s, _)| s.to_range()).map(|r| map(r.start));
            let mut msg = v.as_inner().to_string();
            let mut src: Option<&dyn std::error::Error> = std::error::Error::source(v.as_inner());
            while let Some(s) = src {
                msg.push_str(": ");
                msg.push_str(&s.to_string());
                src = s.source();
            }
            (off, msg)
        }
        ComposerErrorInner::ImportNotFound(name, pos) => (Some(*pos), format!("import '{name}' not found")),
        ComposerErrorInner::ImportParseError(m, pos) => (Some(*pos), format!("invalid import: {m}")),
        ComposerErrorInner::NotEnoughEndIfs(pos)
        | ComposerErrorInner::TooManyEndIfs(pos)
        | ComposerErrorInner::ElseWithoutCondition(pos)
        | ComposerErrorInner::UnknownShaderDef { pos, .. }
        | ComposerErrorInner::UnknownShaderDefOperator { pos, .. }
        | ComposerErrorInner::InvalidShaderDefComparisonValue { pos, .. }
        | ComposerErrorInner::DefineInModule(pos)
        | ComposerErrorInner::InvalidShaderDefDefinitionValue { pos, .. } => (Some(*pos), err.inner.to_string()),
        ComposerErrorInner::InvalidIdentifier { at, .. } => {
            (at.to_range().map(|r| map(r.start)), err.inner.to_string())
        }
        other => (None, other.to_string()),
    };
    let mut message = undecorate(&message);
    if let Some(hint) = override_import_hint(composer, &message) {
        message.push_str(&hint);
    }
    match offset {
        Some(o) => ShaderError::at_offset(path, &source, o, message),
        None => ShaderError::unlocated(path, message),
    }
}

/// naga_oil does not carry a module's `override` constants into the files that import it; an
/// unknown `module::name` that is one gets said so, with the way that works.
fn override_import_hint(composer: &Composer, message: &str) -> Option<String> {
    let rest = message.split("no definition in scope for identifier: `").nth(1)?;
    let path = &rest[..rest.find('`')?];
    let (module, name) = path.rsplit_once("::")?;
    let source = &composer.module_sets.get(module)?.sanitized_source;
    let declares = source.lines().any(|l| {
        let t = l.trim_start();
        t.strip_prefix("override").is_some_and(|r| r.trim_start().strip_prefix(name).is_some_and(|a| a.trim_start().starts_with([':', '=', ';'])))
    });
    declares.then(|| format!(" (`{name}` is an `override` of {module}: naga_oil does not import those by name; read it through a function of {module}, or declare the override in this file)"))
}

const DECORATION_PRE: &str = "X_naga_oil_mod_X";

/// Turns naga_oil's mangled names (`nameX_naga_oil_mod_X<base32>X`) back into `module::name`.
pub fn undecorate(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(DECORATION_PRE) {
        let (head, tail) = rest.split_at(i);
        let name_start = head
            .char_indices()
            .rev()
            .take_while(|(_, c)| c.is_ascii_alphanumeric() || *c == '_')
            .last()
            .map_or(head.len(), |(j, _)| j);
        let after = &tail[DECORATION_PRE.len()..];
        let run = after.len() - after.trim_start_matches(|c: char| c.is_ascii_uppercase() || c.is_ascii_digit()).len();
        let Some(end) = after[..run].rfind('X') else {
            out.push_str(&rest[..i + DECORATION_PRE.len()]);
            rest = after;
            continue;
        };
        out.push_str(&head[..name_start]);
        if let Some(module) = base32_decode(&after[..end]) {
            out.push_str(&module);
            out.push_str("::");
        }
        out.push_str(&head[name_start..]);
        rest = &after[end + 1..];
    }
    out.push_str(rest);
    out
}

fn base32_decode(s: &str) -> Option<String> {
    let mut bits: u64 = 0;
    let mut nbits = 0;
    let mut bytes = Vec::new();
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'2'..=b'7' => c - b'2' + 26,
            _ => return None,
        } as u64;
        bits = (bits << 5) | v;
        nbits += 5;
        if nbits >= 8 {
            nbits -= 8;
            bytes.push((bits >> nbits) as u8);
            bits &= (1 << nbits) - 1;
        }
    }
    String::from_utf8(bytes).ok()
}

#[cfg(test)]
mod tests {
    #[test]
    fn undecorates_module_names() {
        // "pavilion::brdf" in RFC 4648 base32 without padding.
        let enc = "OBQXM2LMNFXW4OR2MJZGIZQ";
        let s = format!("call to ggxX_naga_oil_mod_X{enc}X failed");
        assert_eq!(super::undecorate(&s), "call to pavilion::brdf::ggx failed");
    }
}
