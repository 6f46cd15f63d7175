//! Type strings of stream parameters: `"v point"`, `"int[2]"`, `"f l color[3]"`.

use crate::types::{Flags, Type};

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct TypeSpec {
    pub ty: Type,
    pub array_length: Option<usize>,
    pub flags: Flags,
}

/// Parses a type string. Flag words before the type are made of the letters `v`
/// (per-vertex), `f` (per-face), `l` (linear) and `i` (the legacy "indirect" prefix, which
/// 3Delight reads as nothing). Returns a message naming what is wrong.
pub fn parse_typespec(s: &[u8]) -> Result<TypeSpec, String> {
    let text = String::from_utf8_lossy(s);
    let mut words: Vec<&[u8]> = s
        .split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty())
        .collect();
    let Some(last) = words.pop() else {
        return Err("empty type string".into());
    };
    let mut flags = Flags::NONE;
    for w in words {
        for &c in w {
            flags = flags.with(match c {
                b'v' => Flags::PER_VERTEX,
                b'f' => Flags::PER_FACE,
                b'l' => Flags::INTERPOLATE_LINEAR,
                b'i' => Flags::NONE,
                _ => return Err(format!("unknown type \"{text}\"")),
            });
        }
    }
    let (base, array_length) = match last.iter().position(|&b| b == b'[') {
        None => (last, None),
        Some(open) => {
            let rest = &last[open + 1..];
            let Some(inner) = rest.strip_suffix(b"]") else {
                return Err(format!("unknown type \"{text}\": missing ']'"));
            };
            let n = std::str::from_utf8(inner)
                .ok()
                .and_then(|t| t.parse::<usize>().ok())
                .ok_or_else(|| format!("unknown type \"{text}\": bad array length"))?;
            if n == 0 {
                return Err(format!("type \"{text}\": array length 0 is not allowed"));
            }
            (&last[..open], Some(n))
        }
    };
    let ty = Type::from_stream_name(base).ok_or_else(|| format!("unknown type \"{text}\""))?;
    Ok(TypeSpec {
        ty,
        array_length,
        flags,
    })
}

/// The stream spelling of a type with its flags and array length.
pub fn format_typespec(ty: Type, array_length: Option<usize>, flags: Flags) -> String {
    let mut s = String::new();
    for (flag, letter) in [
        (Flags::PER_VERTEX, "v "),
        (Flags::PER_FACE, "f "),
        (Flags::INTERPOLATE_LINEAR, "l "),
    ] {
        if flags.contains(flag) {
            s.push_str(letter);
        }
    }
    s.push_str(ty.stream_name());
    if let Some(n) = array_length {
        s.push_str(&format!("[{n}]"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spellings() {
        let t = parse_typespec(b"v point").unwrap();
        assert_eq!(
            (t.ty, t.array_length, t.flags),
            (Type::Point, None, Flags::PER_VERTEX)
        );
        let t = parse_typespec(b"integer[2]").unwrap();
        assert_eq!((t.ty, t.array_length), (Type::Integer, Some(2)));
        let t = parse_typespec(b"i float[2]").unwrap();
        assert_eq!(
            (t.ty, t.array_length, t.flags),
            (Type::Float, Some(2), Flags::NONE)
        );
        let t = parse_typespec(b"f l color").unwrap();
        assert_eq!(t.flags, Flags::PER_FACE | Flags::INTERPOLATE_LINEAR);
        assert!(parse_typespec(b"quaternion").is_err());
        assert!(parse_typespec(b"x point").is_err());
        assert!(parse_typespec(b"int[0]").is_err());
        assert!(parse_typespec(b"int[2").is_err());
        assert!(parse_typespec(b"").is_err());
    }

    #[test]
    fn format_parses_back() {
        for ty in Type::ALL {
            for al in [None, Some(1), Some(7)] {
                let f = Flags::PER_VERTEX | Flags::INTERPOLATE_LINEAR;
                let s = format_typespec(ty, al, f);
                let t = parse_typespec(s.as_bytes()).unwrap();
                assert_eq!((t.ty, t.array_length, t.flags), (ty, al, f));
            }
        }
    }
}
