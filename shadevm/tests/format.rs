//! OSL printf/format semantics through the public API of `nodal_shadevm::format`.
//! (The C-level engine is checked against glibc's own output in the module's
//! unit tests.)

// In a module so that `cargo test format` selects these tests too.
mod osl_format {
    use nodal_shadevm::format::{
        FormatArg, FormatError, MAX_PRECISION, MAX_WIDTH, format, format_into,
    };
    use proptest::prelude::*;

    fn f(fmt: &str, args: &[FormatArg<'_>]) -> String {
        format(fmt, args).unwrap_or_else(|e| panic!("{fmt:?}: {e}"))
    }

    fn err(fmt: &str, args: &[FormatArg<'_>]) -> String {
        format(fmt, args).unwrap_err().message
    }

    #[allow(non_snake_case)]
    fn I(v: &[i32]) -> FormatArg<'_> {
        FormatArg::Int(v)
    }

    #[allow(non_snake_case)]
    fn F(v: &[f32]) -> FormatArg<'_> {
        FormatArg::Float(v)
    }

    #[test]
    fn literals_and_percent() {
        assert_eq!(f("", &[]), "");
        assert_eq!(f("hello\n", &[]), "hello\n");
        assert_eq!(f("100%%", &[]), "100%");
        assert_eq!(f("%%d", &[]), "%d");
        assert_eq!(f("a%%b%%%%c", &[]), "a%b%%c");
        assert_eq!(
            f("caf\u{e9} %d \u{2713}", &[I(&[1])]),
            "caf\u{e9} 1 \u{2713}"
        );
        // C strings end at a NUL.
        assert_eq!(f("ab\0%d", &[]), "ab");
        assert_eq!(f("[%s]", &[FormatArg::Str(&["x\0y"])]), "[x]");
    }

    #[test]
    fn components_are_repeated_with_single_spaces() {
        assert_eq!(f("%g", &[F(&[0.25, 1.0, 1.0])]), "0.25 1 1");
        assert_eq!(f("P = (%g)\n", &[F(&[1.0, -2.5, 3.0])]), "P = (1 -2.5 3)\n");
        assert_eq!(f("%5.1f|", &[F(&[0.25, 1.0, 10.0])]), "  0.2   1.0  10.0|");
        let identity = [
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0,
        ];
        assert_eq!(f("%g", &[F(&identity)]), "1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1");
        // OSL's testsuite/printf-whole-array reference output.
        assert_eq!(
            f("iarray = %i\n", &[I(&[1, 2, 3, 4, 5])]),
            "iarray = 1 2 3 4 5\n"
        );
        assert_eq!(
            f(
                "sarray = %s\n",
                &[FormatArg::Str(&["a", "b", "c", "d", "e"])]
            ),
            "sarray = a b c d e\n"
        );
        assert_eq!(
            f("farray = %f\n", &[F(&[1.0, 2.0, 3.0, 4.0, 5.0])]),
            "farray = 1.000000 2.000000 3.000000 4.000000 5.000000\n"
        );
        // An array of colors is all components, flat.
        assert_eq!(
            f("%.1f", &[F(&[1.0, 0.0, 0.0, 0.0, 0.5, 0.0])]),
            "1.0 0.0 0.0 0.0 0.5 0.0"
        );
        assert_eq!(f("[%d]", &[I(&[])]), "[]");
        assert_eq!(
            f("%d,%g,%s", &[I(&[1, 2]), F(&[0.5]), FormatArg::Str(&["s"])]),
            "1 2,0.5,s"
        );
    }

