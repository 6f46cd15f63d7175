//! testshade's command line, parsed as OIIO's `ArgParse` does for `testshade.cpp`.
//!
//! Every option is accepted with one or two leading dashes (`-param` = `--param`), and
//! modifiers follow the name after colons (`--param:type=color:interpolated=1`). An option
//! takes the next N arguments whatever they look like (`--param x -1`). Arguments that set
//! up the shader group — shader names, `--layer`, `--param`, `--shader`, `--connect` — are
//! kept in command-line order: parameters apply to the next layer declared.

use super::param::{Param, parse_param};

/// One shader-setup argument, in command-line order.
#[derive(Clone, Debug, PartialEq)]
pub enum Setup {
    /// A positional shader name: declares a layer from the pending params and layer name.
    Shader(String),
    /// `--layer NAME`: the name of the next layer declared.
    Layer(String),
    /// `--param NAME VALUE`: a value for the next layer declared.
    Param(Param),
    /// `--shader SHADER LAYERNAME`: `--layer LAYERNAME` then SHADER.
    ShaderDecl { shader: String, layer: String },
    /// `--connect FROMLAYER FROMOUTPUT TOLAYER TOINPUT`.
    Connect([String; 4]),
}

/// Everything the command line says.
#[derive(Clone, Debug)]
pub struct Options {
    pub help: bool,
    pub xres: i32,
    pub yres: i32,
    pub center: bool,
    pub setup: Vec<Setup>,
    /// `-o VAR FILE`, in order.
    pub outputs: Vec<(String, String)>,
    /// `-d`/`-od`: "uint8", "half" or "float" (anything else keeps the output's own type).
    pub dataformat: String,
    pub print: bool,
    pub raytype: String,
    pub userdata: Vec<Param>,
    pub iters: i32,
    pub uscale: f32,
    pub vscale: f32,
    pub uoffset: f32,
    pub voffset: f32,
    pub vary_udxdy: bool,
    pub vary_vdxdy: bool,
    pub vary_pdxdy: bool,
    pub groupname: String,
    /// `--options error_repeats=1`: report repeated warnings and errors too.
    pub error_repeats: bool,
    /// `--options max_warnings_per_thread=N` (OSL's default 100; 0 = unlimited).
    pub max_warnings: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            help: false,
            xres: 1,
            yres: 1,
            center: false,
            setup: Vec::new(),
            outputs: Vec::new(),
            dataformat: String::new(),
            print: false,
            raytype: "camera".into(),
            userdata: Vec::new(),
            iters: 1,
            uscale: 1.0,
            vscale: 1.0,
            uoffset: 0.0,
            voffset: 0.0,
            vary_udxdy: false,
            vary_vdxdy: false,
            vary_pdxdy: false,
            groupname: String::new(),
            error_repeats: false,
            max_warnings: 100,
        }
    }
}

/// What an option does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Help,
    Grid,
    Center,
    Param,
    Layer,
    ShaderDecl,
    Connect,
    Output,
    DataFormat,
    Print,
    Raytype,
    Userdata,
    Iters,
    ScaleUv,
    OffsetSt,
    /// `--offsetuv`: testshade declares it without storage, so it changes nothing.
    OffsetUvNoop,
    VaryU,
    VaryV,
    VaryP,
    GroupName,
    Options,
    /// Accepted and ignored: it only tunes speed or the JIT, or picks between equivalent
    /// code paths.
    Ignore,
    /// Recognised but not supported: a usage error naming the option.
    Unsupported(&'static str),
}

