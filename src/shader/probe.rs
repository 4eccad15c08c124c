//! The expression probe: any named `let` or `var` of a pipeline shader, over the whole screen.
//! Done on naga's IR of the composed module: the value is stored into a private variable where
//! it is evaluated (after the statement that evaluates a `let`, after every store to a `var`),
//! and the entry point writes that variable in place of its colour (a fragment shader's
//! location 0; a compute shader's texture stores). Scalars show in r, g and b; vectors keep
//! their components; alpha is 1 unless the value has four.

use naga::{
    Block, Expression, Function, Handle, Literal, Module, ScalarKind, Span, Statement, Type, TypeInner, VectorSize,
};

use super::compose::undecorate;
use super::ShaderLibrary;

/// What to probe: a pipeline shader and a name in it (or the line that declares one).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct ProbeSpec {
    /// Relative to the shader folder (`passes/lighting.wgsl`).
    pub shader: String,
    pub target: ProbeTarget,
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum ProbeTarget {
    /// A `let` or `var` name, optionally in one function (`fs_main/n_dot_l`).
    Name { function: Option<String>, name: String },
    /// The `let` or `var` declared on this 1-based line of the shader file.
    Line(usize),
}

impl std::fmt::Display for ProbeSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.target {
            ProbeTarget::Name { function: Some(func), name } => write!(f, "{}:{func}/{name}", self.shader),
            ProbeTarget::Name { function: None, name } => write!(f, "{}:{name}", self.shader),
            ProbeTarget::Line(l) => write!(f, "{}:{l}", self.shader),
        }
    }
}

impl std::str::FromStr for ProbeSpec {
    type Err = String;
    /// `SHADER:NAME`, `SHADER:FUNCTION/NAME` or `SHADER:LINE`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (shader, what) = s.rsplit_once(':').ok_or_else(|| format!("a probe is SHADER:NAME or SHADER:LINE (as passes/lighting.wgsl:n_dot_l), not '{s}'"))?;
        if shader.is_empty() || what.is_empty() {
            return Err(format!("a probe is SHADER:NAME or SHADER:LINE (as passes/lighting.wgsl:n_dot_l), not '{s}'"));
        }
        let target = match what.parse::<usize>() {
            Ok(0) => return Err("probe lines count from 1".into()),
            Ok(line) => ProbeTarget::Line(line),
            Err(_) => match what.split_once('/') {
                Some((func, name)) => ProbeTarget::Name { function: Some(func.to_owned()), name: name.to_owned() },
                None => ProbeTarget::Name { function: None, name: what.to_owned() },
            },
        };
        Ok(ProbeSpec { shader: shader.to_owned(), target })
    }
}

/// One function the entry point runs and the names a probe can show in it.
#[derive(Clone, Debug, PartialEq)]
pub struct FunctionOutline {
    /// As written (`fs_main`, `pavilion::brdf::ggx`).
    pub function: String,
    /// `let` and `var` names, in order, each once.
    pub names: Vec<String>,
}

/// Where a function is: the entry point's own, or one it calls.
#[derive(Clone, Copy, Debug, PartialEq)]
enum FnRef {
    Entry(usize),
    Func(Handle<Function>),
}

fn function(module: &Module, f: FnRef) -> &Function {
    match f {
        FnRef::Entry(i) => &module.entry_points[i].function,
        FnRef::Func(h) => &module.functions[h],
    }
}

fn function_mut(module: &mut Module, f: FnRef) -> &mut Function {
    match f {
        FnRef::Entry(i) => &mut module.entry_points[i].function,
        FnRef::Func(h) => &mut module.functions[h],
    }
}

fn function_name(module: &Module, f: FnRef) -> String {
    match f {
        FnRef::Entry(i) => module.entry_points[i].name.clone(),
        FnRef::Func(h) => module.functions[h].name.as_deref().map(undecorate).unwrap_or_else(|| format!("function {}", h.index())),
    }
}

/// The entry point a probe writes through: `named` (a pipeline's own, where a shader has
/// several: the sky's Reference, the lighting's variance filters), else the fragment shader,
/// else the compute shader.
fn probed_entry(module: &Module, named: Option<&str>) -> Result<usize, String> {
    let drawn = |e: &naga::EntryPoint| matches!(e.stage, naga::ShaderStage::Fragment | naga::ShaderStage::Compute);
    if let Some(i) = named.and_then(|n| module.entry_points.iter().position(|e| e.name == n && drawn(e))) {
        return Ok(i);
    }
    let find = |stage| module.entry_points.iter().position(|e| e.stage == stage);
    find(naga::ShaderStage::Fragment).or_else(|| find(naga::ShaderStage::Compute)).ok_or_else(|| "the shader has no fragment or compute entry point to write a probe through".into())
}

