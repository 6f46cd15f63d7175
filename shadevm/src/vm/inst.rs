//! The executable instruction set: OSL ops specialised by operand types at load time, with
//! structured control flow lowered to jumps. Operands are register offsets (see `layout`).

use std::sync::Arc;

use super::layout::F;
use crate::closure::ClosureId;
use crate::noise::NoiseKind;

/// Elementwise float functions of one argument.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Un {
    Neg,
    Abs,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Exp,
    Exp2,
    Expm1,
    Log,
    Log2,
    Log10,
    Logb,
    Sqrt,
    InverseSqrt,
    Cbrt,
    Floor,
    Ceil,
    Round,
    Trunc,
    Sign,
    Erf,
    Erfc,
    Degrees,
    Radians,
}

/// Elementwise float functions of two arguments (a one-value operand broadcasts).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Bin {
    Add,
    Sub,
    Mul,
    Div,
    Fmod,
    Mod,
    Pow,
    Atan2,
    Min,
    Max,
    Step,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Tern {
    Mix,
    Smoothstep,
    Clamp,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum IOp {
    Add,
    Sub,
    Mul,
    Div,
    Mod,
    BitAnd,
    BitOr,
    Xor,
    Shl,
    Shr,
    Min,
    Max,
    And,
    Or,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum IUn {
    Neg,
    Abs,
    Compl,
    Sign,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Cmp {
    Eq,
    Neq,
    Lt,
    Le,
    Gt,
    Ge,
}

/// Float predicates giving an int.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum FTest {
    Nan,
    Inf,
    Finite,
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum TripleKind {
    Point,
    Vector,
    Normal,
}

/// Where a transform's matrix comes from.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum MatSrc {
    /// A matrix register (16 floats).
    Reg(u32),
    /// `from` → `to`, two string registers.
    Spaces { from: u32, to: u32 },
}

/// An operand of the three-value instructions ([`Unary3`](Inst::Unary3) and its kin): value
/// `k` is float register `off + step·k`, `step` 0 broadcasting a one-value operand.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub struct V3 {
    pub off: u32,
    pub step: u32,
}

impl V3 {
    #[inline(always)]
    pub fn at(self, k: u32) -> u32 {
        self.off + self.step * k
    }
}

/// One value of any class, for printf-family arguments and closure arguments.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Val {
    F { f: F, base: crate::oso::BaseType },
    I { off: u32, n: u32 },
    S { off: u32, n: u32 },
    C { off: u32, n: u32 },
}

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Message {
    Printf,
    Warning,
    Error,
    /// `format`: the result string register.
    Format(u32),
}

#[derive(Clone, Debug)]
pub struct Printf {
    pub kind: Message,
    pub fmt: u32,
    pub args: Box<[Val]>,
    /// The shader's name, for the prefix OSL gives `warning` and `error` text.
    pub shader: Arc<str>,
}

#[derive(Clone, Debug)]
pub struct ClosureOp {
    pub dst: u32,
    pub weight: Option<F>,
    pub id: ClosureId,
    pub args: Box<[Val]>,
    pub keywords: Box<[(Arc<str>, Val)]>,
}

#[derive(Clone, Debug)]
pub struct NoiseOp {
    /// Resolved at load when the name is a constant; else read from `name` per call.
    pub kind: Option<NoiseKind>,
    pub name: Option<u32>,
    pub periodic: bool,
    pub dst: F,
    pub p: F,
    pub t: Option<F>,
    pub pp: Option<F>,
    pub pt: Option<F>,
}

/// A texture option whose value comes from a register.
#[derive(Clone, Debug)]
pub struct TexOption {
    pub name: Arc<str>,
    pub value: Val,
}

#[derive(Clone, Debug)]
pub struct TextureOp {
    pub dst: F,
    pub file: u32,
    pub s: F,
    pub t: F,
    /// dsdx, dtdx, dsdy, dtdy when given explicitly.
    pub derivs: Option<[F; 4]>,
    pub options: Box<[TexOption]>,
    /// Index into the group's op descriptions (for warnings).
    pub op: u32,
}

#[derive(Clone, Debug)]
pub struct EnvironmentOp {
    pub dst: F,
    pub file: u32,
    /// The direction (a vector operand; its partials when `derivs` is absent).
    pub r: F,
    /// dRdx, dRdy when given explicitly.
    pub derivs: Option<[F; 2]>,
    pub options: Box<[TexOption]>,
    pub op: u32,
}

