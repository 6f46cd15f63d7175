//! `Evaluate`: splicing the commands of another stream (a file or an in-memory buffer) into
//! the current one, in place.
//!
//! Nested `Evaluate`s inside an evaluated stream are expanded here rather than handed to
//! the sink, so that one function sees the whole include chain and can stop a file that
//! includes itself. Everything else goes to the sink with the location it was read from.

use crate::arg::{self, Arg, Pointer, Values};
use crate::ascii::Reader;
use crate::command::{Command, CommandSink};
use crate::diagnostic::{Code, Diagnostic, Level, Location, Report};
use crate::expand::{expand_env, replace_nsidir};
use crate::nsi_str::NsiStr;
use std::borrow::Cow;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// How deep evaluated streams may nest. Real scenes nest a few levels; the limit stops an
/// include cycle that the path check cannot see (the same file reached through a hard link).
pub const MAX_DEPTH: usize = 64;

/// The source name of an evaluated in-memory buffer.
pub const BUFFER_SOURCE: &str = "<buffer>";

/// Carries out one `Evaluate` call. `origin` is where the call itself was read from (if it
/// came from a stream); it locates errors about the call and gives `${NSIDIR}` its meaning
/// for the call's own `filename`.
///
/// Arguments: `type` (`apistream`; `lua` and `dynamiclibrary` are reported as not supported
/// yet), `filename` or `buffer` (a string holding the stream, or a pointer to a `Vec<u8>`,
/// `Arc<[u8]>`, `Box<[u8]>`, `String`, `Arc<str>` or `&'static [u8]`/`&'static str`),
/// `size` (bytes of `buffer` to read) and `replacensidir` (default 1).
pub fn evaluate(
    args: &[Arg],
    origin: Option<&Location>,
    sink: &mut dyn CommandSink,
    report: &dyn Report,
) {
    // The stream the call was read from is the first link of the chain: a file that
    // evaluates itself is stopped before its commands are applied a second time.
    let mut chain: Vec<Frame> = origin
        .filter(|o| directory_of(&o.source).is_some())
        .map(|o| Frame {
            name: o.source.to_string(),
            canonical: std::fs::canonicalize(&*o.source).ok(),
        })
        .into_iter()
        .collect();
    Evaluator {
        sink,
        report,
        chain: &mut chain,
    }
    .run(args, origin);
}

/// A sink for a stream file read as `Evaluate` reads one (as `renderdl FILE` does): its
/// strings' `${NSIDIR}` is the file's directory. Streams that are no file (`<stdin>`)
/// pass through unchanged.
pub struct NsidirSink<'a> {
    dir: Option<Vec<u8>>,
    sink: &'a mut dyn CommandSink,
}

impl<'a> NsidirSink<'a> {
    /// For the stream named `source` (a path, or `<stdin>`).
    pub fn new(source: &str, sink: &'a mut dyn CommandSink) -> NsidirSink<'a> {
        NsidirSink {
            dir: directory_of(source),
            sink,
        }
    }
}

impl CommandSink for NsidirSink<'_> {
    fn command(&mut self, mut command: Command, origin: Option<&Location>) {
        if let Some(dir) = &self.dir {
            replace_nsidir_in(&mut command, dir);
        }
        self.sink.command(command, origin);
    }
}

/// One stream being read, for the include chain.
struct Frame {
    name: String,
    /// The canonical path of a file, to recognise it when reached again by another name.
    canonical: Option<PathBuf>,
}

struct Evaluator<'a> {
    sink: &'a mut dyn CommandSink,
    report: &'a dyn Report,
    chain: &'a mut Vec<Frame>,
}

enum Source<'b> {
    File { written: NsiStr, path: PathBuf },
    Buffer(&'b [u8]),
}

