//! The embedding API: [`Context`], shaped like the `nsi` crate 0.10's so that code written
//! for it ports by changing the crate name (`use nodal as nsi;`).

use crate::callback::{ErrorCallback, RenderStatus, StatusCallback};
use crate::node::Action;
use crate::render_job::{Scene, tell};
use crate::stream::Stream;
use nodal_nsi::{Arg, Code, Command, CommandSink, Diagnostic, Level, NsiStr, Report, arg};
use std::collections::HashSet;
use std::fmt;
use std::hash::{Hash, Hasher};
use std::io::Write;
use std::marker::PhantomData;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::{Arc, Mutex, MutexGuard};

/// An NSI context: a scene being described to the renderer (`type` `render`, the default)
/// or a stream of the calls being written out (`type` `apistream`).
///
/// Cheap to clone (clones share the context) and usable from any number of threads at
/// once; the calls of each thread keep their order. Dropping the last clone ends the
/// context, which finishes and flushes an apistream's output.
///
/// No call returns an error. Problems go to the context's error handler with a level, a
/// numeric code and a message, and the call does what it still can: an invalid argument
/// is dropped, the rest of the call applies, and every later call works as before.
///
/// The lifetime exists only so that code naming `nsi::Context<'a>` compiles. The `nsi`
/// crate ties referenced data to it; Nodal copies all argument data at call time and
/// keeps only the address of a [`Reference`](crate::Reference), so nothing is borrowed.
///
/// The error handler runs inside the call that raised the message, while the context is
/// locked: it must not call back into the same context.
pub struct Context<'a> {
    inner: Arc<Inner>,
    _lifetime: PhantomData<fn(&'a ()) -> &'a ()>,
}

pub(crate) struct Inner {
    /// `render` or `apistream`, kept apart from the backend so that `Debug` need not lock.
    kind: &'static str,
    handler: Arc<Handler>,
    backend: Mutex<Backend>,
}

enum Backend {
    Render(Box<Scene>),
    Stream(Stream),
}

impl Context<'_> {
    /// A handle on an existing context (for callbacks called from render threads).
    pub(crate) fn from_inner(inner: Arc<Inner>) -> Self {
        Context {
            inner,
            _lifetime: PhantomData,
        }
    }
}

impl Clone for Context<'_> {
    fn clone(&self) -> Self {
        Context {
            inner: self.inner.clone(),
            _lifetime: PhantomData,
        }
    }
}

/// Identity: two clones of one context are equal.
impl PartialEq for Context<'_> {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.inner, &other.inner)
    }
}

impl Eq for Context<'_> {}

impl Hash for Context<'_> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        Arc::as_ptr(&self.inner).hash(state)
    }
}

impl fmt::Debug for Context<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Context")
            .field("type", &self.inner.kind)
            .finish()
    }
}

/// Where the context's messages go: the user's [`ErrorCallback`], or stderr.
pub(crate) struct Handler {
    callback: Option<ErrorCallback>,
}

impl Report for Handler {
    fn report(&self, d: Diagnostic) {
        let message = d.located_message();
        match &self.callback {
            Some(cb) => {
                let level = match d.level {
                    Level::Message => log::Level::Trace,
                    Level::Info => log::Level::Info,
                    Level::Warning => log::Level::Warn,
                    Level::Error => log::Level::Error,
                };
                // A panicking handler would otherwise unwind through the engine in the
                // middle of an edit. The panic hook has already printed the panic.
                let _ = catch_unwind(AssertUnwindSafe(|| cb.call(level, d.code.0, &message)));
            }
            None => {
                let mut err = std::io::stderr().lock();
                // `Message` is output such as a shader's printf, which brings its own
                // newlines and is shown as is (the manual's default handler does the same).
                let _ = match d.level {
                    Level::Message => write!(err, "{message}"),
                    level => writeln!(err, "{level}: {message}"),
                };
            }
        }
    }
}

fn error(report: &dyn Report, code: Code, message: String) {
    report.report(Diagnostic::new(Level::Error, code, message));
}

