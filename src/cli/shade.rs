//! `nodal shade`: OSL's `testshade` on Nodal's VM.
//!
//! It takes testshade's own arguments ([`args`]), so an OSL testsuite command runs with the
//! program name swapped, and prints what testshade prints (`src/testshade/testshade.cpp`
//! in the OSL repository):
//!
//! 1. `Connect A.x to B.y` for each `--connect`, before the group is built;
//! 2. an empty line if any `-o` was given, then `Output VAR to FILE` for each output found
//!    (file not `null`);
//! 3. with `--print`, `Pixel (x, y):` and `  NAME : v v v` (floats `%g`, ints `%d`) per
//!    point, in scanline order, while shading;
//! 4. the shaders' printf output (stdout) and warnings/errors (stderr, `WARNING: `/`ERROR: `,
//!    each distinct message once among the last 25), after the whole grid — testshade
//!    journals them during the shade and replays the journal afterwards;
//! 5. an empty line when the only output is `null` (the default `Cout`), "an output oddity
//!    from long ago" that testshade keeps.
//!
//! With no `-o`, the output is `Cout` to `null`. Images are written at the end (EXR only).

mod args;
mod output;
mod param;
mod services;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use nodal_shadevm::closure::ClosureRegistry;
use nodal_shadevm::oso::OsoFile;
use nodal_shadevm::vm::{ConnectionSpec, LayerSpec, MessageKind, ShaderGroup, ShadingContext};

use super::exit;
use args::Setup;
use output::{Output, resolve_outputs};
use services::SimpleRenderer;

/// Run OSL shaders over a grid of points, as OSL's testshade does (same arguments).
///
/// `nodal shade --help` lists the options. Exit status: 0 success, 1 a shader failed to
/// load or build or an image could not be written, 2 usage error.
#[derive(clap::Args, Debug)]
#[command(disable_help_flag = true, disable_version_flag = true)]
pub struct Args {
    /// testshade's arguments: options (one or two leading dashes) and shader names.
    #[arg(
        trailing_var_arg = true,
        allow_hyphen_values = true,
        num_args = 0..,
        value_name = "ARG"
    )]
    pub args: Vec<String>,
}

fn usage_error(msg: &str) -> u8 {
    crate::errln!("nodal shade: error: {msg}");
    crate::errln!("Try `nodal shade --help` for an explanation of all arguments");
    exit::USAGE
}

/// Where OSL's `loadshader` would find shader `name`: `name.oso` (or `name` when it already
/// ends in `.oso`) in the current directory, then in each `$OSL_SHADER_PATH` directory.
fn find_shader(name: &str) -> Result<PathBuf, Vec<PathBuf>> {
    let file = if name.ends_with(".oso") {
        name.to_string()
    } else {
        format!("{name}.oso")
    };
    let mut tried = vec![PathBuf::from(&file)];
    if let Some(path) = std::env::var_os("OSL_SHADER_PATH") {
        for dir in std::env::split_paths(&path) {
            tried.push(dir.join(&file));
        }
    }
    match tried.iter().find(|p| p.is_file()) {
        Some(p) => Ok(p.clone()),
        None => Err(tried),
    }
}

