//! TLAS + BLAS traversal against brute force, for random meshes, random instance
//! transforms (rotations, non-uniform scales, translations to 1e6, scales 1e-4 to 1e5) and
//! random rays, before and after refits, rebuilds and instance edits.

mod shapes;

use glam::{DMat4, DVec3};
use nodal_render::accel::{
    ALL_RAYS, Blas, BuildQuality, Changes, Hit, Instance, Ray, Refit, Scene, TlasUpdate,
};
use proptest::prelude::*;
use shapes::{Mesh, grid, random_rotation, soup, trs};
use std::sync::Arc;

/// The scene as the test knows it, for the f64 reference.
struct World {
    meshes: Vec<Mesh>,
    instances: Vec<Option<Instance>>,
}

/// The closest hit by the f64 reference.
#[derive(Clone, Copy, Debug)]
struct RefHit {
    t: f64,
    instance: u32,
    triangle: u32,
    /// How far inside the triangle (`edge_closeness` of the hit point).
    edge: f64,
    /// |cos| of the angle between the ray and the triangle's normal.
    cos: f64,
    /// The distance of the next hit (on another triangle).
    next: f64,
}

/// Möller–Trumbore in f64 on world-space triangles: an implementation independent of
/// the one under test.
fn reference(world: &World, ray: &Ray) -> Option<RefHit> {
    let mut best: Option<RefHit> = None;
    for (id, inst) in world.instances.iter().enumerate() {
        let Some(inst) = inst else { continue };
        let mesh = &world.meshes[inst.geometry as usize];
        for t in 0..mesh.triangles.len() {
            let object = mesh.corners(t);
            let [a, b, c] = object;
            // Triangles without area are never hit.
            if (b - a).cross(c - a) == DVec3::ZERO {
                continue;
            }
            let [a, b, c] = object.map(|p| inst.transform.transform_point3(p));
            let (e1, e2) = (b - a, c - a);
            let p = ray.dir.cross(e2);
            let det = e1.dot(p);
            if det == 0.0 || !det.is_finite() {
                continue;
            }
            let s = ray.origin - a;
            let u = s.dot(p) / det;
            let q = s.cross(e1);
            let v = ray.dir.dot(q) / det;
            let tt = e2.dot(q) / det;
            if u < 0.0 || v < 0.0 || u + v > 1.0 || !(tt > ray.tmin && tt < ray.tmax) {
                continue;
            }
            let next = best.map_or(
                f64::INFINITY,
                |b| if tt < b.t { b.t } else { b.next.min(tt) },
            );
            if best.is_none_or(|b| tt < b.t) {
                best = Some(RefHit {
                    next,
                    t: tt,
                    instance: id as u32,
                    triangle: t as u32,
                    edge: edge_closeness(
                        object,
                        object[0] + (object[1] - object[0]) * u + (object[2] - object[0]) * v,
                    ),
                    cos: e1.cross(e2).normalize().dot(ray.dir.normalize()).abs(),
                });
            } else if let Some(b) = &mut best {
                b.next = next;
            }
        }
    }
    best
}

/// The scene's answer must be the brute-force closest hit, bit for bit: same `t` (ties
/// may be broken either way) and the same hit data; `occluded` must agree.
fn check_ray(scene: &Scene, ray: &Ray) -> Result<Option<Hit>, TestCaseError> {
    let hit = scene.intersect(ray).map(|h| h.surface());
    let all = scene.all_hits(ray);
    let best = all.iter().map(|h| h.t).fold(f64::INFINITY, f64::min);
    match hit {
        None => prop_assert!(
            all.is_empty(),
            "missed {} hits, nearest at {}",
            all.len(),
            best
        ),
        Some(h) => {
            prop_assert_eq!(h.t, best, "not the nearest hit");
            prop_assert!(
                all.contains(&h),
                "hit {:?} is not among the brute-force hits at that distance",
                h
            );
        }
    }
    prop_assert_eq!(scene.occluded(ray), !all.is_empty(), "occlusion disagrees");
    Ok(hit)
}

