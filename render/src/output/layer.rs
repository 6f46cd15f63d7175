//! The `outputlayer` node, decoded.

use crate::camera::Warning;
use crate::film::{Dither, Filter, LayerSpec, LayerType, ScalarFormat};

/// The layer's attributes as they come from the scene, before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct OutputLayerParams {
    pub variablename: Option<String>,
    pub variablesource: Option<String>,
    pub layername: Option<String>,
    pub scalarformat: Option<String>,
    pub layertype: Option<String>,
    pub withalpha: Option<i32>,
    pub dithering: Option<i32>,
    pub sortkey: Option<i32>,
    pub filter: Option<String>,
    pub filterwidth: Option<f64>,
    pub backgroundvalue: Option<f32>,
}

/// `variablesource`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum VariableSource {
    #[default]
    Shader,
    Attribute,
    Builtin,
}

/// A validated output layer.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputLayer {
    pub variable_name: String,
    pub variable_source: VariableSource,
    /// The name drivers write: `layername`, or the variable name when it is unset or
    /// empty.
    pub name: String,
    pub layer_type: LayerType,
    pub with_alpha: bool,
    pub format: ScalarFormat,
    /// Only ever on for integer formats.
    pub dithering: bool,
    pub sort_key: i32,
    pub filter: Filter,
    pub background: f32,
}

impl OutputLayer {
    /// Validates every attribute, replacing bad ones by their defaults with a warning.
    pub fn decode(p: &OutputLayerParams) -> (OutputLayer, Vec<Warning>) {
        let mut warnings = Vec::new();
        let variable_name = match p.variablename.as_deref() {
            Some(v) if !v.is_empty() => v.to_owned(),
            _ => {
                warnings.push(Warning::new("variablename", "missing or empty; using Ci"));
                "Ci".to_owned()
            }
        };
        let variable_source = match p.variablesource.as_deref() {
            None | Some("shader") => VariableSource::Shader,
            Some("attribute") => VariableSource::Attribute,
            Some("builtin") => VariableSource::Builtin,
            Some(other) => {
                warnings.push(Warning::new(
                    "variablesource",
                    format!("unknown source {other:?} (shader, attribute, builtin); using shader"),
                ));
                VariableSource::Shader
            }
        };
        let name = match p.layername.as_deref() {
            Some(n) if !n.is_empty() => n.to_owned(),
            _ => variable_name.clone(),
        };
        let layer_type = match p.layertype.as_deref() {
            None => LayerType::default(),
            Some(t) => LayerType::parse(t).unwrap_or_else(|| {
                warnings.push(Warning::new(
                    "layertype",
                    format!("unknown type {t:?} (scalar, color, vector, quad); using color"),
                ));
                LayerType::default()
            }),
        };
        let format = match p.scalarformat.as_deref() {
            None => ScalarFormat::default(),
            Some(f) => ScalarFormat::parse(f).unwrap_or_else(|| {
                warnings.push(Warning::new(
                    "scalarformat",
                    format!("unknown format {f:?}; using uint8"),
                ));
                ScalarFormat::default()
            }),
        };
        let with_alpha = flag(p.withalpha, "withalpha", &mut warnings);
        let dithering = flag(p.dithering, "dithering", &mut warnings) && format.is_integer();
        let (filter, filter_warnings) = Filter::decode(p.filter.as_deref(), p.filterwidth);
        warnings.extend(filter_warnings);
        let background = match p.backgroundvalue {
            None => 0.0,
            Some(b) if b.is_finite() => b,
            Some(b) => {
                warnings.push(Warning::new(
                    "backgroundvalue",
                    format!("{b} is not finite; using 0"),
                ));
                0.0
            }
        };
        let layer = OutputLayer {
            variable_name,
            variable_source,
            name,
            layer_type,
            with_alpha,
            format,
            dithering,
            sort_key: p.sortkey.unwrap_or(0),
            filter,
            background,
        };
        (layer, warnings)
    }

    pub fn channel_count(&self) -> usize {
        self.layer_type.channel_count(self.with_alpha)
    }

    pub fn channel_names(&self) -> Vec<&'static str> {
        self.layer_type.channel_names(self.with_alpha)
    }

    /// What the film needs for this layer.
    pub fn film_spec(&self) -> LayerSpec {
        LayerSpec {
            channels: self.channel_count(),
            filter: self.filter,
            background: self.background,
        }
    }

    /// The dither of this layer; `seed` tells layers apart so their noise is not
    /// correlated.
    pub fn dither(&self, seed: u32) -> Dither {
        if self.dithering {
            Dither::Hash { seed }
        } else {
            Dither::Off
        }
    }
}

/// NSI's 0/1 integers; anything else non-zero reads as 1 with a warning.
fn flag(v: Option<i32>, attribute: &'static str, warnings: &mut Vec<Warning>) -> bool {
    match v {
        None | Some(0) => false,
        Some(1) => true,
        Some(other) => {
            warnings.push(Warning::new(
                attribute,
                format!("{other} is not 0 or 1; using 1"),
            ));
            true
        }
    }
}
