//! `--param NAME VALUE` as testshade's `add_param` reads it: an optional `type=` modifier,
//! else the type is inferred in this order — 16 comma-separated floats (matrix), 3
//! (vector), a whole-string int, a whole-string float, else a string. With an explicit
//! float or int type that the value does not spell, the components are read one by one
//! (separated by optional commas; missing ones are 0), so `type=color "1 2 3"` works.

use nodal_shadevm::oso::{ArrayLen, BaseType, OsoFile, TypeDesc};
use nodal_shadevm::vm::ParamValue;

/// A parsed `--param`/`--userdata` value.
#[derive(Clone, Debug, PartialEq)]
pub struct Param {
    pub name: String,
    /// The OSL type: base (Float for plain floats, Color/Point/... for triples, Matrix) and
    /// array length (None: not an array).
    pub base: BaseType,
    pub array: Option<usize>,
    pub value: ParamValue,
}

/// OIIO's `TypeDesc::fromstring` for the names testshade's users write: a base name and an
/// optional `[N]`. `None` for anything else (testshade then infers, as for no type).
fn type_from_str(s: &str) -> Option<(BaseType, Option<usize>)> {
    let (base, array) = match s.find('[') {
        Some(open) if s.ends_with(']') => {
            let n = s[open + 1..s.len() - 1].trim().parse::<usize>().ok()?;
            (&s[..open], Some(n))
        }
        Some(_) => return None,
        None => (s, None),
    };
    let base = match base.trim() {
        "float" => BaseType::Float,
        "int" => BaseType::Int,
        "string" => BaseType::String,
        "color" => BaseType::Color,
        "point" => BaseType::Point,
        "vector" => BaseType::Vector,
        "normal" => BaseType::Normal,
        "matrix" => BaseType::Matrix,
        _ => return None,
    };
    Some((base, array))
}

fn components(base: BaseType) -> usize {
    match base {
        BaseType::Color | BaseType::Point | BaseType::Vector | BaseType::Normal => 3,
        BaseType::Matrix => 16,
        _ => 1,
    }
}

fn is_float_based(base: BaseType) -> bool {
    !matches!(base, BaseType::Int | BaseType::String | BaseType::Struct)
}

/// C's `strtod`-like prefix parse after optional whitespace: the longest prefix that is a
/// float, and the rest.
fn float_prefix(s: &str) -> Option<(f32, &str)> {
    let t = s.trim_start();
    let b = t.as_bytes();
    let mut end = 0;
    if end < b.len() && (b[end] == b'+' || b[end] == b'-') {
        end += 1;
    }
    let lower = t[end..].to_ascii_lowercase();
    for word in ["infinity", "inf", "nan"] {
        if lower.starts_with(word) {
            let e = end + word.len();
            return t[..e].parse::<f32>().ok().map(|v| (v, &t[e..]));
        }
    }
    let digits_start = end;
    while end < b.len() && b[end].is_ascii_digit() {
        end += 1;
    }
    if end < b.len() && b[end] == b'.' {
        end += 1;
        while end < b.len() && b[end].is_ascii_digit() {
            end += 1;
        }
    }
    if end == digits_start || &t[digits_start..end] == "." {
        return None;
    }
    if end < b.len() && (b[end] == b'e' || b[end] == b'E') {
        let mut e = end + 1;
        if e < b.len() && (b[e] == b'+' || b[e] == b'-') {
            e += 1;
        }
        let exp_digits = e;
        while e < b.len() && b[e].is_ascii_digit() {
            e += 1;
        }
        if e > exp_digits {
            end = e;
        }
    }
    t[..end].parse::<f32>().ok().map(|v| (v, &t[end..]))
}

/// `strtol`-like prefix parse (base 10) after optional whitespace.
fn int_prefix(s: &str) -> Option<(i32, &str)> {
    let t = s.trim_start();
    let b = t.as_bytes();
    let mut end = 0;
    if end < b.len() && (b[end] == b'+' || b[end] == b'-') {
        end += 1;
    }
    let digits = end;
    while end < b.len() && b[end].is_ascii_digit() {
        end += 1;
    }
    if end == digits {
        return None;
    }
    // strtol saturates; so does this.
    let v = t[..end].parse::<i64>().unwrap_or(if t.starts_with('-') {
        i64::MIN
    } else {
        i64::MAX
    });
    Some((v.clamp(i32::MIN as i64, i32::MAX as i64) as i32, &t[end..]))
}

/// OIIO's `parse_char(str, ',')`: skip whitespace, then consume `,` if it is next.
fn comma(s: &str) -> Option<&str> {
    s.trim_start().strip_prefix(',')
}

