//! `nodal shade` (testshade on the VM) as the OSL testsuite drives it: testshade's
//! arguments, its shading globals, spaces and attributes, its output format, layers and
//! connections, images. The shaders are in tests/shade/ (compiled by tests/shade/build.sh).
//! Expected values are derived by hand from testshade.cpp's `setup_shaderglobals` and
//! simplerend.cpp.

mod pipe_support;

use pipe_support::first_line_then_close;
use std::path::{Path, PathBuf};
use std::process::Output;

const SHADERS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/shade");

fn shade_env(args: &[&str], env: &[(&str, &str)], dir: &Path) -> Output {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_nodal"));
    cmd.arg("shade").args(args).current_dir(dir);
    cmd.env_remove("OSL_SHADER_PATH");
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output().expect("run nodal")
}

/// Runs `nodal shade ARGS` in the shader directory.
fn shade(args: &[&str]) -> Output {
    shade_env(args, &[], Path::new(SHADERS))
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).unwrap()
}

/// Runs and expects success with empty stderr; returns stdout.
fn ok(args: &[&str]) -> String {
    let o = shade(args);
    assert_eq!(
        o.status.code(),
        Some(0),
        "nodal shade {args:?}\nstdout:\n{}\nstderr:\n{}",
        stdout(&o),
        stderr(&o)
    );
    assert_eq!(stderr(&o), "", "nodal shade {args:?}");
    stdout(&o)
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nodal-shade-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// The line globals.osl prints for one point.
#[allow(clippy::too_many_arguments)]
fn globals_line(u: &str, v: &str, dudx: &str, dvdy: &str, dpdx: &str, dpdy: &str) -> String {
    format!(
        "u={u} v={v} P={u} {v} 1 N=0 0 1 Ng=0 0 1 dudx={dudx} dvdy={dvdy} dPdx={dpdx} 0 0 \
         dPdy=0 {dpdy} 0 dPdu=1 0 0 dPdv=0 1 0 I=0 0 0 area=1 time=0\n"
    )
}

#[test]
fn grid_globals_at_corners() {
    // -g 3 2: u = x/(3-1), v = y/(2-1); Dx(u) = dPdx.x = 1/2, Dy(v) = dPdy.y = 1/1.
    let mut want = String::new();
    for v in ["0", "1"] {
        for u in ["0", "0.5", "1"] {
            want += &globals_line(u, v, "0.5", "1", "0.5", "1");
        }
    }
    want += "\n"; // testshade's trailing empty line (the only output is Cout to null)
    assert_eq!(ok(&["-g", "3", "2", "globals"]), want);
}

#[test]
fn grid_globals_at_centers() {
    // --center: u = (x+0.5)/3, v = (y+0.5)/2; Dx(u) = 1/3, Dy(v) = 1/2, but testshade
    // still sets dPdx = 1/(3-1) and dPdy = 1/(2-1).
    let mut want = String::new();
    for v in ["0.25", "0.75"] {
        for u in ["0.166667", "0.5", "0.833333"] {
            want += &globals_line(u, v, "0.333333", "0.5", "0.5", "1");
        }
    }
    want += "\n";
    assert_eq!(ok(&["-g", "3", "2", "--center", "globals"]), want);
}

#[test]
fn single_point_is_at_the_middle() {
    // A dimension of 1 puts u (v) at 0.5; the derivatives are 1/max(1, res-1) = 1.
    let want = globals_line("0.5", "0.5", "1", "1", "1", "1") + "\n";
    assert_eq!(ok(&["globals"]), want);
    // Centred, 1 x 1 is the same point with Dx(u) = 1/1.
    assert_eq!(ok(&["--center", "globals"]), want);
}

#[test]
fn options_take_one_or_two_dashes() {
    let a = ok(&["-g", "2", "2", "-center", "-param", "i", "4", "params"]);
    let b = ok(&["--res", "2", "2", "--center", "--param", "i", "4", "params"]);
    assert_eq!(a, b);
    assert!(a.starts_with("i=4 "), "{a}");
}

#[test]
fn param_type_inference() {
    let out = ok(&[
        "--param",
        "i",
        "3", // a whole-string int
        "--param",
        "f",
        "2.5", // a whole-string float
        "--param",
        "s",
        "hello", // anything else
        "--param",
        "p",
        "1,2,3", // 3 comma-separated floats: a vector, fine for a point
        "--param",
        "m",
        "1,0,0,0,0,2,0,0,0,0,3,0,0,0,0,1", // 16: a matrix
        "params",
    ]);
    assert_eq!(
        out,
        "i=3 f=2.5 s=hello c=0 0 0 p=1 2 3 fa=0 0 0 0 ia=0 0 sa= \n\
         m=1 0 0 0 0 2 0 0 0 0 3 0 0 0 0 1\n\n"
    );
    // "1 2 3" is a string (spaces, not commas); a whole-string float is a float.
    let out = ok(&["--param", "f", "7.0", "--param", "s", "1 2 3", "params"]);
    assert!(out.starts_with("i=0 f=7 s=1 2 3 "), "{out}");
    // One float for a triple fills it (compatible_param's one exception).
    let out = ok(&["--param", "c", "0.5", "params"]);
    assert!(out.contains(" c=0.5 0.5 0.5 "), "{out}");
}

#[test]
fn params_of_the_wrong_type_keep_their_defaults() {
    // testshade reads "7" as an int, and OSL's ShaderInstance::parameters does not bind an
    // int to a float (nor a vector to a float, a float to a matrix, a string to an int, a
    // float[2] to a float[4]): each is a warning, the default stays, shading goes on. So
    // does a parameter the shader does not have.
    let o = shade(&[
        "--param",
        "f",
        "7",
        "--param",
        "i",
        "x",
        "--param",
        "m",
        "2.0",
        "--param",
        "f",
        "1,2,3",
        "--param:type=float[2]",
        "fa",
        "1,2",
        "--param",
        "nosuch",
        "1",
        "--param",
        "s",
        "kept",
        "params",
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        stdout(&o),
        "i=0 f=0 s=kept c=0 0 0 p=0 0 0 fa=0 0 0 0 ia=0 0 sa= \n\
         m=0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n\n"
    );
    assert_eq!(
        stderr(&o),
        "WARNING: attempting to set parameter with wrong type: f (expected 'float', received 'int')\n\
         WARNING: attempting to set parameter with wrong type: i (expected 'int', received 'string')\n\
         WARNING: attempting to set parameter with wrong type: m (expected 'matrix', received 'float')\n\
         WARNING: attempting to set parameter with wrong type: f (expected 'float', received 'vector')\n\
         WARNING: attempting to set parameter with wrong type: fa (expected 'float[4]', received 'float[2]')\n\
         WARNING: attempting to set nonexistent parameter: nosuch\n"
    );
}

#[test]
fn param_explicit_types() {
    let out = ok(&[
        "--param:type=color",
        "c",
        "1 2 3", // spaces: read component by component
        "--param:type=float",
        "f",
        "4", // not an int although it looks like one
        "--param:type=string",
        "s",
        "12",
        "--param:type=float[4]",
        "fa",
        "1,2,3,4",
        "--param:type=int[2]",
        "ia",
        "5,6",
        "--param:type=string[2]",
        "sa",
        "x,y",
        "--param:type=point:interpolated=1",
        "p",
        "7, 8, 9",
        "params",
    ]);
    assert_eq!(
        out,
        "i=0 f=4 s=12 c=1 2 3 p=7 8 9 fa=1 2 3 4 ia=5 6 sa=x y\n\
         m=0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n\n"
    );
    // A single value for a colour: the missing components are 0, as testshade reads them.
    let out = ok(&["--param:type=color", "c", "0.5", "params"]);
    assert!(out.contains(" c=0.5 0 0 "), "{out}");
    // The last value of a parameter wins.
    let out = ok(&["--param", "i", "1", "--param", "i", "2", "params"]);
    assert!(out.starts_with("i=2 "), "{out}");
}

#[test]
fn unknown_param_type_is_a_usage_error() {
    let o = shade(&["--param:type=colour", "c", "1", "params"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("colour"), "{}", stderr(&o));
}

#[test]
fn params_apply_to_the_next_layer() {
    // Two unconnected layers: both run, in order, each with the params declared before it.
    let out = ok(&[
        "--param", "tag", "first", "--layer", "a", "upstream", "--param", "tag", "second",
        "--layer", "b", "upstream",
    ]);
    assert_eq!(out, "first ran at u=0.5\nsecond ran at u=0.5\n\n");
    // `--shader SHADER LAYER` is `--layer LAYER SHADER`.
    let out2 = ok(&[
        "--param", "tag", "first", "--shader", "upstream", "a", "--param", "tag", "second",
        "--shader", "upstream", "b",
    ]);
    assert_eq!(out2, out);
}

#[test]
fn params_after_the_last_shader_are_an_error() {
    let o = shade(&["upstream", "--param", "tag", "x", "--param", "scale", "2"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert!(
        err.contains("ERROR: Pending parameters without a shader: tag scale"),
        "{err}"
    );
}

#[test]
fn connected_layers_run_lazily() {
    // downstream starts first; upstream runs when its output is first read.
    let out = ok(&[
        "--layer",
        "up",
        "upstream",
        "--layer",
        "down",
        "downstream",
        "--connect",
        "up",
        "out",
        "down",
        "in",
    ]);
    assert_eq!(
        out,
        "Connect up.out to down.in\ndownstream start\nup ran at u=0.5\n\
         downstream in=0.5\ndownstream g=-1\n\n"
    );
}

#[test]
fn connections_to_components() {
    // Cout[1] = 2 * scale feeds a float; the upstream layer still runs once.
    let out = ok(&[
        "-g",
        "2",
        "1",
        "--param",
        "scale",
        "3.0", // a float: testshade does not bind an int to a float parameter
        "--layer",
        "up",
        "upstream",
        "--layer",
        "down",
        "downstream",
        "--connect",
        "up",
        "Cout[1]",
        "down",
        "g",
        "--connect",
        "up",
        "out",
        "down",
        "in",
    ]);
    let mut want = String::from("Connect up.Cout[1] to down.g\nConnect up.out to down.in\n");
    for (u, i) in [("0", "0"), ("1", "3")] {
        want += &format!("downstream start\nup ran at u={u}\ndownstream in={i}\ndownstream g=6\n");
    }
    want += "\n";
    assert_eq!(out, want);
}

#[test]
fn bad_connection_fails_the_build() {
    let o = shade(&[
        "--layer",
        "up",
        "upstream",
        "--layer",
        "down",
        "downstream",
        "--connect",
        "nolayer",
        "out",
        "down",
        "in",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(stdout(&o), "Connect nolayer.out to down.in\n");
    assert!(stderr(&o).starts_with("ERROR: "), "{}", stderr(&o));
    assert!(stderr(&o).contains("nolayer"), "{}", stderr(&o));
}

#[test]
fn print_format() {
    // "Pixel (x, y):" then "  NAME : v…" per -o output (%g floats, ints as ints); no trailing
    // empty line because there is more than one output.
    let out = ok(&[
        "-g", "2", "2", "--print", "-o", "Cout", "null", "-o", "fout", "null", "-o", "iout",
        "null", "-o", "nosuch", "null", "params",
    ]);
    let mut want = String::from("\n"); // the empty line testshade prints when -o is given
    for (x, y) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        want += &format!(
            "Pixel ({x}, {y}):\n  Cout : {x} {y} 0.25\n  fout : {}\n  iout : {}\n",
            x + 10 * y,
            2 * x + 20 * y
        );
    }
    // The shader's printf output comes after the grid (testshade's journal).
    for _ in 0..4 {
        want += "i=0 f=0 s=none c=0 0 0 p=0 0 0 fa=0 0 0 0 ia=0 0 sa= \n\
                 m=0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
    }
    assert_eq!(out, want);
}

#[test]
fn print_defaults_to_cout() {
    let out = ok(&["-g", "2", "1", "--center", "--print", "params"]);
    assert!(
        out.starts_with(
            "Pixel (0, 0):\n  Cout : 0.25 0.5 0.25\nPixel (1, 0):\n  Cout : 0.75 0.5 0.25\n"
        ),
        "{out}"
    );
    assert!(out.ends_with("0 0 0\n\n"), "{out}");
}

#[test]
fn exr_outputs_read_back() {
    use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
    let (cout, fout, iout) = (tmp("cout.exr"), tmp("fout.exr"), tmp("iout.exr"));
    let out = ok(&[
        "-g",
        "3",
        "2",
        "-o",
        "Cout",
        cout.to_str().unwrap(),
        "-o",
        "fout",
        fout.to_str().unwrap(),
        "-o",
        "lay.iout",
        iout.to_str().unwrap(),
        "--layer",
        "lay",
        "params",
    ]);
    assert!(
        out.starts_with(&format!(
            "\nOutput Cout to {}\nOutput fout to {}\nOutput lay.iout to {}\n",
            cout.display(),
            fout.display(),
            iout.display()
        )),
        "{out}"
    );
    let read = |p: &Path| {
        let img = read_all_flat_layers_from_file(p).unwrap();
        let layer = &img.layer_data[0];
        assert_eq!((layer.size.x(), layer.size.y()), (3, 2), "{}", p.display());
        layer
            .channel_data
            .list
            .iter()
            .map(|c| {
                let v = match &c.sample_data {
                    FlatSamples::F32(v) => (false, v.clone()),
                    FlatSamples::F16(v) => (true, v.iter().map(|h| h.to_f32()).collect()),
                    FlatSamples::U32(_) => panic!("u32 channel"),
                };
                (c.name.to_string(), v)
            })
            .collect::<Vec<_>>()
    };
    // Cout = (u, v, 0.25), u = x/2, v = y; float data, channels R G B (stored sorted).
    let c = read(&cout);
    let names: Vec<&str> = c.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["B", "G", "R"]);
    let us = vec![0.0, 0.5, 1.0, 0.0, 0.5, 1.0];
    let vs = vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0];
    assert_eq!(c[2].1, (false, us.clone()));
    assert_eq!(c[1].1, (false, vs.clone()));
    assert_eq!(c[0].1, (false, vec![0.25; 6]));
    // One channel is "Y".
    let f = read(&fout);
    assert_eq!(f.len(), 1);
    assert_eq!(f[0].0, "Y");
    let want: Vec<f32> = us.iter().zip(&vs).map(|(u, v)| u + 10.0 * v).collect();
    assert_eq!(f[0].1, (false, want));
    // An int output is written as half (OIIO's EXR writer), converted to float values.
    let i = read(&iout);
    assert_eq!(i[0].1, (true, vec![0.0, 1.0, 2.0, 20.0, 21.0, 22.0]));
}

#[test]
fn exr_data_format() {
    use exr::prelude::{FlatSamples, read_all_flat_layers_from_file};
    for (fmt, half) in [("half", true), ("uint8", true), ("float", false)] {
        let path = tmp(&format!("fmt-{fmt}.exr"));
        ok(&[
            "-g",
            "2",
            "1",
            "-od",
            fmt,
            "-o",
            "fout",
            path.to_str().unwrap(),
            "params",
        ]);
        let img = read_all_flat_layers_from_file(&path).unwrap();
        let samples = &img.layer_data[0].channel_data.list[0].sample_data;
        match samples {
            FlatSamples::F16(v) if half => {
                // Not quantised: OIIO converts straight to half.
                // -g 2 1: v = 0.5, so fout = u + 5.
                assert_eq!(v.iter().map(|h| h.to_f32()).collect::<Vec<_>>(), [5.0, 6.0]);
            }
            FlatSamples::F32(v) if !half => assert_eq!(v, &[5.0, 6.0]),
            other => panic!("-od {fmt}: {other:?}"),
        }
    }
    // -d is the current name of -od.
    let path = tmp("fmt-d.exr");
    ok(&["-d", "half", "-o", "fout", path.to_str().unwrap(), "params"]);
    let img = read_all_flat_layers_from_file(&path).unwrap();
    assert!(matches!(
        img.layer_data[0].channel_data.list[0].sample_data,
        FlatSamples::F16(_)
    ));
}

#[test]
fn non_exr_images_are_refused() {
    let o = shade(&["-o", "Cout", "out.tif", "params"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("out.tif"), "{}", stderr(&o));
    assert!(stderr(&o).contains(".exr"), "{}", stderr(&o));
    // With --print nothing is written, so any name is fine.
    let o = shade(&["--print", "-o", "Cout", "out.tif", "params"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!Path::new(SHADERS).join("out.tif").exists());
}

#[test]
fn spaces_and_camera() {
    // P = (0.5, 0.5, 1).
    // object: rotate 90° about z then translate (0,1,0); common→object undoes it.
    // shader: rotate 45° then translate (1,0,0): (P - (1,0,0)) rotated by -45°.
    // myspace: scale (1,2,1). camera: identity. screen: perspective fov 90, near 0.1,
    // far 1000: z' = (1000 - 100) / 999.9. NDC = screen/2 + 0.5; raster = NDC * (1,1).
    let out = ok(&["spaces"]);
    assert_eq!(
        out,
        "object -0.5 -0.5 1\n\
         shader 0 0.707107 1\n\
         myspace 0.5 0.25 1\n\
         camera 0.5 0.5 1\n\
         screen 0.50000 0.50000 0.90009\n\
         NDC 0.75000 0.75000 0.90009\n\
         raster 0.75000 0.75000 0.90009\n\
         from object -4.37114e-08 2 0\n\
         attrs 7: res=1 1 proj=perspective fov=90 aspect=1 clip=0.1 1000 win=-1 -1 1 1 \
         blah=3.14159\n\
         index=0 s=0.5 t=0.5 found=2\n\
         raytype camera=1 shadow=0 diffuse=0\n\n"
    );
    // 4 x 2: resolution, screen window (aspect 2), raster scales by the grid; shading:index
    // counts in scanline order.
    let out = ok(&["-g", "4", "2", "spaces"]);
    assert!(
        out.contains("res=4 2 proj=perspective fov=90 aspect=1 clip=0.1 1000 win=-2 -1 2 1"),
        "{out}"
    );
    let idx: Vec<&str> = out
        .lines()
        .filter(|l| l.starts_with("index="))
        .map(|l| l.split(' ').next().unwrap())
        .collect();
    assert_eq!(
        idx,
        [
            "index=0", "index=1", "index=2", "index=3", "index=4", "index=5", "index=6", "index=7"
        ]
    );
    // Point (0,0) of 4 x 2 is P = (0, 0, 1): screen (0,0), NDC (0.5,0.5), raster (2, 1).
    assert!(out.contains("raster 2.00000 1.00000 0.90009\n"), "{out}");
}

#[test]
fn raytype_option() {
    let out = ok(&["--raytype", "shadow", "spaces"]);
    assert!(
        out.contains("raytype camera=0 shadow=1 diffuse=0\n"),
        "{out}"
    );
    let out = ok(&["-raytype", "diffuse", "spaces"]);
    assert!(
        out.contains("raytype camera=0 shadow=0 diffuse=1\n"),
        "{out}"
    );
}

#[test]
fn userdata() {
    // "s" is testshade's built-in userdata (u with its derivatives); --userdata values
    // answer getattribute and interpolated parameters, matched by name and exact type.
    let out = ok(&[
        "-g",
        "3",
        "1",
        "--userdata:type=float",
        "myfloat",
        "2.5",
        "--userdata",
        "mycolor",
        "1,2,3",
        "--userdata:type=color",
        "mycolor",
        "4,5,6",
        "--userdata",
        "myint",
        "7",
        "--userdata",
        "mystring",
        "hi",
        "userdata",
    ]);
    let mut want = String::new();
    for u in ["0", "0.5", "1"] {
        want += &format!("s={u} Dx(s)=0.5 myfloat=2.5 | n=4 f=2.5 c=4 5 6 i=7 str=hi\n");
    }
    want += "\n";
    assert_eq!(out, want);
    let out = ok(&["userdata"]);
    assert_eq!(
        out,
        "s=0.5 Dx(s)=1 myfloat=-1 | n=0 f=-1 c=-1 -1 -1 i=-1 str=\n\n"
    );
}

#[test]
fn warnings_and_errors_once_each() {
    let o = shade(&["-g", "2", "1", "messages"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(stdout(&o), "point 0 0.5\npoint 1 0.5\n\n");
    // OIIO's handler adds a newline after the shader's own.
    let err = stderr(&o);
    assert!(err.contains("WARNING: "), "{err}");
    assert_eq!(err.matches("same warning\n\n").count(), 1, "{err}");
    assert_eq!(err.matches("same error\n\n").count(), 1, "{err}");
    assert!(
        err.find("WARNING: ").unwrap() < err.find("ERROR: ").unwrap(),
        "{err}"
    );
    // --options error_repeats=1 reports every one.
    let o = shade(&["--options", "error_repeats=1", "-g", "2", "1", "messages"]);
    let err = stderr(&o);
    assert_eq!(err.matches("same warning\n\n").count(), 2, "{err}");
    assert_eq!(err.matches("same error\n\n").count(), 2, "{err}");
}

#[test]
fn iterations_shade_the_grid_again() {
    let out = ok(&["--iters", "2", "-t", "4", "-O2", "upstream"]);
    assert_eq!(out, "up ran at u=0.5\nup ran at u=0.5\n\n");
}

#[test]
fn usage_errors_name_the_option() {
    for (args, needle) in [
        (&["--bogus", "params"][..], "\"--bogus\""),
        (&["-g", "3"][..], "-g needs 2 values"),
        (&["params", "--param", "x"][..], "--param needs 2 values"),
        (&["-g", "three", "2", "params"][..], "XRES"),
        (&["--expr", "Cout=1;"][..], "--expr is not supported"),
        (
            &["--reparam", "a", "b", "1", "params"][..],
            "--reparam is not supported",
        ),
        (
            &["--options", "colorspace=ACES", "params"][..],
            "\"colorspace\"",
        ),
        (&["-v", "params"][..], "-v is not supported"),
        (&[][..], "No shader or group was specified"),
    ] {
        let o = shade(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(needle), "{args:?}: {}", stderr(&o));
        assert_eq!(stdout(&o), "", "{args:?}");
    }
}

#[test]
fn speed_options_are_accepted() {
    let plain = ok(&["globals"]);
    for extra in [
        &["-t", "8"][..],
        &["-O0"][..],
        &["--batched"][..],
        &["--options", "lazylayers=0,opt_coalesce_temps=0"][..],
        &["--llvm_opt", "2", "--warmup"][..],
    ] {
        let mut args = extra.to_vec();
        args.push("globals");
        assert_eq!(ok(&args), plain, "{extra:?}");
    }
}

#[test]
fn help() {
    let out = ok(&["--help"]);
    assert!(out.contains("Usage: nodal shade"), "{out}");
    assert!(out.contains("--connect"), "{out}");
}

#[test]
fn shader_lookup() {
    // With or without .oso; a path works; $OSL_SHADER_PATH is searched.
    let plain = ok(&["upstream"]);
    assert_eq!(ok(&["upstream.oso"]), plain);
    let abs = format!("{SHADERS}/upstream");
    let elsewhere = std::env::temp_dir();
    let o = shade_env(&[&abs], &[], &elsewhere);
    assert_eq!(stdout(&o), plain);
    let o = shade_env(&["upstream"], &[("OSL_SHADER_PATH", SHADERS)], &elsewhere);
    assert_eq!(stdout(&o), plain, "{}", stderr(&o));
}

#[test]
fn missing_shader_names_the_path() {
    let o = shade(&["--param", "x", "1", "no_such_shader"]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.starts_with("ERROR: "), "{err}");
    assert!(err.contains("no_such_shader.oso"), "{err}");
    assert_eq!(stdout(&o), "");
}

#[test]
fn unreadable_shader_names_the_file_and_reason() {
    let bad = tmp("broken.oso");
    std::fs::write(
        &bad,
        "OpenShadingLanguage 1.00\nshader broken\nthis is not oso\n",
    )
    .unwrap();
    let o = shade(&[bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(err.contains("broken.oso"), "{err}");
}

#[test]
fn closed_stdout_ends_quietly() {
    // 40 000 lines of ~170 bytes: far more than a pipe holds, so writes meet EPIPE.
    let (line, code, err) = first_line_then_close(
        &["shade", "-g", "200", "200", "globals"],
        Path::new(SHADERS),
    );
    assert_eq!(
        line,
        globals_line(
            "0",
            "0",
            "0.00502513",
            "0.00502513",
            "0.00502513",
            "0.00502513"
        )
    );
    assert_eq!((code, err.as_str()), (Some(0), ""));
    // --print's pixel lines go through the same writer.
    let (line, code, err) = first_line_then_close(
        &[
            "shade", "-g", "200", "200", "--print", "-o", "Cout", "null", "globals",
        ],
        Path::new(SHADERS),
    );
    assert_eq!((line.as_str(), code, err.as_str()), ("\n", Some(0), ""));
}

#[test]
fn whole_structs_connect_field_by_field() {
    // OSL's struct-layers: a struct parameter connected to another of an equivalent struct
    // (the same field types in order, whatever the names) connects each field, nested
    // structs and array fields included.
    let out = ok(&[
        "-g",
        "1",
        "1",
        "--layer",
        "up",
        "struct_up",
        "--layer",
        "down",
        "struct_down",
        "--connect",
        "up",
        "o",
        "down",
        "x",
        "--connect",
        "up",
        "o",
        "down",
        "y",
        "--connect",
        "up",
        "o.c",
        "down",
        "z",
        "--connect",
        "up",
        "r",
        "down",
        "r",
    ]);
    // u = 0.5 at the one point: o.c.s = 10.5, o.f = {7, 80}; r.Copac = 0.25; the closure
    // printed as describe.rs does (stdosl.h's diffuse has label keywords).
    assert_eq!(
        out,
        "Connect up.o to down.x\nConnect up.o to down.y\nConnect up.o.c to down.z\n\
         Connect up.r to down.r\n\
         x 10.5 2 3 4 5 6 7 80\ny 10.5 2 3 4 5 6 7 80\nz 10.5 2\n\
         r (0.5, 0.5, 0.5) * diffuse ((0, 0, 1), \"label\", \"\") 0.25 0.25 0.25\n\n"
    );
    // A struct of other field types does not connect.
    let o = shade(&[
        "--layer",
        "up",
        "struct_up",
        "--layer",
        "down",
        "struct_down",
        "--connect",
        "up",
        "o",
        "down",
        "z",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("cannot connect up.o to down.z: the struct types do not match"),
        "{}",
        stderr(&o)
    );
}