    #[test]
    fn integers() {
        assert_eq!(f("%d %i", &[I(&[-42]), I(&[7])]), "-42 7");
        assert_eq!(f("%x", &[I(&[-1])]), "ffffffff");
        assert_eq!(f("%X", &[I(&[-255])]), "FFFFFF01");
        assert_eq!(f("%o", &[I(&[-8])]), "37777777770");
        assert_eq!(f("%u", &[I(&[-1])]), "4294967295");
        assert_eq!(f("%d", &[I(&[i32::MIN])]), "-2147483648");
        assert_eq!(
            f("%-6d|%6d|%06d", &[I(&[42]), I(&[42]), I(&[-42])]),
            "42    |    42|-00042"
        );
        assert_eq!(f("%+d % d %+d", &[I(&[5]), I(&[5]), I(&[-5])]), "+5  5 -5");
        assert_eq!(
            f("%.4d|%8.3d|%.0d|", &[I(&[7]), I(&[-7]), I(&[0])]),
            "0007|    -007||"
        );
        assert_eq!(
            f("%#x %#X %#o %#x", &[I(&[255]), I(&[255]), I(&[8]), I(&[0])]),
            "0xff 0XFF 010 0"
        );
        assert_eq!(f("%#08x", &[I(&[255])]), "0x0000ff");
        assert_eq!(
            f("%hd %hhd %hx", &[I(&[70000]), I(&[300]), I(&[-1])]),
            "4464 44 ffff"
        );
        assert_eq!(f("%ld", &[I(&[-3])]), "-3");
    }

    #[test]
    fn floats() {
        assert_eq!(
            f("%f %e %g", &[F(&[0.5]), F(&[0.5]), F(&[0.5])]),
            "0.500000 5.000000e-01 0.5"
        );
        assert_eq!(f("%g", &[F(&[1e-5])]), "1e-05");
        assert_eq!(f("%g", &[F(&[123456789.0])]), "1.23457e+08");
        assert_eq!(f("%f", &[F(&[1e21])]), "1000000020040877342720.000000");
        assert_eq!(f("%g", &[F(&[1e21])]), "1e+21");
        assert_eq!(f("%g", &[F(&[0.0001])]), "0.0001");
        assert_eq!(
            f("%g %g", &[F(&[100000.0]), F(&[1000000.0])]),
            "100000 1e+06"
        );
        // The f32 nearest 9.9999995 (written as text: clippy rightly notes
        // the literal has more digits than an f32 holds).
        let x: f32 = "9.9999995".parse().unwrap();
        assert_eq!(f("%g", &[F(&[x])]), "10");
        assert_eq!(f("%.8g %.9g", &[F(&[x]), F(&[x])]), "9.999999 9.99999905");
        // Floats are promoted to double before printing: f32 digits show.
        assert_eq!(f("%.17g", &[F(&[0.1])]), "0.10000000149011612");
        assert_eq!(
            f("%g %e", &[F(&[1.4e-45]), F(&[1.4e-45])]),
            "1.4013e-45 1.401298e-45"
        );
        assert_eq!(f("%e", &[F(&[f32::MAX])]), "3.402823e+38");
        assert_eq!(f("%g %f", &[F(&[0.0]), F(&[-0.0])]), "0 -0.000000");
        assert_eq!(
            f("%.0f %.0f %.0f", &[F(&[0.5]), F(&[2.5]), F(&[3.5])]),
            "0 2 4"
        );
        assert_eq!(f("%.3g", &[F(&[0.00012345])]), "0.000123");
        assert_eq!(
            f(
                "%06.2f|%-8.3e|%+.3e",
                &[F(&[-1.005]), F(&[1.0]), F(&[12345.678])]
            ),
            "-01.00|1.000e+00|+1.235e+04"
        );
        assert_eq!(
            f(
                "%#.0f %#.0e %#g %#.3g",
                &[F(&[3.0]), F(&[3.0]), F(&[1.0]), F(&[999.5])]
            ),
            "3. 3.e+00 1.00000 1.e+03"
        );
        assert_eq!(
            f("% f|%08.3g|%-8g|", &[F(&[1.0]), F(&[-1.5]), F(&[2.0])]),
            " 1.000000|-00001.5|2       |"
        );
    }

