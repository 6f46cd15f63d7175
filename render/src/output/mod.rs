//! Output layers and output drivers.

mod assemble;
pub mod callback;
mod driver;
mod exr;
mod layer;
mod null;

pub use assemble::image_desc;
pub use callback::CallbackDriver;
pub use driver::{DriverError, ImageDesc, ImageLayer, OutputDriver, check_write};
pub use exr::ExrDriver;
pub use layer::{OutputLayer, OutputLayerParams, VariableSource};
pub use null::NullDriver;

/// The driver for `outputdriver.drivername`, writing to `imagefilename`.
pub fn create_driver(
    drivername: &str,
    imagefilename: &str,
) -> Result<Box<dyn OutputDriver>, DriverError> {
    match drivername {
        "exr" => {
            if imagefilename.is_empty() {
                return Err(DriverError::Invalid(
                    "the exr driver needs an imagefilename".into(),
                ));
            }
            Ok(Box::new(ExrDriver::new(imagefilename)))
        }
        "null" => Ok(Box::new(NullDriver::new())),
        other => Err(DriverError::UnknownDriver(other.to_owned())),
    }
}
