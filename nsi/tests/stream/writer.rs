//! The writer: exact text, floats that read back bit for bit, escapes, errors.

use super::*;
use nodal_nsi::ascii::{Writer, escape_into};
use nodal_nsi::{Arg, CommandSink, NsiStr, Pointer, Type};

fn f32_specials() -> Vec<f32> {
    vec![
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.1,
        1.0 / 3.0,
        f32::EPSILON,
        f32::MIN_POSITIVE,
        f32::from_bits(1),
        f32::from_bits(0x007f_ffff),
        -f32::from_bits(1),
        f32::MAX,
        f32::MIN,
        16_777_217.0,
        1e-40,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NAN,
        -f32::NAN,
    ]
}

fn f64_specials() -> Vec<f64> {
    vec![
        0.0,
        -0.0,
        0.1,
        0.1 + 0.2,
        1.0 / 3.0,
        f64::EPSILON,
        f64::MIN_POSITIVE,
        f64::from_bits(1),
        f64::from_bits(0x000f_ffff_ffff_ffff),
        f64::MAX,
        f64::MIN,
        1e300,
        -1e-300,
        9_007_199_254_740_993.0,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        -f64::NAN,
    ]
}

#[test]
fn ryu_spellings_parse_back() {
    // The writer uses ryu; the reader uses fast-float2. They must agree on the
    // non-finite spellings.
    let mut b = ryu::Buffer::new();
    assert_eq!(b.format(f32::NAN), "NaN");
    assert_eq!(b.format(f32::INFINITY), "inf");
    assert_eq!(b.format(f32::NEG_INFINITY), "-inf");
    assert_eq!(b.format(f64::NAN), "NaN");
    assert!(fast_float2::parse::<f32, _>("NaN").unwrap().is_nan());
    assert_eq!(fast_float2::parse::<f32, _>("inf").unwrap(), f32::INFINITY);
    assert_eq!(
        fast_float2::parse::<f32, _>("-inf").unwrap(),
        f32::NEG_INFINITY
    );
    assert!(fast_float2::parse::<f64, _>("NaN").unwrap().is_nan());
    assert_eq!(fast_float2::parse::<f64, _>("inf").unwrap(), f64::INFINITY);
    assert_eq!(
        fast_float2::parse::<f64, _>("-inf").unwrap(),
        f64::NEG_INFINITY
    );
}

