//! How each field of a settings struct is edited: every field type says what control it
//! needs (checkbox, combo, slider, list of points, text) and how to read and write its value,
//! so the workbench builds every control from the schema and no setting is left without one.

use serde::de::{self, Deserializer, Visitor};
use serde::{Deserialize, Serialize};

/// The control a field gets in the workbench.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlKind {
    /// A `bool`.
    Checkbox,
    /// An enum: its variants in declaration order.
    Combo(Vec<&'static str>),
    /// Numbers with `components` values (1 scalar, 3 for colours and points); `integer` for
    /// counts. The documented range is the field's [`super::FieldInfo::range`]. `optional`
    /// fields (overrides) can be unset.
    Slider { components: usize, integer: bool, optional: bool },
    /// A list of points in metres (`Vec<[f32; 3]>`).
    Points,
    /// Free text (file paths).
    Text,
}

/// A field's value as a control reads and writes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Bool(bool),
    /// Index into the [`ControlKind::Combo`] variants.
    Choice(usize),
    /// Empty for an unset optional field.
    Numbers(Vec<f64>),
    Points(Vec<[f32; 3]>),
    Text(String),
}

/// Implemented by every type a settings field may have.
pub trait Control {
    fn kind() -> ControlKind;
    fn value(&self) -> Value;
    /// Takes `v` if it is the right kind of value; false (and unchanged) otherwise.
    fn set_value(&mut self, v: &Value) -> bool;
}

impl Control for bool {
    fn kind() -> ControlKind {
        ControlKind::Checkbox
    }
    fn value(&self) -> Value {
        Value::Bool(*self)
    }
    fn set_value(&mut self, v: &Value) -> bool {
        let Value::Bool(b) = v else { return false };
        *self = *b;
        true
    }
}

fn set_numbers(target: &mut dyn super::Numeric, v: &Value) -> bool {
    let Value::Numbers(xs) = v else { return false };
    if xs.is_empty() {
        return false;
    }
    for (i, &x) in xs.iter().enumerate() {
        target.set_component(i, x);
    }
    true
}

impl Control for f32 {
    fn kind() -> ControlKind {
        ControlKind::Slider { components: 1, integer: false, optional: false }
    }
    fn value(&self) -> Value {
        Value::Numbers(vec![*self as f64])
    }
    fn set_value(&mut self, v: &Value) -> bool {
        set_numbers(self, v)
    }
}

impl Control for u32 {
    fn kind() -> ControlKind {
        ControlKind::Slider { components: 1, integer: true, optional: false }
    }
    fn value(&self) -> Value {
        Value::Numbers(vec![*self as f64])
    }
    fn set_value(&mut self, v: &Value) -> bool {
        set_numbers(self, v)
    }
}

impl<const N: usize> Control for [f32; N] {
    fn kind() -> ControlKind {
        ControlKind::Slider { components: N, integer: false, optional: false }
    }
    fn value(&self) -> Value {
        Value::Numbers(self.iter().map(|&x| x as f64).collect())
    }
    fn set_value(&mut self, v: &Value) -> bool {
        matches!(v, Value::Numbers(xs) if xs.len() == N) && set_numbers(self, v)
    }
}

impl<T: Control + super::Numeric + Default + Clone> Control for Option<T> {
    fn kind() -> ControlKind {
        match T::kind() {
            ControlKind::Slider { components, integer, .. } => ControlKind::Slider { components, integer, optional: true },
            k => k,
        }
    }
    fn value(&self) -> Value {
        self.as_ref().map_or(Value::Numbers(Vec::new()), T::value)
    }
    fn set_value(&mut self, v: &Value) -> bool {
        match v {
            Value::Numbers(xs) if xs.is_empty() => {
                *self = None;
                true
            }
            _ => {
                let mut x = self.clone().unwrap_or_default();
                let ok = x.set_value(v);
                if ok {
                    *self = Some(x);
                }
                ok
            }
        }
    }
}

