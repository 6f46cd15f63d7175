//! Compiled shader networks, kept across frames: a network is compiled when it is new or its
//! revision moved (the engine's `shaders_recompile`), and `.oso` masters are loaded once per
//! file. A network that fails to build is reported once and shades with the default
//! material.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use nodal_engine::networks::NetworkRecord;
use nodal_nsi::Values;
use nodal_shadevm::closure::ClosureRegistry;
use nodal_shadevm::oso::{self, OsoFile};
use nodal_shadevm::vm::{ConnectionSpec, LayerSpec, ParamValue, ShaderGroup};

use super::params::param_value;

/// Attributes of a shader node that are not parameters.
const NOT_PARAMETERS: &[&str] = &[
    "shaderfilename",
    "filename",
    "shaderobject",
    "materialxnodedef",
    "materialxversion",
];

type Master = Result<Arc<OsoFile>, String>;

/// Why a network does not build (one message each), and the warnings found on the way.
type Broken = (Vec<String>, Vec<String>);

/// What compiling a frame's networks did.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ShaderStats {
    /// Networks compiled for this frame (new or changed).
    pub compiled: usize,
    /// Networks reused from an earlier frame.
    pub reused: usize,
    pub failed: usize,
}

struct Compiled {
    revision: u64,
    group: Option<Arc<ShaderGroup>>,
}

/// Networks by root key, masters by resolved file.
pub struct ShaderCache {
    registry: Arc<ClosureRegistry>,
    groups: HashMap<u64, Compiled>,
    /// By path, with the modification time it was loaded at: a recompiled file reloads.
    masters: HashMap<PathBuf, (Option<std::time::SystemTime>, Master)>,
    default: Arc<ShaderGroup>,
    /// Directories searched for relative shader names, after the current directory.
    search: Vec<PathBuf>,
}

impl Default for ShaderCache {
    fn default() -> Self {
        Self::new()
    }
}

impl ShaderCache {
    pub fn new() -> Self {
        let registry = ClosureRegistry::standard();
        let master = nodal_shadevm::library::get(nodal_shadevm::library::DEFAULT_SURFACE)
            .expect("the default material is part of the library");
        let default = Arc::new(
            ShaderGroup::single(master, vec![], registry.clone())
                .expect("the default material builds"),
        );
        let search = std::env::var_os("NODAL_SHADER_PATH")
            .map(|p| std::env::split_paths(&p).collect())
            .unwrap_or_default();
        ShaderCache {
            registry,
            groups: HashMap::new(),
            masters: HashMap::new(),
            default,
            search,
        }
    }

    /// The material of geometry without a (working) surface shader: the library's
    /// `defaultsurface`.
    pub fn default_material(&self) -> &Arc<ShaderGroup> {
        &self.default
    }

    /// Brings the cache up to date with a snapshot's networks; problems go to `say` once
    /// per network revision.
    pub fn update(
        &mut self,
        networks: &[NetworkRecord],
        say: &mut dyn FnMut(String),
    ) -> ShaderStats {
        let mut stats = ShaderStats::default();
        let live: std::collections::HashSet<u64> = networks.iter().map(|n| n.key).collect();
        self.groups.retain(|k, _| live.contains(k));
        for n in networks {
            if self
                .groups
                .get(&n.key)
                .is_some_and(|c| c.revision == n.revision)
            {
                stats.reused += 1;
                continue;
            }
            stats.compiled += 1;
            let group = match self.compile(n) {
                Ok((g, warnings)) => {
                    for w in warnings {
                        say(format!("shader network \"{}\": {w}", n.root));
                    }
                    Some(Arc::new(g))
                }
                Err((errors, warnings)) => {
                    stats.failed += 1;
                    for w in warnings {
                        say(format!("shader network \"{}\": {w}", n.root));
                    }
                    for e in errors {
                        say(format!(
                            "shader network \"{}\": {e}; the default material is used",
                            n.root
                        ));
                    }
                    None
                }
            };
            self.groups.insert(
                n.key,
                Compiled {
                    revision: n.revision,
                    group,
                },
            );
        }
        stats
    }

    /// The compiled network of root `key`, `None` when unknown or broken.
    pub fn group(&self, key: u64) -> Option<&Arc<ShaderGroup>> {
        self.groups.get(&key)?.group.as_ref()
    }