#[test]
fn floats_read_back_bit_identical() {
    let f = f32_specials();
    let d = f64_specials();
    let m32: Vec<[f32; 16]> = vec![std::array::from_fn(|i| f[i % f.len()])];
    let m64: Vec<[f64; 16]> = vec![std::array::from_fn(|i| d[i % d.len()])];
    let trip: Vec<[f32; 3]> = f
        .chunks(3)
        .filter(|c| c.len() == 3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let mut cmds = vec![Command::SetAttribute {
        handle: "h".into(),
        args: vec![
            Arg::float("f", &f),
            Arg::double("d", &d),
            Arg::matrix("m", &m32),
            Arg::double_matrix("dm", &m64),
            Arg::triples("c", Type::Color, &trip),
            Arg::triples("p", Type::Point, &trip).array_len(2),
        ],
    }];
    for t in &d {
        cmds.push(Command::SetAttributeAtTime {
            handle: "h".into(),
            time: *t,
            args: vec![Arg::float("one", &[f[cmds.len() % f.len()]])],
        });
    }
    let text = write(&cmds);
    let out = read(&text);
    out.clean();
    assert!(
        bit_eq_all(&out.cmds, &cmds),
        "{}",
        String::from_utf8_lossy(&text)
    );
    // Shortest forms, and the sign of NaN kept.
    let text = String::from_utf8(text).unwrap();
    assert!(
        text.contains("\"f\" \"float\" 19 [ 0 -0 1 -1 0.1 0.33333334 1.1920929e-7"),
        "{text}"
    );
    assert!(text.contains("inf -inf NaN -NaN ]"), "{text}");
    assert!(text.contains("SetAttributeAtTime \"h\" -NaN\n"), "{text}");
}

#[test]
fn nan_payloads_become_the_quiet_nan_of_the_same_sign() {
    // The text format has no spelling for a NaN's payload.
    let odd = f32::from_bits(0xffc0_1234);
    let cmds = [Command::SetAttribute {
        handle: "h".into(),
        args: vec![Arg::float("x", &[odd])],
    }];
    let out = read(&write(&cmds));
    let v = out.cmds[0].args()[0].as_f32().unwrap()[0];
    assert_eq!(v.to_bits(), (-f32::NAN).to_bits());
}

#[test]
fn exact_text() {
    let cmds = [
        Command::Create {
            handle: "m".into(),
            node_type: "mesh".into(),
            args: vec![],
        },
        Command::SetAttribute {
            handle: "m".into(),
            args: vec![
                Arg::triples("P", Type::Point, &[[0.0, 0.5, 1.0]]).per_vertex(),
                Arg::integer("nvertices", &[3]),
                Arg::string("s", &["a\"b\\c\n\t\x01\x7f\u{e9}"]),
                Arg::double("r", &[1.0, 2.0])
                    .array_len(2)
                    .linear_interpolation(),
                Arg::int64("e", &[]),
            ],
        },
        Command::Connect {
            from: "m".into(),
            from_attr: "".into(),
            to: ".root".into(),
            to_attr: "objects".into(),
            args: vec![Arg::integer("priority", &[2])],
        },
        Command::SetAttributeAtTime {
            handle: "t".into(),
            time: 0.25,
            args: vec![],
        },
        Command::End,
    ];
    let text = write(&cmds);
    assert_eq!(
        String::from_utf8(text).unwrap(),
        "Create \"m\" \"mesh\"\n\
         SetAttribute \"m\"\n  \
           \"P\" \"v point\" 1 [ 0 0.5 1 ]\n  \
           \"nvertices\" \"int\" 1 3\n  \
           \"s\" \"string\" 1 \"a\\\"b\\\\c\\n\\t\\001\x7f\u{e9}\"\n  \
           \"r\" \"l double[2]\" 1 [ 1 2 ]\n  \
           \"e\" \"int64\" 0 [ ]\n\
         Connect \"m\" \"\" \".root\" \"objects\"\n  \
           \"priority\" \"int\" 1 2\n\
         SetAttributeAtTime \"t\" 0.25\n\
         End\n"
    );
}

#[test]
fn long_lists_are_wrapped() {
    let v: Vec<i32> = (0..30).collect();
    let cmds = [Command::SetAttribute {
        handle: "h".into(),
        args: vec![Arg::integer("v", &v)],
    }];
    let text = String::from_utf8(write(&cmds)).unwrap();
    assert_eq!(text.lines().count(), 4, "{text}");
    assert!(text.contains(" 11\n    12 "), "{text}");
    assert_eq!(read(text.as_bytes()).clean().cmds, cmds);
}

#[test]
fn every_byte_is_escaped_to_printable_text() {
    let all: Vec<u8> = (0..=255u8).collect();
    let mut q = Vec::new();
    escape_into(&mut q, &all);
    // No control byte is written raw; bytes from 0x7f up are (strings are bytes).
    assert!(
        q.iter().all(|&b| b >= 0x20),
        "{:?}",
        q.escape_ascii().to_string()
    );
    let cmds = [Command::Create {
        handle: NsiStr::new(&all),
        node_type: NsiStr::new(&all[128..]),
        args: vec![Arg::string("s", &[NsiStr::new(&all), NsiStr::new(b"")])],
    }];
    let out = read(&write(&cmds));
    out.clean();
    assert_eq!(out.cmds, cmds);
}

#[test]
fn pointers_are_written_as_zeros_and_refused_on_reading() {
    let cmds = [Command::SetAttribute {
        handle: "h".into(),
        args: vec![
            Arg::pointer("cb", &[Pointer::new(5u32), Pointer::new(6u32)]),
            Arg::integer("k", &[1]),
        ],
    }];
    let text = write(&cmds);
    assert!(String::from_utf8_lossy(&text).contains("\"cb\" \"pointer\" 2 [ 0 0 ]"));
    let out = read(&text);
    assert_eq!(out.codes(), [(Level::Error, 1010, 2, 8)]);
    assert_eq!(
        out.cmds,
        [Command::SetAttribute {
            handle: "h".into(),
            args: vec![Arg::integer("k", &[1])]
        }]
    );
}

/// A sink that accepts `room` bytes, then fails.
struct Full {
    room: usize,
}

impl io::Write for Full {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.room == 0 {
            return Err(io::Error::other("disk full"));
        }
        let n = buf.len().min(self.room);
        self.room -= n;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_write_error_is_kept_and_later_commands_are_discarded() {
    let mut w = Writer::new(Full { room: 10 });
    w.command(Command::End, None);
    assert!(w.take_error().is_none());
    w.command(
        Command::Evaluate {
            args: vec![Arg::string("filename", &["a.nsi"])],
        },
        None,
    );
    w.command(Command::End, None);
    let e = w.take_error().expect("the second command overflows");
    assert_eq!(e.to_string(), "disk full");
    // Only the first error is kept.
    assert!(w.take_error().is_none());
    assert_eq!(w.into_inner().room, 0);
}