/// The entry point and every function it calls, the entry first.
fn reachable(module: &Module, entry: usize) -> Vec<FnRef> {
    fn calls(block: &Block, out: &mut Vec<Handle<Function>>) {
        for s in block.iter() {
            match s {
                Statement::Call { function, .. } => out.push(*function),
                Statement::Block(b) => calls(b, out),
                Statement::If { accept, reject, .. } => {
                    calls(accept, out);
                    calls(reject, out);
                }
                Statement::Switch { cases, .. } => cases.iter().for_each(|c| calls(&c.body, out)),
                Statement::Loop { body, continuing, .. } => {
                    calls(body, out);
                    calls(continuing, out);
                }
                _ => {}
            }
        }
    }
    let mut out = vec![FnRef::Entry(entry)];
    let mut i = 0;
    while i < out.len() {
        let mut found = Vec::new();
        calls(&function(module, out[i]).body, &mut found);
        for h in found {
            if !out.contains(&FnRef::Func(h)) {
                out.push(FnRef::Func(h));
            }
        }
        i += 1;
    }
    out
}

fn names_in(f: &Function) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for n in f.local_variables.iter().filter_map(|(_, v)| v.name.clone()).chain(f.named_expressions.values().cloned()) {
        if !names.contains(&n) {
            names.push(n);
        }
    }
    names
}

/// The functions the probed entry point runs and their names, for the workbench's outline.
pub fn outline(module: &Module) -> Result<Vec<FunctionOutline>, String> {
    let entry = probed_entry(module, None)?;
    Ok(reachable(module, entry)
        .into_iter()
        .map(|f| FunctionOutline { function: function_name(module, f), names: names_in(function(module, f)) })
        .filter(|o| !o.names.is_empty())
        .collect())
}

/// The `let`/`var` name declared on `line` of `source`, and the function around it.
fn name_on_line(source: &str, line: usize) -> Result<(Option<String>, String), String> {
    let lines: Vec<&str> = source.lines().collect();
    let text = lines.get(line - 1).ok_or_else(|| format!("the file has {} lines, not {line}", lines.len()))?;
    let ident = |s: &str| s.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect::<String>();
    let name = ["let ", "var "]
        .iter()
        .filter_map(|kw| text.find(kw).map(|i| ident(text[i + kw.len()..].trim_start())))
        .find(|n| !n.is_empty())
        .ok_or_else(|| format!("line {line} declares no `let` or `var`: {}", text.trim()))?;
    let function = lines[..line].iter().rev().find_map(|l| l.trim_start().strip_prefix("fn ").map(|r| ident(r.trim_start())));
    Ok((function, name))
}