/// testshade's options: name without dashes, value count, value names, what it does.
const OPTIONS: &[(&str, usize, &str, Kind)] = &[
    ("help", 0, "", Kind::Help),
    ("g", 2, "XRES YRES", Kind::Grid),
    ("res", 2, "XRES YRES", Kind::Grid),
    ("center", 0, "", Kind::Center),
    ("param", 2, "NAME VALUE", Kind::Param),
    ("layer", 1, "NAME", Kind::Layer),
    ("shader", 2, "SHADER LAYERNAME", Kind::ShaderDecl),
    (
        "connect",
        4,
        "FROMLAYER FROMOUTPUT TOLAYER TOINPUT",
        Kind::Connect,
    ),
    ("o", 2, "VARIABLE FILENAME", Kind::Output),
    ("d", 1, "NAME", Kind::DataFormat),
    ("od", 1, "NAME", Kind::DataFormat),
    ("print", 0, "", Kind::Print),
    ("raytype", 1, "NAME", Kind::Raytype),
    ("userdata", 2, "NAME VALUE", Kind::Userdata),
    ("iters", 1, "ITERS", Kind::Iters),
    ("scaleuv", 2, "USCALE VSCALE", Kind::ScaleUv),
    ("scalest", 2, "USCALE VSCALE", Kind::ScaleUv),
    ("offsetst", 2, "UOFFSET VOFFSET", Kind::OffsetSt),
    ("offsetuv", 2, "UOFFSET VOFFSET", Kind::OffsetUvNoop),
    ("vary_udxdy", 0, "", Kind::VaryU),
    ("vary_vdxdy", 0, "", Kind::VaryV),
    ("vary_pdxdy", 0, "", Kind::VaryP),
    ("groupname", 1, "NAME", Kind::GroupName),
    ("options", 1, "LIST", Kind::Options),
    // Speed, JIT and code-path choices: the VM has one path, so these change nothing.
    ("t", 1, "NTHREADS", Kind::Ignore),
    ("O0", 0, "", Kind::Ignore),
    ("O1", 0, "", Kind::Ignore),
    ("O2", 0, "", Kind::Ignore),
    ("llvm_opt", 1, "LEVEL", Kind::Ignore),
    ("llvm_debug", 0, "", Kind::Ignore),
    ("batched", 0, "", Kind::Ignore),
    ("warmup", 0, "", Kind::Ignore),
    ("raytype_opt", 0, "", Kind::Ignore),
    ("shadeimage", 0, "", Kind::Ignore),
    ("noshadeimage", 0, "", Kind::Ignore),
    ("no-output-placement", 0, "", Kind::Ignore),
    ("use_rs_bitcode", 0, "", Kind::Ignore),
    ("jbufferMB", 1, "JBUFFER", Kind::Ignore),
    ("optix_no_inline", 0, "", Kind::Ignore),
    ("optix_no_inline_layer_funcs", 0, "", Kind::Ignore),
    ("optix_no_merge_layer_funcs", 0, "", Kind::Ignore),
    ("optix_no_inline_rend_lib", 0, "", Kind::Ignore),
    ("optix_no_rend_lib_bitcode", 0, "", Kind::Ignore),
    ("optix_no_inline_thresh", 1, "THRESH", Kind::Ignore),
    ("optix_force_inline_thresh", 1, "THRESH", Kind::Ignore),
    ("optix_register_inline_funcs", 0, "", Kind::Ignore),
    // Recognised, not supported.
    ("v", 0, "", Kind::Unsupported("verbose group dumps")),
    ("optix", 0, "", Kind::Unsupported("OptiX")),
    ("saveptx", 0, "", Kind::Unsupported("OptiX")),
    ("debug", 0, "", Kind::Unsupported("debugging reports")),
    ("debug2", 0, "", Kind::Unsupported("debugging reports")),
    ("runstats", 0, "", Kind::Unsupported("run statistics")),
    ("stats", 0, "", Kind::Unsupported("run statistics")),
    ("profile", 0, "", Kind::Unsupported("profiling")),
    (
        "print-groupdata",
        0,
        "",
        Kind::Unsupported("group data sizes"),
    ),
    (
        "print-group-stats",
        0,
        "",
        Kind::Unsupported("compile statistics"),
    ),
    (
        "texoptions",
        1,
        "LIST",
        Kind::Unsupported("texture system options"),
    ),
    ("colorspace", 1, "NAME", Kind::Unsupported("colour spaces")),
    (
        "reparam",
        3,
        "LAYERNAME PARAMNAME VALUE",
        Kind::Unsupported("re-parameterising"),
    ),
    (
        "group",
        1,
        "GROUPSPEC",
        Kind::Unsupported("serialized groups"),
    ),
    (
        "expr",
        1,
        "EXPR",
        Kind::Unsupported("compiling expressions"),
    ),
    (
        "inbuffer",
        0,
        "",
        Kind::Unsupported("compiling from buffers"),
    ),
    (
        "archivegroup",
        1,
        "FILENAME",
        Kind::Unsupported("archiving groups"),
    ),
    ("entry", 1, "LAYERNAME", Kind::Unsupported("entry layers")),
    ("entryoutput", 1, "NAME", Kind::Unsupported("entry outputs")),
    ("debugnan", 0, "", Kind::Unsupported("debug_nan")),
    ("debuguninit", 0, "", Kind::Unsupported("debug_uninit")),
    ("groupoutputs", 0, "", Kind::Unsupported("group outputs")),
    ("oslquery", 0, "", Kind::Unsupported("OSLQuery reports")),
    (
        "userdata_isconnected",
        0,
        "",
        Kind::Unsupported("userdata_isconnected"),
    ),
    ("locale", 1, "NAME", Kind::Unsupported("locales")),
];

