//! `-o VAR FILE` outputs: found as testshade's `setup_output_images` finds them, filled
//! per point (`save_outputs`, which also prints them for `--print`), and written as EXR.

use std::io::Write;
use std::path::Path;

use nodal_shadevm::format::{FormatArg, format};
use nodal_shadevm::oso::BaseType;
use nodal_shadevm::vm::{ShaderGroup, ShadingContext, Value};

use super::args::Options;

/// What an output's pixels hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    Float,
    Int,
    /// Strings and closures: found (so "Output … to …" is printed) but never saved or
    /// printed, as testshade drops outputs that are not float- or int-based.
    Other,
}

pub struct Output {
    /// As given on the command line (`layer.name` or `name`).
    pub var: String,
    /// The parameter's name: what `--print` shows.
    pub name: String,
    pub layer: usize,
    pub kind: Kind,
    pub nchans: usize,
    pub file: String,
    pixels: Vec<f32>,
}

/// Non-`null` files must be EXR, unless `--print` means nothing is written.
pub fn check_files(opts: &Options) -> Result<(), String> {
    if opts.print {
        return Ok(());
    }
    for (var, file) in &opts.outputs {
        if file == "null" {
            continue;
        }
        let ext = Path::new(file)
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if ext.as_deref() != Some("exr") {
            return Err(format!(
                "-o {var} {file}: only OpenEXR images (.exr) can be written, or \"null\" \
                 for none"
            ));
        }
    }
    Ok(())
}

/// For each requested (VAR, FILE): VAR is `layer.param` or `param`; the layers are searched
/// from the last to the first for an output parameter of that name. Names that match no
/// output are dropped silently, as testshade does.
pub fn resolve_outputs(
    group: &ShaderGroup,
    requested: &[(String, String)],
    opts: &Options,
) -> Vec<Output> {
    let mut found = Vec::new();
    for (var, file) in requested {
        let (layer_name, name) = match var.split_once('.') {
            Some((l, n)) => (Some(l), n),
            None => (None, var.as_str()),
        };
        let layers = group.layers();
        let hit = (0..layers.len()).rev().find_map(|l| {
            if layer_name.is_some_and(|n| n != layers[l].name) {
                return None;
            }
            layers[l]
                .shader
                .params()
                .find(|(_, s)| s.is_output() && s.name == name)
                .map(|(_, s)| (l, s.ty.clone()))
        });
        let Some((layer, ty)) = hit else { continue };
        let kind = if ty.closure || ty.is_struct() {
            Kind::Other
        } else {
            match ty.base {
                BaseType::Int => Kind::Int,
                BaseType::String | BaseType::Struct => Kind::Other,
                _ => Kind::Float,
            }
        };
        let nchans = ty.base.components() * ty.fixed_len().unwrap_or(1) as usize;
        found.push(Output {
            var: var.clone(),
            name: name.to_string(),
            layer,
            kind,
            nchans,
            file: file.clone(),
            pixels: vec![0.0; (opts.xres * opts.yres) as usize * nchans],
        });
    }
    found
}

fn g(v: f32) -> String {
    format("%g", &[FormatArg::Float(&[v])]).unwrap_or_else(|_| v.to_string())
}

impl Output {
    /// Stores point (x, y) of this output; with `print`, also prints it as testshade does.
    #[allow(clippy::too_many_arguments)]
    pub fn save(
        &mut self,
        ctx: &ShadingContext,
        group: &ShaderGroup,
        x: i32,
        y: i32,
        xres: i32,
        print: bool,
        out: &mut impl Write,
    ) {
        if self.kind == Kind::Other {
            return;
        }
        let at = (y * xres + x) as usize * self.nchans;
        let pixel = &mut self.pixels[at..at + self.nchans];
        let mut line = String::new();
        match ctx.value(group, self.layer, &self.name) {
            Some(Value::Float(v)) => {
                for (p, f) in pixel.iter_mut().zip(&v) {
                    *p = *f;
                }
                if print {
                    line = format!("  {} :", self.name);
                    for f in v.iter().take(self.nchans) {
                        line.push(' ');
                        line.push_str(&g(*f));
                    }
                }
            }
            Some(Value::Int(v)) => {
                for (p, i) in pixel.iter_mut().zip(&v) {
                    *p = *i as f32;
                }
                if print {
                    line = format!("  {} :", self.name);
                    for i in v.iter().take(self.nchans) {
                        line.push_str(&format!(" {i}"));
                    }
                }
            }
            _ => return,
        }
        if print {
            let _ = writeln!(out, "{line}");
        }
    }

    /// Writes the image: EXR with OIIO's default channel names (Y for one channel, else R,
    /// G, B, A, channel4, …). OpenEXR stores float, half or uint: `-d float` and float
    /// outputs are float; `-d half`, `-d uint8` and int outputs are half (OIIO's EXR writer
    /// turns every other type into half).
    pub fn write(&self, path: &Path, opts: &Options) -> Result<(), String> {
        use exr::prelude::*;
        let half = match opts.dataformat.as_str() {
            "uint8" | "half" => true,
            "float" => false,
            _ => self.kind == Kind::Int,
        };
        let (w, h) = (opts.xres as usize, opts.yres as usize);
        let names: Vec<String> = if self.nchans == 1 {
            vec!["Y".into()]
        } else {
            (0..self.nchans)
                .map(|c| match c {
                    0 => "R".into(),
                    1 => "G".into(),
                    2 => "B".into(),
                    3 => "A".into(),
                    _ => format!("channel{c}"),
                })
                .collect()
        };
        let channels: Vec<AnyChannel<FlatSamples>> = names
            .iter()
            .enumerate()
            .map(|(c, name)| {
                let plane = self.pixels.iter().skip(c).step_by(self.nchans).copied();
                let samples = if half {
                    FlatSamples::F16(plane.map(f16::from_f32).collect())
                } else {
                    FlatSamples::F32(plane.collect())
                };
                AnyChannel::new(name.as_str(), samples)
            })
            .collect();
        let layer = Layer::new(
            (w, h),
            LayerAttributes::default(),
            Encoding::FAST_LOSSLESS,
            AnyChannels::sort(SmallVec::from_vec(channels)),
        );
        Image::from_layer(layer)
            .write()
            .to_file(path)
            .map_err(|e| e.to_string())
    }
}