impl Evaluator<'_> {
    fn error(&self, origin: Option<&Location>, code: Code, message: String) {
        self.report
            .report(Diagnostic::new(Level::Error, code, message).at(origin));
    }

    fn warning(&self, origin: Option<&Location>, code: Code, message: String) {
        self.report
            .report(Diagnostic::new(Level::Warning, code, message).at(origin));
    }

    fn run(&mut self, args: &[Arg], origin: Option<&Location>) {
        let ty = match string_arg(args, "type") {
            Ok(Some(t)) => t,
            Ok(None) => {
                return self.error(
                    origin,
                    Code::MISSING_ARGUMENT,
                    "Evaluate needs a \"type\" argument (apistream, lua or dynamiclibrary)".into(),
                );
            }
            Err(e) => return self.error(origin, Code::INVALID_ARGUMENT, format!("Evaluate: {e}")),
        };
        match ty.as_bytes() {
            b"apistream" => {}
            b"lua" | b"dynamiclibrary" => {
                return self.error(
                    origin,
                    Code::NOT_AVAILABLE,
                    format!(
                        "Evaluate of type \"{ty}\" is not supported yet; only \"apistream\" is"
                    ),
                );
            }
            _ => {
                return self.error(
                    origin,
                    Code::UNKNOWN_VALUE,
                    format!(
                        "unknown Evaluate type \"{ty}\": expected apistream, lua or dynamiclibrary"
                    ),
                );
            }
        }
        let replace_dir = match int_arg(args, "replacensidir") {
            Ok(v) => v.unwrap_or(1) != 0,
            Err(e) => {
                self.error(origin, Code::INVALID_ARGUMENT, format!("Evaluate: {e}"));
                true
            }
        };
        let filename = match string_arg(args, "filename") {
            Ok(f) => f,
            Err(e) => return self.error(origin, Code::INVALID_ARGUMENT, format!("Evaluate: {e}")),
        };
        let buffer = arg::find(args, "buffer");
        let source = match (filename, buffer) {
            (Some(f), b) => {
                if b.is_some() {
                    self.warning(
                        origin,
                        Code::INVALID_ARGUMENT,
                        "Evaluate has both \"filename\" and \"buffer\"; reading the file only"
                            .into(),
                    );
                }
                self.file_source(f, origin, replace_dir)
            }
            (None, Some(b)) => match buffer_bytes(b).and_then(|bytes| sized(args, bytes)) {
                Ok(bytes) => Source::Buffer(bytes),
                Err(e) => {
                    return self.error(origin, Code::INVALID_ARGUMENT, format!("Evaluate: {e}"));
                }
            },
            (None, None) => {
                return self.error(
                    origin,
                    Code::MISSING_ARGUMENT,
                    "Evaluate of type \"apistream\" needs a \"filename\" or a \"buffer\"".into(),
                );
            }
        };
        self.read(source, origin, replace_dir);
    }

    /// The file an `Evaluate` names: `${NSIDIR}` is the directory of the stream the call
    /// came from, then `${VAR}` comes from the environment.
    fn file_source(
        &self,
        written: &NsiStr,
        origin: Option<&Location>,
        replace_dir: bool,
    ) -> Source<'static> {
        let mut name: Cow<'_, [u8]> = Cow::Borrowed(written.as_bytes());
        if replace_dir && let Some(dir) = origin.and_then(|o| directory_of(&o.source)) {
            name = Cow::Owned(replace_nsidir(&name, &dir).into_owned());
        }
        let name = expand_env(&name).into_owned();
        Source::File {
            written: written.clone(),
            path: path_from_bytes(&name),
        }
    }

    fn chain_text(&self, last: &str) -> String {
        let mut names: Vec<&str> = self.chain.iter().map(|f| f.name.as_str()).collect();
        names.push(last);
        names.join(" → ")
    }

    fn read(&mut self, source: Source<'_>, origin: Option<&Location>, replace_dir: bool) {
        let (name, canonical, nsidir, input): (String, _, _, Box<dyn std::io::Read + '_>) =
            match source {
                Source::Buffer(bytes) => (BUFFER_SOURCE.to_string(), None, None, Box::new(bytes)),
                Source::File { written, path } => {
                    let shown = path.to_string_lossy().into_owned();
                    let also = if written.as_bytes() != shown.as_bytes() {
                        format!(" (written \"{written}\")")
                    } else {
                        String::new()
                    };
                    let opened = std::fs::metadata(&path).and_then(|m| {
                        if m.is_dir() {
                            Err(std::io::Error::other("it is a directory"))
                        } else {
                            std::fs::File::open(&path)
                        }
                    });
                    let file = match opened {
                        Ok(f) => f,
                        Err(e) => {
                            return self.error(
                                origin,
                                Code::IO,
                                format!("Evaluate: cannot read \"{shown}\"{also}: {e}"),
                            );
                        }
                    };
                    let canonical = std::fs::canonicalize(&path).ok();
                    let nsidir = replace_dir.then(|| directory_of(&shown)).flatten();
                    (shown, canonical, nsidir, Box::new(file))
                }
            };
        if canonical.is_some() && self.chain.iter().any(|f| f.canonical == canonical) {
            return self.error(
                origin,
                Code::INVALID_ARGUMENT,
                format!(
                    "Evaluate: \"{name}\" includes itself: {}",
                    self.chain_text(&name)
                ),
            );
        }
        if self.chain.len() >= MAX_DEPTH {
            return self.error(
                origin,
                Code::INVALID_ARGUMENT,
                format!(
                    "Evaluate: streams nest deeper than {MAX_DEPTH} levels: {}",
                    self.chain_text(&name)
                ),
            );
        }
        self.chain.push(Frame {
            name: name.clone(),
            canonical,
        });
        let report = self.report;
        let mut reader = Reader::new(input, &name, report);
        while let Some((mut cmd, loc)) = reader.next_command() {
            if let Some(dir) = &nsidir {
                replace_nsidir_in(&mut cmd, dir);
            }
            match cmd {
                Command::Evaluate { args } => self.run(&args, Some(&loc)),
                cmd => self.sink.command(cmd, Some(&loc)),
            }
        }
        self.chain.pop();
    }
}

