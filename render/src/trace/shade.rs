//! Shading at a hit: the OSL globals from the hit, its triangle and its ray
//! differentials, the instance's material run on the VM, and the closure flattened.

use glam::{DVec3, Mat4, Vec3};
use nodal_shadevm::closure::Flattened;
use nodal_shadevm::noise::Dual2;
use nodal_shadevm::vm::{
    BatchContext, LANES, NoServices, Services, ShaderGlobals, ShaderGroup, ShadingContext, ray,
};

use super::ShadingScene;
use crate::accel::Hit;
use crate::mesh::shading_normal;
use crate::shading::{Barycentric, HitServices};

/// Per-thread shading state, reused from shade to shade.
#[derive(Default)]
pub struct ThreadShading {
    pub ctx: ShadingContext,
    /// For camera hits, shaded [`LANES`] at a time.
    pub batch: BatchContext,
    /// A batch's globals and surfaces (buffers kept from batch to batch).
    batch_globals: Vec<ShaderGlobals>,
    batch_surfaces: Vec<SurfacePoint>,
    pub flat: Flattened,
    /// A second result, for light shaders run while a surface's result is still in use.
    pub light_flat: Flattened,
}

/// The surface at a hit, oriented toward the incoming ray.
#[derive(Copy, Clone, Debug)]
pub struct SurfacePoint {
    /// Unit geometric normal on the side the ray came from.
    pub ng: Vec3,
    /// Shading normal on that side.
    pub n: Vec3,
    pub backfacing: bool,
}

/// Screen-space change of a hit point, from the camera ray's differentials.
#[derive(Copy, Clone, Debug)]
pub struct PointDiffs {
    pub dpdx: DVec3,
    pub dpdy: DVec3,
}

fn v3(v: DVec3) -> Vec3 {
    v.as_vec3()
}

/// World vertices of a triangle of an instance.
pub fn triangle_world(
    scene: &ShadingScene<'_>,
    instance: u32,
    triangle: u32,
) -> Option<[DVec3; 3]> {
    let inst = scene.instances.get(instance as usize)?.as_ref()?;
    let p = &inst.prepared;
    let t = p.mesh.triangles.get(triangle as usize)?;
    let at = |i: u32| {
        let k = i as usize * 3;
        let v = DVec3::new(
            f64::from(p.positions[k]),
            f64::from(p.positions[k + 1]),
            f64::from(p.positions[k + 2]),
        );
        inst.transform.transform_point3(v)
    };
    Some([at(t[0]), at(t[1]), at(t[2])])
}