    #[test]
    fn non_finite_floats_print_like_glibc() {
        let nan = f32::NAN;
        assert_eq!(
            f(
                "%f %g %e",
                &[F(&[f32::INFINITY]), F(&[f32::NEG_INFINITY]), F(&[nan])]
            ),
            "inf -inf nan"
        );
        assert_eq!(f("%f", &[F(&[-nan])]), "-nan");
        assert_eq!(
            f(
                "%+f|%06f|%-6g|",
                &[F(&[nan]), F(&[f32::INFINITY]), F(&[nan])]
            ),
            "+nan|   inf|nan   |"
        );
    }

    #[test]
    fn conversions_are_doctored_to_the_argument_type() {
        // float given an int conversion, or %s: OSL substitutes %f.
        assert_eq!(f("%d", &[F(&[1.5])]), "1.500000");
        assert_eq!(f("%5.2d|", &[F(&[1.23456])]), " 1.23|");
        assert_eq!(f("%s", &[F(&[0.5])]), "0.500000");
        assert_eq!(
            f("%x %i %u %o", &[F(&[1.0]), F(&[2.0]), F(&[3.0]), F(&[4.0])]),
            "1.000000 2.000000 3.000000 4.000000"
        );
        // float with c m n p v: OSL keeps them, C cannot print them; %f here.
        assert_eq!(
            f("%p", &[F(&[1.0, 2.0, 3.0])]),
            "1.000000 2.000000 3.000000"
        );
        assert_eq!(
            f(
                "%.2v %c %m %n",
                &[F(&[1.0]), F(&[2.0]), F(&[3.0]), F(&[4.0])]
            ),
            "1.00 2.000000 3.000000 4.000000"
        );
        // int given anything but d i o u x X: %d.
        assert_eq!(
            f(
                "%f %g %e %s %c",
                &[I(&[3]), I(&[4]), I(&[5]), I(&[6]), I(&[65])]
            ),
            "3 4 5 6 65"
        );
        assert_eq!(f("%05.3f", &[I(&[7])]), "  007");
        // strings (and closures, described as strings) always print as %s.
        assert_eq!(
            f("%d|%5f|%-4g|", &[FormatArg::Str(&["ab"]); 3]),
            "ab|   ab|ab  |"
        );
        assert_eq!(
            f(
                "%.3s|%5s|%-5s|",
                &[
                    FormatArg::Str(&["abcdef"]),
                    FormatArg::Str(&["ab"]),
                    FormatArg::Str(&["ab"])
                ]
            ),
            "abc|   ab|ab   |"
        );
    }

    #[test]
    fn text_inside_a_spec_reaches_c() {
        // 'l', 'h' and letters that are not OSL conversion characters stay in
        // the spec; C decides what they mean.
        assert_eq!(f("%lf %lg", &[F(&[0.5]), F(&[0.5])]), "0.500000 0.5");
        assert_eq!(f("%E and", &[F(&[0.5])]), "5.000000E-01 and");
        assert_eq!(f("%G x", &[F(&[1.0, 2.0])]), "1 f 2 f");
    }

    #[test]
    fn errors() {
        assert!(
            err("%d %d", &[I(&[1])]).starts_with("Mismatch between format string and arguments")
        );
        assert!(err("%d", &[]).starts_with("Mismatch"));
        assert!(err("50%", &[]).starts_with("Mismatch"));
        assert!(err("50%", &[I(&[1])]).contains("no conversion character"));
        assert!(err("%5", &[I(&[1])]).contains("no conversion character"));
        assert!(err("%E\n", &[F(&[1.0])]).contains("no conversion character"));
        assert!(err("%*d", &[I(&[1])]).contains("'*'"));
        assert!(err("%.*f", &[F(&[1.0])]).contains("'*'"));
        assert!(err("%1$d", &[I(&[1])]).contains("positional"));
        assert!(err("%E f", &[I(&[1])]).contains("needs a float"));
        assert!(err("%a %f", &[F(&[1.0])]).starts_with("Mismatch"));
        let e: FormatError = format("%d", &[]).unwrap_err();
        assert_eq!(e.to_string(), e.message);
        let _: &dyn std::error::Error = &e;
    }

