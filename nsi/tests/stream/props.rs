//! Property tests: write → read is the identity, read → write → read is a fixed point,
//! and no input (random bytes, mutated streams, corrupted gzip) panics or hangs.

use super::*;
use nodal_nsi::types::Scalar;
use nodal_nsi::{Arg, Flags, NsiStr, Type, Values};
use proptest::collection::vec;
use proptest::prelude::*;
use proptest::sample::select;

// ---- strategies ----

fn odd_byte() -> impl Strategy<Value = u8> {
    prop_oneof![
        4 => b'a'..=b'z',
        1 => Just(b'"'),
        1 => Just(b'\\'),
        1 => 0u8..0x20,
        1 => 0x80u8..=0xff,
        1 => any::<u8>(),
        1 => select(&b"#[] \n\t078"[..]),
    ]
}

fn odd_string() -> impl Strategy<Value = NsiStr> {
    prop_oneof![
        1 => Just(NsiStr::default()),
        6 => vec(odd_byte(), 0..10).prop_map(NsiStr::from),
        // Invalid UTF-8, and strings that look like other tokens.
        1 => select(vec![
            &b"\xc3\x28\xff"[..], b"End", b"Create", b".root", b"nan", b"#", b"[", b"]", b"1", b"\\101",
        ])
        .prop_map(NsiStr::new),
    ]
}

fn canonical_nan32(v: f32) -> f32 {
    // A NaN's payload has no text spelling; its sign does.
    if v.is_nan() { f32::NAN.copysign(v) } else { v }
}

fn canonical_nan64(v: f64) -> f64 {
    if v.is_nan() { f64::NAN.copysign(v) } else { v }
}

fn f32v() -> impl Strategy<Value = f32> {
    prop_oneof![
        3 => any::<u32>().prop_map(f32::from_bits),
        2 => any::<f32>(),
        2 => (-1000i32..1000).prop_map(|i| i as f32 / 8.0),
        2 => select(vec![
            0.0,
            -0.0,
            f32::MAX,
            f32::MIN,
            f32::MIN_POSITIVE,
            f32::from_bits(1),
            -f32::from_bits(0x007f_ffff),
            f32::EPSILON,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            0.1,
        ]),
    ]
    .prop_map(canonical_nan32)
}

fn f64v() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => any::<u64>().prop_map(f64::from_bits),
        2 => any::<f64>(),
        2 => (-1000i32..1000).prop_map(|i| f64::from(i) / 8.0),
        2 => select(vec![
            0.0,
            -0.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            5e-324,
            1e-300,
            1e300,
            -1.7976931348623157e308,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
            0.1,
            f64::from(f32::MAX) * 2.0,
        ]),
    ]
    .prop_map(canonical_nan64)
}

fn i32v() -> impl Strategy<Value = i32> {
    prop_oneof![3 => any::<i32>(), 2 => -10i32..10, 1 => select(vec![i32::MIN, i32::MAX])]
}

fn i64v() -> impl Strategy<Value = i64> {
    prop_oneof![3 => any::<i64>(), 2 => -10i64..10, 1 => select(vec![i64::MIN, i64::MAX])]
}

const STREAM_TYPES: [Type; 11] = [
    Type::Float,
    Type::Integer,
    Type::String,
    Type::Color,
    Type::Point,
    Type::Vector,
    Type::Normal,
    Type::Matrix,
    Type::Double,
    Type::Int64,
    Type::DoubleMatrix,
];

fn values(ty: Type, n: usize) -> BoxedStrategy<Values> {
    match ty.scalar() {
        Scalar::F32 => vec(f32v(), n).prop_map(|v| Values::F32(v.into())).boxed(),
        Scalar::F64 => vec(f64v(), n).prop_map(|v| Values::F64(v.into())).boxed(),
        Scalar::I32 => vec(i32v(), n).prop_map(|v| Values::I32(v.into())).boxed(),
        Scalar::I64 => vec(i64v(), n).prop_map(|v| Values::I64(v.into())).boxed(),
        Scalar::String => vec(odd_string(), n)
            .prop_map(|v| Values::String(v.into()))
            .boxed(),
        Scalar::Pointer => unreachable!("streams carry no pointers"),
    }
}

