//! The `null` driver: accepts everything and keeps nothing (renders for statistics,
//! or outputs nobody reads). It still checks calls, so a renderer bug shows up here.

use super::driver::{DriverError, ImageDesc, OutputDriver, check_write};
use crate::camera::PixelRect;
use crate::film::PixelData;

#[derive(Debug, Default)]
pub struct NullDriver {
    image: Option<ImageDesc>,
    pixels_written: u64,
}

impl NullDriver {
    pub fn new() -> NullDriver {
        NullDriver::default()
    }

    pub fn pixels_written(&self) -> u64 {
        self.pixels_written
    }
}

impl OutputDriver for NullDriver {
    fn open(&mut self, image: &ImageDesc) -> Result<(), DriverError> {
        if self.image.is_some() {
            return Err(DriverError::State("open called twice"));
        }
        self.image = Some(image.clone());
        Ok(())
    }

    fn write(&mut self, rect: PixelRect, layers: &[PixelData]) -> Result<(), DriverError> {
        let image = self
            .image
            .as_ref()
            .ok_or(DriverError::State("write before open"))?;
        check_write(image, rect, layers)?;
        self.pixels_written += rect.area();
        Ok(())
    }

    fn finish(&mut self) -> Result<(), DriverError> {
        self.image
            .take()
            .map(|_| ())
            .ok_or(DriverError::State("finish before open"))
    }
}