impl Control for Vec<[f32; 3]> {
    fn kind() -> ControlKind {
        ControlKind::Points
    }
    fn value(&self) -> Value {
        Value::Points(self.clone())
    }
    fn set_value(&mut self, v: &Value) -> bool {
        let Value::Points(p) = v else { return false };
        *self = p.clone();
        true
    }
}

/// An HDRI is chosen by its path (empty: none); its other settings are a section of their own
/// (`passes.sky.hdri` in the schema).
impl Control for Option<super::passes::HdriParams> {
    fn kind() -> ControlKind {
        ControlKind::Text
    }
    fn value(&self) -> Value {
        Value::Text(self.as_ref().map(|h| h.path.clone()).unwrap_or_default())
    }
    fn set_value(&mut self, v: &Value) -> bool {
        let Value::Text(t) = v else { return false };
        match (t.trim().is_empty(), self.as_mut()) {
            (true, _) => *self = None,
            (false, Some(h)) => h.path = t.clone(),
            (false, None) => *self = Some(super::passes::HdriParams { path: t.clone(), ..Default::default() }),
        }
        true
    }
}

impl Control for String {
    fn kind() -> ControlKind {
        ControlKind::Text
    }
    fn value(&self) -> Value {
        Value::Text(self.clone())
    }
    fn set_value(&mut self, v: &Value) -> bool {
        let Value::Text(t) = v else { return false };
        *self = t.clone();
        true
    }
}

/// The variant names of a fieldless enum, as serde knows them.
pub fn variants_of<'de, T: Deserialize<'de>>() -> Vec<&'static str> {
    struct Probe(Option<&'static [&'static str]>);
    #[derive(Debug)]
    struct Stop;
    impl std::fmt::Display for Stop {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("variant probe")
        }
    }
    impl std::error::Error for Stop {}
    impl de::Error for Stop {
        fn custom<M: std::fmt::Display>(_: M) -> Self {
            Stop
        }
    }
    impl<'de> Deserializer<'de> for &mut Probe {
        type Error = Stop;
        fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Stop> {
            Err(Stop)
        }
        fn deserialize_enum<V: Visitor<'de>>(self, _: &'static str, variants: &'static [&'static str], _: V) -> Result<V::Value, Stop> {
            self.0 = Some(variants);
            Err(Stop)
        }
        serde::forward_to_deserialize_any! {
            bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option unit
            unit_struct newtype_struct seq tuple tuple_struct map struct identifier ignored_any
        }
    }
    let mut probe = Probe(None);
    let _ = T::deserialize(&mut probe);
    probe.0.map(<[&str]>::to_vec).unwrap_or_default()
}

/// The index of a fieldless enum's value among its variants.
pub fn variant_index<T: Serialize>(value: &T, variants: &[&str]) -> usize {
    let name = ron::to_string(value).unwrap_or_default();
    variants.iter().position(|v| *v == name).unwrap_or(0)
}

/// The value of a fieldless enum's variant `i`.
pub fn variant_value<T: for<'de> Deserialize<'de>>(variants: &[&str], i: usize) -> Option<T> {
    variants.get(i).and_then(|v| ron::from_str(v).ok())
}

/// Makes fieldless enums editable as combo boxes.
#[macro_export]
macro_rules! choice_controls {
    ($($ty:ty),* $(,)?) => {$(
        impl $crate::settings::Control for $ty {
            fn kind() -> $crate::settings::ControlKind {
                $crate::settings::ControlKind::Combo($crate::settings::control::variants_of::<$ty>())
            }
            fn value(&self) -> $crate::settings::Value {
                $crate::settings::Value::Choice($crate::settings::control::variant_index(self, &$crate::settings::control::variants_of::<$ty>()))
            }
            fn set_value(&mut self, v: &$crate::settings::Value) -> bool {
                let $crate::settings::Value::Choice(i) = v else { return false };
                match $crate::settings::control::variant_value::<$ty>(&$crate::settings::control::variants_of::<$ty>(), *i) {
                    Some(x) => {
                        *self = x;
                        true
                    }
                    None => false,
                }
            }
        }
    )*};
}
