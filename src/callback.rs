//! Closures and references passed as `pointer` arguments, as the `nsi` crate 0.10 spells
//! them: [`ErrorCallback`] (`"errorhandler"` of [`Context::new`](crate::Context::new)),
//! [`StatusCallback`] (`"callback"` of
//! [`Context::render_control`](crate::Context::render_control)) and [`Reference`].
//!
//! Unlike the `nsi` crate, which must turn closures into C function pointers, Nodal keeps
//! them as Rust values inside a [`Pointer`], so they must be `Send + Sync + 'static`: they
//! may be called from any thread that uses the context.

use crate::Context;
use nodal_nsi::Pointer;
use std::fmt;
use std::pin::Pin;
use std::sync::Arc;

/// A value that a `callback!` argument carries.
pub trait CallbackPtr {
    fn to_pointer(self) -> Pointer;
}

/// Receives the context's messages: level, numeric message id (0 when none applies) and
/// the message, prefixed with the stream location when there is one.
///
/// NSI levels map to `log` levels as in the `nsi` crate: message → `Trace`, info → `Info`,
/// warning → `Warn`, error → `Error`.
#[derive(Clone)]
pub struct ErrorCallback(Arc<ErrorFn>);

type ErrorFn = dyn Fn(log::Level, i32, &str) + Send + Sync;

impl ErrorCallback {
    pub fn new<F>(f: F) -> ErrorCallback
    where
        F: Fn(log::Level, i32, &str) + Send + Sync + 'static,
    {
        ErrorCallback(Arc::new(f))
    }

    pub fn call(&self, level: log::Level, code: i32, message: &str) {
        (self.0)(level, code, message)
    }
}

impl fmt::Debug for ErrorCallback {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("ErrorCallback")
    }
}

impl CallbackPtr for ErrorCallback {
    fn to_pointer(self) -> Pointer {
        Pointer::new(self)
    }
}

/// The status of a render, as `NSIStoppingStatus` numbers it.
#[repr(i32)]
#[derive(Debug, Copy, Clone, PartialEq, Eq, Hash)]
pub enum RenderStatus {
    Completed = 0,
    Aborted = 1,
    Synchronized = 2,
    Restarted = 3,
}

/// Told when the status of a render changes.
#[derive(Clone)]
pub struct StatusCallback(Arc<StatusFn>);

type StatusFn = dyn Fn(&Context<'_>, RenderStatus) + Send + Sync;

impl StatusCallback {
    pub fn new<F>(f: F) -> StatusCallback
    where
        F: Fn(&Context<'_>, RenderStatus) + Send + Sync + 'static,
    {
        StatusCallback(Arc::new(f))
    }

    pub fn call(&self, context: &Context<'_>, status: RenderStatus) {
        (self.0)(context, status)
    }
}

impl fmt::Debug for StatusCallback {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("StatusCallback")
    }
}

impl CallbackPtr for StatusCallback {
    fn to_pointer(self) -> Pointer {
        Pointer::new(self)
    }
}

/// The address of data the caller owns, passed as a `pointer` attribute (`reference!`).
///
/// Nodal stores the address and never dereferences it, so unlike the `nsi` crate nothing
/// here is `unsafe`; the caller's data is theirs to keep alive for whoever does read it.
#[derive(Debug, Copy, Clone, PartialEq, Eq, Hash)]
pub struct Reference {
    address: usize,
}

/// Owners whose data does not move: what [`Reference::new`] accepts, as in the `nsi` crate.
pub trait StableDeref {
    fn stable_address(&self) -> usize;
}

impl<T: ?Sized> StableDeref for &Box<T> {
    fn stable_address(&self) -> usize {
        (&***self as *const T).cast::<()>() as usize
    }
}

impl<T: ?Sized> StableDeref for &Arc<T> {
    fn stable_address(&self) -> usize {
        Arc::as_ptr(self).cast::<()>() as usize
    }
}

impl<T: ?Sized> StableDeref for &Pin<Box<T>> {
    fn stable_address(&self) -> usize {
        (self.as_ref().get_ref() as *const T).cast::<()>() as usize
    }
}

impl Reference {
    pub fn new<S: StableDeref>(data: S) -> Reference {
        Reference {
            address: data.stable_address(),
        }
    }

    #[allow(clippy::borrowed_box)]
    pub fn from_box<T: ?Sized>(data: &Box<T>) -> Reference {
        Reference::new(data)
    }

    pub fn from_arc<T: ?Sized>(data: &Arc<T>) -> Reference {
        Reference::new(data)
    }

    pub fn from_pin_box<T: ?Sized>(data: &Pin<Box<T>>) -> Reference {
        Reference::new(data)
    }

    /// Any reference; whether its address stays valid is the caller's business.
    pub fn from_stable<T: ?Sized>(data: &T) -> Reference {
        Reference {
            address: (data as *const T).cast::<()>() as usize,
        }
    }

    pub fn address(&self) -> usize {
        self.address
    }
}

impl CallbackPtr for Reference {
    fn to_pointer(self) -> Pointer {
        Pointer::new(self)
    }
}