/// Any argument a stream can carry: every type but pointer, with or without an array
/// length, every flag combination.
fn arg() -> impl Strategy<Value = Arg> {
    (
        odd_string(),
        select(&STREAM_TYPES[..]),
        prop::option::of(1usize..4),
        prop_oneof![3 => 1usize..3, 1 => Just(0usize), 1 => 3usize..5],
        0u32..8,
    )
        .prop_flat_map(|(name, ty, al, count, flags)| {
            let n = count * al.unwrap_or(1) * ty.components();
            values(ty, n).prop_map(move |v| {
                let flags = Flags::from_bits_truncate(flags << 1);
                Arg::with_layout(name.clone(), ty, count, al, flags, v).expect("a valid layout")
            })
        })
}

fn command() -> impl Strategy<Value = Command> {
    let s = odd_string;
    let args = || vec(arg(), 0..4);
    prop_oneof![
        args().prop_map(|args| Command::Begin { args }),
        Just(Command::End),
        (s(), s(), args()).prop_map(|(handle, node_type, args)| Command::Create {
            handle,
            node_type,
            args
        }),
        (s(), args()).prop_map(|(handle, args)| Command::Delete { handle, args }),
        (s(), s(), args()).prop_map(|(from, to, args)| Command::Rename { from, to, args }),
        (s(), args()).prop_map(|(handle, args)| Command::SetAttribute { handle, args }),
        (s(), f64v(), args()).prop_map(|(handle, time, args)| Command::SetAttributeAtTime {
            handle,
            time,
            args
        }),
        (s(), s()).prop_map(|(handle, name)| Command::DeleteAttribute { handle, name }),
        (s(), s(), s(), s(), args()).prop_map(|(from, from_attr, to, to_attr, args)| {
            Command::Connect {
                from,
                from_attr,
                to,
                to_attr,
                args,
            }
        }),
        (s(), s(), s(), s()).prop_map(|(from, from_attr, to, to_attr)| Command::Disconnect {
            from,
            from_attr,
            to,
            to_attr
        }),
        args().prop_map(|args| Command::Evaluate { args }),
        args().prop_map(|args| Command::RenderControl { args }),
    ]
}

fn commands() -> impl Strategy<Value = Vec<Command>> {
    vec(command(), 0..8)
}

// ---- a writer with random style, to feed the reader what other writers may write ----

/// Writes commands with random spacing, comments, escapes, number spellings, type name
/// aliases, `i` prefixes, bare values and extra values (which the reader drops with a
/// warning). Reading its output must give the same commands.
struct Styler {
    state: u64,
    out: Vec<u8>,
    /// Parameters given more values than their count.
    extras: usize,
}

impl Styler {
    fn new(seed: u64) -> Styler {
        Styler {
            state: seed | 1,
            out: Vec::new(),
            extras: 0,
        }
    }

    fn pick(&mut self, n: usize) -> usize {
        self.state ^= self.state << 13;
        self.state ^= self.state >> 7;
        self.state ^= self.state << 17;
        (self.state % n as u64) as usize
    }

    fn put(&mut self, s: &[u8]) {
        self.out.extend_from_slice(s);
    }

    fn sep(&mut self) {
        let seps: [&[u8]; 8] = [
            b" ",
            b" ",
            b"\n",
            b"\t",
            b"   ",
            b" # comment \" [ ] End\n",
            b"\r\n",
            b"\n#\n",
        ];
        let i = self.pick(seps.len());
        self.put(seps[i]);
    }

