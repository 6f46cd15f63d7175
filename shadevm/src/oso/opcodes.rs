//! The opcode table: the 157 opcodes of OSL's `shading_system_setup_op_descriptors` (plus the
//! legacy aliases `strtof` and `strtoi`), and the subset the VM executes.
//!
//! Opcodes carry no types: the operand symbols' types decide what an op does. New opcodes
//! arrive in OSL without a file-format version bump, which is why the loader validates names.

macro_rules! opcodes {
    ($($variant:ident = $name:literal,)*) => {
        /// An OSL opcode.
        #[derive(Copy, Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum Opcode {
            $($variant,)*
        }

        impl Opcode {
            /// Every opcode, in the table's (alphabetical) order.
            pub const ALL: &'static [Opcode] = &[$(Opcode::$variant,)*];

            /// The name oslc writes.
            pub fn name(self) -> &'static str {
                match self {
                    $(Opcode::$variant => $name,)*
                }
            }

            /// Looks an opcode up by name, mapping the legacy aliases to their opcodes.
            pub fn from_name(name: &str) -> Option<Opcode> {
                match name {
                    $($name => Some(Opcode::$variant),)*
                    "strtof" => Some(Opcode::Stof),
                    "strtoi" => Some(Opcode::Stoi),
                    _ => None,
                }
            }
        }
    };
}

opcodes! {
    Dx = "Dx", Dy = "Dy", Dz = "Dz", Aassign = "aassign", Abs = "abs", Acos = "acos", Add = "add",
    And = "and", Area = "area", Aref = "aref", Arraycopy = "arraycopy",
    Arraylength = "arraylength", Asin = "asin", Assign = "assign", Atan = "atan", Atan2 = "atan2",
    Backfacing = "backfacing", Bitand = "bitand", Bitor = "bitor", Blackbody = "blackbody",
    Break = "break", Calculatenormal = "calculatenormal", Cbrt = "cbrt", Ceil = "ceil",
    Cellnoise = "cellnoise", Clamp = "clamp", Closure = "closure", Color = "color",
    Compassign = "compassign", Compl = "compl", Compref = "compref", Concat = "concat",
    Continue = "continue", Cos = "cos", Cosh = "cosh", Cross = "cross", Degrees = "degrees",
    Determinant = "determinant", DictFind = "dict_find", DictNext = "dict_next",
    DictValue = "dict_value", Distance = "distance", Div = "div", Dot = "dot",
    Dowhile = "dowhile", End = "end", Endswith = "endswith", Environment = "environment",
    Eq = "eq", Erf = "erf", Erfc = "erfc", Error = "error", Exit = "exit", Exp = "exp",
    Exp2 = "exp2", Expm1 = "expm1", Fabs = "fabs", Filterwidth = "filterwidth", Floor = "floor",
    Fmod = "fmod", For = "for", Format = "format", Fprintf = "fprintf",
    Functioncall = "functioncall", FunctioncallNr = "functioncall_nr", Ge = "ge",
    Getattribute = "getattribute", Getchar = "getchar", Getmatrix = "getmatrix",
    Getmessage = "getmessage", Gettextureinfo = "gettextureinfo", Gt = "gt", Hash = "hash",
    Hashnoise = "hashnoise", If = "if", Inversesqrt = "inversesqrt", Isconnected = "isconnected",
    Isconstant = "isconstant", Isfinite = "isfinite", Isinf = "isinf", Isnan = "isnan", Le = "le",
    Length = "length", Log = "log", Log10 = "log10", Log2 = "log2", Logb = "logb", Lt = "lt",
    Luminance = "luminance", Matrix = "matrix", Max = "max", Min = "min", Mix = "mix",
    Mod = "mod", Mul = "mul", Mxcompassign = "mxcompassign", Mxcompref = "mxcompref", Neg = "neg",
    Neq = "neq", Noise = "noise", Nop = "nop", Normal = "normal", Normalize = "normalize",
    Or = "or", Pnoise = "pnoise", Point = "point", PointcloudGet = "pointcloud_get",
    PointcloudSearch = "pointcloud_search", PointcloudWrite = "pointcloud_write", Pow = "pow",
    Printf = "printf", Psnoise = "psnoise", Radians = "radians", Raytype = "raytype",
    RegexMatch = "regex_match", RegexSearch = "regex_search", Return = "return", Round = "round",
    Select = "select", Setmessage = "setmessage", Shl = "shl", Shr = "shr", Sign = "sign",
    Sin = "sin", Sincos = "sincos", Sinh = "sinh", Smoothstep = "smoothstep", Snoise = "snoise",
    Spline = "spline", Splineinverse = "splineinverse", Split = "split", Sqrt = "sqrt",
    Startswith = "startswith", Step = "step", Stof = "stof", Stoi = "stoi", Strlen = "strlen",
    Sub = "sub", Substr = "substr", Surfacearea = "surfacearea", Tan = "tan", Tanh = "tanh",
    Texture = "texture", Texture3d = "texture3d", Trace = "trace", Transform = "transform",
    Transformc = "transformc", Transformn = "transformn", Transformv = "transformv",
    Transpose = "transpose", Trunc = "trunc", Useparam = "useparam", Vector = "vector",
    Warning = "warning", WavelengthColor = "wavelength_color", While = "while", Xor = "xor",
}