    /// The network's group and its warnings; else why it cannot build (every shader
    /// without a master, or the group's first error) with the warnings found before.
    fn compile(&mut self, n: &NetworkRecord) -> Result<(ShaderGroup, Vec<String>), Broken> {
        let mut layers = Vec::with_capacity(n.nodes.len());
        let mut warnings = Vec::new();
        let mut missing = Vec::new();
        for (i, node) in n.nodes.iter().enumerate() {
            let handle = node.handle.to_string();
            let master = match self.master(&handle, &node.attributes) {
                Ok(m) => m,
                Err(e) => {
                    // The other shaders are still looked at, so that one pass tells every
                    // problem of the network.
                    missing.push(e);
                    continue;
                }
            };
            let mut values = Vec::new();
            for (name, attr) in &node.attributes.0 {
                let name = name.to_string();
                if NOT_PARAMETERS.contains(&name.as_str()) || name.ends_with(".priority") {
                    continue;
                }
                let connected = n
                    .links
                    .iter()
                    .any(|l| l.to == i && l.to_attr.to_string() == name);
                if connected {
                    continue;
                }
                let Some(sym) = master
                    .find(&name)
                    .map(|id| master.symbol(id))
                    .filter(|s| s.is_param())
                else {
                    warnings.push(format!(
                        "shader \"{handle}\" ({}) has no parameter \"{name}\": ignored",
                        master.name
                    ));
                    continue;
                };
                match param_value(attr, sym) {
                    Ok(v) => values.push((name, v)),
                    Err(e) => warnings.push(format!("shader \"{handle}\": {e}; ignored")),
                }
            }
            for h in n.handles.iter().filter(|h| h.node == i) {
                values.push((
                    h.attr.to_string(),
                    ParamValue::Str(vec![h.handle.to_string()]),
                ));
            }
            layers.push(LayerSpec {
                name: handle,
                shader: master,
                values,
            });
        }
        if !missing.is_empty() {
            return Err((missing, warnings));
        }
        let connections: Vec<ConnectionSpec> = n
            .links
            .iter()
            .map(|l| ConnectionSpec {
                src_layer: n.nodes[l.from].handle.to_string(),
                src_param: l.from_attr.to_string(),
                dst_layer: n.nodes[l.to].handle.to_string(),
                dst_param: l.to_attr.to_string(),
            })
            .collect();
        let group = match ShaderGroup::build_pruned(&layers, &connections, self.registry.clone()) {
            Ok(g) => g,
            Err(e) => return Err((vec![e.to_string()], warnings)),
        };
        warnings.extend(group.warnings().iter().cloned());
        Ok((group, warnings))
    }

    /// The master of a shader node: inline `shaderobject` code, else `shaderfilename` (or
    /// the proposed `filename`) as a path, with `.oso` added when missing, searched in the
    /// current directory then `NODAL_SHADER_PATH`; else a library shader of that name.
    fn master(
        &mut self,
        handle: &str,
        attrs: &nodal_engine::attributes::Attributes,
    ) -> Result<Arc<OsoFile>, String> {
        let string = |name: &str| match attrs.get(name).map(|a| a.first().values()) {
            Some(Values::String(v)) => v.first().map(|s| s.to_string()),
            _ => None,
        };
        if let Some(code) = string("shaderobject") {
            return oso::parse(code.as_bytes(), &format!("<shaderobject of {handle}>"))
                .map(Arc::new)
                .map_err(|e| e.to_string());
        }
        let Some(name) = string("shaderfilename").or_else(|| string("filename")) else {
            return Err(format!("shader \"{handle}\" has no shaderfilename"));
        };
        let mut candidates = vec![PathBuf::from(&name)];
        if Path::new(&name).extension().is_none() {
            candidates.push(PathBuf::from(format!("{name}.oso")));
        }
        let relative = Path::new(&name).is_relative();
        let mut tried = candidates.clone();
        if relative {
            for dir in &self.search {
                for c in &candidates {
                    tried.push(dir.join(c));
                }
            }
        }
        if let Some(path) = tried.iter().find(|p| p.is_file()) {
            let path = path.clone();
            let mtime = std::fs::metadata(&path).and_then(|m| m.modified()).ok();
            if let Some((t, m)) = self.masters.get(&path)
                && *t == mtime
            {
                return m.clone();
            }
            let m = oso::load(&path).map(Arc::new).map_err(|e| e.to_string());
            self.masters.insert(path, (mtime, m.clone()));
            return m;
        }
        if let Some(lib) = nodal_shadevm::library::get(&name) {
            return Ok(lib);
        }
        Err(format!(
            "shader \"{handle}\": cannot find \"{name}\" (tried {}, and the shader library)",
            tried
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ))
    }
}