/// The directory of a stream's source, or `None` for sources that are not files
/// (`<stdin>`, `<buffer>`). A bare file name lives in `.`.
fn directory_of(source: &str) -> Option<Vec<u8>> {
    if source.starts_with('<') && source.ends_with('>') {
        return None;
    }
    let dir = Path::new(source).parent()?;
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    Some(dir.as_os_str().as_encoded_bytes().to_vec())
}

#[cfg(unix)]
fn path_from_bytes(bytes: &[u8]) -> PathBuf {
    use std::os::unix::ffi::OsStrExt;
    PathBuf::from(std::ffi::OsStr::from_bytes(bytes))
}

#[cfg(not(unix))]
fn path_from_bytes(bytes: &[u8]) -> PathBuf {
    PathBuf::from(String::from_utf8_lossy(bytes).into_owned())
}

/// Rewrites `${NSIDIR}` in every string value of a command read from a file.
fn replace_nsidir_in(cmd: &mut Command, dir: &[u8]) {
    let args = match cmd {
        Command::Begin { args }
        | Command::Create { args, .. }
        | Command::Delete { args, .. }
        | Command::Rename { args, .. }
        | Command::SetAttribute { args, .. }
        | Command::SetAttributeAtTime { args, .. }
        | Command::Connect { args, .. }
        | Command::Evaluate { args }
        | Command::RenderControl { args } => args,
        Command::End | Command::DeleteAttribute { .. } | Command::Disconnect { .. } => return,
    };
    for a in args.iter_mut() {
        let Some(strings) = a.as_strings() else {
            continue;
        };
        if !strings
            .iter()
            .any(|s| memchr::memmem::find(s.as_bytes(), b"${NSIDIR}").is_some())
        {
            continue;
        }
        let replaced: Arc<[NsiStr]> = strings
            .iter()
            .map(|s| NsiStr::new(replace_nsidir(s.as_bytes(), dir)))
            .collect();
        // Same type, count and layout as the argument just read, so this cannot fail.
        if let Ok(new) = Arg::with_layout(
            a.name().clone(),
            a.ty(),
            a.count(),
            a.is_array().then_some(a.array_length()),
            a.flags(),
            Values::String(replaced),
        ) {
            *a = new;
        }
    }
}

/// A single string argument, if present.
fn string_arg<'a>(args: &'a [Arg], name: &str) -> Result<Option<&'a NsiStr>, String> {
    let Some(a) = arg::find(args, name) else {
        return Ok(None);
    };
    match a.as_strings() {
        Some([s]) => Ok(Some(s)),
        _ => Err(format!(
            "argument \"{name}\" must be one string, got {}",
            a.layout()
        )),
    }
}

/// A single int or int64 argument, if present.
fn int_arg(args: &[Arg], name: &str) -> Result<Option<i64>, String> {
    let Some(a) = arg::find(args, name) else {
        return Ok(None);
    };
    match (a.as_i32(), a.as_i64()) {
        (Some([v]), _) => Ok(Some(i64::from(*v))),
        (_, Some([v])) => Ok(Some(*v)),
        _ => Err(format!(
            "argument \"{name}\" must be one int, got {}",
            a.layout()
        )),
    }
}

/// The bytes of a `buffer` argument: a string value, or a pointer to owned bytes.
fn buffer_bytes(a: &Arg) -> Result<&[u8], String> {
    if let Some([s]) = a.as_strings() {
        return Ok(s.as_bytes());
    }
    if let Some([p]) = a.as_pointers() {
        return pointer_bytes(p).ok_or_else(|| {
            "argument \"buffer\" points at something other than bytes (Vec<u8>, Arc<[u8]>, \
             Box<[u8]>, String, Arc<str>, &'static [u8] or &'static str)"
                .to_string()
        });
    }
    Err(format!(
        "argument \"buffer\" must be one string or one pointer, got {}",
        a.layout()
    ))
}

