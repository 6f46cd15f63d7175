//! Primitive variables at a hit through the renderer's shading services: the value by the
//! barycentrics, and its screen derivatives as the barycentric steps times the triangle's
//! edges (what a shader's `getattribute` with derivatives receives).

use nodal_engine::Engine;
use nodal_nsi::{Arg, Command, CommandSink, Diagnostic, Report, Type};
use nodal_render::frame::geometry::{Prepared, prepare};
use nodal_render::shading::{Barycentric, HitServices, ShaderLog, Spaces};
use nodal_shadevm::oso::BaseType;
use nodal_shadevm::texture::TextureSystem;
use nodal_shadevm::vm::Services;
use nodal_shadevm::vm::{AttrDest, MessageKind, ShaderGlobals};
use std::sync::Arc;

struct Quiet;

impl Report for Quiet {
    fn report(&self, _: Diagnostic) {}
}

impl ShaderLog for Quiet {
    fn log(&self, _: MessageKind, _: &str) {}
}

/// One quad (two triangles) with a per-vertex `st` and a per-face `k`.
fn prepared() -> Prepared {
    let mut e = Engine::new(Arc::new(Quiet));
    let cmd = |e: &mut Engine, c| e.command(c, None);
    cmd(
        &mut e,
        Command::Create {
            handle: "m".into(),
            node_type: "mesh".into(),
            args: vec![],
        },
    );
    let p = [
        [0.0f32, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    cmd(
        &mut e,
        Command::SetAttribute {
            handle: "m".into(),
            args: vec![
                Arg::triples("P", Type::Point, &p),
                Arg::integer("nvertices", &[4]),
                Arg::float("st", &[0.0, 0.0, 2.0, 0.0, 2.0, 3.0, 0.0, 3.0]).array_len(2),
                Arg::float("k", &[7.5]),
            ],
        },
    );
    cmd(
        &mut e,
        Command::Connect {
            from: "m".into(),
            from_attr: "".into(),
            to: ".root".into(),
            to_attr: "objects".into(),
            args: vec![],
        },
    );
    e.synchronize();
    let snap = e.snapshot();
    let g = &snap.geometries[0];
    let (p, problems) = prepare(&g.decl, &g.attributes);
    assert!(problems.is_empty(), "{problems:?}");
    p.expect("a mesh")
}

#[test]
fn values_and_derivatives_follow_the_barycentrics() {
    let p = prepared();
    let textures = Arc::new(TextureSystem::new(1 << 20));
    let spaces = Spaces::default();
    for triangle in 0..p.mesh.triangles.len() {
        let bary = Barycentric {
            triangle,
            u: 0.25,
            v: 0.5,
            dudx: 0.125,
            dvdx: -0.0625,
            dudy: 0.03125,
            dvdy: 0.25,
        };
        let services = HitServices {
            prepared: Some(&p),
            bary,
            attributes: None,
            spaces: &spaces,
            textures: &textures,
            log: &Quiet,
        };
        let corner = |c: usize| {
            let i = p.mesh.triangles[triangle][c] as usize;
            let st = [[0.0, 0.0], [2.0, 0.0], [2.0, 3.0], [0.0, 3.0]];
            st[i]
        };
        let (a, b, c) = (corner(0), corner(1), corner(2));
        let (mut v, mut dx, mut dy) = ([0.0f32; 2], [0.0f32; 2], [0.0f32; 2]);
        let dest = AttrDest::Float {
            base: BaseType::Float,
            value: &mut v,
            dx: Some(&mut dx),
            dy: Some(&mut dy),
        };
        assert!(services.get_attribute(&ShaderGlobals::default(), None, "st", None, dest));
        for k in 0..2 {
            let want = (1.0 - 0.25 - 0.5) * a[k] + 0.25 * b[k] + 0.5 * c[k];
            assert_eq!(v[k], want, "st[{k}] on triangle {triangle}");
            let d = |du: f32, dv: f32| du * (b[k] - a[k]) + dv * (c[k] - a[k]);
            assert_eq!(dx[k], d(0.125, -0.0625), "d st[{k}]/dx");
            assert_eq!(dy[k], d(0.03125, 0.25), "d st[{k}]/dy");
        }
        // A per-face value: exact, and flat.
        let (mut v, mut dx) = ([0.0f32; 1], [1.0f32; 1]);
        let dest = AttrDest::Float {
            base: BaseType::Float,
            value: &mut v,
            dx: Some(&mut dx),
            dy: None,
        };
        assert!(services.get_attribute(&ShaderGlobals::default(), None, "k", None, dest));
        assert_eq!((v[0], dx[0]), (7.5, 0.0));
    }
}