/// Distance from `p` to the nearest edge of `tri`, relative to the triangle's coordinates
/// and size: what f32 resolves.
fn edge_closeness(tri: [DVec3; 3], p: DVec3) -> f64 {
    let seg = |a: DVec3, b: DVec3| {
        let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
        (a + (b - a) * t - p).length()
    };
    let [a, b, c] = tri;
    let d = seg(a, b).min(seg(b, c)).min(seg(c, a));
    let coords = tri
        .iter()
        .map(|v| v.abs().max_element())
        .fold(0.0, f64::max);
    let size = (b - a).length().max((c - b).length()).max((a - c).length());
    d / (coords + size)
}

/// Where f32 and f64 may disagree about inside and outside: near an edge, the more so
/// along a grazing ray, and anywhere on a triangle the ray all but runs along.
fn near_edge(closeness: f64, cos: f64) -> bool {
    cos < 1e-3 || closeness < 1e-5 / cos
}

/// Also against the independent f64 reference, where the ray is well conditioned: its
/// origin within 100 sizes of the instance, so f32 object space resolves it. f32 errors
/// along the normal grow by 1/cos along a grazing ray, so the tolerance does too.
fn check_reference(world: &World, hit: Option<Hit>, ray: &Ray) -> Result<(), TestCaseError> {
    let mesh_of = |i: u32| {
        let inst = world.instances[i as usize].unwrap();
        (inst, &world.meshes[inst.geometry as usize])
    };
    // Whether f32 may see this hit where f64 does not.
    let hit_near_edge = |h: &Hit| {
        let (inst, mesh) = mesh_of(h.instance);
        let dir = inst
            .transform
            .inverse()
            .transform_vector3(ray.dir)
            .normalize();
        let cos = h.ng_object.dot(dir).abs();
        near_edge(
            edge_closeness(mesh.corners(h.triangle as usize), h.p_object),
            cos,
        )
    };
    match (hit, reference(world, ray)) {
        (Some(h), Some(r)) => {
            // Relative to the distance, and to the instance's size for rays that start
            // close to the surface (f32 resolves its coordinates, not the distance).
            let (inst, _) = mesh_of(r.instance);
            let size = inst.transform.transform_vector3(DVec3::ONE).length();
            let tol = 1e-5 * (r.t + size / ray.dir.length()) / r.cos.clamp(1e-3, 1.0);
            if (h.t - r.t).abs() <= tol || r.cos < 1e-3 {
                // Away from edges and from other surfaces, the same triangle.
                if !near_edge(r.edge, r.cos) && !hit_near_edge(&h) && r.next - r.t > 2.0 * tol {
                    prop_assert_eq!(
                        (h.instance, h.triangle),
                        (r.instance, r.triangle),
                        "hit {:?}, reference {:?}, ray {:?}",
                        h,
                        r,
                        ray
                    );
                    prop_assert!((h.p_world - ray.at(r.t)).length() <= tol * ray.dir.length());
                }
            } else {
                // Different surfaces: one side saw an edge hit the other did not.
                prop_assert!(
                    (h.t < r.t && hit_near_edge(&h)) || (h.t > r.t && near_edge(r.edge, r.cos)),
                    "hit {:?} against the f64 reference {:?}",
                    h,
                    r
                );
            }
        }
        (None, Some(r)) => prop_assert!(
            near_edge(r.edge, r.cos),
            "missed a hit the reference finds well inside: {:?}",
            r
        ),
        (Some(h), None) => prop_assert!(
            hit_near_edge(&h),
            "hit {:?} that the reference does not find",
            h
        ),
        (None, None) => {}
    }
    Ok(())
}

#[derive(Clone, Debug)]
struct Xf {
    translation: DVec3,
    axis: [f64; 3],
    angle: f64,
    scale: DVec3,
}