/// ShadingSystem `--options` that only steer optimisation or laziness (results are the
/// same): accepted and ignored. Any other name is a usage error.
fn ignorable_option(name: &str) -> bool {
    name.starts_with("opt_")
        || name.starts_with("llvm_")
        || name.starts_with("lazy")
        || name.starts_with("jit_")
        || name.starts_with("optix_")
        || matches!(
            name,
            "optimize"
                | "range_checking"
                | "max_local_mem_KB"
                | "countlayerexecs"
                | "profile"
                | "compile_report"
                | "clearmemory"
                | "debug"
                | "buffer_printf"
                | "no_noise"
                | "no_pointcloud"
                | "force_derivs"
                | "allow_shader_replacement"
                | "exec_repeat"
                | "connection_error"
                | "relaxed_param_typecheck"
                | "strict_messages"
                | "greedyjit"
                | "llvm_output_bitcode"
        )
}

fn parse_int(option: &str, what: &str, s: &str) -> Result<i32, String> {
    s.trim()
        .parse::<i32>()
        .map_err(|_| format!("option {option}: {what} must be an integer, not \"{s}\""))
}

fn parse_f32(option: &str, what: &str, s: &str) -> Result<f32, String> {
    s.trim()
        .parse::<f32>()
        .map_err(|_| format!("option {option}: {what} must be a number, not \"{s}\""))
}

