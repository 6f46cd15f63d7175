//! Code sections and instruction lines: `code NAME`, then
//! `opcode args... jumps... hints...` per line. Arguments are resolved to symbols here and
//! opcodes checked against OSL's table.

use std::collections::HashMap;
use std::sync::Arc;

use super::errors::{ErrorKind, OsoError};
use super::file::{CodeSection, ParamInit};
use super::hints::Hint;
use super::instructions::{ArgAccess, Instruction, SourceLoc};
use super::lexer::Tok;
use super::opcodes::Opcode;
use super::parser::Parser;
use super::symbols::{OpRange, Symbol, SymbolId};
use super::values::Literal;

pub(super) struct Code {
    pub ops: Vec<Instruction>,
    pub sections: Vec<CodeSection>,
    pub param_init: Vec<ParamInit>,
    pub main: OpRange,
}

/// Where the last `%filename`/`%line` left the source position.
struct Source {
    file: Option<Arc<str>>,
    line: u32,
}

fn op_index(p: &Parser<'_>, n: usize, line: u32) -> Result<u32, OsoError> {
    u32::try_from(n).map_err(|_| p.error_at(line, 0, ErrorKind::Limit, "too many instructions"))
}

pub(super) fn sections(
    p: &mut Parser<'_>,
    symbols: &mut [Symbol],
    by_name: &HashMap<String, SymbolId>,
) -> Result<Code, OsoError> {
    let mut ops = Vec::new();
    let mut sections = Vec::new();
    let mut param_init = Vec::new();
    let mut main = None;
    let mut src = Source {
        file: None,
        line: 0,
    };
    loop {
        p.skip_blank_lines()?;
        let t = p.next()?;
        match t.tok {
            Tok::Eof => break,
            Tok::Code => {}
            Tok::SymType(k) => {
                return Err(p.error(
                    &t,
                    ErrorKind::Syntax,
                    format!(
                        "`{}` declaration after the code; symbols come first",
                        k.keyword()
                    ),
                ));
            }
            _ => return Err(p.unexpected(&t, "`code`")),
        }
        let marker_line = t.line;
        let n = p.next()?;
        let Tok::Ident(name) = n.tok else {
            return Err(p.unexpected(&n, "the code section name"));
        };
        p.end_line("the end of the `code` line")?;
        let symbol = if name == "___main___" {
            if main.is_some() {
                return Err(p.error(&n, ErrorKind::Section, "a second `code ___main___` section"));
            }
            None
        } else {
            let Some(&id) = by_name.get(name) else {
                return Err(p.error(
                    &n,
                    ErrorKind::Section,
                    format!("code section `{name}` names no parameter"),
                ));
            };
            let sym = &symbols[id.index()];
            if !sym.is_param() {
                return Err(p.error(
                    &n,
                    ErrorKind::Section,
                    format!(
                        "code section `{name}` names a {}, not a parameter",
                        sym.kind.keyword()
                    ),
                ));
            }
            if sym.init_ops.is_some() {
                return Err(p.error(
                    &n,
                    ErrorKind::Section,
                    format!("a second code section for `{name}`"),
                ));
            }
            Some(id)
        };
        // OSL forgets the file at each section (each one restates it) but keeps the line.
        src.file = None;
        let start = op_index(p, ops.len(), marker_line)?;
        loop {
            p.skip_blank_lines()?;
            if matches!(p.peek()?.tok, Tok::Code | Tok::Eof | Tok::SymType(_)) {
                break;
            }
            ops.push(instruction(p, by_name, &mut src)?);
        }
        let ops_range = OpRange::new(start, op_index(p, ops.len(), marker_line)?);
        match symbol {
            None => main = Some(ops_range),
            Some(id) => {
                symbols[id.index()].init_ops = Some(ops_range);
                param_init.push(ParamInit {
                    symbol: id,
                    ops: ops_range,
                });
            }
        }
        sections.push(CodeSection {
            name: name.to_string(),
            symbol,
            ops: ops_range,
            line: marker_line,
        });
    }
    let Some(main) = main else {
        return Err(p.error_at(0, 0, ErrorKind::Section, "no `code ___main___` section"));
    };
    Ok(Code {
        ops,
        sections,
        param_init,
        main,
    })
}