fn pointer_bytes(p: &Pointer) -> Option<&[u8]> {
    if let Some(v) = p.downcast_ref::<Vec<u8>>() {
        return Some(v);
    }
    if let Some(v) = p.downcast_ref::<Arc<[u8]>>() {
        return Some(v);
    }
    if let Some(v) = p.downcast_ref::<Box<[u8]>>() {
        return Some(v);
    }
    if let Some(v) = p.downcast_ref::<String>() {
        return Some(v.as_bytes());
    }
    if let Some(v) = p.downcast_ref::<Arc<str>>() {
        return Some(v.as_bytes());
    }
    if let Some(v) = p.downcast_ref::<&'static [u8]>() {
        return Some(v);
    }
    if let Some(v) = p.downcast_ref::<&'static str>() {
        return Some(v.as_bytes());
    }
    None
}

/// Applies `size`: at most the buffer's own length, since reading past it is what a C
/// caller's wrong size would do and Rust knows better.
fn sized<'b>(args: &[Arg], bytes: &'b [u8]) -> Result<&'b [u8], String> {
    let Some(size) = int_arg(args, "size")? else {
        return Ok(bytes);
    };
    match usize::try_from(size) {
        Ok(n) if n <= bytes.len() => Ok(&bytes[..n]),
        Ok(n) => Err(format!(
            "argument \"size\" is {n} but the buffer holds only {} bytes",
            bytes.len()
        )),
        Err(_) => Err(format!("argument \"size\" is negative ({size})")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::diagnostic::Collect;

    fn s(name: &str, v: &str) -> Arg {
        Arg::string(name, &[v])
    }

    fn run(args: &[Arg]) -> (Vec<Command>, Vec<Diagnostic>) {
        let report = Collect::default();
        let mut out = Vec::new();
        evaluate(args, None, &mut out, &report);
        (out, report.take())
    }

    #[test]
    fn string_buffer_is_read() {
        let (cmds, diags) = run(&[
            s("type", "apistream"),
            s(
                "buffer",
                "Create \"a\" \"mesh\"\nConnect \"a\" \"\" \".root\" \"objects\"\n",
            ),
        ]);
        assert!(diags.is_empty(), "{diags:?}");
        assert_eq!(cmds.len(), 2);
        assert_eq!(cmds[0].keyword(), "Create");
    }

    #[test]
    fn pointer_buffer_with_size() {
        let text = b"Create \"a\" \"mesh\"\nCreate \"b\" \"mesh\"\n".to_vec();
        let first = "Create \"a\" \"mesh\"\n".len() as i32;
        let (cmds, diags) = run(&[
            s("type", "apistream"),
            Arg::pointer("buffer", &[Pointer::new(text)]),
            Arg::integer("size", &[first]),
        ]);
        assert!(diags.is_empty(), "{diags:?}");
        assert_eq!(cmds.len(), 1);
    }

    #[test]
    fn oversized_size_is_an_error() {
        let (cmds, diags) = run(&[
            s("type", "apistream"),
            Arg::pointer("buffer", &[Pointer::new(Arc::<[u8]>::from(&b"End"[..]))]),
            Arg::int64("size", &[100]),
        ]);
        assert!(cmds.is_empty());
        assert_eq!(diags.len(), 1);
        assert!(diags[0].message.contains("holds only 3 bytes"), "{diags:?}");
    }

    #[test]
    fn unsupported_types_say_so() {
        for ty in ["lua", "dynamiclibrary"] {
            let (_, diags) = run(&[s("type", ty), s("filename", "x")]);
            assert_eq!(diags.len(), 1);
            assert_eq!(diags[0].code, Code::NOT_AVAILABLE);
            assert!(diags[0].message.contains("not supported yet"));
        }
        let (_, diags) = run(&[s("filename", "x")]);
        assert_eq!(diags[0].code, Code::MISSING_ARGUMENT);
        let (_, diags) = run(&[s("type", "archive"), s("filename", "x")]);
        assert_eq!(diags[0].code, Code::UNKNOWN_VALUE);
    }

    #[test]
    fn directory_of_sources() {
        assert_eq!(directory_of("<stdin>"), None);
        assert_eq!(directory_of("a.nsi").as_deref(), Some(&b"."[..]));
        assert_eq!(directory_of("x/y/a.nsi").as_deref(), Some(&b"x/y"[..]));
    }
}
