//! `clippingrange`: camera-space depths (distances along −Z) outside of which nothing
//! is seen.

use super::warning::Warning;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClippingRange {
    pub near: f64,
    pub far: f64,
}

impl Default for ClippingRange {
    /// Everything in front of the camera: no renderer-chosen epsilon, since camera rays
    /// start on no surface and cannot self-intersect.
    fn default() -> Self {
        ClippingRange {
            near: 0.0,
            far: f64::INFINITY,
        }
    }
}

impl ClippingRange {
    /// Needs `0 ≤ near < far`; `far` may be infinite.
    pub fn decode(range: Option<[f64; 2]>) -> (ClippingRange, Option<Warning>) {
        let Some([near, far]) = range else {
            return (ClippingRange::default(), None);
        };
        if near.is_nan() || far.is_nan() || near < 0.0 || near >= far || near.is_infinite() {
            let warning = Warning::new(
                "clippingrange",
                format!("[{near} {far}] is not 0 ≤ near < far; using [0 inf]"),
            );
            return (ClippingRange::default(), Some(warning));
        }
        (ClippingRange { near, far }, None)
    }
}