    #[test]
    fn extra_arguments_are_ignored() {
        assert_eq!(f("x", &[I(&[1])]), "x");
        assert_eq!(f("%d", &[I(&[1]), F(&[2.0])]), "1");
    }

    #[test]
    fn format_into_appends_and_leaves_output_alone_on_error() {
        let mut out = String::from("> ");
        format_into(&mut out, "%d", &[I(&[1])]).unwrap();
        assert_eq!(out, "> 1");
        assert!(format_into(&mut out, "%d %d %d", &[I(&[1]), I(&[2])]).is_err());
        assert!(format_into(&mut out, "%d %E f", &[I(&[1]), I(&[2])]).is_err());
        assert_eq!(out, "> 1");
    }

    #[test]
    fn huge_widths_and_precisions_are_clamped() {
        let s = f("%999999999d", &[I(&[1])]);
        assert_eq!(s.len(), MAX_WIDTH);
        assert!(s.ends_with(" 1"));
        let s = f("%.99999999999999999999f", &[F(&[1.0])]);
        assert_eq!(s.len(), 2 + MAX_PRECISION);
        let s = f("%-99999999999999999999s|", &[FormatArg::Str(&["a"])]);
        assert_eq!(s.len(), MAX_WIDTH + 1);
        assert_eq!(f("%.3000f", &[F(&[1.0])]).len(), 3002);
    }

    // --- proptests ----------------------------------------------------------

    #[derive(Debug, Clone)]
    enum Owned {
        Int(Vec<i32>),
        Float(Vec<f32>),
        Str(Vec<String>),
    }

    fn owned_arg() -> impl Strategy<Value = Owned> {
        prop_oneof![
            prop::collection::vec(any::<i32>(), 0..4).prop_map(Owned::Int),
            prop::collection::vec(any::<u32>().prop_map(f32::from_bits), 0..4)
                .prop_map(Owned::Float),
            prop::collection::vec("[a-z\u{e9}%\0 ]{0,6}", 0..4).prop_map(Owned::Str),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

        #[test]
        fn never_panics(
            fmt in "([%%.#*$'+ -]|[0-9]{1,3}|[a-zA-Z]|\u{e9}|\0){0,16}",
            owned in prop::collection::vec(owned_arg(), 0..4),
        ) {
            let strs: Vec<Vec<&str>> = owned
                .iter()
                .map(|o| match o {
                    Owned::Str(v) => v.iter().map(String::as_str).collect(),
                    _ => Vec::new(),
                })
                .collect();
            let args: Vec<FormatArg<'_>> = owned
                .iter()
                .zip(&strs)
                .map(|(o, s)| match o {
                    Owned::Int(v) => FormatArg::Int(v),
                    Owned::Float(v) => FormatArg::Float(v),
                    Owned::Str(_) => FormatArg::Str(s),
                })
                .collect();
            let mut out = String::from("keep");
            match format_into(&mut out, &fmt, &args) {
                Ok(()) => prop_assert!(out.starts_with("keep")),
                Err(e) => {
                    prop_assert_eq!(out, "keep");
                    prop_assert!(!e.message.is_empty());
                }
            }
        }

        #[test]
        fn triples_print_like_their_components(
            xs in prop::collection::vec(any::<u32>().prop_map(f32::from_bits), 1..5),
            spec in "%[-+ #0]{0,2}[0-9]{0,2}(\\.[0-9]{1,2})?[efgdsx]",
        ) {
            let whole = format(&spec, &[FormatArg::Float(&xs)]).unwrap();
            let parts: Vec<String> = xs.iter().map(|x| format(&spec, &[FormatArg::Float(&[*x])]).unwrap()).collect();
            prop_assert_eq!(whole, parts.join(" "));
        }
    }
}