#[derive(Clone, Debug)]
pub struct GetAttr {
    pub result: u32,
    pub object: Option<u32>,
    pub name: u32,
    pub index: Option<u32>,
    pub dst: Val,
}

/// The register file of an element access other than floats.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum File {
    Int,
    Str,
    Closure,
}

/// An array element access: element `idx` (an int register, clamped to `0..len`) of
/// `comps` values.
#[derive(Copy, Clone, Debug)]
pub struct Elem {
    pub file: File,
    pub dst: u32,
    pub src: u32,
    pub comps: u32,
    pub len: u32,
    pub idx: u32,
    pub op: u32,
}

#[derive(Clone, Debug)]
pub enum Inst {
    Jump(u32),
    JumpIfZero {
        cond: u32,
        target: u32,
    },
    /// `exit`: leaves the current layer.
    Exit,
    /// Runs the upstream layer of connection `conn` if it has not run, then copies the
    /// connected value.
    UseParam {
        conn: u32,
    },

    Unary {
        f: Un,
        dst: F,
        a: F,
    },
    Binary {
        f: Bin,
        dst: F,
        a: F,
        b: F,
    },
    Ternary {
        f: Tern,
        dst: F,
        a: F,
        b: F,
        c: F,
    },
    /// [`Unary`](Inst::Unary) of one value without partials; operands are float registers.
    UnaryS {
        f: Un,
        dst: u32,
        a: u32,
    },
    /// [`Binary`](Inst::Binary) of one value without partials.
    BinaryS {
        f: Bin,
        dst: u32,
        a: u32,
        b: u32,
    },
    /// [`BinaryS`](Inst::BinaryS) of the four arithmetic operations, each its own
    /// instruction: they are most of a shade's arithmetic, and the interpreter's one
    /// dispatch then picks the operation too (a second branch on `f` mispredicts often).
    AddS {
        dst: u32,
        a: u32,
        b: u32,
    },
    SubS {
        dst: u32,
        a: u32,
        b: u32,
    },
    MulS {
        dst: u32,
        a: u32,
        b: u32,
    },
    DivS {
        dst: u32,
        a: u32,
        b: u32,
    },
    /// [`Unary`](Inst::Unary) of three values (a colour or a vector) without partials.
    Unary3 {
        f: Un,
        dst: u32,
        a: V3,
    },
    /// [`Binary`](Inst::Binary) of three values without partials.
    Binary3 {
        f: Bin,
        dst: u32,
        a: V3,
        b: V3,
    },
    FTest {
        f: FTest,
        dst: u32,
        a: F,
    },
    IUnary {
        f: IUn,
        dst: u32,
        a: u32,
    },
    IBinary {
        f: IOp,
        dst: u32,
        a: u32,
        b: u32,
    },
    /// [`IBinary`](Inst::IBinary) followed by a [`Jump`](Inst::Jump) to `target` (a loop's
    /// step and its jump back), fused by [`fuse_branches`]; the jump keeps its slot.
    IBinaryJump {
        f: IOp,
        dst: u32,
        a: u32,
        b: u32,
        target: u32,
    },
    IntToFloat {
        dst: F,
        src: u32,
    },
    FloatToInt {
        dst: u32,
        src: F,
        n: u32,
    },
    CmpF {
        op: Cmp,
        dst: u32,
        a: F,
        b: F,
    },
    /// [`CmpF`](Inst::CmpF) of one value each: operands are float registers (partials are
    /// not compared).
    CmpF1 {
        op: Cmp,
        dst: u32,
        a: u32,
        b: u32,
    },
    /// [`CmpI`](Inst::CmpI) whose result the next instruction, a `JumpIfZero` on `dst`,
    /// tests ([`fuse_branches`]): writes `dst` as the compare does, then jumps to `target`
    /// when it is 0, else past that `JumpIfZero` (which stays, for jumps that land on it).
    BranchCmpI {
        op: Cmp,
        dst: u32,
        a: u32,
        b: u32,
        target: u32,
    },
    /// [`CmpF1`](Inst::CmpF1) fused with the `JumpIfZero` after it, as
    /// [`BranchCmpI`](Inst::BranchCmpI).
    BranchCmpF1 {
        op: Cmp,
        dst: u32,
        a: u32,
        b: u32,
        target: u32,
    },
    /// A run of [`CopyF1`](Inst::CopyF1) and [`CopyF3`](Inst::CopyF3) (`(dst, src)` each, in
    /// order) as one instruction
    /// ([`fuse_copies`]); the run's other copies keep their slots, for jumps that land on
    /// them, and this jumps past them.
    CopyF1s {
        pairs: Box<[(u32, u32)]>,
        /// The instructions after this one that the run covers (a three-value copy is
        /// three pairs).
        skip: u32,
    },
    /// A run of one-closure [`CopyC`](Inst::CopyC), as [`CopyF1s`](Inst::CopyF1s).
    CopyCs {
        pairs: Box<[(u32, u32)]>,
        skip: u32,
    },
    CmpI {
        op: Cmp,
        dst: u32,
        a: u32,
        b: u32,
    },
    CmpS {
        op: Cmp,
        dst: u32,
        a: u32,
        b: u32,
    },
    /// `dst = src`, src broadcast when it has one value.
    CopyF {
        dst: F,
        src: F,
    },
    /// [`CopyF`](Inst::CopyF) of one value without partials.
    CopyF1 {
        dst: u32,
        src: u32,
    },
    /// [`CopyF`](Inst::CopyF) of three values without partials.
    CopyF3 {
        dst: u32,
        src: V3,
    },
    /// A float times the identity.
    Diag {
        dst: F,
        src: F,
    },
    CopyI {
        dst: u32,
        src: u32,
        n: u32,
    },
    CopyS {
        dst: u32,
        src: u32,
        n: u32,
    },
    CopyC {
        dst: u32,
        src: u32,
        n: u32,
    },
    NullC {
        dst: u32,
        n: u32,
    },

