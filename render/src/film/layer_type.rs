//! `outputlayer.layertype` and `withalpha`: how many values a layer's pixel holds and
//! what the channels are called.

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum LayerType {
    Scalar,
    #[default]
    Color,
    Vector,
    /// Four values; the fourth is data, not alpha.
    Quad,
}

impl LayerType {
    pub fn parse(name: &str) -> Option<LayerType> {
        Some(match name {
            "scalar" => LayerType::Scalar,
            "color" => LayerType::Color,
            "vector" => LayerType::Vector,
            "quad" => LayerType::Quad,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            LayerType::Scalar => "scalar",
            LayerType::Color => "color",
            LayerType::Vector => "vector",
            LayerType::Quad => "quad",
        }
    }

    pub fn components(self) -> usize {
        match self {
            LayerType::Scalar => 1,
            LayerType::Color | LayerType::Vector => 3,
            LayerType::Quad => 4,
        }
    }

    /// Values per pixel, alpha included when asked for (always last).
    pub fn channel_count(self, with_alpha: bool) -> usize {
        self.components() + with_alpha as usize
    }

    /// Channel names as written to files: R G B / Y / X Y Z / X Y Z W, then A. Quad's
    /// fourth is W so that it cannot be mistaken for alpha.
    pub fn channel_names(self, with_alpha: bool) -> Vec<&'static str> {
        let mut names: Vec<&'static str> = match self {
            LayerType::Scalar => vec!["Y"],
            LayerType::Color => vec!["R", "G", "B"],
            LayerType::Vector => vec!["X", "Y", "Z"],
            LayerType::Quad => vec!["X", "Y", "Z", "W"],
        };
        if with_alpha {
            names.push("A");
        }
        names
    }
}