/// testshade's `parse_float_list`: exactly `n` floats separated by commas (trailing text
/// after the last one is allowed, as in testshade).
fn float_list(s: &str, n: usize) -> Option<Vec<f32>> {
    let mut out = Vec::with_capacity(n);
    let mut rest = s;
    for i in 0..n {
        let (v, r) = float_prefix(rest)?;
        out.push(v);
        rest = r;
        if i + 1 < n {
            rest = comma(rest)?;
        }
    }
    Some(out)
}

fn whole_int(s: &str) -> Option<i32> {
    match int_prefix(s) {
        Some((v, "")) => Some(v),
        _ => None,
    }
}

fn whole_float(s: &str) -> Option<f32> {
    match float_prefix(s) {
        Some((v, "")) => Some(v),
        _ => None,
    }
}

/// What OSL's `ShaderInstance::parameters` does with an instance value for `shader`:
/// `Ok(true)` to set it, `Ok(false)` to skip it silently (a struct placeholder), or the
/// warning it prints when it skips it (the parameter keeps its default; shading goes on).
/// A value must have the parameter's type (`compatible_param`: equivalent types, all
/// triples alike, an unsized array taking any length), or be one float for a triple; an
/// int is not promoted to a float.
pub fn check_param(shader: &OsoFile, p: &Param) -> Result<bool, String> {
    let sym = shader
        .find(&p.name)
        .map(|id| shader.symbol(id))
        .filter(|s| s.is_param())
        .ok_or_else(|| format!("attempting to set nonexistent parameter: {}", p.name))?;
    if sym.ty.closure {
        return Err(format!("skipping assignment of closure: {}", sym.name));
    }
    if sym.ty.base == BaseType::Struct {
        return Ok(false);
    }
    // OIIO's basetype and aggregate: every triple is FLOAT×3.
    let kind = |b: BaseType| match b {
        BaseType::Int => (0, 1),
        BaseType::String => (2, 1),
        BaseType::Matrix => (1, 16),
        b => (1, components(b)),
    };
    let array_ok = match (sym.ty.arraylen, p.array) {
        (None, None) => true,
        (Some(ArrayLen::Fixed(n)), Some(m)) => n as usize == m,
        (Some(ArrayLen::Unsized), Some(_)) => true,
        _ => false,
    };
    let float_for_triple = sym.ty.arraylen.is_none()
        && components(sym.ty.base) == 3
        && p.base == BaseType::Float
        && p.array.is_none();
    if (kind(sym.ty.base) == kind(p.base) && array_ok) || float_for_triple {
        return Ok(true);
    }
    let mut received = TypeDesc::simple(p.base);
    received.arraylen = p.array.map(|n| ArrayLen::Fixed(n as u32));
    Err(format!(
        "attempting to set parameter with wrong type: {} (expected '{}', received '{}')",
        sym.name, sym.ty, received
    ))
}

