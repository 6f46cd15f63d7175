//! Shared helpers of the rule tests: drive an engine from ASCII NSI, collect its
//! diagnostics, and look up resolved instances and attributes by path.

#![allow(dead_code)]

use nodal_engine::xform::Motion;
use nodal_engine::{AttrView, CameraView, ChangeReport, Engine, InstanceView, ValueView};
use nodal_nsi::ascii::read_stream;
use nodal_nsi::diagnostic::Collect;
use nodal_nsi::{Code, Diagnostic, Level};
use std::sync::Arc;

pub struct Scene {
    pub engine: Engine,
    pub diags: Arc<Collect>,
}

impl Scene {
    pub fn new() -> Scene {
        let diags = Arc::new(Collect::default());
        Scene {
            engine: Engine::new(diags.clone()),
            diags,
        }
    }

    /// A scene built from `src` and synchronized once; asserts the build was silent.
    pub fn quiet(src: &str) -> Scene {
        let mut s = Scene::new();
        s.sync(src);
        s.expect_quiet();
        s
    }

    /// Queues the commands of `src` without applying them.
    pub fn feed(&mut self, src: &str) {
        read_stream(src.as_bytes(), "test.nsi", &mut self.engine, &*self.diags);
    }

    /// Queues `src` and synchronizes.
    pub fn sync(&mut self, src: &str) -> ChangeReport {
        self.feed(src);
        let r = self.engine.synchronize();
        self.engine
            .check_integrity()
            .unwrap_or_else(|e| panic!("integrity: {e}"));
        r
    }

    pub fn take(&self) -> Vec<Diagnostic> {
        self.diags.take()
    }

    pub fn expect_quiet(&self) {
        let d = self.take();
        assert!(d.is_empty(), "unexpected diagnostics: {d:#?}");
    }

    /// Asserts that exactly one diagnostic was emitted since the last check, with this
    /// level and code, and that its message contains every needle.
    pub fn expect_one(&self, level: Level, code: Code, needles: &[&str]) -> Diagnostic {
        let d = self.take();
        assert_eq!(d.len(), 1, "expected one diagnostic, got {d:#?}");
        let d = d.into_iter().next().unwrap();
        check(&d, level, code, needles);
        d
    }

    /// Asserts the diagnostics emitted since the last check, in order.
    pub fn expect_all(&self, expected: &[(Level, Code, &[&str])]) -> Vec<Diagnostic> {
        let d = self.take();
        assert_eq!(d.len(), expected.len(), "diagnostics: {d:#?}");
        for (d, (level, code, needles)) in d.iter().zip(expected) {
            check(d, *level, *code, needles);
        }
        d
    }

    /// The paths of every render instance, as handle strings, sorted.
    pub fn paths(&self) -> Vec<Vec<String>> {
        self.engine
            .instances()
            .iter()
            .map(|i| strings(&i.path))
            .collect()
    }

    pub fn instance(&self, path: &[&str]) -> InstanceView {
        self.engine
            .instances()
            .into_iter()
            .find(|i| strings(&i.path) == path)
            .unwrap_or_else(|| panic!("no instance {path:?}; have {:?}", self.paths()))
    }

    pub fn attr(&self, path: &[&str], name: &str) -> Option<AttrView> {
        self.instance(path)
            .attributes
            .into_iter()
            .find(|a| a.name == name)
    }

    /// The resolved attribute `name` on `path`, which must exist.
    pub fn resolved(&self, path: &[&str], name: &str) -> AttrView {
        self.attr(path, name)
            .unwrap_or_else(|| panic!("{path:?} has no resolved \"{name}\""))
    }

    pub fn camera(&self, path: &[&str]) -> CameraView {
        self.engine
            .cameras()
            .into_iter()
            .find(|c| strings(&c.path) == path)
            .unwrap_or_else(|| panic!("no camera {path:?}"))
    }
}

pub fn check(d: &Diagnostic, level: Level, code: Code, needles: &[&str]) {
    assert_eq!(d.level, level, "{d}");
    assert_eq!(d.code, code, "{d}");
    for n in needles {
        assert!(d.message.contains(n), "message {:?} lacks {n:?}", d.message);
    }
}