fn instruction(
    p: &mut Parser<'_>,
    by_name: &HashMap<String, SymbolId>,
    src: &mut Source,
) -> Result<Instruction, OsoError> {
    let mut t = p.next()?;
    let line = t.line;
    let mut label = None;
    if let Tok::Lit(Literal::Int(n)) = t.tok {
        let colon = p.next()?;
        if colon.tok != Tok::Punct(b':') {
            return Err(p.unexpected(&colon, "`:` after an instruction label"));
        }
        label = Some(n);
        t = p.next()?;
    }
    let Tok::Ident(name) = t.tok else {
        return Err(p.unexpected(&t, "an opcode"));
    };
    let Some(opcode) = Opcode::from_name(name) else {
        return Err(p.error(
            &t,
            ErrorKind::UnknownOpcode,
            format!(
                "shader \"{}\": instruction \"{name}\" is not known (maybe compiled with a too-new oslc?)",
                p.shader
            ),
        ));
    };

    let mut args = Vec::new();
    while let Tok::Ident(arg) = p.peek()?.tok {
        let a = p.next()?;
        let Some(&id) = by_name.get(arg) else {
            return Err(p.error(
                &a,
                ErrorKind::UnknownSymbol,
                format!("unknown argument `{arg}` of `{name}`"),
            ));
        };
        args.push(id);
    }
    let mut jumps = Vec::new();
    while let Tok::Lit(Literal::Int(target)) = p.peek()?.tok {
        let j = p.next()?;
        let target = u32::try_from(target).map_err(|_| {
            p.error(
                &j,
                ErrorKind::ControlFlow,
                format!("jump target {target} of `{name}` is not an op index"),
            )
        })?;
        jumps.push(target);
    }
    let hints = p.hints()?;
    let after = p.peek()?.clone();
    if let Tok::Ident(_) = after.tok {
        return Err(p.unexpected(&after, "jump targets, hints or the end of the instruction (arguments come before jump targets)"));
    }
    p.end_line("arguments, jump targets, hints or the end of the instruction")?;

    let mut ins = Instruction {
        opcode,
        args,
        jumps,
        access: None,
        arg_derivs: Vec::new(),
        hints: Vec::new(),
        source: SourceLoc::default(),
        label,
        line,
    };
    for h in &hints {
        decode_hint(&mut ins, h, src).map_err(|m| p.error_at(h.line, h.col, ErrorKind::Hint, m))?;
    }
    ins.source = SourceLoc {
        file: src.file.clone(),
        line: src.line,
    };
    ins.hints = hints;
    Ok(ins)
}

fn decode_hint(ins: &mut Instruction, h: &Hint, src: &mut Source) -> Result<(), String> {
    let nargs = ins.args.len();
    match h.name.as_str() {
        "filename" => src.file = Some(Arc::from(h.single_str()?)),
        "line" => {
            src.line = u32::try_from(h.single_int()?)
                .map_err(|_| format!("{} is not a line number", h.text))?;
        }
        "argrw" => {
            let text = h.single_str()?;
            let access = text
                .chars()
                .map(ArgAccess::from_char)
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| format!("{} may only hold r, w, W and -", h.text))?;
            if access.len() != nargs {
                return Err(format!(
                    "{} describes {} arguments, but `{}` has {nargs}",
                    h.text,
                    access.len(),
                    ins.opcode
                ));
            }
            ins.access = Some(access);
        }
        "argderivs" => {
            for i in h.ints()? {
                match u32::try_from(i) {
                    Ok(a) if (a as usize) < nargs => ins.arg_derivs.push(a),
                    _ => {
                        return Err(format!(
                            "{} names argument {i}, but `{}` has {nargs}",
                            h.text, ins.opcode
                        ));
                    }
                }
            }
        }
        _ => {}
    }
    Ok(())
}
