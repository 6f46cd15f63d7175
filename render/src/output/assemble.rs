//! From the layers connected to one driver to the image it is opened with.

use super::driver::{ImageDesc, ImageLayer};
use super::layer::OutputLayer;
use crate::camera::{Screen, Warning};

/// The image for `layers` (all connected to one driver and one screen), and for each
/// image layer the index of its source in `layers`. Layers are ordered by `sortkey`,
/// lowest first, ties kept in the given order; a name already used on the driver gets
/// a `_2`, `_3`… suffix so no two layers write the same channels.
pub fn image_desc(
    screen: &Screen,
    layers: &[OutputLayer],
    tile_size: u32,
) -> (ImageDesc, Vec<usize>, Vec<Warning>) {
    let mut order: Vec<usize> = (0..layers.len()).collect();
    order.sort_by_key(|&i| layers[i].sort_key);
    let mut warnings = Vec::new();
    let mut used: Vec<String> = Vec::new();
    let mut image_layers = Vec::with_capacity(layers.len());
    for &i in &order {
        let l = &layers[i];
        let mut name = l.name.clone();
        let mut n = 2;
        while used.contains(&name) {
            name = format!("{}_{n}", l.name);
            n += 1;
        }
        if name != l.name {
            warnings.push(Warning::new(
                "layername",
                format!(
                    "{:?} is used twice on one driver; writing it as {name:?}",
                    l.name
                ),
            ));
        }
        used.push(name.clone());
        image_layers.push(ImageLayer {
            name,
            channels: l.channel_names().into_iter().map(str::to_owned).collect(),
            format: l.format,
        });
    }
    let desc = ImageDesc {
        resolution: screen.resolution,
        data_window: screen.data_window(),
        pixel_aspect_ratio: screen.pixel_aspect_ratio as f32,
        tile_size,
        layers: image_layers,
    };
    (desc, order, warnings)
}