/// `"name"` with its quotes, as messages quote handles.
pub fn q(handle: &str) -> String {
    format!("\"{handle}\"")
}

pub fn strings(v: &[nodal_nsi::NsiStr]) -> Vec<String> {
    v.iter().map(|h| h.to_string()).collect()
}

/// The int values of a resolved plain value.
pub fn ints(v: &ValueView) -> Vec<i32> {
    match v {
        ValueView::Attr(a) => a
            .first()
            .as_i32()
            .unwrap_or_else(|| panic!("not int: {v:?}"))
            .to_vec(),
        other => panic!("not a plain value: {other:?}"),
    }
}

pub fn int(v: &ValueView) -> i32 {
    let v = ints(v);
    assert_eq!(v.len(), 1, "{v:?}");
    v[0]
}

/// The float values of a resolved plain value.
pub fn floats(v: &ValueView) -> Vec<f32> {
    match v {
        ValueView::Attr(a) => a
            .first()
            .as_f32()
            .unwrap_or_else(|| panic!("not float: {v:?}"))
            .to_vec(),
        other => panic!("not a plain value: {other:?}"),
    }
}

pub fn connected(v: &ValueView) -> String {
    match v {
        ValueView::Connected(h) => h.to_string(),
        other => panic!("not a connection: {other:?}"),
    }
}

/// Overrides as (receiver, int value, source) triples.
pub fn conditional_ints(a: &AttrView) -> Vec<(String, i32, String)> {
    a.conditional
        .iter()
        .map(|(r, v, f)| (r.to_string(), int(v), f.to_string()))
        .collect()
}

pub fn static_matrix(m: &Motion) -> [f64; 16] {
    match m {
        Motion::Static(_) => m.nsi_array(),
        Motion::Samples(s) => panic!("expected a static matrix, got {} samples", s.len()),
    }
}

pub fn translation(m: &Motion) -> [f64; 3] {
    let a = static_matrix(m);
    [a[12], a[13], a[14]]
}

/// A row-vector translation matrix, NSI-style (translation in elements 12–14), as stream
/// text.
pub fn translate(x: f64, y: f64, z: f64) -> String {
    format!("\"transformationmatrix\" \"doublematrix\" 1 [1 0 0 0 0 1 0 0 0 0 1 0 {x} {y} {z} 1]")
}

/// A valid one-triangle mesh called `h`.
pub fn triangle(h: &str) -> String {
    format!(
        "Create \"{h}\" \"mesh\"\nSetAttribute \"{h}\" \"P\" \"point\" 3 [0 0 0 1 0 0 0 1 0] \"nvertices\" \"int\" 1 3\n"
    )
}

/// A transform `h` with a translation, connected under `parent`.
pub fn transform_under(h: &str, parent: &str, t: [f64; 3]) -> String {
    format!(
        "Create \"{h}\" \"transform\"\nSetAttribute \"{h}\" {}\nConnect \"{h}\" \"\" \"{parent}\" \"objects\"\n",
        translate(t[0], t[1], t[2])
    )
}

/// An attributes node `h` with the given attribute text, connected to `target`'s
/// `geometryattributes`.
pub fn attributes_on(h: &str, target: &str, attrs: &str) -> String {
    format!(
        "Create \"{h}\" \"attributes\"\nSetAttribute \"{h}\" {attrs}\nConnect \"{h}\" \"\" \"{target}\" \"geometryattributes\"\n"
    )
}

impl Scene {
    /// Every connection as `from.from_attr -> to.to_attr`, in creation order.
    pub fn connections(&mut self) -> Vec<String> {
        self.engine
            .dump()
            .into_iter()
            .filter_map(|c| match c {
                nodal_nsi::Command::Connect {
                    from,
                    from_attr,
                    to,
                    to_attr,
                    ..
                } => Some(format!("{from}.{from_attr} -> {to}.{to_attr}")),
                _ => None,
            })
            .collect()
    }

    pub fn handles(&self) -> Vec<String> {
        strings(&self.engine.handles())
    }
}