/// Parses testshade's arguments (without the program name).
pub fn parse(args: &[String]) -> Result<Options, String> {
    let mut o = Options::default();
    let mut i = 0;
    while i < args.len() {
        let arg = &args[i];
        i += 1;
        if !arg.starts_with('-') || arg == "-" {
            o.setup.push(Setup::Shader(arg.clone()));
            continue;
        }
        let bare = arg.trim_start_matches('-');
        if arg.len() - bare.len() > 2 {
            return Err(format!("unknown option \"{arg}\""));
        }
        let (name, modifiers) = match bare.find(':') {
            Some(c) => (&bare[..c], &bare[c..]),
            None => (bare, ""),
        };
        let Some(&(_, nargs, value_names, kind)) = OPTIONS.iter().find(|(n, ..)| *n == name) else {
            return Err(format!("unknown option \"{arg}\""));
        };
        if !modifiers.is_empty() && !matches!(kind, Kind::Param | Kind::Userdata) {
            return Err(format!(
                "option {arg}: only --param and --userdata take modifiers"
            ));
        }
        if args.len() - i < nargs {
            return Err(format!(
                "option {arg} needs {nargs} value{} ({value_names}), got {}",
                if nargs == 1 { "" } else { "s" },
                args.len() - i
            ));
        }
        let v = &args[i..i + nargs];
        i += nargs;
        match kind {
            Kind::Help => o.help = true,
            Kind::Grid => {
                o.xres = parse_int(arg, "XRES", &v[0])?;
                o.yres = parse_int(arg, "YRES", &v[1])?;
                if o.xres < 1 || o.yres < 1 {
                    return Err(format!(
                        "option {arg}: the grid must be at least 1 x 1, not {} x {}",
                        o.xres, o.yres
                    ));
                }
            }
            Kind::Center => o.center = true,
            Kind::Param => o
                .setup
                .push(Setup::Param(parse_param(modifiers, &v[0], &v[1])?)),
            Kind::Layer => o.setup.push(Setup::Layer(v[0].clone())),
            Kind::ShaderDecl => o.setup.push(Setup::ShaderDecl {
                shader: v[0].clone(),
                layer: v[1].clone(),
            }),
            Kind::Connect => o.setup.push(Setup::Connect([
                v[0].clone(),
                v[1].clone(),
                v[2].clone(),
                v[3].clone(),
            ])),
            Kind::Output => o.outputs.push((v[0].clone(), v[1].clone())),
            Kind::DataFormat => o.dataformat = v[0].clone(),
            Kind::Print => o.print = true,
            Kind::Raytype => o.raytype = v[0].clone(),
            Kind::Userdata => o.userdata.push(parse_param(modifiers, &v[0], &v[1])?),
            Kind::Iters => o.iters = parse_int(arg, "ITERS", &v[0])?,
            Kind::ScaleUv => {
                o.uscale = parse_f32(arg, "USCALE", &v[0])?;
                o.vscale = parse_f32(arg, "VSCALE", &v[1])?;
            }
            Kind::OffsetSt => {
                o.uoffset = parse_f32(arg, "UOFFSET", &v[0])?;
                o.voffset = parse_f32(arg, "VOFFSET", &v[1])?;
            }
            Kind::OffsetUvNoop => {
                parse_f32(arg, "UOFFSET", &v[0])?;
                parse_f32(arg, "VOFFSET", &v[1])?;
            }
            Kind::VaryU => o.vary_udxdy = true,
            Kind::VaryV => o.vary_vdxdy = true,
            Kind::VaryP => o.vary_pdxdy = true,
            Kind::GroupName => o.groupname = v[0].clone(),
            Kind::Options => {
                for item in v[0].split(',').map(str::trim).filter(|s| !s.is_empty()) {
                    let (key, value) = item.split_once('=').unwrap_or((item, ""));
                    // OSL allows a type before the name ("int lazylayers=0").
                    let key = key.trim();
                    let key = key.rsplit(' ').next().unwrap_or(key);
                    let value = value.trim().trim_matches('"');
                    if key == "error_repeats" {
                        o.error_repeats = parse_int(arg, key, value)? != 0;
                    } else if key == "max_warnings_per_thread" {
                        o.max_warnings = parse_int(arg, key, value)?.max(0) as usize;
                    } else if !ignorable_option(key) {
                        return Err(format!(
                            "option {arg}: ShadingSystem option \"{key}\" is not supported"
                        ));
                    }
                }
            }
            Kind::Ignore => {}
            Kind::Unsupported(what) => {
                return Err(format!("option {arg} is not supported ({what})"));
            }
        }
    }
    Ok(o)
}

/// The usage text of `nodal shade --help`.
pub const USAGE: &str = "\
Usage: nodal shade [options] shader...

Runs OSL shaders (.oso) over a grid of points, as OSL's testshade does, with the same
arguments. Options take one or two leading dashes.

  -g XRES YRES, --res XRES YRES   grid of shading points (default 1 1)
  --center                        shade at pixel centres rather than corners
  --param[:type=T] NAME VALUE     a parameter of the next layer (type inferred if absent:
                                  16 or 3 comma-separated floats, int, float, string)
  --layer NAME                    the name of the next layer
  --shader SHADER LAYERNAME       declare a layer (= --layer LAYERNAME SHADER)
  --connect FROMLAYER FROMOUTPUT TOLAYER TOINPUT
  -o VARIABLE FILENAME            save an output (.exr, or null for none)
  -d, -od uint8|half|float        data type of saved images
  --print                         print every -o output per point instead of saving
  --raytype NAME                  the ray type of every shade (default camera)
  --userdata[:type=T] NAME VALUE  userdata bound to interpolated parameters / getattribute
  --iters N                       shade the grid N times
  --scaleuv, --offsetst U V       scale and offset u and v
  --vary_udxdy, --vary_vdxdy, --vary_pdxdy   varying derivatives
  --options LIST                  error_repeats=, max_warnings_per_thread=, and options
                                  that only steer optimisation (opt_*, lazy*, llvm_*, ...)
  -t N, -O0/-O1/-O2, --batched, ... accepted and ignored (speed only)

Shader names are looked up as NAME.oso (or NAME) in the current directory and in
$OSL_SHADER_PATH. printf output goes to standard output after the whole grid, in scanline
order; warnings and errors go to standard error.
Exit status: 0 success, 1 a shader failed to load or build, 2 usage error.
";