/// Rewrites `module` so that its entry point `entry` (by default its fragment, else compute,
/// entry point) outputs the probed value.
pub fn apply(module: &mut Module, lib: &ShaderLibrary, spec: &ProbeSpec, entry: Option<&str>) -> Result<(), String> {
    let (function_filter, name) = match &spec.target {
        ProbeTarget::Name { function, name } => (function.clone(), name.clone()),
        ProbeTarget::Line(line) => {
            let file = lib.file(&spec.shader).ok_or_else(|| format!("no shader file '{}'", spec.shader))?;
            name_on_line(&file.source, *line)?
        }
    };
    let entry = probed_entry(module, entry)?;
    let runs = reachable(module, entry);
    let matches_fn = |f: FnRef| {
        function_filter.as_ref().is_none_or(|want| {
            let n = function_name(module, f);
            n == *want || n.rsplit("::").next() == Some(want.as_str())
        })
    };
    let mut holders: Vec<FnRef> = runs.iter().copied().filter(|&f| matches_fn(f) && names_in(function(module, f)).contains(&name)).collect();
    // The shader file's own functions come before those of the modules it imports.
    let own: Vec<FnRef> = holders.iter().copied().filter(|&f| !function_name(module, f).contains("::")).collect();
    if own.len() == 1 {
        holders = own;
    }
    let target = match holders.as_slice() {
        [one] => *one,
        [] => {
            if let Some(want) = &function_filter
                && !runs.iter().any(|&f| matches_fn(f))
            {
                let names: Vec<String> = runs.iter().map(|&f| function_name(module, f)).collect();
                return Err(format!("no function `{want}` among those `{}` runs ({})", module.entry_points[entry].name, names.join(", ")));
            }
            let anywhere = module.functions.iter().any(|(_, f)| names_in(f).contains(&name))
                || module.entry_points.iter().any(|e| names_in(&e.function).contains(&name));
            let entry_name = &module.entry_points[entry].name;
            return Err(match (anywhere, &function_filter) {
                (true, _) => format!("`{name}` is in {}, but not in a function that `{entry_name}` runs", spec.shader),
                (false, Some(func)) => format!("no `let` or `var` named `{name}` in `{func}` of {}", spec.shader),
                (false, None) => format!("no `let` or `var` named `{name}` in {} or what it imports", spec.shader),
            });
        }
        many => {
            let names: Vec<String> = many.iter().map(|&f| function_name(module, f)).collect();
            return Err(format!("`{name}` is in several functions ({}): name one, as {}:{}/{name}", names.join(", "), spec.shader, names[0]));
        }
    };

    let info = naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(module)
        .map_err(|e| format!("the shader did not validate before probing: {}", e.into_inner()))?;
    let vec4 = module.types.insert(Type { name: None, inner: TypeInner::Vector { size: VectorSize::Quad, scalar: naga::Scalar::F32 } }, Span::UNDEFINED);
    let zero = module.global_expressions.append(Expression::ZeroValue(vec4), Span::UNDEFINED);
    let probe = module.global_variables.append(
        naga::GlobalVariable { name: Some("pavilion_probe".into()), space: naga::AddressSpace::Private, binding: None, ty: vec4, init: Some(zero), memory_decorations: Default::default() },
        Span::UNDEFINED,
    );
    let types = module.types.clone();
    let f_info = match target {
        FnRef::Entry(i) => info.get_entry_point(i),
        FnRef::Func(h) => &info[h],
    };
    let local = function(module, target).local_variables.iter().find(|(_, v)| v.name.as_deref() == Some(name.as_str())).map(|(h, v)| (h, v.ty, v.init.is_some()));
    let func = function_mut(module, target);
    let body = std::mem::take(&mut func.body);
    let mut failed = None;
    let mut start: Vec<Statement> = Vec::new();
    match local {
        Some((lv, ty, has_init)) => {
            // After every store to the variable (through any part of it, or a call given a
            // pointer to it) and at the start when it has an initializer.
            let inner = types[ty].inner.clone();
            check_probeable(&name, &inner)?;
            let copy = |func: &mut Function| -> Result<Vec<Statement>, String> {
                let ptr = func.expressions.append(Expression::LocalVariable(lv), Span::UNDEFINED);
                let load = func.expressions.append(Expression::Load { pointer: ptr }, Span::UNDEFINED);
                let mut out = vec![Statement::Emit(naga::Range::new_from_bounds(load, load))];
                out.extend(store_statements(func, load, &inner, probe, vec4)?);
                Ok(out)
            };
            if has_init {
                start = copy(func)?;
            }
            func.body = rewrite(body, &mut |s| {
                let writes = match &s {
                    Statement::Store { pointer, .. } => roots_at(&func.expressions, *pointer, lv),
                    Statement::Call { arguments, .. } => arguments.iter().any(|a| roots_at(&func.expressions, *a, lv)),
                    _ => false,
                };
                let mut out = vec![s];
                if writes {
                    match copy(func) {
                        Ok(more) => out.extend(more),
                        Err(e) => failed = Some(e),
                    }
                }
                out
            });
        }
        None => {
            let handles: Vec<Handle<Expression>> = func.named_expressions.iter().filter(|(_, n)| **n == name).map(|(h, _)| *h).collect();
            let first = *handles.first().ok_or_else(|| format!("no `{name}`"))?;
            check_probeable(&name, f_info[first].ty.inner_with(&types))?;
            let mut placed = vec![false; handles.len()];
            func.body = rewrite(body, &mut |s| {
                let evaluates = |h: Handle<Expression>| match &s {
                    Statement::Emit(range) => range.clone().any(|e| e == h),
                    Statement::Call { result: Some(r), .. } => *r == h,
                    _ => false,
                };
                let hits: Vec<usize> = (0..handles.len()).filter(|&i| evaluates(handles[i])).collect();
                let mut out = vec![s];
                for i in hits {
                    placed[i] = true;
                    match store_statements(func, handles[i], f_info[handles[i]].ty.inner_with(&types), probe, vec4) {
                        Ok(more) => out.extend(more),
                        Err(e) => failed = Some(e),
                    }
                }
                out
            });
            // A name bound to what no statement evaluates (a constant, an argument) is known
            // from the start.
            for (i, &h) in handles.iter().enumerate() {
                if !placed[i] {
                    start.extend(store_statements(func, h, f_info[h].ty.inner_with(&types), probe, vec4)?);
                }
            }
        }
    }
    if let Some(e) = failed {
        return Err(e);
    }
    if !start.is_empty() {
        let mut b = Block::new();
        for st in start {
            b.push(st, Span::UNDEFINED);
        }
        b.append(&mut func.body);
        func.body = b;
    }
    write_through_entry(module, entry, &runs, probe, vec4)
}

