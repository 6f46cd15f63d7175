//! One view of a frame: a camera path seen through one screen, its output layers, and the
//! drivers they feed. Broken chains are reported and skipped, never rendered half-way.

use super::params::{f64_1, f64s, i32_1, layer_params, screen_params, string};
use crate::camera::{
    Camera, ClippingRange, DepthOfField, DepthOfFieldParams, Projection, ProjectionParams, Screen,
};
use crate::output::callback::{self, FinishCallback, OpenCallback, PixelType, WriteCallback};
use crate::output::{
    CallbackDriver, DriverError, ImageDesc, OutputDriver, OutputLayer, create_driver, image_desc,
};
use nodal_engine::attributes::Attributes;
use nodal_engine::snapshot::ViewRecord;
use nodal_nsi::Pointer;
use nodal_nsi::expand::expand_env;

/// One driver of a view with the layers it receives.
pub struct DriverSetup {
    pub handle: String,
    pub driver: Box<dyn OutputDriver>,
    pub desc: ImageDesc,
    /// Indices into [`ViewSetup::layers`], in the driver's `sortkey` order.
    pub layers: Vec<usize>,
}

pub struct ViewSetup {
    /// `camera path / screen`, for messages.
    pub name: String,
    pub camera: Camera,
    pub screen: Screen,
    pub layers: Vec<OutputLayer>,
    /// Per layer: the handles of its `lightset` (empty: every light).
    pub lightsets: Vec<Vec<String>>,
    pub drivers: Vec<DriverSetup>,
}

/// The `ferris_*` drivers call the closures given as `callback.open`, `callback.write`
/// and `callback.finish` on the driver node (`None`: not a callback driver).
fn callback_driver(
    drivername: &str,
    filename: &str,
    attrs: &Attributes,
) -> Option<Result<Box<dyn OutputDriver>, DriverError>> {
    fn pointer<'a>(attrs: &'a Attributes, name: &str) -> Option<&'a Pointer> {
        attrs.get(name)?.first().as_pointers()?.first()
    }
    fn driver<T: PixelType>(
        filename: &str,
        attrs: &Attributes,
    ) -> Result<Box<dyn OutputDriver>, DriverError> {
        let open = pointer(attrs, "callback.open")
            .and_then(|p| p.downcast_ref::<OpenCallback>())
            .cloned();
        let write = pointer(attrs, "callback.write")
            .and_then(|p| p.downcast_ref::<WriteCallback<T>>())
            .cloned();
        let finish = pointer(attrs, "callback.finish")
            .and_then(|p| p.downcast_ref::<FinishCallback>())
            .cloned();
        if write.is_none() && pointer(attrs, "callback.write").is_some() {
            return Err(DriverError::Invalid(
                "\"callback.write\" is a WriteCallback of another pixel type than the driver's"
                    .into(),
            ));
        }
        Ok(Box::new(CallbackDriver::<T>::new(
            filename, open, write, finish,
        )))
    }
    Some(match drivername {
        callback::FERRIS_F32 => driver::<f32>(filename, attrs),
        callback::FERRIS_U32 => driver::<u32>(filename, attrs),
        callback::FERRIS_I32 => driver::<i32>(filename, attrs),
        callback::FERRIS_U16 => driver::<u16>(filename, attrs),
        callback::FERRIS_I16 => driver::<i16>(filename, attrs),
        callback::FERRIS_U8 => driver::<u8>(filename, attrs),
        callback::FERRIS_I8 => driver::<i8>(filename, attrs),
        _ => return None,
    })
}

