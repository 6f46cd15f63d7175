//! VM conformance, part 4: noise over a grid, derivatives of known functions, renderer
//! queries (attributes, ray types, backfacing, surface area).

mod vm_harness;

use glam::Vec3;
use nodal_shadevm::noise::{self, Dual2};
use nodal_shadevm::vm::ray;
use vm_harness::*;

#[test]
fn noise_ranges_periods_cells_and_relations() {
    let g = single("vm_noise", vec![]);
    let (w, h) = (9, 7);
    let mut cells = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let sg = grid(x, y, w, h);
            let (ctx, svc) = shade(&g, &sg);
            let f = floats(&ctx, &g, 0, "fout");
            let q = sg.p.val * 3.7;
            assert!((0.0..=1.0).contains(&f[0]), "noise {f:?}");
            assert!(f[1].abs() <= 1.02, "snoise {f:?}");
            // noise = 0.5·(snoise + 1); noise("perlin") is the signed one.
            close(&[f[0]], &[0.5 * (f[1] + 1.0)], 1e-6);
            close(&[f[2]], &[f[1]], 0.0);
            // pnoise repeats with its period (2, 3, 4).
            close(&[f[3]], &[f[4]], 2e-4);
            assert!((0.0..=1.0).contains(&f[3]));
            // cellnoise is constant over each unit cell.
            close(&[f[5]], &[f[6]], 0.0);
            assert!((0.0..=1.0).contains(&f[5]) && (0.0..=1.0).contains(&f[7]));
            cells.push(f[5]);
            // 2D noise of (u, v)·3.7, and the same relation.
            assert!((0.0..=1.0).contains(&f[8]));
            close(&[f[8]], &[0.5 * (f[9] + 1.0)], 1e-6);
            // The VM's noise is the library's noise at the same point.
            close(&[f[0]], &[noise::noise(q)], 1e-6);
            close(&[f[7]], &[noise::hashnoise(q)], 0.0);
            let c = floats(&ctx, &g, 0, "cout");
            assert!(c[..3].iter().all(|x| (0.0..=1.0).contains(x)), "{c:?}");
            assert!(c[3..6].iter().all(|x| x.abs() <= 1.02), "{c:?}");
            close(&c[2 * 3..], &noise::vcellnoise(q).to_array(), 0.0);
            assert_eq!(svc.out(), format!("noise {} {}\n", g6(f[0]), g6(f[1])));
            // Deterministic: the same point gives the same values.
            let (again, _) = shade(&g, &sg);
            assert_eq!(floats(&again, &g, 0, "fout"), f);
        }
    }
    // Different cells give different values (not a constant).
    cells.sort_by(f32::total_cmp);
    cells.dedup();
    assert!(cells.len() > 5, "{cells:?}");
}

/// C's `%g`: 6 significant digits, exponent form below 1e-4 or from 1e6, zeros trimmed.
fn g6(x: f32) -> String {
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if x == 0.0 {
        return "0".into();
    }
    let e = format!("{x:.5e}");
    let (mant, exp) = e.split_once('e').unwrap();
    let exp: i32 = exp.parse().unwrap();
    if !(-4..6).contains(&exp) {
        let sign = if exp < 0 { '-' } else { '+' };
        format!("{}e{sign}{:02}", trim(mant.to_string()), exp.abs())
    } else {
        trim(format!("{:.*}", (5 - exp) as usize, x))
    }
}