/// Whether pointer expression `e` points into local variable `lv`.
fn roots_at(exprs: &naga::Arena<Expression>, mut e: Handle<Expression>, lv: Handle<naga::LocalVariable>) -> bool {
    loop {
        match exprs[e] {
            Expression::LocalVariable(h) => return h == lv,
            Expression::Access { base, .. } | Expression::AccessIndex { base, .. } => e = base,
            _ => return false,
        }
    }
}

/// Rebuilds a block statement by statement (nested blocks first); `f` gives what replaces each.
fn rewrite(body: Block, f: &mut dyn FnMut(Statement) -> Vec<Statement>) -> Block {
    let mut out = Block::with_capacity(body.len());
    for (s, span) in body.span_into_iter() {
        let s = match s {
            Statement::Block(b) => Statement::Block(rewrite(b, f)),
            Statement::If { condition, accept, reject } => Statement::If { condition, accept: rewrite(accept, f), reject: rewrite(reject, f) },
            Statement::Switch { selector, cases } => Statement::Switch {
                selector,
                cases: cases.into_iter().map(|c| naga::SwitchCase { body: rewrite(c.body, f), ..c }).collect(),
            },
            Statement::Loop { body, continuing, break_if } => Statement::Loop { body: rewrite(body, f), continuing: rewrite(continuing, f), break_if },
            other => other,
        };
        for r in f(s) {
            out.push(r, span);
        }
    }
    out
}

/// Whether a value of this type can be shown.
fn check_probeable(name: &str, inner: &TypeInner) -> Result<(), String> {
    match inner {
        TypeInner::Scalar(_) | TypeInner::Vector { .. } => Ok(()),
        TypeInner::Matrix { .. } => Err(format!("`{name}` is a matrix: probe one of its columns (a `let` of it)")),
        TypeInner::Struct { .. } => Err(format!("`{name}` is a struct: probe one of its members (a `let` of it)")),
        _ => Err(format!("`{name}` is not a scalar, vector or boolean: probes show those")),
    }
}

/// Statements that convert `value` to vec4<f32> and store it in the probe variable.
fn store_statements(
    func: &mut Function,
    value: Handle<Expression>,
    inner: &TypeInner,
    probe: Handle<naga::GlobalVariable>,
    vec4: Handle<Type>,
) -> Result<Vec<Statement>, String> {
    let (size, scalar) = match *inner {
        TypeInner::Scalar(s) => (None, s),
        TypeInner::Vector { size, scalar } => (Some(size), scalar),
        _ => return Err("probes show scalars, vectors and booleans".into()),
    };
    // Pre-emitted expressions (pointers to globals, literals) first, then one emitted range.
    let ptr = func.expressions.append(Expression::GlobalVariable(probe), Span::UNDEFINED);
    let one = func.expressions.append(Expression::Literal(Literal::F32(1.0)), Span::UNDEFINED);
    let zero = func.expressions.append(Expression::Literal(Literal::F32(0.0)), Span::UNDEFINED);
    let mut emitted: Vec<Handle<Expression>> = Vec::new();
    let mut push = |func: &mut Function, e: Expression| {
        let h = func.expressions.append(e, Span::UNDEFINED);
        emitted.push(h);
        h
    };
    let float = if scalar.kind == ScalarKind::Float && scalar.width == 4 {
        value
    } else {
        push(func, Expression::As { expr: value, kind: ScalarKind::Float, convert: Some(4) })
    };
    let out = match size {
        None => push(func, Expression::Compose { ty: vec4, components: vec![float, float, float, one] }),
        Some(VectorSize::Bi) => push(func, Expression::Compose { ty: vec4, components: vec![float, zero, one] }),
        Some(VectorSize::Tri) => push(func, Expression::Compose { ty: vec4, components: vec![float, one] }),
        Some(VectorSize::Quad) => float,
    };
    let mut stmts = Vec::new();
    if let (Some(&first), Some(&last)) = (emitted.first(), emitted.last()) {
        stmts.push(Statement::Emit(naga::Range::new_from_bounds(first, last)));
    }
    stmts.push(Statement::Store { pointer: ptr, value: out });
    Ok(stmts)
}