/// Builds a view, or explains why it cannot render. `warn` receives every problem that
/// does not stop it.
pub fn setup(
    view: &ViewRecord,
    tile_size: u32,
    warn: &mut dyn FnMut(String),
) -> Result<ViewSetup, String> {
    let path: Vec<String> = view
        .camera_path
        .iter()
        .map(|h| h.lossy().into_owned())
        .collect();
    let name = format!(
        "camera \"{}\" through screen \"{}\"",
        path.join(" > "),
        view.screen.handle
    );
    let (screen, warnings) = Screen::decode(&screen_params(&view.screen.attributes));
    for w in warnings {
        warn(format!("screen \"{}\": {w}", view.screen.handle));
    }
    let cam = &view.camera.attributes;
    let params = ProjectionParams {
        fov: f64_1(cam, "fov"),
        mapping: string(cam, "mapping"),
        horizontalfov: f64_1(cam, "horizontalfov"),
        eyeoffset: f64_1(cam, "eyeoffset"),
    };
    let (projection, ws) = Projection::decode_params(&view.camera_type.name(), &params)
        .ok_or_else(|| {
            format!(
                "{name}: {} cameras are not supported yet",
                view.camera_type.name()
            )
        })?;
    for w in ws {
        warn(format!("camera \"{}\": {w}", view.camera.handle));
    }
    let (dof, ws) = if matches!(projection, Projection::Perspective { .. }) {
        DepthOfField::decode(&DepthOfFieldParams {
            enable: i32_1(cam, "depthoffield.enable"),
            fstop: f64_1(cam, "depthoffield.fstop"),
            focallength: f64_1(cam, "depthoffield.focallength"),
            focaldistance: f64_1(cam, "depthoffield.focaldistance"),
            aperture_enable: i32_1(cam, "depthoffield.aperture.enable"),
            aperture_sides: i32_1(cam, "depthoffield.aperture.sides"),
            aperture_angle: f64_1(cam, "depthoffield.aperture.angle"),
            focallengthratio: f64_1(cam, "depthoffield.focallengthratio"),
        })
    } else {
        (None, Vec::new())
    };
    for w in ws {
        warn(format!("camera \"{}\": {w}", view.camera.handle));
    }
    let clip = f64s(cam, "clippingrange")
        .filter(|v| v.len() >= 2)
        .map(|v| [v[0], v[1]]);
    let (clipping, w) = ClippingRange::decode(clip);
    if let Some(w) = w {
        warn(format!("camera \"{}\": {w}", view.camera.handle));
    }
    let shutter = f64s(cam, "shutterrange")
        .filter(|v| v.len() >= 2)
        .map_or(0.0, |v| 0.5 * (v[0] + v[1]));
    let camera = Camera::new(projection, clipping, view.world.at(shutter), screen.clone())
        .map_err(|e| format!("{name}: {e}"))?
        .with_depth_of_field(dof);
    let mut layers = Vec::new();
    let mut lightsets = Vec::new();
    let mut drivers: Vec<(String, Box<dyn OutputDriver>, Vec<usize>)> = Vec::new();
    for l in &view.layers {
        let (layer, warnings) = OutputLayer::decode(&layer_params(&l.layer.attributes));
        for w in warnings {
            warn(format!("outputlayer \"{}\": {w}", l.layer.handle));
        }
        if l.drivers.is_empty() {
            warn(format!(
                "outputlayer \"{}\" of {name} has no output driver; it is not rendered",
                l.layer.handle
            ));
            continue;
        }
        let index = layers.len();
        layers.push(layer);
        lightsets.push(l.lightset.iter().map(|h| h.lossy().into_owned()).collect());
        for d in &l.drivers {
            let handle = d.handle.lossy().into_owned();
            if let Some(entry) = drivers.iter_mut().find(|(h, _, _)| *h == handle) {
                entry.2.push(index);
                continue;
            }
            let drivername = string(&d.attributes, "drivername").unwrap_or_default();
            let filename = string(&d.attributes, "imagefilename").unwrap_or_default();
            let filename = String::from_utf8_lossy(&expand_env(filename.as_bytes())).into_owned();
            match callback_driver(&drivername, &filename, &d.attributes)
                .unwrap_or_else(|| create_driver(&drivername, &filename))
            {
                Ok(driver) => drivers.push((handle, driver, vec![index])),
                Err(e) => warn(format!(
                    "outputdriver \"{handle}\": {e}; its layers are not written"
                )),
            }
        }
    }
    if drivers.is_empty() {
        return Err(format!(
            "{name} has no output layer with a working driver; it is not rendered"
        ));
    }
    let drivers = drivers
        .into_iter()
        .map(|(handle, driver, idx)| {
            let own: Vec<OutputLayer> = idx.iter().map(|&i| layers[i].clone()).collect();
            let (desc, order, warnings) = image_desc(&screen, &own, tile_size);
            for w in warnings {
                warn(format!("outputdriver \"{handle}\": {w}"));
            }
            DriverSetup {
                handle,
                driver,
                desc,
                layers: order.into_iter().map(|o| idx[o]).collect(),
            }
        })
        .collect();
    Ok(ViewSetup {
        name,
        camera,
        screen,
        layers,
        lightsets,
        drivers,
    })
}