impl Xf {
    fn matrix(&self) -> DMat4 {
        trs(
            self.translation,
            random_rotation(self.axis, self.angle),
            self.scale,
        )
    }
}

fn xf() -> impl Strategy<Value = Xf> {
    let scale = prop::sample::select(vec![1e-4, 1e-2, 1.0, 1e2, 1e5]);
    let offset = prop::sample::select(vec![0.0, 1.0, 1e3, 1e6]);
    (
        prop::array::uniform3(-1.0f64..1.0),
        offset,
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..6.3,
        scale,
        prop::array::uniform3(0.5f64..2.0),
        any::<bool>(),
    )
        .prop_map(|(dir, offset, axis, angle, s, stretch, uniform)| Xf {
            translation: DVec3::from(dir) * offset,
            axis,
            angle,
            scale: if uniform {
                DVec3::splat(s)
            } else {
                DVec3::from(stretch) * s
            },
        })
}

fn mesh_strategy() -> impl Strategy<Value = Mesh> {
    prop_oneof![
        (
            prop::collection::vec(0.0f32..1.0, 9..120),
            prop::collection::vec(prop::array::uniform3(0u32..64), 1..60)
        )
            .prop_map(|(c, t)| soup(&c, &t)),
        (1u32..12, 0.0f32..3.0).prop_map(|(n, a)| grid(n, move |x, y| (a * x).sin() * y)),
    ]
}

/// Rays aimed at random points of random instances from random distances, plus rays
/// in random directions from near the instances.
#[derive(Clone, Debug)]
struct RaySpec {
    instance: usize,
    triangle: usize,
    bary: [f64; 2],
    from: [f64; 3],
    distance: f64,
    aimed: bool,
}

fn ray_spec() -> impl Strategy<Value = RaySpec> {
    (
        0usize..64,
        0usize..4096,
        prop::array::uniform2(0.0f64..1.0),
        prop::array::uniform3(-1.0f64..1.0),
        -2.0f64..2.0,
        prop::bool::weighted(0.8),
    )
        .prop_map(|(instance, triangle, bary, from, log_d, aimed)| RaySpec {
            instance,
            triangle,
            bary,
            from,
            distance: 10f64.powf(log_d),
            aimed,
        })
}

fn make_ray(world: &World, spec: &RaySpec) -> Option<Ray> {
    let live: Vec<&Instance> = world.instances.iter().flatten().collect();
    let inst = live.get(spec.instance % live.len().max(1))?;
    let mesh = &world.meshes[inst.geometry as usize];
    if mesh.triangles.is_empty() {
        return None;
    }
    let [a, b, c] = mesh.corners(spec.triangle % mesh.triangles.len());
    let (mut u, mut v) = (spec.bary[0], spec.bary[1]);
    if u + v > 1.0 {
        (u, v) = (1.0 - u, 1.0 - v);
    }
    let target = inst
        .transform
        .transform_point3(a + (b - a) * u + (c - a) * v);
    // The instance's size in world space.
    let size = inst
        .transform
        .transform_vector3(DVec3::ONE)
        .length()
        .max(1e-300);
    let from = DVec3::from(spec.from);
    if from.length() < 1e-3 {
        return None;
    }
    let origin = target + from.normalize() * spec.distance * size;
    let dir = if spec.aimed {
        target - origin
    } else {
        -from.normalize().cross(DVec3::new(0.3, 0.5, 0.7)) - from
    };
    Some(Ray::new(origin, dir))
}

fn build_scene(world: &World, quality: BuildQuality) -> (Scene, nodal_render::accel::Commit) {
    let mut scene = Scene::new(quality);
    for (g, m) in world.meshes.iter().enumerate() {
        let blas = Blas::build(&m.positions, &m.triangles, quality);
        scene.set_geometry(g as u32, Some(Arc::new(blas)));
    }
    for (id, inst) in world.instances.iter().enumerate() {
        scene.set_instance(id as u32, *inst);
    }
    let c = scene.commit();
    (scene, c)
}