    fn string(&mut self, s: &[u8]) {
        self.put(b"\"");
        for (i, &b) in s.iter().enumerate() {
            let next_is_octal = s.get(i + 1).is_some_and(|n| (b'0'..=b'7').contains(n));
            let octal3 = format!("\\{b:03o}");
            let short = format!("\\{b:o}");
            let named: Option<&[u8]> = match b {
                b'"' => Some(b"\\\""),
                b'\\' => Some(b"\\\\"),
                b'\n' => Some(b"\\n"),
                b'\t' => Some(b"\\t"),
                b'\r' => Some(b"\\r"),
                0x07 => Some(b"\\a"),
                0x08 => Some(b"\\b"),
                0x0c => Some(b"\\f"),
                0x0b => Some(b"\\v"),
                _ => None,
            };
            let must_escape = b == b'"' || b == b'\\';
            match self.pick(4) {
                0 => self.put(octal3.as_bytes()),
                1 if !next_is_octal => self.put(short.as_bytes()),
                2 if named.is_some() => self.put(named.unwrap_or_default()),
                _ if must_escape => self.put(named.unwrap_or_default()),
                _ => self.out.push(b),
            }
        }
        self.put(b"\"");
    }

    fn f32(&mut self, v: f32) {
        if let Some(s) = self.non_finite(v.is_nan(), v.is_infinite(), v.is_sign_negative()) {
            return self.put(s.as_bytes());
        }
        let s = match self.pick(4) {
            0 => ryu::Buffer::new().format(v).to_string(),
            1 => format!("{v}"),
            2 => format!("{v:e}"),
            // Nine significant digits identify every f32.
            _ => format!("{v:.8e}"),
        };
        self.put(s.as_bytes());
    }

    fn f64(&mut self, v: f64) {
        if let Some(s) = self.non_finite(v.is_nan(), v.is_infinite(), v.is_sign_negative()) {
            return self.put(s.as_bytes());
        }
        let s = match self.pick(4) {
            0 => ryu::Buffer::new().format(v).to_string(),
            1 => format!("{v}"),
            2 => format!("{v:e}"),
            _ => format!("{v:.16e}"),
        };
        self.put(s.as_bytes());
    }

    /// The spellings of ryu, C's printf and others.
    fn non_finite(&mut self, nan: bool, inf: bool, neg: bool) -> Option<&'static str> {
        let pick = |s: &mut Styler, v: &[&'static str]| v[s.pick(v.len())];
        Some(match (nan, inf, neg) {
            (true, _, false) => pick(self, &["NaN", "nan", "+nan", "NAN"]),
            (true, _, true) => pick(self, &["-NaN", "-nan"]),
            (_, true, false) => pick(self, &["inf", "Infinity", "+inf", "INF"]),
            (_, true, true) => pick(self, &["-inf", "-Infinity", "-INF"]),
            _ => return None,
        })
    }

    fn int(&mut self, v: i64) {
        let s = match (self.pick(3), v < 0) {
            (0, false) => format!("+{v}"),
            (1, false) => format!("00{v}"),
            (1, true) => format!("-00{}", v.unsigned_abs()),
            _ => v.to_string(),
        };
        self.put(s.as_bytes());
    }

    fn typespec(&mut self, a: &Arg) {
        let mut letters: Vec<u8> = Vec::new();
        for (flag, l) in [
            (Flags::PER_VERTEX, b'v'),
            (Flags::PER_FACE, b'f'),
            (Flags::INTERPOLATE_LINEAR, b'l'),
        ] {
            if a.flags().contains(flag) {
                letters.push(l);
            }
        }
        if self.pick(4) == 0 {
            letters.push(b'i');
        }
        // Any order, as one word or as several.
        let k = letters.len();
        for i in 0..k {
            letters.swap(i, i + self.pick(k - i));
        }
        let mut spec = Vec::new();
        let joined = self.pick(2) == 0;
        for l in letters {
            spec.push(l);
            if !joined {
                spec.push(b' ');
            }
        }
        if joined && !spec.is_empty() {
            spec.push(b' ');
        }
        let base = match a.ty() {
            Type::Integer if self.pick(2) == 0 => "integer",
            t => t.stream_name(),
        };
        spec.extend_from_slice(base.as_bytes());
        if a.is_array() {
            spec.extend_from_slice(format!("[{}]", a.array_length()).as_bytes());
        }
        self.string(&spec);
    }

    fn value(&mut self, v: &Values, i: usize) {
        match v {
            Values::F32(x) => self.f32(x[i]),
            Values::F64(x) => self.f64(x[i]),
            Values::I32(x) => self.int(i64::from(x[i])),
            Values::I64(x) => self.int(x[i]),
            Values::String(x) => self.string(x[i].as_bytes()),
            Values::Pointer(_) => unreachable!("streams carry no pointers"),
        }
    }

