//! The grammar of OSL's `osogram.y`, line by line:
//!
//! ```text
//! oso_file  := version shader symbol* (code_marker instruction*)+
//! version   := IDENT FLOAT EOL                        "OpenShadingLanguage 1.00"
//! shader    := IDENT IDENT HINT* EOL                  "surface misc %meta{...}"
//! symbol    := SYMTYPE type ([INT] | [])? IDENT literal* HINT* EOL
//! code      := CODE IDENT EOL                         "code ___main___", "code uu"
//! instr     := (INT ':')? IDENT IDENT* INT* HINT* EOL  opcode, arguments, jumps, hints
//! ```
//!
//! Blank and comment-only lines may appear anywhere. The last line may end at the end of the
//! file without a newline (oslc writes `end` that way). Symbol lines are in `declare.rs`,
//! code sections in `code.rs`; this file holds the token plumbing and the first two lines.

use std::collections::HashMap;
use std::sync::Arc;

use super::code;
use super::declare;
use super::errors::{ErrorKind, OsoError};
use super::file::{OsoFile, ShaderType, Version};
use super::flow;
use super::hints::{Hint, Meta};
use super::lexer::{Lexer, Tok, Token};
use super::symbols::{Symbol, SymbolId};
use super::values::Literal;

pub(super) struct Parser<'a> {
    lx: Lexer<'a>,
    peeked: Option<Token<'a>>,
    pub file: Arc<str>,
    /// Set once the shader line is read, for messages.
    pub shader: String,
}

impl<'a> Parser<'a> {
    pub fn new(src: &'a [u8], file: Arc<str>) -> Parser<'a> {
        Parser {
            lx: Lexer::new(src, file.clone()),
            peeked: None,
            file,
            shader: String::new(),
        }
    }

    pub fn peek(&mut self) -> Result<&Token<'a>, OsoError> {
        if self.peeked.is_none() {
            self.peeked = Some(self.lx.next_token()?);
        }
        match &self.peeked {
            Some(t) => Ok(t),
            None => Err(self.error_at(0, 0, ErrorKind::Syntax, "lexer lost a token")),
        }
    }

    pub fn next(&mut self) -> Result<Token<'a>, OsoError> {
        match self.peeked.take() {
            Some(t) => Ok(t),
            None => self.lx.next_token(),
        }
    }

    pub fn error_at(
        &self,
        line: u32,
        col: u32,
        kind: ErrorKind,
        msg: impl Into<String>,
    ) -> OsoError {
        OsoError::new(&self.file, line, col, kind, msg)
    }

    pub fn error(&self, t: &Token<'_>, kind: ErrorKind, msg: impl Into<String>) -> OsoError {
        self.error_at(t.line, t.col, kind, msg)
    }

    /// "expected X, found Y" at the token.
    pub fn unexpected(&self, t: &Token<'_>, expected: &str) -> OsoError {
        self.error(
            t,
            ErrorKind::Syntax,
            format!("expected {expected}, found {}", t.tok.describe()),
        )
    }

    pub fn skip_blank_lines(&mut self) -> Result<(), OsoError> {
        while self.peek()?.tok == Tok::Newline {
            self.next()?;
        }
        Ok(())
    }

    /// Ends a line: a newline, or the end of the file (left for the caller to see).
    pub fn end_line(&mut self, expected: &str) -> Result<(), OsoError> {
        let t = self.peek()?;
        match t.tok {
            Tok::Newline => {
                self.next()?;
                Ok(())
            }
            Tok::Eof => Ok(()),
            _ => {
                let t = t.clone();
                Err(self.unexpected(&t, expected))
            }
        }
    }

    pub fn hints(&mut self) -> Result<Vec<Hint>, OsoError> {
        let mut hints = Vec::new();
        while matches!(self.peek()?.tok, Tok::Hint(_)) {
            if let Tok::Hint(h) = self.next()?.tok {
                hints.push(h);
            }
        }
        Ok(hints)
    }
}