fn check_all(scene: &Scene, world: &World, rays: &[RaySpec]) -> Result<(), TestCaseError> {
    let mut traced = Vec::new();
    for spec in rays {
        let Some(ray) = make_ray(world, spec) else {
            continue;
        };
        let hit = check_ray(scene, &ray)?;
        if spec.distance <= 100.0 {
            check_reference(world, hit, &ray)?;
        }
        traced.push((ray, hit));
    }
    // The interleaved traversal finds the same hits, bit for bit.
    let batch: Vec<Ray> = traced.iter().map(|t| t.0).collect();
    let mut out = vec![None; batch.len()];
    scene.intersect_stream(&batch, ALL_RAYS, &mut out);
    for ((_, want), got) in traced.iter().zip(&out) {
        prop_assert_eq!(&got.map(|h| h.surface()), want);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn traversal_matches_brute_force_through_edits(
        meshes in prop::collection::vec(mesh_strategy(), 1..4),
        xfs in prop::collection::vec((xf(), 0u32..8), 1..8),
        rays in prop::collection::vec(ray_spec(), 48),
        jitter in prop::collection::vec(-0.2f32..0.2, 64),
        moved in xf(),
        high in any::<bool>(),
    ) {
        let quality = if high { BuildQuality::High } else { BuildQuality::Fast };
        let mut world = World {
            instances: xfs
                .iter()
                .map(|(x, g)| {
                    Some(Instance {
                        geometry: g % meshes.len() as u32,
                        transform: x.matrix(),
                        mask: ALL_RAYS,
                    })
                })
                .collect(),
            meshes,
        };
        let (mut scene, commit) = build_scene(&world, quality);
        // Instances of geometries without a usable triangle are left out.
        let empty = |s: &Scene, i: &Instance| s.geometry(i.geometry).unwrap().bounds().is_none();
        let rejected = world.instances.iter().flatten().filter(|i| empty(&scene, i)).count();
        prop_assert_eq!(commit.rejected, rejected);
        prop_assert_eq!(commit.live, world.instances.len() - rejected);
        if commit.live > 0 {
            prop_assert_eq!(commit.tlas, TlasUpdate::Rebuilt);
        }
        check_all(&scene, &world, &rays)?;

        // Refit: every point of geometry 0 moves, same topology.
        let m = &mut world.meshes[0];
        for (i, p) in m.positions.iter_mut().enumerate() {
            *p += jitter[i % jitter.len()];
        }
        let positions = m.positions.clone();
        let blas = scene.geometry_mut(0).unwrap();
        // A triangle left out for having no area may have gained some: then a rebuild.
        let excluded = blas.excluded_count();
        let r = blas.refit(&positions);
        prop_assert!(r == Ok(Refit::Refitted) || (excluded > 0 && r == Ok(Refit::Rebuilt)));
        scene.commit();
        check_all(&scene, &world, &rays)?;

        // Rebuild: geometry 0 loses its first triangle.
        let m = &mut world.meshes[0];
        if m.triangles.len() > 1 {
            m.triangles.remove(0);
        }
        let blas = Blas::build(&m.positions, &m.triangles, quality);
        scene.set_geometry(0, Some(Arc::new(blas)));
        scene.commit();
        check_all(&scene, &world, &rays)?;

        // One instance moves (a refit of the TLAS when there are enough instances), then
        // the last disappears and a new one appears (rebuilds).
        let first = world.instances[0].unwrap();
        let moved = Instance { transform: moved.matrix(), ..first };
        world.instances[0] = Some(moved);
        let c = scene.apply(Changes {
            instances: vec![(0, Some(moved))],
            ..Changes::default()
        });
        if !empty(&scene, &moved) {
            prop_assert_ne!(c.tlas, TlasUpdate::Unchanged);
        }
        check_all(&scene, &world, &rays)?;
        let last = world.instances.len() as u32 - 1;
        let removed = world.instances[last as usize].unwrap();
        world.instances[last as usize] = None;
        world.instances.push(Some(first));
        let c = scene.apply(Changes {
            instances: vec![(last, None), (last + 1, Some(first))],
            ..Changes::default()
        });
        if !empty(&scene, &removed) || !empty(&scene, &first) {
            prop_assert_eq!(c.tlas, TlasUpdate::Rebuilt);
        }
        let live = world.instances.iter().flatten().filter(|i| !empty(&scene, i)).count();
        prop_assert_eq!(c.live, live);
        check_all(&scene, &world, &rays)?;

        // The same scene built from scratch answers the same.
        let (fresh, _) = build_scene(&world, quality);
        for spec in &rays {
            let Some(ray) = make_ray(&world, spec) else { continue };
            let (a, b) = (scene.intersect(&ray), fresh.intersect(&ray));
            prop_assert_eq!(a.map(|h| h.t), b.map(|h| h.t));
        }
    }
}

#[test]
fn a_ray_hits_the_nearest_of_many_instances() {
    let m = shapes::cube();
    let mut scene = Scene::new(BuildQuality::Fast);
    scene.set_geometry(
        0,
        Some(Arc::new(Blas::build(
            &m.positions,
            &m.triangles,
            BuildQuality::Fast,
        ))),
    );
    for i in 0..100u32 {
        let t = DMat4::from_translation(DVec3::new(0.0, 0.0, -4.0 * i as f64));
        scene.set_instance(
            i,
            Some(Instance {
                geometry: 0,
                transform: t,
                // The first cube is seen by rays of bit 0 only.
                mask: if i == 0 { 1 } else { ALL_RAYS },
            }),
        );
    }
    assert_eq!(scene.commit().live, 100);
    let ray = Ray::new(DVec3::new(0.25, 0.5, 10.0), DVec3::new(0.0, 0.0, -1.0));
    let h = scene.intersect(&ray).unwrap().surface();
    assert_eq!((h.instance, h.t), (0, 9.0));
    assert_eq!(h.p_world, DVec3::new(0.25, 0.5, 1.0));
    assert_eq!(h.ng_world, DVec3::Z);
    // Hidden from rays of bit 1 by its mask, the next cube behind takes it.
    let h = scene.intersect_masked(&ray, 2).unwrap().surface();
    assert_eq!((h.instance, h.t), (1, 13.0));
    assert_eq!(h.p_object, DVec3::new(0.25, 0.5, 1.0));
    assert_eq!(scene.intersect_masked(&ray, 1).unwrap().instance, 0);
    assert!(scene.occluded(&ray) && scene.occluded_masked(&ray, 2));
    assert!(!scene.occluded_masked(&ray, 0));
    // A mask edit alone leaves the TLAS as it is and shows in the next query.
    let first = *scene.instance(0).unwrap();
    scene.set_instance(0, Some(Instance { mask: 2, ..first }));
    assert_eq!(scene.commit().tlas, TlasUpdate::Unchanged);
    assert_eq!(scene.intersect_masked(&ray, 2).unwrap().instance, 0);
    assert_eq!(scene.intersect_masked(&ray, 1).unwrap().instance, 1);
    scene.set_instance(0, Some(first));
    scene.commit();
    // tmax before the first cube: nothing.
    let short = Ray { tmax: 8.5, ..ray };
    assert!(scene.intersect(&short).is_none() && !scene.occluded(&short));
    // Moving one cube out of the way is a TLAS refit.
    let away = Instance {
        geometry: 0,
        transform: DMat4::from_translation(DVec3::new(50.0, 0.0, 0.0)),
        mask: ALL_RAYS,
    };
    let c = scene.apply(Changes {
        instances: vec![(0, Some(away))],
        ..Changes::default()
    });
    assert_eq!((c.tlas, c.instances_updated), (TlasUpdate::Refitted, 1));
    assert_eq!(scene.intersect(&ray).unwrap().instance, 1);
    assert_eq!(scene.commit().tlas, TlasUpdate::Unchanged);
}
