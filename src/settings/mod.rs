//! The settings: every pass's tunables (`passes/`), the preset schema (`preset`), and the
//! machinery that declares them. A leaf module: it uses only `util`, so both `scene/` and
//! `render/` import it and neither imports the other's settings.
//!
//! One macro declares a settings struct, its defaults, the documented range of each numeric
//! field and the doc text the workbench shows, so the schema, the range checks and the
//! extremes tests cannot drift apart.

pub mod control;
pub mod passes;
pub mod preset;
pub mod ron_locate;
pub mod ron_patch;

use serde::{Deserialize, Serialize};

pub use control::{Control, ControlKind, Value};

/// The quality level of an expensive pass. `Reference` is the slow ground truth that lower
/// levels are measured against.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Quality {
    Low,
    Medium,
    #[default]
    High,
    Reference,
}

impl Quality {
    pub const ALL: [Quality; 4] = [Quality::Low, Quality::Medium, Quality::High, Quality::Reference];
}

/// A numeric range violation found after parsing, with the dotted field path.
#[derive(Clone, Debug, PartialEq)]
pub struct RangeError {
    pub path: String,
    pub message: String,
}

/// A field of a settings struct, as the schema lists it.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldInfo {
    pub name: &'static str,
    /// The doc comment: meaning, unit, default, range, advice.
    pub doc: &'static str,
    /// Documented inclusive range of numeric fields.
    pub range: Option<(f64, f64)>,
    /// The control that edits it.
    pub kind: ControlKind,
}

/// Implemented by every struct made with [`settings!`].
pub trait Settings {
    fn fields() -> Vec<FieldInfo>
    where
        Self: Sized;
    /// Appends every numeric field outside its documented range (or not finite).
    fn check_ranges(&self, path: &str, out: &mut Vec<RangeError>);
    /// Sets every component of numeric field `name` to `value`; false if there is no such field.
    fn set_number(&mut self, name: &str, value: f64) -> bool;
    /// The components of numeric field `name` (one for scalars, three for colours and points).
    fn get_numbers(&self, name: &str) -> Option<Vec<f64>>;
    /// Sets component `i` of numeric field `name`; false if there is no such field.
    fn set_component(&mut self, name: &str, i: usize, value: f64) -> bool;
    /// The value of any field `name`, as its control shows it.
    fn value(&self, name: &str) -> Option<Value>;
    /// Sets field `name` from its control; false if there is no such field or `v` is the wrong kind.
    fn set_value(&mut self, name: &str, v: &Value) -> bool;
}

/// Numbers inside a field, for range checks and for the extremes suite.
pub trait Numeric {
    fn components(&self) -> Vec<f64>;
    fn set_all(&mut self, v: f64);
    fn set_component(&mut self, i: usize, v: f64) {
        if i == 0 {
            self.set_all(v);
        }
    }
}

impl Numeric for f32 {
    fn components(&self) -> Vec<f64> {
        vec![*self as f64]
    }
    fn set_all(&mut self, v: f64) {
        *self = v as f32;
    }
}

impl Numeric for u32 {
    fn components(&self) -> Vec<f64> {
        vec![*self as f64]
    }
    fn set_all(&mut self, v: f64) {
        *self = v.round().clamp(0.0, u32::MAX as f64) as u32;
    }
}

impl<const N: usize> Numeric for [f32; N] {
    fn components(&self) -> Vec<f64> {
        self.iter().map(|&x| x as f64).collect()
    }
    fn set_all(&mut self, v: f64) {
        self.iter_mut().for_each(|x| *x = v as f32);
    }
    fn set_component(&mut self, i: usize, v: f64) {
        if let Some(x) = self.get_mut(i) {
            *x = v as f32;
        }
    }
}

impl<T: Numeric + Default> Numeric for Option<T> {
    fn components(&self) -> Vec<f64> {
        self.as_ref().map(Numeric::components).unwrap_or_default()
    }
    fn set_all(&mut self, v: f64) {
        let mut x = T::default();
        x.set_all(v);
        *self = Some(x);
    }
    fn set_component(&mut self, i: usize, v: f64) {
        let x = self.get_or_insert_with(T::default);
        x.set_component(i, v);
    }
}