/// One shading point of a hit: the OSL globals built from `hit`, seen along unit direction
/// `dir`, the services that answer its attributes, and its surface.
pub fn hit_point<'a>(
    scene: &'a ShadingScene<'_>,
    hit: &Hit,
    dir: Vec3,
    diffs: Option<PointDiffs>,
    raytype: u32,
) -> (ShaderGlobals, HitServices<'a>, SurfacePoint) {
    let inst = scene.instances[hit.instance as usize].as_ref();
    let mut ng = v3(hit.ng_world);
    let mut n = ng;
    let mut bary = Barycentric {
        triangle: hit.triangle as usize,
        u: hit.u,
        v: hit.v,
        ..Barycentric::default()
    };
    let (mut dpdu, mut dpdv) = (Vec3::X, Vec3::Y);
    let (mut dpdx, mut dpdy) = (Vec3::ZERO, Vec3::ZERO);
    if let Some(inst) = inst {
        let p = &inst.prepared;
        if let Some(nv) = p.n.as_ref().and_then(|v| v.view(&p.mesh))
            && let Some(sn) = shading_normal(&nv, &p.mesh, bary.triangle, hit.u, hit.v)
        {
            n = v3((inst.normal * sn.as_dvec3()).normalize_or_zero());
        }
        if let Some([a, b, c]) = triangle_world(scene, hit.instance, hit.triangle) {
            let (e1, e2) = (b - a, c - a);
            dpdu = v3(e1);
            dpdv = v3(e2);
            if let Some(d) = diffs {
                dpdx = v3(d.dpdx);
                dpdy = v3(d.dpdy);
                // Barycentric steps: the least-squares solution of dP = du·e1 + dv·e2.
                let (a11, a12, a22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
                let det = a11 * a22 - a12 * a12;
                if det.abs() > 1e-300 {
                    let solve = |dp: DVec3| {
                        let (r1, r2) = (e1.dot(dp), e2.dot(dp));
                        (
                            ((a22 * r1 - a12 * r2) / det) as f32,
                            ((a11 * r2 - a12 * r1) / det) as f32,
                        )
                    };
                    (bary.dudx, bary.dvdx) = solve(d.dpdx);
                    (bary.dudy, bary.dvdy) = solve(d.dpdy);
                }
            }
        }
    }
    if n == Vec3::ZERO || !n.is_finite() {
        n = ng;
    }
    // OSL's convention: N and Ng face the incoming ray, `backfacing()` says it was flipped.
    let backfacing = ng.dot(dir) > 0.0;
    if backfacing {
        ng = -ng;
        n = -n;
    }
    let area = inst.map_or(1.0, |i| i.area_at(hit.triangle));
    let object2common = inst.map_or(Mat4::IDENTITY, |i| i.transform.as_mat4());
    let p = v3(hit.p_world);
    let sg = ShaderGlobals {
        p: Dual2::new(p, dpdx, dpdy),
        i: Dual2::<Vec3>::constant(dir),
        n,
        ng,
        u: Dual2::new(hit.u, bary.dudx, bary.dudy),
        v: Dual2::new(hit.v, bary.dvdx, bary.dvdy),
        dpdu,
        dpdv,
        ps: Dual2::new(p, dpdx, dpdy),
        time: 0.0,
        dtime: 0.0,
        dpdtime: Vec3::ZERO,
        surfacearea: area,
        raytype,
        backfacing,
        flip_handedness: inst.is_some_and(|i| i.transform.determinant() < 0.0),
        object2common,
        shader2common: object2common,
        object: u64::from(hit.instance),
    };
    let services = HitServices {
        prepared: inst.map(|i| &*i.prepared),
        bary,
        attributes: inst.map(|i| &**i.attributes_at(hit.triangle)),
        spaces: scene.spaces,
        textures: scene.textures,
        log: scene.log,
    };
    (sg, services, SurfacePoint { ng, n, backfacing })
}

impl ThreadShading {
    /// Runs `group` with globals built from `hit`, seen along unit direction `dir`, and
    /// flattens its closure into `self.flat` (or `self.light_flat` when `for_light`).
    #[allow(clippy::too_many_arguments)]
    pub fn shade(
        &mut self,
        scene: &ShadingScene<'_>,
        group: &ShaderGroup,
        hit: &Hit,
        dir: Vec3,
        diffs: Option<PointDiffs>,
        raytype: u32,
        for_light: bool,
    ) -> SurfacePoint {
        let (sg, services, sp) = hit_point(scene, hit, dir, diffs, raytype);
        self.ctx.execute(group, &sg, &services);
        let root = self.ctx.result_closure(group);
        let out = if for_light {
            &mut self.light_flat
        } else {
            &mut self.flat
        };
        self.ctx.arena().flatten_into(root, group.registry(), out);
        sp
    }

    /// Runs an environment's shader for direction `dir` (it sees only `I`) and returns the
    /// radiance it gives (emission and background closures).
    pub fn shade_environment(
        &mut self,
        scene: &ShadingScene<'_>,
        group: &ShaderGroup,
        dir: Vec3,
        raytype: u32,
    ) -> Vec3 {
        let sg = ShaderGlobals {
            p: Dual2::<Vec3>::constant(Vec3::ZERO),
            i: Dual2::<Vec3>::constant(dir),
            n: -dir,
            ng: -dir,
            u: Dual2::<f32>::constant(0.0),
            v: Dual2::<f32>::constant(0.0),
            ps: Dual2::<Vec3>::constant(Vec3::ZERO),
            raytype,
            ..ShaderGlobals::default()
        };
        let services = HitServices {
            prepared: None,
            bary: Barycentric::default(),
            attributes: None,
            spaces: scene.spaces,
            textures: scene.textures,
            log: scene.log,
        };
        self.ctx.execute(group, &sg, &services);
        let root = self.ctx.result_closure(group);
        self.ctx
            .arena()
            .flatten_into(root, group.registry(), &mut self.light_flat);
        self.light_flat.emission + self.light_flat.background
    }
}

/// A camera hit shaded ahead of its path, in a batch with others of its material: the
/// flattened closure and the surface, as [`ThreadShading::shade`] leaves them.
#[derive(Default)]
pub struct FirstShade {
    pub flat: Flattened,
    /// `None`: not shaded ahead (the path shades it).
    pub sp: Option<SurfacePoint>,
}

/// A camera hit to shade ahead: the sample it belongs to, the hit, the unit direction of
/// the ray, and the ray's differentials there.
pub type CameraHit = (usize, Hit, Vec3, Option<PointDiffs>);

impl ThreadShading {
    /// Shades camera hits that share material `group`, [`LANES`] per batch, each into
    /// `out[its sample]`. Each result is what [`shade`](Self::shade) gives for the hit with
    /// `ray::CAMERA`, bit for bit.
    pub fn shade_camera_hits(
        &mut self,
        scene: &ShadingScene<'_>,
        group: &ShaderGroup,
        hits: &[CameraHit],
        out: &mut [FirstShade],
    ) {
        let mut services = Vec::with_capacity(LANES);
        let (sgs, sps) = (&mut self.batch_globals, &mut self.batch_surfaces);
        for chunk in hits.chunks(LANES) {
            sgs.clear();
            services.clear();
            sps.clear();
            for (_, hit, dir, diffs) in chunk {
                let (sg, svc, sp) = hit_point(scene, hit, *dir, *diffs, ray::CAMERA);
                sgs.push(sg);
                services.push(svc);
                sps.push(sp);
            }
            let mut svc: [&dyn Services; LANES] = [&NoServices; LANES];
            for (to, s) in svc.iter_mut().zip(&services) {
                *to = s;
            }
            self.batch.execute(group, sgs, &svc[..chunk.len()]);
            for (l, ((sample, ..), sp)) in chunk.iter().zip(sps.iter()).enumerate() {
                let root = self.batch.result_closure(group, l);
                let slot = &mut out[*sample];
                (self.batch.arena(l)).flatten_into(root, group.registry(), &mut slot.flat);
                slot.sp = Some(*sp);
            }
        }
    }
}