fn warning(report: &dyn Report, code: Code, message: String) {
    report.report(Diagnostic::new(Level::Warning, code, message));
}

/// The valid arguments of a call, each name once (the last one given wins, as `nsi.h`
/// callers such as the `nsi` crate rely on). Invalid ones are reported and dropped.
fn checked(report: &dyn Report, call: &str, args: &[Arg]) -> Vec<Arg> {
    let mut seen: HashSet<&NsiStr> = HashSet::with_capacity(args.len());
    let mut last = vec![false; args.len()];
    for (i, a) in args.iter().enumerate().rev() {
        last[i] = seen.insert(a.name());
    }
    let mut out = Vec::with_capacity(args.len());
    for (a, _) in args.iter().zip(last).filter(|(_, last)| *last) {
        match a.validate() {
            Ok(()) => out.push(a.clone()),
            Err(e) => error(report, Code::INVALID_ARGUMENT, format!("{call}: {e}")),
        }
    }
    out
}

/// A Begin option that must be one string.
fn begin_string(report: &dyn Report, args: &[Arg], name: &str) -> Option<String> {
    let a = arg::find(args, name)?;
    match a.as_strings() {
        Some([s]) => Some(s.lossy().into_owned()),
        _ => {
            error(
                report,
                Code::INVALID_ARGUMENT,
                format!(
                    "Begin: argument \"{name}\" must be one string, got {}; ignored",
                    a.layout()
                ),
            );
            None
        }
    }
}

/// The last of several spellings of one option.
fn last_of<'a>(args: &'a [Arg], names: &[&str]) -> Option<&'a str> {
    args.iter()
        .rev()
        .find(|a| names.iter().any(|n| a.name() == *n))
        .and_then(|a| a.name().to_str())
}

