//! Shader-declared parameters: every WGSL `override` constant of a pipeline's shader (or of a
//! module it imports) is a tunable. naga reflection finds them in the composed module; the
//! doc comment above the declaration (`/// Foam gain. @range(0, 4)`) gives the tooltip and the
//! slider's limits. Values reach the GPU as wgpu's pipeline-overridable constants.

use std::collections::BTreeMap;

use super::{compose::undecorate, ShaderError, ShaderLibrary};

/// The scalar type of an `override`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum ParamType {
    F32,
    I32,
    U32,
    Bool,
}

impl ParamType {
    pub fn name(self) -> &'static str {
        match self {
            ParamType::F32 => "f32",
            ParamType::I32 => "i32",
            ParamType::U32 => "u32",
            ParamType::Bool => "bool",
        }
    }
}

/// One `override` constant as the shader declares it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ShaderParam {
    /// The file that declares it, relative to the shader root (`passes/water.wgsl`).
    pub file: String,
    /// The name as written in that file.
    pub name: String,
    /// The key wgpu's pipeline constants take: its `@id` or its name in the composed module.
    #[serde(skip)]
    pub key: String,
    pub ty: ParamType,
    /// The declared initializer, when it is a literal (an override without one must be set).
    pub default: Option<f64>,
    /// The doc comment above the declaration, without the range annotation.
    pub doc: String,
    /// Inclusive limits from `@range(lo, hi)` in the doc comment.
    pub range: Option<(f64, f64)>,
    /// 1-based line of the declaration (0 when it could not be found in the text).
    pub line: usize,
}

/// The `override` constants of a composed module, each attributed to the file declaring it.
pub fn reflect(module: &naga::Module, lib: &ShaderLibrary, entry_rel: &str) -> Vec<ShaderParam> {
    let mut out = Vec::new();
    for (_, o) in module.overrides.iter() {
        let Some(mangled) = o.name.as_deref() else { continue };
        let ty = match &module.types[o.ty].inner {
            naga::TypeInner::Scalar(s) => match (s.kind, s.width) {
                (naga::ScalarKind::Float, _) => ParamType::F32,
                (naga::ScalarKind::Sint, _) => ParamType::I32,
                (naga::ScalarKind::Uint, _) => ParamType::U32,
                (naga::ScalarKind::Bool, _) => ParamType::Bool,
                _ => continue,
            },
            _ => continue,
        };
        // naga_oil names an imported module's items `name` + its module, decorated.
        let plain = undecorate(mangled);
        let (file, name) = match plain.rsplit_once("::") {
            Some((module_path, name)) => match lib.module(module_path) {
                Some(f) => (f.rel.clone(), name.to_owned()),
                None => continue,
            },
            None => (entry_rel.to_owned(), plain.clone()),
        };
        let default = o.init.and_then(|h| literal(&module.global_expressions, h));
        let (doc, range, line) = lib.file(&file).map(|f| declaration_doc(&f.source, &name)).unwrap_or_default();
        let key = o.id.map_or_else(|| mangled.to_owned(), |id| id.to_string());
        out.push(ShaderParam { file, name, key, ty, default, doc, range, line });
    }
    out
}

fn literal(exprs: &naga::Arena<naga::Expression>, h: naga::Handle<naga::Expression>) -> Option<f64> {
    use naga::{Expression, Literal};
    match &exprs[h] {
        Expression::Literal(l) => Some(match *l {
            Literal::F32(v) => v as f64,
            Literal::F64(v) => v,
            Literal::I32(v) => v as f64,
            Literal::U32(v) => v as f64,
            Literal::I64(v) => v as f64,
            Literal::U64(v) => v as f64,
            Literal::AbstractInt(v) => v as f64,
            Literal::AbstractFloat(v) => v,
            Literal::Bool(b) => b as u8 as f64,
            _ => return None,
        }),
        Expression::Unary { op: naga::UnaryOperator::Negate, expr } => literal(exprs, *expr).map(|v| -v),
        _ => None,
    }
}