/// Parses a whole `.oso` file. `path` names it in messages.
pub fn parse(src: &[u8], path: &str) -> Result<OsoFile, OsoError> {
    let mut p = Parser::new(src, Arc::from(path));
    p.skip_blank_lines()?;
    let version = version_line(&mut p)?;
    p.skip_blank_lines()?;
    let (shader_type, name, hints) = shader_line(&mut p)?;
    p.shader = name.clone();
    let meta = hints
        .iter()
        .filter(|h| h.name == "meta")
        .map(|h| Meta::from_hint(h).map_err(|m| p.error_at(h.line, h.col, ErrorKind::Hint, m)))
        .collect::<Result<Vec<_>, _>>()?;

    let mut symbols: Vec<Symbol> = Vec::new();
    let mut by_name: HashMap<String, SymbolId> = HashMap::new();
    loop {
        p.skip_blank_lines()?;
        let t = p.peek()?.clone();
        match t.tok {
            Tok::SymType(_) => {
                let (sym, (line, col)) = declare::symbol_line(&mut p)?;
                let id = SymbolId(u32::try_from(symbols.len()).unwrap_or(u32::MAX));
                if let Some(prev) = by_name.insert(sym.name.clone(), id) {
                    let first = &symbols[prev.index()];
                    return Err(p.error_at(
                        line,
                        col,
                        ErrorKind::DuplicateSymbol,
                        format!(
                            "symbol `{}` is declared twice (first on line {})",
                            sym.name, first.line
                        ),
                    ));
                }
                symbols.push(sym);
            }
            Tok::Code => break,
            Tok::Eof => {
                return Err(p.error(&t, ErrorKind::Section, "no `code` section"));
            }
            _ => return Err(p.unexpected(&t, "a symbol declaration or `code`")),
        }
    }
    declare::resolve_struct_members(&mut symbols, &by_name);

    let code = code::sections(&mut p, &mut symbols, &by_name)?;
    declare::check_spans(&p, &symbols, code.ops.len())?;
    let flow = flow::build(&p.file, &symbols, &code.ops, &code.sections)?;
    Ok(OsoFile {
        path: p.file.clone(),
        version,
        compiled_by: p.lx.compiled_by.take(),
        shader_type,
        name,
        hints,
        meta,
        symbols,
        code: code.ops,
        sections: code.sections,
        param_init: code.param_init,
        main: code.main,
        flow,
        embedded_source: p.lx.embedded_source.take(),
    })
}

fn version_line(p: &mut Parser<'_>) -> Result<Version, OsoError> {
    let t = p.next()?;
    if t.tok != Tok::Ident("OpenShadingLanguage") {
        return Err(p.unexpected(
            &t,
            "`OpenShadingLanguage <version>` (is this an .oso file?)",
        ));
    }
    let t = p.next()?;
    let v = match t.tok {
        Tok::Lit(Literal::Float(v)) => f64::from(v),
        Tok::Lit(Literal::Int(v)) => v as f64,
        _ => return Err(p.unexpected(&t, "the file format version")),
    };
    if !(0.0..=f64::from(u32::MAX)).contains(&v) {
        return Err(p.error(
            &t,
            ErrorKind::Syntax,
            format!("bad file format version {v}"),
        ));
    }
    // As OSL reads it: major is the integer part, minor the rounded hundredths.
    let major = v.trunc();
    let minor = (100.0 * (v - major) + 0.5).trunc();
    p.end_line("the end of the version line")?;
    Ok(Version {
        major: major as u32,
        minor: minor as u32,
    })
}

fn shader_line(p: &mut Parser<'_>) -> Result<(ShaderType, String, Vec<Hint>), OsoError> {
    let t = p.next()?;
    let Tok::Ident(word) = t.tok else {
        return Err(p.unexpected(&t, "the shader type"));
    };
    let ty = ShaderType::from_name(word).ok_or_else(|| {
        p.error(
            &t,
            ErrorKind::Syntax,
            format!(
                "unknown shader type `{word}` (expected shader, surface, displacement, volume or light)"
            ),
        )
    })?;
    let t = p.next()?;
    let Tok::Ident(name) = t.tok else {
        return Err(p.unexpected(&t, "the shader name"));
    };
    let hints = p.hints()?;
    p.end_line("shader hints or the end of the shader line")?;
    Ok((ty, name.to_string(), hints))
}