impl<'a> Context<'a> {
    /// Begins a context (`NSIBegin`).
    ///
    /// Arguments: `type` (`render`, the default, or `apistream`); for `apistream`,
    /// `streamfilename` (a path, `stdout` or `stderr`), `streamformat` (`nsi`; `binarynsi`
    /// and `autonsi` write ASCII until the binary writer exists) and `stream.compression`
    /// or `streamcompression` (`gzip`); `errorhandler`, a
    /// `callback!("errorhandler", ErrorCallback::new(..))`. Without one, messages are
    /// printed to stderr as `level: message`.
    ///
    /// Returns `None` (after telling the error handler why) only when an apistream cannot
    /// be opened or has no `streamfilename`. Other problems are reported and the context
    /// is made with the defaults for what was wrong.
    pub fn new(args: Option<&[Arg]>) -> Option<Context<'a>> {
        let args = args.unwrap_or(&[]);
        let (handler, handler_problem) = error_handler(args);
        let handler = Arc::new(handler);
        let report: &dyn Report = &*handler;
        if let Some(problem) = handler_problem {
            error(report, Code::INVALID_ARGUMENT, problem);
        }
        let args = checked(report, "Begin", args);
        let apistream = match begin_string(report, &args, "type").as_deref() {
            None | Some("render") => false,
            Some("apistream") => true,
            Some(other) => {
                error(
                    report,
                    Code::UNKNOWN_VALUE,
                    format!(
                        "Begin: unknown context type \"{other}\": expected render or apistream; \
                         making a render context"
                    ),
                );
                false
            }
        };
        let backend = if apistream {
            Backend::Stream(open_stream(report, &args)?)
        } else {
            if arg::find(&args, "streamfilename").is_some() {
                warning(
                    report,
                    Code::INVALID_ARGUMENT,
                    "Begin: \"streamfilename\" is ignored without \"type\" \"apistream\"; \
                     this context renders"
                        .into(),
                );
            }
            Backend::Render(Box::new(Scene::new(handler.clone())))
        };
        Some(Context {
            inner: Arc::new(Inner {
                kind: if apistream { "apistream" } else { "render" },
                handler,
                backend: Mutex::new(backend),
            }),
            _lifetime: PhantomData,
        })
    }

    fn report(&self) -> &dyn Report {
        &*self.inner.handler
    }

    fn checked(&self, call: &str, subject: &str, args: &[Arg]) -> Vec<Arg> {
        checked(self.report(), &format!("{call} \"{subject}\""), args)
    }

    fn apply(&self, cmd: Command) {
        let mut backend = self.inner.lock();
        match &mut *backend {
            Backend::Render(scene) => scene.engine.command(cmd, None),
            Backend::Stream(stream) => stream.write(&cmd, self.report()),
        }
    }

    /// Creates a node of `node_type` (any string: the constants in [`node`](crate::node)
    /// or a type of the renderer's own).
    pub fn create(&self, handle: &str, node_type: &str, args: Option<&[Arg]>) {
        let args = self.checked("Create", handle, args.unwrap_or(&[]));
        self.apply(Command::Create {
            handle: handle.into(),
            node_type: node_type.into(),
            args,
        });
    }

    /// Deletes a node and its connections; `recursive` (int) also deletes what feeds it.
    pub fn delete(&self, handle: &str, args: Option<&[Arg]>) {
        let args = self.checked("Delete", handle, args.unwrap_or(&[]));
        self.apply(Command::Delete {
            handle: handle.into(),
            args,
        });
    }

    /// Gives a node a new handle, keeping its attributes and connections (`NSIRename` of
    /// the 2018 manual; the `nsi` crate has no such method).
    pub fn rename(&self, old_handle: &str, new_handle: &str, args: Option<&[Arg]>) {
        let args = self.checked("Rename", old_handle, args.unwrap_or(&[]));
        self.apply(Command::Rename {
            from: old_handle.into(),
            to: new_handle.into(),
            args,
        });
    }

    /// Sets attributes, replacing earlier values and all time samples.
    pub fn set_attribute(&self, handle: &str, args: &[Arg]) {
        let args = self.checked("SetAttribute", handle, args);
        self.apply(Command::SetAttribute {
            handle: handle.into(),
            args,
        });
    }

    /// Sets one time sample of attributes (motion blur).
    pub fn set_attribute_at_time(&self, handle: &str, time: f64, args: &[Arg]) {
        let args = self.checked("SetAttributeAtTime", handle, args);
        self.apply(Command::SetAttributeAtTime {
            handle: handle.into(),
            time,
            args,
        });
    }

    /// Resets an attribute to its default, removing all its time samples.
    pub fn delete_attribute(&self, handle: &str, name: &str) {
        self.apply(Command::DeleteAttribute {
            handle: handle.into(),
            name: name.into(),
        });
    }

    /// Connects `from` (or its attribute `from_attr`) to the attribute `to_attr` of `to`
    /// (`""`: the node itself). Arguments: `value`, `priority`, `strength`, `index`.
    pub fn connect(
        &self,
        from: &str,
        from_attr: Option<&str>,
        to: &str,
        to_attr: &str,
        args: Option<&[Arg]>,
    ) {
        let args = self.checked("Connect", from, args.unwrap_or(&[]));
        self.apply(Command::Connect {
            from: from.into(),
            from_attr: from_attr.unwrap_or("").into(),
            to: to.into(),
            to_attr: to_attr.into(),
            args,
        });
    }

    /// Removes a connection; either handle may be [`ALL`](crate::ALL).
    pub fn disconnect(&self, from: &str, from_attr: Option<&str>, to: &str, to_attr: &str) {
        self.apply(Command::Disconnect {
            from: from.into(),
            from_attr: from_attr.unwrap_or("").into(),
            to: to.into(),
            to_attr: to_attr.into(),
        });
    }

    /// Reads another stream into the scene: `type` `apistream` with `filename` (`${VAR}`
    /// expands from the environment) or `buffer`. A render context reads it now; an
    /// apistream context writes the call out.
    pub fn evaluate(&self, args: &[Arg]) {
        let args = checked(self.report(), "Evaluate", args);
        self.apply(Command::Evaluate { args });
    }

    /// Starts, waits for, synchronizes, suspends, resumes or stops rendering. Arguments:
    /// `progressive`, `interactive`, `frame`, and `callback`, a
    /// `callback!("callback", StatusCallback::new(..))` told of status changes.
    ///
    /// `start` brings the scene up to date with every call made before it and renders every
    /// view into its output drivers in the background: it returns at once; `wait` blocks
    /// until the frame is done; `stop` ends it (the scene stays); `suspend`/`resume` pause
    /// it between buckets. The status callback hears [`Completed`](RenderStatus::Completed)
    /// at the end of a frame, [`Aborted`](RenderStatus::Aborted) when it was stopped or had
    /// nothing to render. With `interactive` 1 the render stays alive: edits are held until
    /// `synchronize`, which (if they changed the scene) tells the callback
    /// [`Restarted`](RenderStatus::Restarted) and renders the new scene, ending with
    /// [`Synchronized`](RenderStatus::Synchronized).
    pub fn render_control(&self, action: Action, args: Option<&[Arg]>) {
        let args = args.unwrap_or(&[]);
        let status = match arg::find(args, "callback") {
            None => None,
            Some(a) => match a.as_pointers().and_then(|p| match p {
                [p] => p.downcast_ref::<StatusCallback>(),
                _ => None,
            }) {
                Some(cb) => Some(cb.clone()),
                None => {
                    error(
                        self.report(),
                        Code::INVALID_ARGUMENT,
                        format!(
                            "RenderControl \"{action}\": argument \"callback\" must be one \
                             StatusCallback; ignored"
                        ),
                    );
                    None
                }
            },
        };
        // The action is the call's own parameter and the callback stays with the context;
        // neither belongs in the command that is applied or streamed.
        let mut args: Vec<Arg> = self
            .checked("RenderControl", action.as_str(), args)
            .into_iter()
            .filter(|a| a.name() != "action" && a.name() != "callback")
            .collect();
        args.push(Arg::string("action", &[action.as_str()]));
        let flag = |name: &str| {
            arg::find(&args, name)
                .and_then(|a| a.as_i32())
                .is_some_and(|v| v.first().is_some_and(|&x| x != 0))
        };
        let (interactive, progressive) = (flag("interactive"), flag("progressive"));
        let frame = arg::find(&args, "frame").and_then(|a| match a.values() {
            nodal_nsi::Values::I32(v) => v.first().map(|&f| f64::from(f)),
            nodal_nsi::Values::F32(v) => v.first().map(|&f| f64::from(f)),
            nodal_nsi::Values::F64(v) => v.first().copied(),
            _ => None,
        });
        let weak = Arc::downgrade(&self.inner);
        let handler = self.inner.handler.clone();
        let (join, restart, refused) = {
            let mut backend = self.inner.lock();
            match &mut *backend {
                Backend::Render(scene) => {
                    scene.engine.command(Command::RenderControl { args }, None);
                    match action {
                        Action::Start => {
                            scene.engine.synchronize();
                            let started = scene.start(
                                weak.clone(),
                                handler.clone(),
                                interactive,
                                progressive,
                                frame,
                                status,
                            );
                            (None, false, !started)
                        }
                        Action::Synchronize => {
                            scene.engine.synchronize();
                            let restart = scene.needs_restart();
                            (
                                restart.then(|| scene.take_thread()).flatten(),
                                restart,
                                false,
                            )
                        }
                        Action::Wait => (scene.take_thread(), false, false),
                        Action::Stop => {
                            scene.stop();
                            (scene.take_thread(), false, false)
                        }
                        Action::Suspend => {
                            scene.suspend();
                            (None, false, false)
                        }
                        Action::Resume => {
                            scene.resume();
                            (None, false, false)
                        }
                    }
                }
                Backend::Stream(stream) => {
                    stream.write(&Command::RenderControl { args }, self.report());
                    stream.flush(self.report());
                    (None, false, false)
                }
            }
        };
        if refused {
            warning(
                self.report(),
                Code::INVALID_ARGUMENT,
                "RenderControl \"start\": a render is already running; stop or wait for it first"
                    .into(),
            );
        }
        // Joined outside the lock: the render thread's status callback may call back
        // into this context.
        if let Some(t) = join {
            let _ = t.join();
        }
        if restart {
            let callback = match &*self.inner.lock() {
                Backend::Render(scene) => scene.callback(),
                Backend::Stream(_) => None,
            };
            tell(&weak, &callback, RenderStatus::Restarted);
            if let Backend::Render(scene) = &mut *self.inner.lock() {
                scene.restart(weak, handler);
            }
        }
    }
}