fn is_vec4_f32(inner: &TypeInner) -> bool {
    matches!(inner, TypeInner::Vector { size: VectorSize::Quad, scalar } if *scalar == naga::Scalar::F32)
}

/// The entry point writes the probe variable where it wrote its colour: a fragment shader's
/// location 0, a compute shader's texture stores (in any function it runs).
fn write_through_entry(module: &mut Module, entry: usize, runs: &[FnRef], probe: Handle<naga::GlobalVariable>, vec4: Handle<Type>) -> Result<(), String> {
    let load_probe = |func: &mut Function| {
        let ptr = func.expressions.append(Expression::GlobalVariable(probe), Span::UNDEFINED);
        let load = func.expressions.append(Expression::Load { pointer: ptr }, Span::UNDEFINED);
        (load, Statement::Emit(naga::Range::new_from_bounds(load, load)))
    };
    let types = module.types.clone();
    if module.entry_points[entry].stage == naga::ShaderStage::Fragment {
        let result = module.entry_points[entry].function.result.clone().ok_or("the fragment shader writes no colour")?;
        let at_zero = |b: &Option<naga::Binding>| matches!(b, Some(naga::Binding::Location { location: 0, .. }));
        let members = match &types[result.ty].inner {
            _ if at_zero(&result.binding) => {
                if !is_vec4_f32(&types[result.ty].inner) {
                    return Err("the fragment shader's colour is not a vec4<f32>".into());
                }
                None
            }
            TypeInner::Struct { members, .. } => {
                let i = members.iter().position(|m| at_zero(&m.binding)).ok_or("the fragment shader writes no colour at location 0")?;
                if !is_vec4_f32(&types[members[i].ty].inner) {
                    return Err("the fragment shader's colour at location 0 is not a vec4<f32>".into());
                }
                Some((members.len(), i))
            }
            _ => return Err("the fragment shader writes no colour at location 0".into()),
        };
        let func = &mut module.entry_points[entry].function;
        let body = std::mem::take(&mut func.body);
        func.body = rewrite(body, &mut |s| match s {
            Statement::Return { value: Some(v) } => {
                let (load, emit) = load_probe(func);
                match members {
                    None => vec![emit, Statement::Return { value: Some(load) }],
                    Some((count, at)) => {
                        let first = func.expressions.len();
                        let mut parts = Vec::new();
                        for m in 0..count {
                            parts.push(if m == at { load } else { func.expressions.append(Expression::AccessIndex { base: v, index: m as u32 }, Span::UNDEFINED) });
                        }
                        let compose = func.expressions.append(Expression::Compose { ty: result.ty, components: parts }, Span::UNDEFINED);
                        let first = func.expressions.iter().nth(first).map_or(compose, |(h, _)| h);
                        vec![emit, Statement::Emit(naga::Range::new_from_bounds(first, compose)), Statement::Return { value: Some(compose) }]
                    }
                }
            }
            other => vec![other],
        });
        return Ok(());
    }
    let mut stores = 0;
    for &f in runs {
        let func = function_mut(module, f);
        let body = std::mem::take(&mut func.body);
        func.body = rewrite(body, &mut |s| match s {
            Statement::ImageStore { image, coordinate, array_index, value: _ } => {
                stores += 1;
                let (load, emit) = load_probe(func);
                vec![emit, Statement::ImageStore { image, coordinate, array_index, value: load }]
            }
            other => vec![other],
        });
    }
    if stores == 0 {
        return Err("the compute shader stores to no texture to show the probe in".into());
    }
    let _ = vec4;
    // A texture of another format than vec4<f32> values is refused by validation below.
    Ok(())
}

/// Composes `spec.shader`, probes it and validates the result.
pub fn probed_module(lib: &ShaderLibrary, spec: &ProbeSpec) -> Result<Module, String> {
    let mut module = super::compose(lib, &spec.shader).map_err(|e| e.to_string())?;
    apply(&mut module, lib, spec, None)?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all())
        .validate(&module)
        .map_err(|e| format!("the probed shader did not validate (a bug of the probe): {}", e.into_inner()))?;
    Ok(module)
}
