//! Pixels for the embedding application, as the `nsi` crate's `output` feature gives them:
//! set `drivername` to [`FERRIS_F32`] (or another `ferris_*` type) on an output driver and
//! pass closures as `callback.open`, `callback.write` and `callback.finish`:
//!
//! ```no_run
//! let (write, finish) = nodal::output::AccumulatingCallbacks::<f32>::new(
//!     |_name, width, height, format, pixels| {
//!         assert_eq!(pixels.len(), width * height * format.channels());
//!         nodal::output::Error::None
//!     },
//! );
//! # let ctx = nodal::Context::new(None).unwrap();
//! ctx.set_attribute(
//!     "driver",
//!     &[
//!         nodal::string!("drivername", nodal::output::FERRIS_F32),
//!         nodal::callback!("callback.write", write),
//!         nodal::callback!("callback.finish", finish),
//!     ],
//! );
//! ```

use crate::callback::CallbackPtr;
use nodal_nsi::Pointer;
pub use nodal_render::output::callback::{
    AccumulatingCallbacks, Error, FERRIS_F32, FERRIS_I8, FERRIS_I16, FERRIS_I32, FERRIS_U8,
    FERRIS_U16, FERRIS_U32, FinishCallback, Layer, LayerDepth, OpenCallback, PixelFormat,
    PixelType, WriteCallback,
};

impl CallbackPtr for OpenCallback {
    fn to_pointer(self) -> Pointer {
        Pointer::new(self)
    }
}

impl<T: PixelType> CallbackPtr for WriteCallback<T> {
    fn to_pointer(self) -> Pointer {
        Pointer::new(self)
    }
}

impl CallbackPtr for FinishCallback {
    fn to_pointer(self) -> Pointer {
        Pointer::new(self)
    }
}
