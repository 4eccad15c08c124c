//! Uniform structs as Rust uploads them: `#[repr(C)]` Pod structs declared with [`crate::uniform`],
//! each with a [`UniformLayout`] that `pavilion check` compares with the WGSL struct it is
//! bound to, member by member.

/// The layout of a uniform struct as Rust uploads it: what `check` compares, member by member,
/// with the WGSL struct the binding has (naga reflection of the composed module).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UniformLayout {
    /// The Rust type.
    pub name: &'static str,
    /// Bytes.
    pub size: u32,
    /// (name, offset, size) of each member, in declaration order.
    pub members: &'static [(&'static str, u32, u32)],
}

impl UniformLayout {
    /// "Name: N B [member @offset (size B), ...]" for error messages.
    pub fn describe(name: &str, size: u32, members: &[(String, u32, u32)]) -> String {
        let m: Vec<String> = members.iter().map(|(n, o, s)| format!("{n} @{o} ({s} B)")).collect();
        format!("{name}: {size} B [{}]", m.join(", "))
    }

    /// The size of a member, for [`crate::uniform`] (a `fn` pointer carries the field's type).
    pub const fn field_size<T, F>(_: fn(&T) -> &F) -> u32 {
        std::mem::size_of::<F>() as u32
    }
}

/// Declares a uniform struct: `#[repr(C)]`, `Pod`, with `LAYOUT` describing it for `check`.
/// Members mirror the WGSL struct's, by name and in order (`vec4<f32>` is `[f32; 4]`).
#[macro_export]
macro_rules! uniform {
    (
        $(#[$m:meta])*
        pub struct $name:ident {
            $( $(#[$fm:meta])* pub $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$m])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name {
            $( $(#[$fm])* pub $field: $ty, )*
        }

        impl $name {
            /// The layout `pavilion check` compares with the WGSL struct.
            pub const LAYOUT: $crate::util::uniform::UniformLayout = $crate::util::uniform::UniformLayout {
                name: stringify!($name),
                size: std::mem::size_of::<$name>() as u32,
                members: &[$( (
                    stringify!($field),
                    std::mem::offset_of!($name, $field) as u32,
                    $crate::util::uniform::UniformLayout::field_size(|s: &$name| &s.$field),
                ) ),*],
            };
        }
    };
}