/// The doc comment (`///` lines right above), its `@range`, and the line of `override name`.
fn declaration_doc(source: &str, name: &str) -> (String, Option<(f64, f64)>, usize) {
    let lines: Vec<&str> = source.lines().collect();
    let is_decl = |l: &str| {
        let mut t = l.trim_start();
        // `@id(3) override x` keeps its attribute in front.
        while let Some(rest) = t.strip_prefix('@') {
            t = rest.find(')').map_or("", |i| rest[i + 1..].trim_start());
        }
        t.strip_prefix("override").and_then(|r| r.strip_prefix(char::is_whitespace)).is_some_and(|r| {
            let r = r.trim_start();
            r.strip_prefix(name).is_some_and(|after| after.trim_start().starts_with([':', '=', ';']))
        })
    };
    let Some(at) = lines.iter().position(|l| is_decl(l)) else { return (String::new(), None, 0) };
    let mut doc: Vec<&str> = lines[..at].iter().rev().map(|l| l.trim()).take_while(|l| l.starts_with("///")).collect();
    doc.reverse();
    let text = doc.iter().map(|l| l.trim_start_matches('/').trim()).collect::<Vec<_>>().join(" ");
    let (text, range) = take_range(&text);
    (text, range, at + 1)
}

/// Removes `@range(lo, hi)` from a doc comment, returning the limits it gave.
fn take_range(doc: &str) -> (String, Option<(f64, f64)>) {
    let Some(i) = doc.find("@range(") else { return (doc.trim().to_owned(), None) };
    let rest = &doc[i + "@range(".len()..];
    let Some(close) = rest.find(')') else { return (doc.trim().to_owned(), None) };
    let mut parts = rest[..close].split(',').map(|s| s.trim().parse::<f64>());
    let range = match (parts.next(), parts.next(), parts.next()) {
        (Some(Ok(lo)), Some(Ok(hi)), None) if lo.is_finite() && hi.is_finite() && lo <= hi => Some((lo, hi)),
        _ => None,
    };
    let text = format!("{}{}", &doc[..i], &rest[close + 1..]);
    (text.split_whitespace().collect::<Vec<_>>().join(" "), range)
}

/// Every parameter any entry shader of the library reaches, once per (file, name), and the
/// errors of the entries that did not compose.
pub fn library_params(lib: &ShaderLibrary) -> (Vec<ShaderParam>, Vec<ShaderError>) {
    let mut found: BTreeMap<(String, String), ShaderParam> = BTreeMap::new();
    let mut errors = Vec::new();
    for f in lib.entry_files() {
        match super::compose(lib, &f.rel) {
            Ok(m) => {
                for p in reflect(&m, lib, &f.rel) {
                    found.entry((p.file.clone(), p.name.clone())).or_insert(p);
                }
            }
            Err(e) => errors.push(e),
        }
    }
    (found.into_values().collect(), errors)
}

/// A value a preset gives a parameter: a number, or a boolean for `bool` overrides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GivenValue {
    pub value: f64,
    pub is_bool: bool,
}

/// What is wrong with one value a preset sets (`name` None: the file itself).
#[derive(Clone, Debug, PartialEq)]
pub struct ParamProblem {
    pub file: String,
    pub name: Option<String>,
    pub message: String,
}