impl Inner {
    /// A panic inside the engine (or a handler) must not make every later call panic.
    fn lock(&self) -> MutexGuard<'_, Backend> {
        self.backend.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Drop for Inner {
    fn drop(&mut self) {
        let backend = self.backend.get_mut().unwrap_or_else(|e| e.into_inner());
        match backend {
            Backend::Stream(stream) => stream.finish(&*self.handler),
            // NSIEnd: a render still running is stopped before the context goes.
            Backend::Render(scene) => scene.shutdown(),
        }
    }
}

/// The handler named by `errorhandler` (the last one given), or the stderr printer and
/// the reason the argument could not be used.
fn error_handler(args: &[Arg]) -> (Handler, Option<String>) {
    let Some(a) = arg::find(args, "errorhandler") else {
        return (Handler { callback: None }, None);
    };
    match a.as_pointers() {
        Some([p]) => match p.downcast_ref::<ErrorCallback>() {
            Some(cb) => (
                Handler {
                    callback: Some(cb.clone()),
                },
                None,
            ),
            None => (
                Handler { callback: None },
                Some(
                    "Begin: argument \"errorhandler\" is not an ErrorCallback; printing \
                     messages to stderr"
                        .into(),
                ),
            ),
        },
        _ => (
            Handler { callback: None },
            Some(format!(
                "Begin: argument \"errorhandler\" must be one ErrorCallback, got {}; printing \
                 messages to stderr",
                a.layout()
            )),
        ),
    }
}

fn open_stream(report: &dyn Report, args: &[Arg]) -> Option<Stream> {
    let Some(name) = begin_string(report, args, "streamfilename") else {
        error(
            report,
            Code::MISSING_ARGUMENT,
            "Begin: an apistream context needs \"streamfilename\" (a path, stdout or stderr)"
                .into(),
        );
        return None;
    };
    let binary_asked = match begin_string(report, args, "streamformat").as_deref() {
        None | Some("nsi") => false,
        Some("binarynsi") => true,
        // The manual's rule: ASCII for `.nsia`, binary otherwise.
        Some("autonsi") => !name.ends_with(".nsia"),
        Some(other) => {
            error(
                report,
                Code::UNKNOWN_VALUE,
                format!(
                    "Begin: unknown streamformat \"{other}\": expected nsi, binarynsi or \
                     autonsi; writing ASCII"
                ),
            );
            false
        }
    };
    if binary_asked {
        warning(
            report,
            Code::NOT_AVAILABLE,
            format!("Begin: binary NSI streams cannot be written yet; writing \"{name}\" as ASCII"),
        );
    }
    let gzip = match last_of(args, &["stream.compression", "streamcompression"]) {
        None => false,
        Some(option) => match begin_string(report, args, option).as_deref() {
            Some("gzip") => true,
            None | Some("") | Some("none") => false,
            Some(other) => {
                error(
                    report,
                    Code::UNKNOWN_VALUE,
                    format!(
                        "Begin: unknown stream compression \"{other}\": expected gzip; \
                         writing uncompressed"
                    ),
                );
                false
            }
        },
    };
    match Stream::open(&name, gzip) {
        Ok(s) => Some(s),
        Err(e) => {
            error(
                report,
                Code::IO,
                format!("Begin: cannot create apistream \"{name}\": {e}"),
            );
            None
        }
    }
}