fn load_shader(name: &str) -> Result<Arc<OsoFile>, String> {
    let path = find_shader(name).map_err(|tried| {
        format!(
            "No .oso file could be found for shader \"{name}\" (looked for {})",
            tried
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })?;
    let file = nodal_shadevm::oso::load(&path).map_err(|e| {
        format!(
            "Unable to load shader \"{name}\" from {}: {e}",
            path.display()
        )
    })?;
    file.check_supported().map_err(|e| {
        format!(
            "Shader \"{name}\" ({}) cannot run on the VM: {e}",
            path.display()
        )
    })?;
    Ok(Arc::new(file))
}

/// The layers and connections the setup arguments declare, in testshade's order.
struct GroupSpec {
    layers: Vec<LayerSpec>,
    connections: Vec<ConnectionSpec>,
}

enum SetupError {
    Usage(String),
    Load(String),
}

fn declare_group(setup: &[Setup]) -> Result<GroupSpec, SetupError> {
    let mut layers = Vec::new();
    let mut connections = Vec::new();
    let mut pending = Vec::new();
    let mut layername = String::new();
    let mut declare = |shader: &str, name: String, pending: &mut Vec<param::Param>| {
        let shader = load_shader(shader).map_err(SetupError::Load)?;
        let values = pending
            .drain(..)
            .filter(|p| match param::check_param(&shader, p) {
                Ok(set) => set,
                Err(warning) => {
                    crate::errln!("WARNING: {warning}");
                    false
                }
            })
            .map(|p| (p.name, p.value))
            .collect();
        layers.push(LayerSpec {
            name,
            shader,
            values,
        });
        Ok::<(), SetupError>(())
    };
    for s in setup {
        match s {
            Setup::Layer(n) => layername = n.clone(),
            Setup::Param(p) => pending.push(p.clone()),
            Setup::Shader(shader) => declare(shader, std::mem::take(&mut layername), &mut pending)?,
            Setup::ShaderDecl { shader, layer } => declare(shader, layer.clone(), &mut pending)?,
            Setup::Connect([a, b, c, d]) => connections.push(ConnectionSpec {
                src_layer: a.clone(),
                src_param: b.clone(),
                dst_layer: c.clone(),
                dst_param: d.clone(),
            }),
        }
    }
    if layers.is_empty() {
        return Err(SetupError::Usage(
            "ERROR: No shader or group was specified.".into(),
        ));
    }
    if !pending.is_empty() {
        let names: Vec<&str> = pending.iter().map(|p| p.name.as_str()).collect();
        return Err(SetupError::Usage(format!(
            "ERROR: Pending parameters without a shader: {}\n\
             Did you mistakenly put --param after the shader declaration?",
            names.join(" ")
        )));
    }
    Ok(GroupSpec {
        layers,
        connections,
    })
}

/// Replays the shades' messages as testshade's journal reader does: printf text to stdout
/// as is; warnings and errors to stderr with OIIO's `WARNING: `/`ERROR: ` prefix and
/// newline (so `warning("hi\n")` ends in an empty line, as in OSL's testsuite), each
/// suppressed when the same text is among the last 25 reported (unless `error_repeats`).
/// Warnings beyond `max_warnings_per_thread` were never journaled.
fn replay_messages(messages: Vec<services::Message>, opts: &args::Options) {
    use std::collections::VecDeque;
    use std::io::Write;
    const HISTORY: usize = 25;
    let mut seen_err: VecDeque<String> = VecDeque::new();
    let mut seen_warn: VecDeque<String> = VecDeque::new();
    let mut out = crate::cli::io::stdout();
    let mut warnings = 0usize;
    for m in messages {
        let (prefix, seen) = match m.kind {
            MessageKind::Printf => {
                let _ = out.write_all(m.text.as_bytes());
                continue;
            }
            MessageKind::Warning => {
                warnings += 1;
                if opts.max_warnings > 0 && warnings > opts.max_warnings {
                    continue;
                }
                ("WARNING: ", &mut seen_warn)
            }
            MessageKind::Error => ("ERROR: ", &mut seen_err),
        };
        if !opts.error_repeats {
            if seen.contains(&m.text) {
                continue;
            }
            if seen.len() >= HISTORY {
                seen.pop_front();
            }
            seen.push_back(m.text.clone());
        }
        let _ = out.flush();
        crate::errln!("{prefix}{}", m.text);
    }
    let _ = out.flush();
}

pub fn run(a: &Args) -> u8 {
    let opts = match args::parse(&a.args) {
        Ok(o) => o,
        Err(e) => return usage_error(&e),
    };
    if opts.help {
        crate::out!("{}", args::USAGE);
        return exit::OK;
    }
    if let Err(e) = output::check_files(&opts) {
        crate::errln!("ERROR: {e}");
        return exit::ERRORS;
    }
    let spec = match declare_group(&opts.setup) {
        Ok(s) => s,
        Err(SetupError::Usage(m)) => {
            crate::errln!("{m}");
            crate::errln!("Try `nodal shade --help` for an explanation of all arguments");
            return exit::USAGE;
        }
        Err(SetupError::Load(m)) => {
            crate::errln!("ERROR: {m}");
            return exit::ERRORS;
        }
    };
    for c in &spec.connections {
        crate::outln!(
            "Connect {}.{} to {}.{}",
            c.src_layer,
            c.src_param,
            c.dst_layer,
            c.dst_param
        );
    }
    let mut group =
        match ShaderGroup::build(&spec.layers, &spec.connections, ClosureRegistry::standard()) {
            Ok(g) => g,
            Err(e) => {
                crate::errln!("ERROR: {e}");
                return exit::ERRORS;
            }
        };
    group.set_name(opts.groupname.as_str());
    for w in group.warnings() {
        crate::errln!("WARNING: {w}");
    }

    // Outputs: the user's, or Cout to null.
    if !opts.outputs.is_empty() {
        crate::outln!();
    }
    let requested = if opts.outputs.is_empty() {
        vec![("Cout".to_string(), "null".to_string())]
    } else {
        opts.outputs.clone()
    };
    let mut outputs: Vec<Output> = resolve_outputs(&group, &requested, &opts);
    for o in &outputs {
        if o.file != "null" {
            crate::outln!("Output {} to {}", o.var, o.file);
        }
    }

    let rend = SimpleRenderer::new(&opts);
    let mut ctx = ShadingContext::new();
    let iters = opts.iters.max(1);
    {
        use std::io::Write;
        let mut out = crate::cli::io::stdout();
        'shade: for iter in 0..iters {
            let save = iter == iters - 1;
            for y in 0..opts.yres {
                for x in 0..opts.xres {
                    if crate::cli::io::stdout_closed() {
                        break 'shade; // nobody reads what is left (`| head`)
                    }
                    let sg = services::shader_globals(&opts, x, y);
                    ctx.execute(&group, &sg, &rend);
                    if save {
                        if opts.print {
                            let _ = writeln!(out, "Pixel ({x}, {y}):");
                        }
                        for o in outputs.iter_mut() {
                            o.save(&ctx, &group, x, y, opts.xres, opts.print, &mut out);
                        }
                    }
                }
            }
        }
        let _ = out.flush();
    }
    let messages = std::mem::take(&mut *rend.messages.lock().unwrap_or_else(|e| e.into_inner()));
    replay_messages(messages, &opts);

    if requested.len() == 1 && requested[0].1 == "null" {
        crate::outln!();
    }
    let mut status = exit::OK;
    if !opts.print {
        for o in &outputs {
            if o.file == "null" {
                continue;
            }
            if let Err(e) = o.write(Path::new(&o.file), &opts) {
                crate::errln!("ERROR: Could not write \"{}\": {e}", o.file);
                status = exit::ERRORS;
            }
        }
    }
    status
}