/// What the VM executes: the 71 opcodes measured over the NSI lights, typical materials and
/// MaterialX genosl (`osl-opcodes-subset.txt`), plus the message ops printf, format, warning
/// and error, and the extras listed last.
pub const SUPPORTED: &[Opcode] = {
    use Opcode::*;
    &[
        Dx,
        Dy,
        Aassign,
        Abs,
        Acos,
        Add,
        Aref,
        Arraycopy,
        Asin,
        Assign,
        Atan2,
        Blackbody,
        Ceil,
        Cellnoise,
        Closure,
        Color,
        Compassign,
        Compref,
        Continue,
        Cos,
        Cross,
        Determinant,
        Div,
        Dot,
        End,
        Eq,
        Exp,
        Fabs,
        Filterwidth,
        Floor,
        Fmod,
        For,
        Functioncall,
        Ge,
        Getattribute,
        Gt,
        If,
        Le,
        Length,
        Log,
        Lt,
        Luminance,
        Matrix,
        Max,
        Min,
        Mix,
        Mul,
        Mxcompref,
        Neg,
        Neq,
        Noise,
        Normalize,
        Point,
        Pow,
        Return,
        Round,
        Sign,
        Sin,
        Smoothstep,
        Sqrt,
        Step,
        Sub,
        Surfacearea,
        Tan,
        Texture,
        Transform,
        Transformc,
        Transformn,
        Transformv,
        Transpose,
        Vector,
        Printf,
        Format,
        Warning,
        Error,
        // Beyond the subset: what Cycles' shipped shaders and common hand-written shaders
        // also use, cheap to run on the same instruction set.
        And,
        Area,
        Arraylength,
        Atan,
        Backfacing,
        Bitand,
        Bitor,
        Break,
        Calculatenormal,
        Cbrt,
        Clamp,
        Compl,
        Concat,
        Cosh,
        Degrees,
        Distance,
        Dowhile,
        Dz,
        Endswith,
        Environment,
        Erf,
        Erfc,
        Exit,
        Exp2,
        Expm1,
        FunctioncallNr,
        Getchar,
        Getmatrix,
        Gettextureinfo,
        Hash,
        Hashnoise,
        Inversesqrt,
        Isconnected,
        Isconstant,
        Isfinite,
        Isinf,
        Isnan,
        Log10,
        Log2,
        Logb,
        Mod,
        Mxcompassign,
        Nop,
        Normal,
        Or,
        Pnoise,
        Psnoise,
        Radians,
        Raytype,
        Select,
        Shl,
        Shr,
        Sincos,
        Sinh,
        Snoise,
        Spline,
        Splineinverse,
        Split,
        Startswith,
        Stof,
        Stoi,
        Strlen,
        Substr,
        Tanh,
        Trunc,
        Useparam,
        While,
        Xor,
    ]
};

impl Opcode {
    pub fn is_supported(self) -> bool {
        SUPPORTED.contains(&self)
    }

    /// Ops whose jump targets structure the code (see `flow`).
    pub fn is_control(self) -> bool {
        matches!(
            self,
            Opcode::If
                | Opcode::For
                | Opcode::While
                | Opcode::Dowhile
                | Opcode::Functioncall
                | Opcode::FunctioncallNr
                | Opcode::Break
                | Opcode::Continue
                | Opcode::Return
        )
    }
}

impl std::fmt::Display for Opcode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