pub fn check_numeric(value: &dyn Numeric, lo: f64, hi: f64, path: String, out: &mut Vec<RangeError>) {
    for c in value.components() {
        if !c.is_finite() {
            out.push(RangeError { path: path.clone(), message: format!("value {c} is not finite") });
            return;
        }
        if c < lo || c > hi {
            out.push(RangeError { path: path.clone(), message: format!("value {c} is outside the documented range {lo} to {hi}") });
            return;
        }
    }
}

/// Declares a settings struct. Numeric fields carry their documented range after `=>`.
#[macro_export]
macro_rules! settings {
    (
        $(#[doc = $sdoc:expr])*
        pub struct $name:ident {
            $(
                $(#[doc = $doc:expr])*
                $field:ident : $ty:ty = $default:expr $(=> $lo:literal ..= $hi:literal)?
            ),* $(,)?
        }
    ) => {
        $(#[doc = $sdoc])*
        #[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(default, deny_unknown_fields)]
        pub struct $name {
            $( $(#[doc = $doc])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                Self { $( $field: $default, )* }
            }
        }

        impl $crate::settings::Settings for $name {
            fn fields() -> Vec<$crate::settings::FieldInfo> {
                vec![ $( $crate::settings::FieldInfo {
                    name: stringify!($field),
                    doc: concat!($($doc, "\n",)* ""),
                    range: $crate::settings!(@range $($lo, $hi)?),
                    kind: <$ty as $crate::settings::Control>::kind(),
                }, )* ]
            }

            #[allow(unused_variables)]
            fn check_ranges(&self, path: &str, out: &mut Vec<$crate::settings::RangeError>) {
                $( $crate::settings!(@check self, $field, path, out $(, $lo, $hi)?); )*
            }

            #[allow(unused_variables)]
            fn set_number(&mut self, name: &str, value: f64) -> bool {
                $( $crate::settings!(@set self, $field, name, value $(, $lo, $hi)?); )*
                false
            }

            #[allow(unused_variables)]
            fn get_numbers(&self, name: &str) -> Option<Vec<f64>> {
                $( $crate::settings!(@get self, $field, name $(, $lo, $hi)?); )*
                None
            }

            fn value(&self, name: &str) -> Option<$crate::settings::Value> {
                $( if name == stringify!($field) {
                    return Some($crate::settings::Control::value(&self.$field));
                } )*
                None
            }

            fn set_value(&mut self, name: &str, v: &$crate::settings::Value) -> bool {
                $( if name == stringify!($field) {
                    return $crate::settings::Control::set_value(&mut self.$field, v);
                } )*
                false
            }

            #[allow(unused_variables)]
            fn set_component(&mut self, name: &str, i: usize, value: f64) -> bool {
                $( $crate::settings!(@setc self, $field, name, i, value $(, $lo, $hi)?); )*
                false
            }
        }
    };
    (@range) => { None };
    (@range $lo:literal, $hi:literal) => { Some(($lo as f64, $hi as f64)) };
    (@check $s:ident, $field:ident, $path:ident, $out:ident) => {};
    (@check $s:ident, $field:ident, $path:ident, $out:ident, $lo:literal, $hi:literal) => {
        $crate::settings::check_numeric(
            &$s.$field, $lo as f64, $hi as f64, format!("{}.{}", $path, stringify!($field)), $out,
        );
    };
    (@get $s:ident, $field:ident, $name:ident) => {};
    (@get $s:ident, $field:ident, $name:ident, $lo:literal, $hi:literal) => {
        if $name == stringify!($field) {
            return Some($crate::settings::Numeric::components(&$s.$field));
        }
    };
    (@setc $s:ident, $field:ident, $name:ident, $i:ident, $value:ident) => {};
    (@setc $s:ident, $field:ident, $name:ident, $i:ident, $value:ident, $lo:literal, $hi:literal) => {
        if $name == stringify!($field) {
            $crate::settings::Numeric::set_component(&mut $s.$field, $i, $value);
            return true;
        }
    };
    (@set $s:ident, $field:ident, $name:ident, $value:ident) => {};
    (@set $s:ident, $field:ident, $name:ident, $value:ident, $lo:literal, $hi:literal) => {
        if $name == stringify!($field) {
            $crate::settings::Numeric::set_all(&mut $s.$field, $value);
            return true;
        }
    };
}

crate::choice_controls!(Quality, preset::ExposureMode, passes::BloomMethod, passes::SpectrumKind, passes::AerosolModel, passes::HdriLight, passes::ShadowFilter, passes::ToneMapper);