    /// `dst = idx` clamped into `0..len`, reported (once per `op`) when out of range: a
    /// matrix's row or column (`mxcompref`, `mxcompassign`).
    CheckIndex {
        dst: u32,
        idx: u32,
        len: u32,
        op: u32,
    },
    /// `dst = src[idx]` over elements of `comps` values (`compref`, `aref`, `mxcompref`).
    GetF {
        dst: F,
        src: F,
        comps: u32,
        len: u32,
        idx: u32,
        op: u32,
    },
    SetF {
        dst: F,
        src: F,
        comps: u32,
        len: u32,
        idx: u32,
        op: u32,
    },
    /// `dst = src[idx]` in a non-float register file (`comps` values per element).
    Get(Elem),
    /// `dst[idx] = src` in a non-float register file.
    Set(Elem),

    Dot {
        dst: F,
        a: F,
        b: F,
    },
    Cross {
        dst: F,
        a: F,
        b: F,
    },
    Length {
        dst: F,
        a: F,
    },
    Distance {
        dst: F,
        a: F,
        b: F,
    },
    Normalize {
        dst: F,
        a: F,
    },
    Luminance {
        dst: F,
        a: F,
    },
    Blackbody {
        dst: F,
        a: F,
    },
    MatMul {
        dst: F,
        a: F,
        b: F,
    },
    /// `a · inverse(b)`; `a` may be a float (one value).
    MatDiv {
        dst: F,
        a: F,
        b: F,
    },
    Determinant {
        dst: F,
        a: F,
    },
    Transpose {
        dst: F,
        a: F,
    },
    /// A matrix from `from` space to `to` space (`to` absent: to common), with an optional
    /// matrix of values in `from` space applied first.
    MatrixSpaces {
        dst: F,
        from: u32,
        to: Option<u32>,
        values: Option<F>,
    },
    /// `getmatrix`: as above, with a success flag.
    GetMatrix {
        result: u32,
        dst: F,
        from: u32,
        to: u32,
    },
    Transform {
        kind: TripleKind,
        dst: F,
        m: MatSrc,
        src: F,
    },
    /// A color converted between color spaces (`transformc`, colour constructors).
    TransformC {
        dst: F,
        from: u32,
        to: u32,
        src: F,
        op: u32,
    },

    Noise(Box<NoiseOp>),
    Deriv {
        y: bool,
        dst: F,
        src: F,
    },
    FilterWidth {
        dst: F,
        src: F,
    },
    Area {
        dst: F,
        p: F,
    },
    CalculateNormal {
        dst: F,
        p: F,
    },

    Closure(Box<ClosureOp>),
    /// closure × (float or color).
    ClMul {
        dst: u32,
        c: u32,
        w: F,
    },
    ClAdd {
        dst: u32,
        a: u32,
        b: u32,
    },

