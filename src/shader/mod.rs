//! Shaders: the WGSL library on disk, its import graph, composition with naga_oil, located
//! diagnostics, and the layouts the Rust side declares for each pipeline.

pub mod compose;
pub mod embedded;
pub mod diagnostics;
pub mod layout;
pub mod library;
pub mod params;
pub mod probe;
pub mod watcher;

pub use compose::compose;
pub use diagnostics::ShaderError;
pub use layout::{BindingDecl, BindingKind, EntryDecl, PipelineDecl, Stage};
pub use library::ShaderLibrary;
