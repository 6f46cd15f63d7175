//! Built-in output variables (`variablesource` `builtin`): values the renderer knows at a
//! camera ray's first hit.

use glam::DVec3;

#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Builtin {
    /// Camera-space depth (distance along −Z).
    Z,
    Alpha,
    /// Shading normal (`N` primvar, else geometric), world space.
    NWorld,
    NgWorld,
    PWorld,
    /// The same in camera space (the book's `N.camera`).
    NCamera,
    NgCamera,
    PCamera,
    /// The `st` primvar (texture coordinates).
    St,
    /// The hit's barycentric (u, v) on its triangle.
    Uv,
    /// Per geometry node, and per instance (path); stable hashes of handles.
    ObjectId,
    InstanceId,
}

impl Builtin {
    pub fn parse(name: &str) -> Option<Builtin> {
        Some(match name {
            "z" => Builtin::Z,
            "alpha" | "a" => Builtin::Alpha,
            "N.world" | "N" => Builtin::NWorld,
            "Ng.world" | "Ng" => Builtin::NgWorld,
            "P.world" | "P" => Builtin::PWorld,
            "N.camera" => Builtin::NCamera,
            "Ng.camera" => Builtin::NgCamera,
            "P.camera" => Builtin::PCamera,
            "st" => Builtin::St,
            "uv" => Builtin::Uv,
            "id.object" | "objectid" | "id.geometry" => Builtin::ObjectId,
            "id.instance" | "instanceid" => Builtin::InstanceId,
            _ => return None,
        })
    }

    /// Whether the value needs the hit's instance (its mesh's primvars, its ids), not only
    /// the hit itself.
    pub fn reads_instance(self) -> bool {
        matches!(
            self,
            Builtin::NWorld
                | Builtin::NCamera
                | Builtin::St
                | Builtin::ObjectId
                | Builtin::InstanceId
        )
    }

    /// Components of the natural value.
    /// Whether this built-in reads a normal of the hit (the others read its point or
    /// nothing of its surface).
    pub fn reads_normal(self) -> bool {
        matches!(
            self,
            Builtin::NWorld | Builtin::NgWorld | Builtin::NCamera | Builtin::NgCamera
        )
    }

    pub fn components(self) -> usize {
        match self {
            Builtin::NWorld
            | Builtin::NgWorld
            | Builtin::PWorld
            | Builtin::NCamera
            | Builtin::NgCamera
            | Builtin::PCamera => 3,
            Builtin::St | Builtin::Uv => 2,
            _ => 1,
        }
    }
}

/// What a camera ray found, for the built-ins.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub z: f64,
    pub p: DVec3,
    pub n: DVec3,
    pub ng: DVec3,
    /// `p`, `n` and `ng` in camera space.
    pub p_camera: DVec3,
    pub n_camera: DVec3,
    pub ng_camera: DVec3,
    pub st: [f32; 2],
    pub uv: [f32; 2],
    pub object_id: u32,
    pub instance_id: u32,
}

/// Ids written as floats: exact for integers below 2^24, so the hash is folded there.
fn id(x: u32) -> f32 {
    ((x >> 8) ^ (x & 0xff)) as f32
}

/// The value of `b` for a sample (`None`: the ray hit nothing), adapted to `out.len()`
/// components: a scalar fills every component, extra components stay 0.
pub fn eval(b: Builtin, s: Option<&Surface>, out: &mut [f32]) {
    out.fill(0.0);
    let Some(s) = s else { return };
    let v3 = |v: DVec3| [v.x as f32, v.y as f32, v.z as f32];
    let natural: ([f32; 3], usize) = match b {
        Builtin::Z => ([s.z as f32; 3], 1),
        Builtin::Alpha => ([1.0; 3], 1),
        Builtin::NWorld => (v3(s.n), 3),
        Builtin::NgWorld => (v3(s.ng), 3),
        Builtin::PWorld => (v3(s.p), 3),
        Builtin::NCamera => (v3(s.n_camera), 3),
        Builtin::NgCamera => (v3(s.ng_camera), 3),
        Builtin::PCamera => (v3(s.p_camera), 3),
        Builtin::St => ([s.st[0], s.st[1], 0.0], 2),
        Builtin::Uv => ([s.uv[0], s.uv[1], 0.0], 2),
        Builtin::ObjectId => ([id(s.object_id); 3], 1),
        Builtin::InstanceId => ([id(s.instance_id); 3], 1),
    };
    for (i, o) in out.iter_mut().enumerate() {
        *o = if natural.1 == 1 {
            natural.0[0]
        } else {
            natural
                .0
                .get(i)
                .copied()
                .filter(|_| i < natural.1)
                .unwrap_or(0.0)
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `reads_instance` is what lets the renderer skip the instance record: every
    /// built-in that claims not to read it must come out the same whatever that record
    /// held (shading normal, `st`, ids).
    #[test]
    fn built_ins_read_the_instance_and_normals_only_when_they_say() {
        let base = Surface {
            z: 2.0,
            p: DVec3::new(1.0, 2.0, 3.0),
            n: DVec3::Z,
            ng: DVec3::Z,
            p_camera: DVec3::new(1.0, 2.0, -3.0),
            n_camera: DVec3::Z,
            ng_camera: DVec3::Z,
            st: [0.0; 2],
            uv: [0.25, 0.5],
            object_id: 0,
            instance_id: 0,
        };
        // What a hit's surface holds when no layer reads a normal.
        let flat = Surface {
            n: DVec3::ZERO,
            ng: DVec3::ZERO,
            n_camera: DVec3::ZERO,
            ng_camera: DVec3::ZERO,
            ..base
        };
        let detailed = Surface {
            n: DVec3::X,
            n_camera: DVec3::X,
            st: [0.5, 0.75],
            object_id: 7,
            instance_id: 9,
            ..base
        };
        for b in [
            Builtin::Z,
            Builtin::Alpha,
            Builtin::NWorld,
            Builtin::NgWorld,
            Builtin::PWorld,
            Builtin::NCamera,
            Builtin::NgCamera,
            Builtin::PCamera,
            Builtin::St,
            Builtin::Uv,
            Builtin::ObjectId,
            Builtin::InstanceId,
        ] {
            let (mut a, mut d, mut f) = ([0.0; 3], [0.0; 3], [0.0; 3]);
            eval(b, Some(&base), &mut a);
            eval(b, Some(&detailed), &mut d);
            eval(b, Some(&flat), &mut f);
            assert_eq!(a != d, b.reads_instance(), "{b:?}");
            assert_eq!(a != f, b.reads_normal(), "{b:?}");
        }
    }
}