    Printf(Box<Printf>),
    Concat {
        dst: u32,
        parts: Box<[u32]>,
    },
    Strlen {
        dst: u32,
        s: u32,
    },
    StartsWith {
        dst: u32,
        s: u32,
        sub: u32,
        ends: bool,
    },
    Substr {
        dst: u32,
        s: u32,
        start: u32,
        len: u32,
    },
    Stoi {
        dst: u32,
        s: u32,
    },
    Stof {
        dst: F,
        s: u32,
    },
    Getchar {
        dst: u32,
        s: u32,
        idx: u32,
    },
    /// OSL's `hash(int)`: lookup3 of the int's bits.
    HashI {
        dst: u32,
        src: u32,
    },
    /// OSL's `hash()` of float bits: a float or a triple, then optionally a float (1 to 4
    /// words, as `inthashf`).
    HashF {
        dst: u32,
        a: F,
        b: Option<F>,
    },
    /// `result = gettextureinfo(file, name, dest)`: the texture system's answer of
    /// `dest`'s type (see `TextureSystem::texture_info`).
    TextureInfo(Box<TextureInfoOp>),
    /// OSL's `spline` / `splineinverse` (see `spline.rs`).
    Spline(Box<SplineOp>),
    /// `dst = split(s, results[len], sep, maxsplit)`: OIIO's `Strutil::split` (whitespace
    /// runs when `sep` is absent or empty; at most `maxsplit` pieces, the last the rest),
    /// `maxsplit` clamped into `0..=len` (absent: `len`).
    Split {
        dst: u32,
        s: u32,
        results: u32,
        len: u32,
        sep: Option<u32>,
        maxsplit: Option<u32>,
    },

    SurfaceArea {
        dst: F,
    },
    RayType {
        dst: u32,
        name: u32,
    },
    Backfacing {
        dst: u32,
    },
    IsConnected {
        dst: u32,
        value: i32,
    },
    GetAttribute(Box<GetAttr>),
    Texture(Box<TextureOp>),
    /// `environment()`: a lat-long lookup by direction.
    Environment(Box<EnvironmentOp>),
}

impl Inst {
    /// The same instruction in a cheaper form where its operands allow one: most shading
    /// arithmetic is on single floats without partials, which need neither the per-value
    /// broadcast test nor the partials' bookkeeping of the general forms.
    pub fn specialised(self) -> Inst {
        let scalar = |dst: F| dst.n == 1 && !dst.has_derivs();
        // Colours and vectors come next; their operands are three values or one broadcast
        // (only partials are read past a value, and these destinations take none).
        let triple = |dst: F| dst.n == 3 && !dst.has_derivs();
        let v3 = |o: F| V3 {
            off: o.off,
            step: (o.n != 1) as u32,
        };
        // With one destination value, every operand is read at its own offset (a one-value
        // operand broadcasts, a wider one gives its first value).
        match self {
            Inst::Unary { f, dst, a } if scalar(dst) => Inst::UnaryS {
                f,
                dst: dst.off,
                a: a.off,
            },
            Inst::Binary { f, dst, a, b } if scalar(dst) => {
                let (dst, a, b) = (dst.off, a.off, b.off);
                match f {
                    Bin::Add => Inst::AddS { dst, a, b },
                    Bin::Sub => Inst::SubS { dst, a, b },
                    Bin::Mul => Inst::MulS { dst, a, b },
                    Bin::Div => Inst::DivS { dst, a, b },
                    f => Inst::BinaryS { f, dst, a, b },
                }
            }
            Inst::CopyF { dst, src } if scalar(dst) => Inst::CopyF1 {
                dst: dst.off,
                src: src.off,
            },
            Inst::Unary { f, dst, a } if triple(dst) => Inst::Unary3 {
                f,
                dst: dst.off,
                a: v3(a),
            },
            Inst::Binary { f, dst, a, b } if triple(dst) => Inst::Binary3 {
                f,
                dst: dst.off,
                a: v3(a),
                b: v3(b),
            },
            Inst::CopyF { dst, src } if triple(dst) => Inst::CopyF3 {
                dst: dst.off,
                src: v3(src),
            },
            Inst::CmpF { op, dst, a, b } if a.n == 1 && b.n == 1 => Inst::CmpF1 {
                op,
                dst,
                a: a.off,
                b: b.off,
            },
            other => other,
        }
    }
}