#[test]
fn derivatives_of_known_functions() {
    let g = single("vm_derivs", vec![]);
    let (w, h) = (5, 5);
    let d = 0.25f32; // 1/(w−1)
    for (x, y) in [(0, 0), (1, 2), (3, 4), (4, 1)] {
        let sg = grid(x, y, w, h);
        let (ctx, svc) = shade(&g, &sg);
        let u = sg.u.val;
        let p4 = Dual2 {
            val: sg.p.val * 4.0,
            dx: sg.p.dx * 4.0,
            dy: sg.p.dy * 4.0,
        };
        let n = noise::noise(p4);
        let want = [
            d,                   // Dx(u)
            0.0,                 // Dy(u)
            0.0,                 // Dx(v)
            d,                   // Dy(v)
            2.0 * u * d,         // Dx(u²)
            u.cos() * d,         // Dx(sin u)
            n.dx,                // Dx(noise(4P))
            n.dy,                //
            d,                   // filterwidth(u) = √(dx² + dy²)
            d * d,               // area(P) = |dPdx × dPdy|
            2.0 * u * d,         // through a copy
            0.0,                 // Dz
            2.0 * u * d,         // through a constructor and a component
            (2.0 * u * d).abs(), // filterwidth(u²)
        ];
        close(&floats(&ctx, &g, 0, "fout"), &want, 1e-5);
        let vout: Vec<f32> = [
            Vec3::new(d, 0.0, 0.0),
            Vec3::new(0.0, d, 0.0),
            Vec3::new(0.0, 0.0, d * d), // dPdx × dPdy
            Vec3::new(d, d, 0.0),
        ]
        .iter()
        .flat_map(|v| v.to_array())
        .collect();
        close(&floats(&ctx, &g, 0, "vout"), &vout, 1e-6);
        assert_eq!(svc.out(), "dudx 0.25 area 0.0625\n");
    }
    // calculatenormal flips with the handedness of the object.
    let mut sg = grid(1, 1, w, h);
    sg.flip_handedness = true;
    let (ctx, _) = shade(&g, &sg);
    close(
        &floats(&ctx, &g, 0, "vout")[6..9],
        &[0.0, 0.0, -d * d],
        1e-6,
    );
}

#[test]
fn renderer_queries() {
    let g = single("vm_query", vec![]);
    let mut sg = grid(0, 0, 2, 2);
    sg.surfacearea = 3.5;
    let (ctx, svc) = shade(&g, &sg);
    // Every known attribute is found (arrays whole and by index, another object's), the
    // missing one is not and leaves its destination alone; camera ray, front facing,
    // nothing connected in a single layer.
    assert_eq!(
        ints(&ctx, &g, 0, "iout"),
        [1, 1, 1, 1, 1, 1, 0, 1, 0, 0, 1, 42]
    );
    close(
        &floats(&ctx, &g, 0, "fout"),
        &[0.5, 1.0 + 20.0 + 300.0, 2.0, 7.0, 3.5, 9.0],
        0.0,
    );
    assert_eq!(strings(&ctx, &g, 0, "sout"), ["abc"]);
    close(&floats(&ctx, &g, 0, "cout"), &[0.1, 0.2, 0.3], 0.0);
    assert_eq!(svc.out(), "attr 1 0.5 42 abc 0.1 0.2 0.3 1 2 3\n");

    sg.raytype = ray::SHADOW;
    sg.backfacing = true;
    let (ctx, _) = shade(&g, &sg);
    let i = ints(&ctx, &g, 0, "iout");
    assert_eq!((i[7], i[8]), (2, 1));
}

#[test]
fn derivatives_survive_assignments_constructors_transforms_and_functions() {
    let g = single("vm_chain", vec![]);
    let mut sg = grid(2, 1, 5, 5); // u = 0.5, v = 0.25, du/dx = dv/dy = 0.25
    sg.object2common = osl_mat([
        2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 1.0, 2.0, 3.0, 1.0,
    ]);
    let (ctx, svc) = shade(&g, &sg);
    let (u, d) = (0.5f32, 0.25f32);
    let p = sg.p.val;
    let want = [
        d,                           // c[1] = u
        d,                           // arr[0] = u
        d,                           // Dy(arr[1] = v)
        3.0 * d,                     // vector(u, v, 0)·3
        2.0 * d,                     // (P·xf).x = 2·P.x + 5
        3.0 * d,                     // Dy((P·xf).y)
        2.0 * d,                     // twice(u)
        2.0 * u * d,                 // pow(u, 2)
        6.0 * u * (1.0 - u) * d,     // smoothstep(0, 1, u)
        2.0 * d,                     // mix(1, 3, u)
        2.0 * p.x * d,               // dot(P, P)
        p.x * d / p.length(),        // length(P)
        2.0 * u * d,                 // the taken branch u·u
        2.0 * d,                     // object → world scales by 2
        d / ((1.0 + u) * (1.0 + u)), // u/(1 + u)
        (u.exp() * u.sqrt() + u.exp() / (2.0 * u.sqrt())) * d,
    ];
    close(&floats(&ctx, &g, 0, "fout"), &want, 1e-5);
    // float → int truncates toward zero.
    assert_eq!(ints(&ctx, &g, 0, "iout"), [-27, -3]);
    assert_eq!(svc.out(), "chain 0.25 0.5\n");
}
