//! Symbol declaration lines: `param float[] arr 1 2 3 %read{41,41} %write{2147483647,-1}`,
//! their type, their values and the hints the loader decodes.

use std::collections::HashMap;

use super::errors::{ErrorKind, OsoError};
use super::hints::{Hint, Meta};
use super::lexer::{Keyword, Tok};
use super::parser::Parser;
use super::symbols::{OpSpan, StructLayout, StructMember, SymKind, Symbol, SymbolId};
use super::types::{ArrayLen, BaseType, MAX_ARRAY_LEN, TypeDesc};
use super::values::{Literal, Values};

/// Parses one declaration line; also returns where the name is, for duplicate reports.
pub(super) fn symbol_line(p: &mut Parser<'_>) -> Result<(Symbol, (u32, u32)), OsoError> {
    let t = p.next()?;
    let Tok::SymType(kind) = t.tok else {
        return Err(p.unexpected(&t, "a symbol declaration"));
    };
    let line = t.line;
    let ty = typespec(p, kind)?;
    let t = p.next()?;
    let Tok::Ident(name) = t.tok else {
        return Err(p.unexpected(&t, "the symbol name"));
    };
    let name_at = (t.line, t.col);
    let name = name.to_string();
    let literals = values(p)?;
    let hints = p.hints()?;
    p.end_line("values, hints or the end of the declaration")?;

    let values_err = |msg: String| {
        p.error_at(
            line,
            0,
            ErrorKind::Value,
            format!("{} `{name}`: {msg}", kind.keyword()),
        )
    };
    let values = if literals.is_empty() {
        Values::None
    } else if !kind.has_values() {
        return Err(values_err(
            "only parameters and constants have values".to_string(),
        ));
    } else if !ty.is_plain_data() {
        return Err(values_err(format!("a {ty} has no values")));
    } else {
        let values = Values::typed(ty.base, literals).map_err(values_err)?;
        check_count(&ty, values.len()).map_err(values_err)?;
        values
    };

    let mut sym = Symbol {
        name,
        kind,
        ty,
        values,
        hints: Vec::new(),
        meta: Vec::new(),
        read: None,
        write: None,
        derivs: false,
        initexpr: false,
        layout: None,
        member_of: None,
        init_ops: None,
        line,
    };
    for h in &hints {
        decode_hint(&mut sym, h).map_err(|m| p.error_at(h.line, h.col, ErrorKind::Hint, m))?;
    }
    if sym.ty.is_struct() {
        // Never fails for a struct type; it creates the layout when no hint did.
        layout(&mut sym).map_err(|m| p.error_at(line, 0, ErrorKind::Type, m))?;
    }
    if let Some(layout) = &sym.layout {
        let nfields = hints.iter().find(|h| h.name == "structnfields");
        if let Some(h) = nfields
            && !layout.fields.is_empty()
            && h.single_int() != Ok(layout.fields.len() as i64)
        {
            return Err(p.error_at(
                h.line,
                h.col,
                ErrorKind::Hint,
                format!("{} disagrees with %structfields", h.text),
            ));
        }
    }
    sym.hints = hints;
    Ok((sym, name_at))
}

fn typespec(p: &mut Parser<'_>, kind: SymKind) -> Result<TypeDesc, OsoError> {
    let t = p.next()?;
    let ty = match t.tok {
        Tok::Keyword(Keyword::Type(base)) => TypeDesc::simple(base),
        Tok::Keyword(Keyword::Closure) => {
            let t = p.next()?;
            match t.tok {
                Tok::Keyword(Keyword::Type(BaseType::Color)) => TypeDesc::closure(),
                Tok::Keyword(Keyword::Type(other)) => {
                    return Err(p.error(
                        &t,
                        ErrorKind::Type,
                        format!(
                            "`closure {}` is not a type; closures are `closure color`",
                            other.keyword()
                        ),
                    ));
                }
                _ => return Err(p.unexpected(&t, "`color` after `closure`")),
            }
        }
        Tok::Keyword(Keyword::Struct) => {
            let t = p.next()?;
            match t.tok {
                Tok::Ident(name) => TypeDesc::structure(name),
                _ => return Err(p.unexpected(&t, "the struct name")),
            }
        }
        _ => return Err(p.unexpected(&t, &format!("a type after `{}`", kind.keyword()))),
    };
    if p.peek()?.tok != Tok::Punct(b'[') {
        return Ok(ty);
    }
    p.next()?;
    let t = p.next()?;
    let len = match t.tok {
        Tok::Punct(b']') => return Ok(ty.array(ArrayLen::Unsized)),
        Tok::Lit(Literal::Int(n)) if n > 0 && n <= i64::from(MAX_ARRAY_LEN) => n as u32,
        Tok::Lit(Literal::Int(n)) if n > 0 => {
            return Err(p.error(
                &t,
                ErrorKind::Limit,
                format!("array length {n} is over the limit of {MAX_ARRAY_LEN}"),
            ));
        }
        Tok::Lit(Literal::Int(n)) => {
            return Err(p.error(&t, ErrorKind::Type, format!("bad array length {n}")));
        }
        _ => return Err(p.unexpected(&t, "an array length or `]`")),
    };
    let t = p.next()?;
    if t.tok != Tok::Punct(b']') {
        return Err(p.unexpected(&t, "`]`"));
    }
    Ok(ty.array(ArrayLen::Fixed(len)))
}