/// Parses `--param[:modifiers] NAME VALUE`; `modifiers` is what followed the option name
/// (e.g. `:type=color:interpolated=1`).
pub fn parse_param(modifiers: &str, name: &str, value: &str) -> Result<Param, String> {
    let mut ty: Option<(BaseType, Option<usize>)> = None;
    for m in modifiers.split(':').filter(|m| !m.is_empty()) {
        let parts: Vec<&str> = m.split('=').collect();
        if parts.len() == 2 && parts[0] == "type" {
            ty = type_from_str(parts[1]);
            if ty.is_none() {
                return Err(format!(
                    "--param {name}: unknown type \"{}\" (float, int, string, color, point, \
                     vector, normal, matrix, optionally with [N])",
                    parts[1]
                ));
            }
        }
        // lockgeom=, interpolated=, interactive=: hints the VM has no use for.
    }
    let param = |base, array, value| Param {
        name: name.to_string(),
        base,
        array,
        value,
    };
    let is = |b: BaseType| matches!(ty, Some((t, None)) if t == b);
    let triple = matches!(
        ty,
        Some((
            BaseType::Color | BaseType::Point | BaseType::Vector | BaseType::Normal,
            None
        ))
    );
    if (ty.is_none() || is(BaseType::Matrix))
        && let Some(f) = float_list(value, 16)
    {
        return Ok(param(BaseType::Matrix, None, ParamValue::Float(f)));
    }
    if (ty.is_none() || triple)
        && let Some(f) = float_list(value, 3)
    {
        let base = ty.map(|t| t.0).unwrap_or(BaseType::Vector);
        return Ok(param(base, None, ParamValue::Float(f)));
    }
    if (ty.is_none() || is(BaseType::Int))
        && let Some(i) = whole_int(value)
    {
        return Ok(param(BaseType::Int, None, ParamValue::Int(vec![i])));
    }
    if (ty.is_none() || is(BaseType::Float))
        && let Some(f) = whole_float(value)
    {
        return Ok(param(BaseType::Float, None, ParamValue::Float(vec![f])));
    }
    if let Some((base, array)) = ty {
        let n = components(base) * array.unwrap_or(1);
        if is_float_based(base) {
            let mut vals = vec![0.0f32; n];
            let mut rest = value;
            for v in vals.iter_mut() {
                if let Some((f, r)) = float_prefix(rest) {
                    *v = f;
                    rest = r;
                }
                rest = comma(rest).unwrap_or(rest);
            }
            return Ok(param(base, array, ParamValue::Float(vals)));
        }
        if base == BaseType::Int {
            let mut vals = vec![0i32; n];
            let mut rest = value;
            for v in vals.iter_mut() {
                if let Some((i, r)) = int_prefix(rest) {
                    *v = i;
                    rest = r;
                }
                rest = comma(rest).unwrap_or(rest);
            }
            return Ok(param(base, array, ParamValue::Int(vals)));
        }
        if let Some(len) = array {
            let mut vals: Vec<String> = value.split(',').map(str::to_string).collect();
            vals.resize(len, String::new());
            return Ok(param(BaseType::String, array, ParamValue::Str(vals)));
        }
    }
    Ok(param(
        BaseType::String,
        None,
        ParamValue::Str(vec![value.to_string()]),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(modifiers: &str, value: &str) -> (BaseType, Option<usize>, ParamValue) {
        let p = parse_param(modifiers, "x", value).unwrap();
        (p.base, p.array, p.value)
    }

    #[test]
    fn inference() {
        use BaseType as B;
        use ParamValue as P;
        assert_eq!(v("", "3"), (B::Int, None, P::Int(vec![3])));
        assert_eq!(v("", "-3"), (B::Int, None, P::Int(vec![-3])));
        assert_eq!(v("", "3.5"), (B::Float, None, P::Float(vec![3.5])));
        assert_eq!(v("", "1e3"), (B::Float, None, P::Float(vec![1000.0])));
        assert_eq!(
            v("", "1,2,3"),
            (B::Vector, None, P::Float(vec![1.0, 2.0, 3.0]))
        );
        assert_eq!(
            v("", "1, 2, 3"),
            (B::Vector, None, P::Float(vec![1.0, 2.0, 3.0]))
        );
        assert_eq!(
            v("", "1 2 3"),
            (B::String, None, P::Str(vec!["1 2 3".into()]))
        );
        assert_eq!(
            v("", "hello"),
            (B::String, None, P::Str(vec!["hello".into()]))
        );
        assert_eq!(v("", "3x"), (B::String, None, P::Str(vec!["3x".into()])));
        let m: Vec<f32> = (1..=16).map(|i| i as f32).collect();
        let ms = m
            .iter()
            .map(|f| f.to_string())
            .collect::<Vec<_>>()
            .join(",");
        assert_eq!(v("", &ms), (B::Matrix, None, P::Float(m)));
        assert_eq!(v(":type=float", "3"), (B::Float, None, P::Float(vec![3.0])));
        assert_eq!(v(":type=int", "2.5"), (B::Int, None, P::Int(vec![2])));
        assert_eq!(
            v(":type=color", "1 2 3"),
            (B::Color, None, P::Float(vec![1.0, 2.0, 3.0]))
        );
        assert_eq!(
            v(":type=color", "0.5"),
            (B::Color, None, P::Float(vec![0.5, 0.0, 0.0]))
        );
        assert_eq!(
            v(":type=float[4]", "1,2,3,4"),
            (B::Float, Some(4), P::Float(vec![1.0, 2.0, 3.0, 4.0]))
        );
        assert_eq!(
            v(":type=int[2]", "7 8"),
            (B::Int, Some(2), P::Int(vec![7, 8]))
        );
        assert_eq!(
            v(":type=string[3]", "a,b"),
            (
                B::String,
                Some(3),
                P::Str(vec!["a".into(), "b".into(), "".into()])
            )
        );
        assert_eq!(
            v(":type=string", "12"),
            (B::String, None, P::Str(vec!["12".into()]))
        );
        assert_eq!(v(":interpolated=1", "4"), (B::Int, None, P::Int(vec![4])));
        assert!(parse_param(":type=bogus", "x", "1").is_err());
    }
}
