//! Symbol types as `.oso` spells them: `float`, `color[3]`, `string[]`, `closure color`,
//! `struct vector2`. Opcodes carry no types, so these decide what every instruction does.

use std::fmt;

/// The element type, without array-ness or closure-ness.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum BaseType {
    Int,
    Float,
    String,
    Color,
    Point,
    Vector,
    Normal,
    Matrix,
    /// A struct placeholder; its name is in [`TypeDesc::struct_name`]. Code never touches it:
    /// oslc flattens every struct into one symbol per field.
    Struct,
}

impl BaseType {
    /// The simple type keywords of declaration mode (`struct` and `closure` are not types on
    /// their own).
    pub fn from_keyword(word: &str) -> Option<BaseType> {
        Some(match word {
            "int" => BaseType::Int,
            "float" => BaseType::Float,
            "string" => BaseType::String,
            "color" => BaseType::Color,
            "point" => BaseType::Point,
            "vector" => BaseType::Vector,
            "normal" => BaseType::Normal,
            "matrix" => BaseType::Matrix,
            _ => return None,
        })
    }

    pub fn keyword(self) -> &'static str {
        match self {
            BaseType::Int => "int",
            BaseType::Float => "float",
            BaseType::String => "string",
            BaseType::Color => "color",
            BaseType::Point => "point",
            BaseType::Vector => "vector",
            BaseType::Normal => "normal",
            BaseType::Matrix => "matrix",
            BaseType::Struct => "struct",
        }
    }

    /// Scalars per element: 3 for the triples, 16 for a matrix.
    pub fn components(self) -> usize {
        match self {
            BaseType::Color | BaseType::Point | BaseType::Vector | BaseType::Normal => 3,
            BaseType::Matrix => 16,
            _ => 1,
        }
    }

    pub fn is_triple(self) -> bool {
        self.components() == 3
    }

    /// Whether values of this type are stored as floats (ints are their own kind).
    pub fn is_float_based(self) -> bool {
        !matches!(self, BaseType::Int | BaseType::String | BaseType::Struct)
    }
}

/// `[N]` or `[]`.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum ArrayLen {
    Fixed(u32),
    /// Its length is the number of default values, and instance values or connections may
    /// change it.
    Unsized,
}

/// The loader refuses longer arrays: every element becomes VM registers, and a declared length
/// must never make us (or the VM) allocate gigabytes.
pub const MAX_ARRAY_LEN: u32 = 1 << 20;

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct TypeDesc {
    pub base: BaseType,
    pub arraylen: Option<ArrayLen>,
    /// `closure color`: the base is then always `Color`.
    pub closure: bool,
    /// For `struct NAME`, as written (OSL prefixes the shader name internally; we do not).
    pub struct_name: Option<String>,
}

impl TypeDesc {
    pub fn simple(base: BaseType) -> TypeDesc {
        TypeDesc {
            base,
            arraylen: None,
            closure: false,
            struct_name: None,
        }
    }

    pub fn closure() -> TypeDesc {
        TypeDesc {
            closure: true,
            ..TypeDesc::simple(BaseType::Color)
        }
    }

    pub fn structure(name: &str) -> TypeDesc {
        TypeDesc {
            struct_name: Some(name.to_string()),
            ..TypeDesc::simple(BaseType::Struct)
        }
    }

    pub fn array(self, len: ArrayLen) -> TypeDesc {
        TypeDesc {
            arraylen: Some(len),
            ..self
        }
    }

    pub fn is_array(&self) -> bool {
        self.arraylen.is_some()
    }

    pub fn is_unsized_array(&self) -> bool {
        self.arraylen == Some(ArrayLen::Unsized)
    }

    pub fn is_struct(&self) -> bool {
        self.base == BaseType::Struct
    }

    /// Plain data that fits in registers: not a closure, not a struct placeholder.
    pub fn is_plain_data(&self) -> bool {
        !self.closure && !self.is_struct()
    }

    /// A non-array int or float: what `if` and the loop ops test.
    pub fn is_scalar_number(&self) -> bool {
        self.is_plain_data()
            && self.arraylen.is_none()
            && matches!(self.base, BaseType::Int | BaseType::Float)
    }

    /// Scalars per element (a closure or struct counts one slot).
    pub fn components(&self) -> usize {
        if self.closure {
            1
        } else {
            self.base.components()
        }
    }

    /// Elements for a fixed array, 1 for a non-array, `None` for an unsized array.
    pub fn fixed_len(&self) -> Option<u32> {
        match self.arraylen {
            None => Some(1),
            Some(ArrayLen::Fixed(n)) => Some(n),
            Some(ArrayLen::Unsized) => None,
        }
    }

    /// Parses a simple type name with an optional array suffix, as `%meta` writes it:
    /// `float`, `int[2]`, `string[]`.
    pub fn parse_simple(text: &str) -> Option<TypeDesc> {
        let (word, suffix) = match text.find('[') {
            Some(i) => (&text[..i], Some(&text[i..])),
            None => (text, None),
        };
        let ty = TypeDesc::simple(BaseType::from_keyword(word)?);
        match suffix {
            None => Some(ty),
            Some("[]") => Some(ty.array(ArrayLen::Unsized)),
            Some(s) => {
                let n: u32 = s.strip_prefix('[')?.strip_suffix(']')?.parse().ok()?;
                (n > 0 && n <= MAX_ARRAY_LEN).then(|| ty.array(ArrayLen::Fixed(n)))
            }
        }
    }
}

impl fmt::Display for TypeDesc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.closure {
            f.write_str("closure ")?;
        }
        match &self.struct_name {
            Some(name) => write!(f, "struct {name}")?,
            None => f.write_str(self.base.keyword())?,
        }
        match self.arraylen {
            None => Ok(()),
            Some(ArrayLen::Fixed(n)) => write!(f, "[{n}]"),
            Some(ArrayLen::Unsized) => f.write_str("[]"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_matches_oso_spelling() {
        assert_eq!(TypeDesc::simple(BaseType::Float).to_string(), "float");
        assert_eq!(
            TypeDesc::simple(BaseType::Color)
                .array(ArrayLen::Fixed(2))
                .to_string(),
            "color[2]"
        );
        assert_eq!(
            TypeDesc::simple(BaseType::String)
                .array(ArrayLen::Unsized)
                .to_string(),
            "string[]"
        );
        assert_eq!(TypeDesc::closure().to_string(), "closure color");
        assert_eq!(TypeDesc::structure("vector2").to_string(), "struct vector2");
    }

    #[test]
    fn parse_simple_reads_meta_types() {
        assert_eq!(
            TypeDesc::parse_simple("int[3]"),
            Some(TypeDesc::simple(BaseType::Int).array(ArrayLen::Fixed(3)))
        );
        assert_eq!(
            TypeDesc::parse_simple("string[]"),
            Some(TypeDesc::simple(BaseType::String).array(ArrayLen::Unsized))
        );
        assert_eq!(TypeDesc::parse_simple("float[0]"), None);
        assert_eq!(TypeDesc::parse_simple("float[x]"), None);
        assert_eq!(TypeDesc::parse_simple("closure"), None);
    }

    #[test]
    fn components() {
        assert_eq!(TypeDesc::simple(BaseType::Matrix).components(), 16);
        assert_eq!(TypeDesc::simple(BaseType::Normal).components(), 3);
        assert_eq!(TypeDesc::closure().components(), 1);
        assert!(TypeDesc::simple(BaseType::Int).is_scalar_number());
        assert!(!TypeDesc::simple(BaseType::Color).is_scalar_number());
    }
}