    fn arg(&mut self, a: &Arg) {
        self.string(a.name().as_bytes());
        self.sep();
        self.typespec(a);
        self.sep();
        self.int(a.count() as i64);
        self.sep();
        let v = a.values();
        let n = v.len();
        let numeric = !matches!(v, Values::String(_));
        let extra = if n > 0 && self.pick(6) == 0 {
            1 + self.pick(3)
        } else {
            0
        };
        if extra == 0 && ((n == 1 && self.pick(2) == 0) || (numeric && n > 1 && self.pick(4) == 0))
        {
            // Bare values: the reader takes as many as the count needs.
            for i in 0..n {
                if i > 0 {
                    self.sep();
                }
                self.value(v, i);
            }
            return;
        }
        self.put(b"[");
        if self.pick(2) == 0 {
            self.sep();
        }
        for i in 0..n + extra {
            if i > 0 {
                self.sep();
            }
            self.value(v, i % n.max(1));
        }
        if self.pick(2) == 0 {
            self.sep();
        }
        self.put(b"]");
        if extra > 0 {
            self.extras += 1;
        }
    }

    fn command(&mut self, c: &Command) {
        self.put(c.keyword().as_bytes());
        let strings: Vec<&NsiStr> = match c {
            Command::Create {
                handle, node_type, ..
            } => vec![handle, node_type],
            Command::Delete { handle, .. }
            | Command::SetAttribute { handle, .. }
            | Command::SetAttributeAtTime { handle, .. } => vec![handle],
            Command::Rename { from, to, .. } => vec![from, to],
            Command::DeleteAttribute { handle, name } => vec![handle, name],
            Command::Connect {
                from,
                from_attr,
                to,
                to_attr,
                ..
            }
            | Command::Disconnect {
                from,
                from_attr,
                to,
                to_attr,
            } => vec![from, from_attr, to, to_attr],
            _ => vec![],
        };
        for s in strings {
            self.sep();
            self.string(s.as_bytes());
        }
        if let Command::SetAttributeAtTime { time, .. } = c {
            self.sep();
            self.f64(*time);
        }
        for a in c.args() {
            self.sep();
            self.arg(a);
        }
        self.sep();
    }
}

fn styled(cmds: &[Command], seed: u64) -> (Vec<u8>, usize) {
    let mut st = Styler::new(seed);
    for c in cmds {
        st.command(c);
    }
    (st.out, st.extras)
}

// ---- mutations ----

#[derive(Clone, Debug)]
enum Mutation {
    Flip(usize, u8),
    Truncate(usize),
    Insert(usize, u8),
    Delete(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), 0u8..8).prop_map(|(p, bit)| Mutation::Flip(p, 1 << bit)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), select(&b"\"[]#\\ "[..])).prop_map(|(p, b)| Mutation::Insert(p, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Insert(p, b)),
        any::<usize>().prop_map(Mutation::Delete),
    ]
}

fn mutate(mut data: Vec<u8>, ms: &[Mutation]) -> Vec<u8> {
    for m in ms {
        let len = data.len();
        match *m {
            Mutation::Flip(p, bit) if len > 0 => data[p % len] ^= bit,
            Mutation::Truncate(p) => data.truncate(p % (len + 1)),
            Mutation::Insert(p, b) => data.insert(p % (len + 1), b),
            Mutation::Delete(p) if len > 0 => {
                data.remove(p % len);
            }
            _ => {}
        }
    }
    data
}

fn gzip(data: &[u8]) -> Vec<u8> {
    use flate2::{Compression, write::GzEncoder};
    use std::io::Write;
    let mut e = GzEncoder::new(Vec::new(), Compression::fast());
    e.write_all(data).unwrap();
    e.finish().unwrap()
}

