//! The shader library (`shadevm/shaders/`, documented in its README), compiled into the
//! crate so a scene can name a library shader (`"shaderfilename" "lambert"`) without a
//! search path, and the renderer always has its default material.

use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

use crate::oso::{OsoFile, parse};

macro_rules! library {
    ($($name:literal),* $(,)?) => {
        /// Every library shader: name and `.oso` text.
        pub const SHADERS: &[(&str, &str)] = &[
            $(($name, include_str!(concat!("../shaders/", $name, ".oso"))),)*
        ];
    };
}

library!(
    "attributereader_color",
    "attributereader_float",
    "checker",
    "defaultsurface",
    "emitter",
    "environmentlight",
    "fbm",
    "glass",
    "hdrlight",
    "lambert",
    "metal",
    "plastic",
    "spotlight",
    "standardsurface",
    "texture",
    "uvcoord",
);

/// The material of geometry without a surface shader.
pub const DEFAULT_SURFACE: &str = "defaultsurface";

fn parsed() -> &'static HashMap<&'static str, Arc<OsoFile>> {
    static LIB: OnceLock<HashMap<&'static str, Arc<OsoFile>>> = OnceLock::new();
    LIB.get_or_init(|| {
        SHADERS
            .iter()
            .filter_map(|(name, text)| {
                let f = parse(text.as_bytes(), &format!("<library>/{name}.oso")).ok()?;
                Some((*name, Arc::new(f)))
            })
            .collect()
    })
}

/// A library shader by name (with or without `.oso`), parsed once.
pub fn get(name: &str) -> Option<Arc<OsoFile>> {
    let name = name.strip_suffix(".oso").unwrap_or(name);
    parsed().get(name).cloned()
}