/// Checks the values a preset sets against the parameters the shaders declare.
pub fn check_values(root: &std::path::Path, known: &[ShaderParam], values: &BTreeMap<String, BTreeMap<String, GivenValue>>) -> Vec<ParamProblem> {
    let mut out = Vec::new();
    for (file, consts) in values {
        let in_file: Vec<&ShaderParam> = known.iter().filter(|p| &p.file == file).collect();
        if in_file.is_empty() {
            let message = match root.join(file).is_file() {
                true => format!("'{file}' declares no `override` constant that a pipeline uses"),
                false => format!("no shader file '{file}' under {} (name it relative to the shader folder, as `passes/water.wgsl`)", root.display()),
            };
            out.push(ParamProblem { file: file.clone(), name: None, message });
            continue;
        }
        for (name, v) in consts {
            let problem = |m: String| ParamProblem { file: file.clone(), name: Some(name.clone()), message: m };
            let Some(p) = in_file.iter().find(|p| &p.name == name) else {
                let names: Vec<&str> = in_file.iter().map(|p| p.name.as_str()).collect();
                out.push(problem(format!("'{file}' has no `override {name}` (it declares: {})", names.join(", "))));
                continue;
            };
            if let Some(m) = type_problem(p, *v) {
                out.push(problem(m));
            } else if let Some((lo, hi)) = p.range.filter(|_| p.ty != ParamType::Bool)
                && (v.value < lo || v.value > hi)
            {
                out.push(problem(format!("value {} is outside the range {lo} to {hi} that '{file}' gives `{name}`", v.value)));
            }
        }
    }
    out
}

fn type_problem(p: &ShaderParam, v: GivenValue) -> Option<String> {
    let ty = p.ty.name();
    match (p.ty, v.is_bool) {
        (ParamType::Bool, false) => Some(format!("`{}` is a bool: give true or false, not {}", p.name, v.value)),
        (ParamType::Bool, true) => None,
        (_, true) => Some(format!("`{}` is an {ty}: give a number, not a boolean", p.name)),
        _ if !v.value.is_finite() => Some(format!("value {} is not finite", v.value)),
        (ParamType::I32, _) if v.value.fract() != 0.0 || v.value.abs() > i32::MAX as f64 => {
            Some(format!("`{}` is an i32: {} is not a whole number in its range", p.name, v.value))
        }
        (ParamType::U32, _) if v.value.fract() != 0.0 || v.value < 0.0 || v.value > u32::MAX as f64 => {
            Some(format!("`{}` is a u32: {} is not a whole number from 0", p.name, v.value))
        }
        _ => None,
    }
}

/// The pipeline constants of one composed pipeline: each of its parameters that `values` sets,
/// under the key wgpu expects. An override with no initializer and no value is an error.
pub fn constants(
    params: &[ShaderParam],
    values: &BTreeMap<String, BTreeMap<String, f64>>,
    lib: &ShaderLibrary,
) -> Result<Vec<(String, f64)>, Vec<ShaderError>> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for p in params {
        match values.get(&p.file).and_then(|m| m.get(&p.name)) {
            Some(&v) => out.push((p.key.clone(), v)),
            None if p.default.is_none() => {
                let display = lib.file(&p.file).map_or_else(|| p.file.clone(), |f| f.display.clone());
                let source = lib.file(&p.file).map(|f| f.source.as_str()).unwrap_or("");
                let offset = source.lines().take(p.line.saturating_sub(1)).map(|l| l.len() + 1).sum::<usize>();
                errors.push(ShaderError::at_offset(
                    display,
                    source,
                    offset,
                    format!("`override {}` has no initializer: give it one, or set it under the preset's shader_params", p.name),
                ));
            }
            None => {}
        }
    }
    if errors.is_empty() { Ok(out) } else { Err(errors) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_doc_and_range() {
        let src = "// not doc\n/// Foam gain:\n/// how white. @range(0, 4)\n@id(2) override foam_gain: f32 = 2.3;\noverride foam: f32;\n";
        let (doc, range, line) = declaration_doc(src, "foam_gain");
        assert_eq!((doc.as_str(), range, line), ("Foam gain: how white.", Some((0.0, 4.0)), 4));
        assert_eq!(declaration_doc(src, "foam").2, 5);
        assert_eq!(declaration_doc(src, "fo").2, 0);
        assert_eq!(take_range("x @range(4, 0) y").1, None);
    }
}
