//! Literal values: symbol defaults, constant values and `%meta` values, typed by the symbol
//! they belong to.

use super::types::BaseType;

/// A literal as the lexer reads it, before it meets a type.
#[derive(Clone, Debug, PartialEq)]
pub enum Literal {
    Int(i64),
    Float(f32),
    Str(String),
}

impl Literal {
    pub fn describe(&self) -> &'static str {
        match self {
            Literal::Int(_) => "an int",
            Literal::Float(_) => "a float",
            Literal::Str(_) => "a string",
        }
    }
}

/// Values in declaration order, flat: a color is 3 floats, a matrix 16, an array the
/// concatenation of its elements. Ints become floats for float-based types, as in OSL.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum Values {
    #[default]
    None,
    Int(Vec<i32>),
    Float(Vec<f32>),
    String(Vec<String>),
}

impl Values {
    pub fn len(&self) -> usize {
        match self {
            Values::None => 0,
            Values::Int(v) => v.len(),
            Values::Float(v) => v.len(),
            Values::String(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn ints(&self) -> Option<&[i32]> {
        match self {
            Values::Int(v) => Some(v),
            _ => None,
        }
    }

    pub fn floats(&self) -> Option<&[f32]> {
        match self {
            Values::Float(v) => Some(v),
            _ => None,
        }
    }

    pub fn strings(&self) -> Option<&[String]> {
        match self {
            Values::String(v) => Some(v),
            _ => None,
        }
    }

    /// Types `literals` for a symbol (or metadata) of base type `base`. The error says which
    /// value does not fit.
    pub fn typed(base: BaseType, literals: Vec<Literal>) -> Result<Values, String> {
        if literals.is_empty() {
            return Ok(Values::None);
        }
        let mismatch = |i: usize, l: &Literal| {
            format!(
                "value {} is {}, which a {} cannot hold",
                i + 1,
                l.describe(),
                base.keyword()
            )
        };
        match base {
            BaseType::Int => literals
                .into_iter()
                .enumerate()
                .map(|(i, l)| match l {
                    Literal::Int(v) => i32::try_from(v)
                        .map_err(|_| format!("value {} ({v}) is out of the int range", i + 1)),
                    other => Err(mismatch(i, &other)),
                })
                .collect::<Result<_, _>>()
                .map(Values::Int),
            BaseType::String => literals
                .into_iter()
                .enumerate()
                .map(|(i, l)| match l {
                    Literal::Str(s) => Ok(s),
                    other => Err(mismatch(i, &other)),
                })
                .collect::<Result<_, _>>()
                .map(Values::String),
            BaseType::Struct => Err("a struct placeholder has no values".to_string()),
            _ => literals
                .into_iter()
                .enumerate()
                .map(|(i, l)| match l {
                    Literal::Float(v) => Ok(v),
                    Literal::Int(v) => Ok(v as f32),
                    other => Err(mismatch(i, &other)),
                })
                .collect::<Result<_, _>>()
                .map(Values::Float),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ints_promote_to_floats_but_not_back() {
        assert_eq!(
            Values::typed(BaseType::Color, vec![Literal::Int(1), Literal::Float(0.5)]),
            Ok(Values::Float(vec![1.0, 0.5]))
        );
        assert!(Values::typed(BaseType::Int, vec![Literal::Float(0.5)]).is_err());
    }

    #[test]
    fn strings_only_in_strings() {
        assert!(Values::typed(BaseType::Float, vec![Literal::Str("x".into())]).is_err());
        assert!(Values::typed(BaseType::String, vec![Literal::Int(0)]).is_err());
        assert_eq!(
            Values::typed(BaseType::String, vec![Literal::Str("}".into())]),
            Ok(Values::String(vec!["}".into()]))
        );
    }

    #[test]
    fn int_range_is_checked() {
        let e = Values::typed(BaseType::Int, vec![Literal::Int(1 << 40)]).unwrap_err();
        assert!(e.contains("out of the int range"), "{e}");
    }

    #[test]
    fn no_literals_is_none() {
        assert_eq!(Values::typed(BaseType::Float, vec![]), Ok(Values::None));
    }
}
