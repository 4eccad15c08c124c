//! The WGSL files under a shader root, their `#define_import_path` names and `#import`s, and
//! the reverse import graph that tells which entry files an edit affects.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use super::ShaderError;

/// One WGSL file of the library.
#[derive(Clone, Debug)]
pub struct ShaderFile {
    /// Path relative to the library root, with `/` separators (`lib/brdf.wgsl`).
    pub rel: String,
    /// Path as shown in diagnostics (root joined with `rel`).
    pub display: String,
    pub source: String,
    /// `#define_import_path` of an import-only module.
    pub module_name: Option<String>,
    /// Module names this file imports.
    pub imports: Vec<String>,
}

/// All WGSL files under one root directory.
#[derive(Clone, Debug)]
pub struct ShaderLibrary {
    root: PathBuf,
    files: BTreeMap<String, ShaderFile>,
}

impl ShaderLibrary {
    /// Reads every `.wgsl` file under `root` (recursively).
    pub fn load(root: impl AsRef<Path>) -> Result<Self, ShaderError> {
        let root = root.as_ref().to_path_buf();
        let mut lib = ShaderLibrary { root: root.clone(), files: BTreeMap::new() };
        let mut stack = vec![root.clone()];
        while let Some(dir) = stack.pop() {
            let entries = std::fs::read_dir(&dir)
                .map_err(|e| ShaderError::unlocated(dir.display().to_string(), format!("cannot read shader folder: {e}")))?;
            for entry in entries.flatten() {
                let p = entry.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().is_some_and(|e| e == "wgsl") {
                    let rel = p.strip_prefix(&root).unwrap_or(&p).to_string_lossy().replace('\\', "/");
                    lib.reload(&rel)?;
                }
            }
        }
        Ok(lib)
    }

    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Re-reads one file (relative path) from disk; a file that vanished is dropped.
    pub fn reload(&mut self, rel: &str) -> Result<(), ShaderError> {
        let path = self.root.join(rel);
        let display = path.display().to_string();
        if !path.exists() {
            self.files.remove(rel);
            return Ok(());
        }
        let source = std::fs::read_to_string(&path)
            .map_err(|e| ShaderError::unlocated(display.clone(), format!("cannot read shader: {e}")))?;
        self.insert(rel, display, source);
        Ok(())
    }

    /// Adds or replaces a file from memory (tests, editors).
    pub fn insert(&mut self, rel: &str, display: String, source: String) {
        let (module_name, imports, _) = naga_oil::compose::get_preprocessor_data(&source);
        let imports = imports.into_iter().map(|i| i.import).collect();
        self.files.insert(rel.to_owned(), ShaderFile { rel: rel.to_owned(), display, source, module_name, imports });
    }

    pub fn file(&self, rel: &str) -> Option<&ShaderFile> {
        self.files.get(rel)
    }

    pub fn files(&self) -> impl Iterator<Item = &ShaderFile> {
        self.files.values()
    }

    /// Files that are pipelines' entry points (not import-only modules).
    pub fn entry_files(&self) -> impl Iterator<Item = &ShaderFile> {
        self.files.values().filter(|f| f.module_name.is_none())
    }

    /// The file that defines import path `module`.
    pub fn module(&self, module: &str) -> Option<&ShaderFile> {
        self.files.values().find(|f| f.module_name.as_deref() == Some(module))
    }

    /// `file`'s imports, transitively, ordered so that every module comes after the ones it
    /// imports. Errors name the importing file when a module is missing or a cycle exists.
    pub fn import_closure<'a>(&'a self, file: &'a ShaderFile) -> Result<Vec<&'a ShaderFile>, ShaderError> {
        let mut order = Vec::new();
        let mut done = BTreeSet::new();
        let mut visiting = BTreeSet::new();
        self.visit(file, &mut order, &mut done, &mut visiting)?;
        Ok(order)
    }

    fn visit<'a>(
        &'a self,
        file: &'a ShaderFile,
        order: &mut Vec<&'a ShaderFile>,
        done: &mut BTreeSet<String>,
        visiting: &mut BTreeSet<String>,
    ) -> Result<(), ShaderError> {
        for import in &file.imports {
            // `pavilion::brdf::ggx` style item imports name their module as a prefix.
            let Some(dep) = self.resolve_import(import) else {
                let offset = file.source.find(import.as_str()).unwrap_or(0);
                return Err(ShaderError::at_offset(
                    &file.display,
                    &file.source,
                    offset,
                    format!("import '{import}' not found in {}", self.root.display()),
                ));
            };
            let name = dep.rel.clone();
            if done.contains(&name) {
                continue;
            }
            if !visiting.insert(name.clone()) {
                return Err(ShaderError::unlocated(&file.display, format!("import cycle through '{import}'")));
            }
            self.visit(dep, order, done, visiting)?;
            visiting.remove(&name);
            done.insert(name);
            order.push(dep);
        }
        Ok(())
    }

    fn resolve_import(&self, import: &str) -> Option<&ShaderFile> {
        let mut candidate = import;
        loop {
            if let Some(f) = self.module(candidate) {
                return Some(f);
            }
            candidate = &candidate[..candidate.rfind("::")?];
        }
    }

    /// Entry files affected by a change of `rel`: itself if it is an entry, and every entry
    /// whose import closure contains it.
    pub fn dependents(&self, rel: &str) -> Vec<String> {
        self.entry_files()
            .filter(|f| {
                f.rel == rel
                    || self.import_closure(f).map(|c| c.iter().any(|d| d.rel == rel)).unwrap_or(true)
            })
            .map(|f| f.rel.clone())
            .collect()
    }
}