/// The literals after the name. oslc prints floats with `%.9g`, which spells infinities and
/// NaNs as words, so those are accepted as float values too.
fn values(p: &mut Parser<'_>) -> Result<Vec<Literal>, OsoError> {
    let mut out = Vec::new();
    loop {
        let t = p.peek()?.clone();
        let negative = match t.tok {
            Tok::Lit(l) => {
                p.next()?;
                out.push(l);
                continue;
            }
            Tok::Punct(b'-') => {
                p.next()?;
                true
            }
            Tok::Ident(_) => false,
            _ => return Ok(out),
        };
        let w = p.next()?;
        let v = match w.tok {
            Tok::Ident("inf" | "infinity" | "Inf") => f32::INFINITY,
            Tok::Ident("nan" | "NaN") => f32::NAN,
            _ => return Err(p.unexpected(&w, "a value or a hint")),
        };
        out.push(Literal::Float(if negative { -v } else { v }));
    }
}

fn check_count(ty: &TypeDesc, n: usize) -> Result<(), String> {
    let comps = ty.components();
    match ty.fixed_len() {
        Some(len) => {
            let want = len as usize * comps;
            if n > want {
                return Err(format!("{n} values for a {ty}, which holds {want}"));
            }
        }
        None => {
            if !n.is_multiple_of(comps) {
                return Err(format!(
                    "{n} values for a {ty}: not a whole number of {comps}-value elements"
                ));
            }
        }
    }
    Ok(())
}

fn span(h: &Hint) -> Result<Option<OpSpan>, String> {
    let (first, last) = h.int_pair()?;
    if first > last {
        // oslc writes "never" as %read{2147483647,-1}.
        return Ok(None);
    }
    match (u32::try_from(first), u32::try_from(last)) {
        (Ok(first), Ok(last)) => Ok(Some(OpSpan { first, last })),
        _ => Err(format!("{} is not a range of op indices", h.text)),
    }
}

fn layout(sym: &mut Symbol) -> Result<&mut StructLayout, String> {
    let Some(name) = sym.ty.struct_name.clone() else {
        return Err(format!(
            "struct hints on `{}`, which is a {}, not a struct",
            sym.name, sym.ty
        ));
    };
    Ok(sym.layout.get_or_insert_with(|| StructLayout {
        name,
        ..StructLayout::default()
    }))
}

fn member(sym: &mut Symbol) -> &mut StructMember {
    sym.member_of.get_or_insert_with(|| StructMember {
        parent: String::new(),
        parent_symbol: None,
        field: None,
    })
}

fn decode_hint(sym: &mut Symbol, h: &Hint) -> Result<(), String> {
    match h.name.as_str() {
        "read" => sym.read = span(h)?,
        "write" => sym.write = span(h)?,
        "derivs" => {
            h.flag()?;
            sym.derivs = true;
        }
        "initexpr" => {
            h.flag()?;
            sym.initexpr = true;
        }
        "meta" => sym.meta.push(Meta::from_hint(h)?),
        "struct" => {
            let name = h.single_str()?.to_string();
            let layout = layout(sym)?;
            if layout.name != name {
                return Err(format!(
                    "{} disagrees with the type `struct {}`",
                    h.text, layout.name
                ));
            }
        }
        "structfields" => {
            let fields = h.idents()?.into_iter().map(str::to_string).collect();
            layout(sym)?.fields = fields;
        }
        "structfieldtypes" => {
            let types = h.single_str()?.to_string();
            layout(sym)?.field_types = Some(types);
        }
        "structnfields" => {
            if h.single_int()? < 0 {
                return Err(format!("{} is negative", h.text));
            }
            layout(sym)?;
        }
        "mystruct" => match h.idents()?.as_slice() {
            [parent] => member(sym).parent = parent.to_string(),
            _ => return Err(format!("malformed hint {}: expected one name", h.text)),
        },
        "mystructfield" => {
            let field = u32::try_from(h.single_int()?)
                .map_err(|_| format!("{} is not a field index", h.text))?;
            member(sym).field = Some(field);
        }
        // Kept verbatim in `hints` (including %depends, %derivparam, %inputdep of old files).
        _ => {}
    }
    Ok(())
}

/// Links flattened fields to their struct's placeholder symbol when there is one.
pub(super) fn resolve_struct_members(symbols: &mut [Symbol], by_name: &HashMap<String, SymbolId>) {
    for sym in symbols.iter_mut() {
        if let Some(m) = &mut sym.member_of {
            m.parent_symbol = by_name.get(&m.parent).copied();
        }
    }
}

/// `%read`/`%write` drive dead-code removal, so a range past the code would make the VM drop
/// live ops: reject it.
pub(super) fn check_spans(p: &Parser<'_>, symbols: &[Symbol], nops: usize) -> Result<(), OsoError> {
    for sym in symbols {
        for (name, span) in [("read", sym.read), ("write", sym.write)] {
            if let Some(s) = span
                && s.last as usize >= nops
            {
                let at = sym.hints.iter().find(|h| h.name == name);
                let (line, col) = at.map_or((sym.line, 0), |h| (h.line, h.col));
                return Err(p.error_at(
                    line,
                    col,
                    ErrorKind::Hint,
                    format!(
                        "%{name}{{{},{}}} of `{}` is past the last op ({} ops)",
                        s.first, s.last, sym.name, nops
                    ),
                ));
            }
        }
    }
    Ok(())
}
