//! Reading node attributes of the engine's snapshot into the render modules' parameter
//! structs. Numbers are read leniently (a float where a double is documented, and so on);
//! what the modules then reject comes back as their warnings.

use crate::camera::ScreenParams;
use crate::output::OutputLayerParams;
use nodal_engine::attributes::{Attr, Attributes};
use nodal_nsi::Values;

fn values<'a>(a: &'a Attributes, name: &str) -> Option<&'a Values> {
    a.get(name).map(|attr: &Attr| attr.first().values())
}

/// Every number of an attribute as f64, whatever its numeric type.
pub fn f64s(a: &Attributes, name: &str) -> Option<Vec<f64>> {
    Some(match values(a, name)? {
        Values::F32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        Values::F64(v) => v.to_vec(),
        Values::I32(v) => v.iter().map(|&x| f64::from(x)).collect(),
        Values::I64(v) => v.iter().map(|&x| x as f64).collect(),
        Values::String(_) | Values::Pointer(_) => return None,
    })
}

/// Integers only (a float where an int is documented is not silently truncated).
pub fn i32s(a: &Attributes, name: &str) -> Option<Vec<i32>> {
    match values(a, name)? {
        Values::I32(v) => Some(v.to_vec()),
        Values::I64(v) => v.iter().map(|&x| i32::try_from(x).ok()).collect(),
        _ => None,
    }
}

pub fn f64_1(a: &Attributes, name: &str) -> Option<f64> {
    f64s(a, name).and_then(|v| v.first().copied())
}

pub fn i32_1(a: &Attributes, name: &str) -> Option<i32> {
    i32s(a, name).and_then(|v| v.first().copied())
}

pub fn string(a: &Attributes, name: &str) -> Option<String> {
    match values(a, name)? {
        Values::String(v) => v.first().map(|s| s.lossy().into_owned()),
        _ => None,
    }
}

fn pair<T: Copy>(v: &[T]) -> Option<[T; 2]> {
    (v.len() >= 2).then(|| [v[0], v[1]])
}

fn two_pairs<T: Copy>(v: &[T]) -> Option<[[T; 2]; 2]> {
    (v.len() >= 4).then(|| [[v[0], v[1]], [v[2], v[3]]])
}

pub fn screen_params(a: &Attributes) -> ScreenParams {
    let f32s = |n: &str| f64s(a, n).map(|v| v.into_iter().map(|x| x as f32).collect::<Vec<f32>>());
    ScreenParams {
        resolution: i32s(a, "resolution").as_deref().and_then(pair),
        oversampling: i32_1(a, "oversampling"),
        crop: f32s("crop").as_deref().and_then(two_pairs),
        prioritywindow: i32s(a, "prioritywindow").as_deref().and_then(two_pairs),
        screenwindow: f64s(a, "screenwindow").as_deref().and_then(two_pairs),
        overscan: i32s(a, "overscan").as_deref().and_then(two_pairs),
        pixelaspectratio: f64_1(a, "pixelaspectratio").map(|x| x as f32),
    }
}

pub fn layer_params(a: &Attributes) -> OutputLayerParams {
    OutputLayerParams {
        variablename: string(a, "variablename"),
        variablesource: string(a, "variablesource"),
        layername: string(a, "layername"),
        scalarformat: string(a, "scalarformat"),
        layertype: string(a, "layertype"),
        withalpha: i32_1(a, "withalpha"),
        dithering: i32_1(a, "dithering"),
        sortkey: i32_1(a, "sortkey"),
        filter: string(a, "filter"),
        filterwidth: f64_1(a, "filterwidth"),
        backgroundvalue: f64_1(a, "backgroundvalue").map(|x| x as f32),
    }
}