/// Makes the jump targets of one layer's instructions (group indices until now) relative
/// to the layer's first instruction, `start`: the interpreter walks a layer's slice.
pub(crate) fn relative_jumps(code: &mut [Inst], start: u32) {
    for inst in code {
        match inst {
            Inst::Jump(t)
            | Inst::IBinaryJump { target: t, .. }
            | Inst::JumpIfZero { target: t, .. }
            | Inst::BranchCmpI { target: t, .. }
            | Inst::BranchCmpF1 { target: t, .. } => *t -= start,
            _ => {}
        }
    }
}

/// Fuses each one-value compare with the `JumpIfZero` on its result that follows it (a
/// loop's or an `if`'s condition) into one instruction, so the pair costs one dispatch; and
/// an int operation followed by a jump (a loop's step and its jump back).
/// Every instruction keeps its index: the `JumpIfZero` stays in place for jumps that land
/// on it, and the fused compare jumps past it. `code` is one layer's instructions.
pub(crate) fn fuse_branches(code: &mut [Inst]) {
    for i in 1..code.len() {
        if let (Inst::IBinary { f, dst, a, b }, Inst::Jump(target)) = (&code[i - 1], &code[i]) {
            code[i - 1] = Inst::IBinaryJump {
                f: *f,
                dst: *dst,
                a: *a,
                b: *b,
                target: *target,
            };
            continue;
        }
        let Inst::JumpIfZero { cond, target } = code[i] else {
            continue;
        };
        let fused = match code[i - 1] {
            Inst::CmpI { op, dst, a, b } if dst == cond => Inst::BranchCmpI {
                op,
                dst,
                a,
                b,
                target,
            },
            Inst::CmpF1 { op, dst, a, b } if dst == cond => Inst::BranchCmpF1 {
                op,
                dst,
                a,
                b,
                target,
            },
            _ => continue,
        };
        code[i - 1] = fused;
    }
}

/// Makes each run of two or more one-value float copies, and each of one-closure copies,
/// one instruction ([`Inst::CopyF1s`], [`Inst::CopyCs`]): OSL's assignments, function
/// results and constructors leave such runs, each copy a dispatch. `code` is one layer's
/// instructions; indices stay as they were.
pub(crate) fn fuse_copies(code: &mut [Inst]) {
    type Pick = dyn Fn(&Inst) -> Option<Vec<(u32, u32)>>;
    // A three-value copy is three one-value copies in order, as it runs them.
    let f1 = |i: &Inst| match *i {
        Inst::CopyF1 { dst, src } => Some(vec![(dst, src)]),
        Inst::CopyF3 { dst, src } => Some((0..3).map(|k| (dst + k, src.at(k))).collect()),
        _ => None,
    };
    let c1 = |i: &Inst| match *i {
        Inst::CopyC { dst, src, n: 1 } => Some(vec![(dst, src)]),
        _ => None,
    };
    let mut i = 0;
    while i < code.len() {
        // The copies of the run from `i`: how many instructions, and their (dst, src).
        let run = |pick: &Pick| {
            let parts: Vec<_> = code[i..].iter().map_while(pick).collect();
            (parts.len(), parts.concat())
        };
        let ((nf, floats), (nc, closures)) = (run(&f1), run(&c1));
        // Each instruction but the first is skipped: the fused one stands for `n`.
        if nf >= 2 {
            code[i] = Inst::CopyF1s {
                pairs: floats.into_boxed_slice(),
                skip: nf as u32 - 1,
            };
        } else if nc >= 2 {
            code[i] = Inst::CopyCs {
                pairs: closures.into_boxed_slice(),
                skip: nc as u32 - 1,
            };
        }
        i += nf.max(nc).max(1);
    }
}

/// `dst = spline(basis, x, [count,] knots)` or `splineinverse`: `knots` the whole array
/// (`len` elements of `comps` floats), `count` the knots to use (absent: `len`).
#[derive(Clone, Debug)]
pub struct SplineOp {
    pub dst: F,
    pub basis: u32,
    pub x: F,
    pub knots: F,
    pub comps: u32,
    pub len: u32,
    pub count: Option<u32>,
    pub inverse: bool,
    /// OSL's choice of dual arithmetic: the result carries derivatives and x (or, for
    /// `spline`, the knots) does too.
    pub duals: bool,
}

#[derive(Clone, Debug)]
pub struct TextureInfoOp {
    pub result: u32,
    pub file: u32,
    pub name: u32,
    pub dest: Val,
    /// This op's origin, to report a missing file once.
    pub op: u32,
}