/// Whatever the input, reading ends, and every command or diagnostic it produced
/// consumed input: at most one of each per byte, plus the final I/O or format error.
/// The trickled read agrees, and whatever came out is a fixed point of write → read.
fn check_any_input(input: &[u8], seed: u64) -> Result<(), TestCaseError> {
    let whole = read(input);
    prop_assert!(whole.cmds.len() + whole.diags.len() <= input.len() + 1);
    let _ = whole.codes();
    let trickled = read_trickle(input, seed);
    let io_error = |o: &Out| o.diags.last().is_some_and(|d| d.code == Code::IO);
    // An error that ends the read: the I/O error, or an inflated prefix that spells a
    // format the reader does not take (the binary stream's 0xcc).
    let ended = |o: &Out| {
        o.diags
            .last()
            .is_some_and(|d| d.code == Code::IO || d.code == Code::UNSUPPORTED_FORMAT)
    };
    if io_error(&whole) || io_error(&trickled) {
        // A corrupt gzip member. The decoder drops what it inflated in the read call that
        // found the corruption, so how much comes out before the error depends on the
        // read sizes: one read may stop on what the other never saw (its first inflated
        // bytes), but both must end on an error that stops reading.
        prop_assert!(
            ended(&whole) && ended(&trickled),
            "{:?}\n{:?}",
            whole.diags,
            trickled.diags
        );
    } else {
        assert_same(&whole, &trickled);
    }
    check_fixed_point(&whole.cmds)?;
    check_fixed_point(&trickled.cmds)
}

/// write → read gives back the commands, and writing them again gives the same text.
fn check_fixed_point(cmds: &[Command]) -> Result<(), TestCaseError> {
    let text = write(cmds);
    let again = read(&text);
    prop_assert!(again.diags.is_empty(), "{:?}", again.diags);
    prop_assert!(bit_eq_all(&again.cmds, cmds));
    prop_assert_eq!(write(&again.cmds), text);
    Ok(())
}

// Case counts keep the whole suite at a few seconds in the debug profile; a run with
// 20,000 cases each found nothing more.
proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    /// (1) Everything the writer writes reads back bit for bit, without a diagnostic,
    /// also through a source that returns a few bytes at a time.
    #[test]
    fn write_then_read_is_the_identity(cmds in commands(), seed in any::<u64>()) {
        let text = write(&cmds);
        let out = read(&text);
        prop_assert!(out.diags.is_empty(), "{:?}\n{}", out.diags, String::from_utf8_lossy(&text));
        prop_assert!(bit_eq_all(&out.cmds, &cmds), "{:?}\n{:?}", out.cmds, cmds);
        assert_same(&out, &read_trickle(&text, seed));
    }

    /// (2) Text in any style reads as the commands it spells, with one warning per
    /// parameter given extra values; read → write → read is then a fixed point.
    #[test]
    fn read_write_read_is_a_fixed_point(cmds in commands(), seed in any::<u64>()) {
        let (text, extras) = styled(&cmds, seed);
        let out = read(&text);
        let shown = String::from_utf8_lossy(&text);
        prop_assert_eq!(out.diags.len(), extras, "{:?}\n{}", out.diags, shown);
        prop_assert!(out.diags.iter().all(|d| d.code == Code::EXTRA_VALUES && d.level == Level::Warning));
        prop_assert!(bit_eq_all(&out.cmds, &cmds), "{:?}\n{:?}\n{}", out.cmds, cmds, shown);
        check_fixed_point(&out.cmds)?;
    }

}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    /// (3) Random bytes never panic or hang.
    #[test]
    fn random_bytes_are_survived(
        bytes in vec(prop_oneof![4 => any::<u8>(), 1 => select(&b"\"[]# \nEndCreate"[..])], 0..600),
        seed in any::<u64>(),
    ) {
        check_any_input(&bytes, seed)?;
    }

    /// (3) Mutated valid streams, plain or gzipped, never panic or hang, and the
    /// commands that survive are a fixed point.
    #[test]
    fn mutated_streams_are_survived(
        cmds in commands(),
        style in any::<u64>(),
        ms in vec(mutation(), 1..6),
        compress in any::<bool>(),
        seed in any::<u64>(),
    ) {
        let (text, _) = styled(&cmds, style);
        let input = if compress { mutate(gzip(&text), &ms) } else { mutate(text, &ms) };
        check_any_input(&input, seed)?;
    }
}
