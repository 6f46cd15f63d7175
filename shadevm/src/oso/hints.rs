//! Hints: `%name` or `%name{a,b,...}` after a shader line, a symbol or an instruction. Each is
//! kept verbatim (unknown ones included) and the ones the loader knows are also decoded into
//! fields of their owner.

use super::types::TypeDesc;
use super::values::{Literal, Values};

/// One item of a hint body.
#[derive(Clone, Debug, PartialEq)]
pub enum HintArg {
    Literal(Literal),
    /// An identifier, with a `[n]` or `[]` suffix kept in the text (`float[3]` in `%meta`).
    Ident(String),
}

#[derive(Clone, Debug, PartialEq)]
pub struct Hint {
    /// Without the `%`.
    pub name: String,
    /// `None` for a bare `%derivs`; `Some(vec![])` for `%name{}`.
    pub args: Option<Vec<HintArg>>,
    /// The token as written, e.g. `%meta{string,help,"a } b"}`.
    pub text: String,
    pub line: u32,
    pub col: u32,
}

impl Hint {
    fn args(&self) -> &[HintArg] {
        self.args.as_deref().unwrap_or(&[])
    }

    fn int_at(&self, i: usize) -> Option<i64> {
        match self.args().get(i) {
            Some(HintArg::Literal(Literal::Int(v))) => Some(*v),
            _ => None,
        }
    }

    /// `%name{n}`.
    pub fn single_int(&self) -> Result<i64, String> {
        match (self.args().len(), self.int_at(0)) {
            (1, Some(v)) => Ok(v),
            _ => Err(format!(
                "malformed hint {}: expected one integer",
                self.text
            )),
        }
    }

    /// `%name{a,b}` (`%read`, `%write`).
    pub fn int_pair(&self) -> Result<(i64, i64), String> {
        match (self.args().len(), self.int_at(0), self.int_at(1)) {
            (2, Some(a), Some(b)) => Ok((a, b)),
            _ => Err(format!(
                "malformed hint {}: expected two integers",
                self.text
            )),
        }
    }

    /// `%name{a,b,...}` of integers (`%argderivs`).
    pub fn ints(&self) -> Result<Vec<i64>, String> {
        (0..self.args().len())
            .map(|i| self.int_at(i))
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| format!("malformed hint {}: expected integers", self.text))
    }

    /// `%name{"text"}` (`%filename`, `%argrw`, `%struct`).
    pub fn single_str(&self) -> Result<&str, String> {
        match self.args() {
            [HintArg::Literal(Literal::Str(s))] => Ok(s),
            _ => Err(format!("malformed hint {}: expected one string", self.text)),
        }
    }

    /// `%name{a,b,...}` of identifiers (`%structfields`, `%mystruct`).
    pub fn idents(&self) -> Result<Vec<&str>, String> {
        self.args()
            .iter()
            .map(|a| match a {
                HintArg::Ident(s) => Some(s.as_str()),
                _ => None,
            })
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| format!("malformed hint {}: expected identifiers", self.text))
    }

    /// A flag hint must not have a body: `%derivs{1}` means something we do not know.
    pub fn flag(&self) -> Result<(), String> {
        match self.args {
            None => Ok(()),
            Some(_) => Err(format!(
                "malformed hint {}: %{} takes no arguments",
                self.text, self.name
            )),
        }
    }
}

/// `%meta{type,name,value...}`: user metadata of a shader or a parameter (`help`, `widget`,
/// `lockgeom`, `min`, ...).
#[derive(Clone, Debug, PartialEq)]
pub struct Meta {
    pub ty: TypeDesc,
    pub name: String,
    pub values: Values,
}

impl Meta {
    pub fn from_hint(h: &Hint) -> Result<Meta, String> {
        let bad = |why: &str| format!("malformed hint {}: {why}", h.text);
        let args = h.args();
        let (ty, name, rest) = match args {
            [HintArg::Ident(ty), HintArg::Ident(name), rest @ ..] => (ty, name, rest),
            _ => return Err(bad("expected %meta{type,name,value...}")),
        };
        let ty = TypeDesc::parse_simple(ty).ok_or_else(|| bad("unknown metadata type"))?;
        let literals = rest
            .iter()
            .map(|a| match a {
                HintArg::Literal(l) => Some(l.clone()),
                HintArg::Ident(_) => None,
            })
            .collect::<Option<Vec<_>>>()
            .ok_or_else(|| bad("a metadata value is an identifier"))?;
        if literals.is_empty() {
            return Err(bad("metadata without a value"));
        }
        let values = Values::typed(ty.base, literals).map_err(|e| bad(&e))?;
        Ok(Meta {
            ty,
            name: name.clone(),
            values,
        })
    }

    pub fn int(&self) -> Option<i32> {
        self.values.ints().and_then(|v| v.first().copied())
    }

    pub fn float(&self) -> Option<f32> {
        self.values.floats().and_then(|v| v.first().copied())
    }

    pub fn string(&self) -> Option<&str> {
        self.values
            .strings()
            .and_then(|v| v.first())
            .map(String::as_str)
    }
}

/// Finds metadata by name (the last one wins, as a later `%meta` overrides an earlier one).
pub fn find_meta<'a>(meta: &'a [Meta], name: &str) -> Option<&'a Meta> {
    meta.iter().rev().find(|m| m.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::oso::types::BaseType;

    fn hint(name: &str, args: Option<Vec<HintArg>>) -> Hint {
        Hint {
            name: name.into(),
            args,
            text: format!("%{name}{{..}}"),
            line: 1,
            col: 1,
        }
    }

    fn int(v: i64) -> HintArg {
        HintArg::Literal(Literal::Int(v))
    }

    fn id(s: &str) -> HintArg {
        HintArg::Ident(s.into())
    }

    #[test]
    fn decoders_check_shapes() {
        let h = hint("read", Some(vec![int(3), int(7)]));
        assert_eq!(h.int_pair(), Ok((3, 7)));
        assert!(h.single_int().is_err());
        assert!(hint("read", Some(vec![int(3)])).int_pair().is_err());
        assert_eq!(
            hint("argderivs", Some(vec![int(2), int(3)])).ints(),
            Ok(vec![2, 3])
        );
        assert!(hint("argderivs", Some(vec![id("x")])).ints().is_err());
        assert_eq!(
            hint("structfields", Some(vec![id("x"), id("y")])).idents(),
            Ok(vec!["x", "y"])
        );
        assert!(hint("derivs", None).flag().is_ok());
        assert!(hint("derivs", Some(vec![])).flag().is_err());
    }

    #[test]
    fn meta_types_its_values() {
        let h = hint(
            "meta",
            Some(vec![
                id("float[2]"),
                id("range"),
                int(0),
                HintArg::Literal(Literal::Float(1.5)),
            ]),
        );
        let m = Meta::from_hint(&h).unwrap();
        assert_eq!(m.name, "range");
        assert_eq!(m.ty.base, BaseType::Float);
        assert_eq!(m.values, Values::Float(vec![0.0, 1.5]));
        let s = hint("meta", Some(vec![id("string"), id("help"), int(1)]));
        assert!(Meta::from_hint(&s).is_err());
        let t = hint("meta", Some(vec![id("shader"), id("x"), int(1)]));
        assert!(
            Meta::from_hint(&t)
                .unwrap_err()
                .contains("unknown metadata type")
        );
    }
}
