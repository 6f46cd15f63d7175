//! Numerical robustness of tracing: no ray slips through a closed mesh at its shared edges
//! and vertices, secondary rays do not re-hit their surface far from the origin, and no
//! degenerate input panics.

mod shapes;

use glam::{DMat4, DQuat, DVec3};
use nodal_render::accel::{
    ALL_RAYS, Blas, BuildQuality, Changes, Instance, Ray, Refit, Rejection, Scene, TlasUpdate,
};
use proptest::prelude::*;
use shapes::{Mesh, cube, icosphere, random_rotation, trs};
use std::sync::Arc;

fn scene_of(mesh: &Mesh, transform: DMat4) -> Scene {
    let mut scene = Scene::new(BuildQuality::Fast);
    let blas = Blas::build(&mesh.positions, &mesh.triangles, BuildQuality::Fast);
    scene.set_geometry(0, Some(Arc::new(blas)));
    scene.set_instance(
        0,
        Some(Instance {
            geometry: 0,
            transform,
            mask: ALL_RAYS,
        }),
    );
    assert_eq!(scene.commit().live, 1);
    scene
}

/// Points exactly on the mesh's vertices and along its edges, in object space.
fn seams(mesh: &Mesh) -> Vec<DVec3> {
    let mut pts: Vec<DVec3> = (0..mesh.positions.len() as u32 / 3)
        .map(|i| mesh.point(i))
        .collect();
    for (a, b) in mesh.edges() {
        let (a, b) = (mesh.point(a), mesh.point(b));
        for k in 1..8 {
            pts.push(a + (b - a) * (k as f64 / 8.0));
        }
    }
    pts
}

/// The unit normals of the triangles that contain `p` (on their plane and within
/// their edges, up to rounding).
fn normals_at(mesh: &Mesh, p: DVec3) -> Vec<DVec3> {
    (0..mesh.triangles.len())
        .filter_map(|t| {
            let [a, b, c] = mesh.corners(t);
            let n = (b - a).cross(c - a);
            let inside = [(a, b), (b, c), (c, a)]
                .iter()
                .all(|&(x, y)| (y - x).cross(p - x).dot(n) >= -1e-9 * n.length_squared());
            ((p - a).dot(n).abs() < 1e-9 * n.length() && inside).then(|| n.normalize())
        })
        .collect()
}

/// Every ray that crosses the closed mesh at a seam point (a vertex or a point of an
/// edge) must hit there: aimed from outside it stops at the point, not at the far side;
/// from the centre out through the point it hits. Rays that only graze the seam are
/// left out under transforms: rounding may rightly move them off the mesh (the exact
/// in-plane cases are `rays_in_the_plane_of_a_face_hit_the_face_they_meet`).
fn check_closed(mesh: &Mesh, transform: DMat4, dirs: &[DVec3]) -> Result<(), TestCaseError> {
    let scene = scene_of(mesh, transform);
    let centre = transform.transform_point3(DVec3::ZERO);
    let mut crossing = 0;
    for p in seams(mesh) {
        let target = transform.transform_point3(p);
        let normals = normals_at(mesh, p);
        prop_assert!(!normals.is_empty());
        for &d in dirs {
            let d = d.normalize();
            if normals.iter().any(|n| n.dot(d) > -0.1) {
                continue;
            }
            crossing += 1;
            let away = transform.transform_vector3(d * 4.0);
            let ray = Ray::new(target - away, away);
            let h = scene.intersect(&ray);
            prop_assert!(h.is_some(), "ray at {} along {} slipped through", p, d);
            let t = h.unwrap().t;
            prop_assert!(
                (t - 1.0).abs() < 1e-4,
                "ray at {p} along {d} stopped at t = {t}"
            );
            prop_assert!(scene.occluded(&ray));
        }
        let out = Ray::new(centre, target - centre);
        let t = scene.intersect(&out).map(|h| h.t);
        prop_assert!(
            t.is_some_and(|t| (t - 1.0).abs() < 1e-4),
            "ray out through {} gave {:?}",
            p,
            t
        );
    }
    prop_assert!(crossing > 0);
    Ok(())
}

/// Directions into the mesh at its seams: the random ones given, and those along the
/// axes and diagonals (zero components).
fn directions(raw: &[[f64; 3]]) -> Vec<DVec3> {
    let mut d: Vec<DVec3> = raw
        .iter()
        .map(|&v| DVec3::from(v))
        .filter(|v| v.length() > 1e-3)
        .collect();
    for a in [
        DVec3::X,
        DVec3::Y,
        DVec3::Z,
        DVec3::new(1.0, 1.0, 0.0),
        DVec3::ONE,
    ] {
        d.extend([a, -a]);
    }
    d
}

fn transform() -> impl Strategy<Value = DMat4> {
    (
        prop::array::uniform3(-1.0f64..1.0),
        0.0f64..6.3,
        prop::sample::select(vec![0.0, 1.0, 1e6]),
        prop::array::uniform3(-1.0f64..1.0),
        prop::sample::select(vec![1e-4, 1.0, 1e5]),
        prop::array::uniform3(0.5f64..2.0),
    )
        .prop_map(|(axis, angle, dist, t, s, stretch)| {
            trs(
                DVec3::from(t) * dist,
                random_rotation(axis, angle),
                DVec3::from(stretch) * s,
            )
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn rays_at_seams_of_a_cube_never_pass_through(
        xf in transform(),
        raw in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 16),
    ) {
        check_closed(&cube(), xf, &directions(&raw))?;
    }

    #[test]
    fn rays_at_seams_of_an_icosphere_never_pass_through(
        xf in transform(),
        raw in prop::collection::vec(prop::array::uniform3(-1.0f64..1.0), 8),
    ) {
        check_closed(&icosphere(2), xf, &directions(&raw))?;
    }
}

#[test]
fn unplaced_closed_meshes_are_closed_at_their_seams() {
    let mut raw = Vec::new();
    for k in 0..64 {
        let a = k as f64 * 0.61;
        raw.push([a.cos(), (a * 1.7).sin(), (a * 0.3).cos() - 0.5]);
    }
    let dirs = directions(&raw);
    check_closed(&cube(), DMat4::IDENTITY, &dirs).unwrap();
    check_closed(&icosphere(3), DMat4::IDENTITY, &dirs).unwrap();
}

#[test]
fn rays_in_the_plane_of_a_face_hit_the_face_they_meet() {
    // Along +x in the plane y = 1 (the top face's plane): the ray meets the face x = −1
    // exactly at its edge with the top face.
    let scene = scene_of(&cube(), DMat4::IDENTITY);
    for k in -8..=8 {
        let z = k as f64 / 8.0;
        let ray = Ray::new(DVec3::new(-3.0, 1.0, z), DVec3::X);
        let h = scene.intersect(&ray).expect("slipped along the face");
        assert_eq!(h.t, 2.0);
        // And on an edge of the cube itself, along it: x = 1, y = 1.
        let along = Ray::new(DVec3::new(1.0, 1.0, -3.0), DVec3::Z);
        assert_eq!(scene.intersect(&along).map(|h| h.t), Some(2.0));
    }
}

/// A square of side 2·`half` in the plane z = 0 of its object space.
fn square(half: f32, at: [f32; 3]) -> Mesh {
    let [x, y, z] = at;
    Mesh {
        positions: vec![
            x - half,
            y - half,
            z,
            x + half,
            y - half,
            z,
            x + half,
            y + half,
            z,
            x - half,
            y + half,
            z,
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// Rays from hits on a lone square (half-size `half` in its object plane z = 0, placed by
/// `xf`), spawned in every direction, must not hit it again.
fn check_spawn(scene: &Scene, xf: DMat4, half: f64, rays: &[[f64; 5]]) {
    let normal = xf
        .inverse()
        .transpose()
        .transform_vector3(DVec3::Z)
        .normalize();
    let size = xf.transform_vector3(DVec3::new(half, half, 0.0)).length();
    for r in rays {
        let target = xf.transform_point3(DVec3::new(r[0], r[1], 0.0) * half * 0.9);
        let (u, v) = normal.any_orthonormal_pair();
        let eye = target + (normal * 2.0 + u * r[2] + v * r[3]) * size;
        let primary = Ray::new(eye, target - eye);
        let hit = scene
            .intersect(&primary)
            .expect("the primary ray hits the plane")
            .surface();
        assert!((hit.p_world - target).length() < 1e-6 * size.max(target.length()));
        let d = DVec3::new(r[2], r[3], r[4]);
        if d.length() < 1e-3 {
            continue;
        }
        // Both sides, and the mirror direction.
        for dir in [d, -d, d - normal * 2.0 * d.dot(normal)] {
            let ray = hit.spawn_ray(dir);
            assert!(
                scene.intersect(&ray).is_none(),
                "a ray spawned at {} along {dir} hit its own plane again",
                hit.p_world
            );
            assert!(!scene.occluded(&ray));
        }
        // Grazing, nearly along the plane, above and below.
        for side in [1.0, -1.0] {
            let graze = u * r[3].signum() + normal * 1e-3 * side;
            assert!(scene.intersect(&hit.spawn_ray(graze)).is_none());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]

    #[test]
    fn spawned_rays_do_not_re_hit_a_plane_a_million_units_out(
        rays in prop::collection::vec(prop::array::uniform5(-1.0f64..1.0), 16),
        axis in prop::array::uniform3(-1.0f64..1.0),
        angle in 0.0f64..6.3,
        offset in prop::array::uniform3(-1.0f64..1.0),
    ) {
        let far = (DVec3::splat(1e6) + DVec3::from(offset) * 1e3).as_vec3();
        // The square's points themselves at 1e6, in an identity instance.
        let at = DMat4::from_translation(far.as_dvec3());
        let scene = scene_of(&square(100.0, far.to_array()), DMat4::IDENTITY);
        check_spawn(&scene, at, 100.0, &rays);
        // A square at the origin of its object space, placed at 1e6 by its instance,
        // rotated and scaled.
        let xf = trs(far.as_dvec3(), random_rotation(axis, angle), DVec3::new(3.0, 0.5, 1.0));
        let scene = scene_of(&square(10.0, [0.0; 3]), xf);
        check_spawn(&scene, xf, 10.0, &rays);
    }
}

#[test]
fn rays_spawned_into_a_cube_cross_it() {
    let xf = trs(
        DVec3::splat(1e6),
        DQuat::from_rotation_y(0.3),
        DVec3::splat(2.0),
    );
    let scene = scene_of(&cube(), xf);
    let centre = DVec3::splat(1e6);
    for k in 0..64 {
        let a = k as f64 * 0.7;
        let eye = centre + DVec3::new(a.cos(), (a * 1.3).sin(), a.sin()) * 10.0;
        let hit = scene
            .intersect(&Ray::new(eye, centre - eye))
            .unwrap()
            .surface();
        // Reflected outward: the convex cube is not hit again.
        let out = (eye - hit.p_world).normalize();
        assert!(scene.intersect(&hit.spawn_ray(out)).is_none());
        // Transmitted inward: the far side, not this one.
        let inside = scene
            .intersect(&hit.spawn_ray(centre - hit.p_world))
            .unwrap()
            .surface();
        assert!(inside.t > 0.5, "re-hit at t = {}", inside.t);
        assert!(inside.ng_world.dot(hit.ng_world) < 0.5);
    }
}

#[test]
fn degenerate_geometry_never_panics_and_is_never_hit() {
    let ray = Ray::new(DVec3::new(0.1, 0.2, 5.0), -DVec3::Z);
    // All-NaN positions, zero-area triangles, no triangles, indices out of range.
    let nan = vec![f32::NAN; 12];
    let flat = vec![0., 0., 0., 1., 1., 1., 2., 2., 2., 0., 0., 0.];
    let meshes: [(&[f32], &[[u32; 3]]); 5] = [
        (&nan, &[[0, 1, 2], [1, 2, 3]]),
        (&flat, &[[0, 1, 2], [0, 0, 1], [3, 3, 3]]),
        (&flat, &[]),
        (&[], &[[0, 1, 2]]),
        (&flat, &[[0, 1, 99], [u32::MAX, 0, 1]]),
    ];
    for (positions, triangles) in meshes {
        for q in [BuildQuality::Fast, BuildQuality::High] {
            let blas = Blas::build(positions, triangles, q);
            assert_eq!(blas.excluded_count(), triangles.len());
            assert_eq!(blas.bounds(), None);
            let mut scene = Scene::new(q);
            scene.set_geometry(0, Some(Arc::new(blas)));
            scene.set_instance(
                0,
                Some(Instance {
                    geometry: 0,
                    transform: DMat4::IDENTITY,
                    mask: ALL_RAYS,
                }),
            );
            let c = scene.commit();
            assert_eq!((c.live, c.rejected), (0, 1));
            assert_eq!(scene.rejection(0), Some(Rejection::EmptyGeometry));
            assert!(scene.intersect(&ray).is_none());
            assert!(!scene.occluded(&ray));
            assert!(scene.all_hits(&ray).is_empty());
        }
    }
}

#[test]
fn bad_instances_are_rejected_and_the_rest_still_traced() {
    let m = cube();
    let mut scene = Scene::new(BuildQuality::Fast);
    scene.set_geometry(
        0,
        Some(Arc::new(Blas::build(
            &m.positions,
            &m.triangles,
            BuildQuality::Fast,
        ))),
    );
    let flat = DMat4::from_scale(DVec3::new(1.0, 0.0, 1.0));
    let mut nan = DMat4::IDENTITY;
    nan.x_axis.y = f64::NAN;
    let mut projective = DMat4::IDENTITY;
    projective.x_axis.w = 0.5;
    let bad = [
        (flat, 0, Rejection::Singular),
        (DMat4::from_scale(DVec3::ZERO), 0, Rejection::Singular),
        (DMat4::ZERO, 0, Rejection::NotAffine),
        (nan, 0, Rejection::NonFinite),
        (
            DMat4::from_translation(DVec3::splat(f64::INFINITY)),
            0,
            Rejection::NonFinite,
        ),
        (projective, 0, Rejection::NotAffine),
        (DMat4::IDENTITY, 7, Rejection::MissingGeometry),
    ];
    for (id, (transform, geometry, _)) in bad.iter().enumerate() {
        scene.set_instance(
            id as u32,
            Some(Instance {
                geometry: *geometry,
                transform: *transform,
                mask: ALL_RAYS,
            }),
        );
    }
    let good = bad.len() as u32;
    scene.set_instance(
        good,
        Some(Instance {
            geometry: 0,
            transform: DMat4::IDENTITY,
            mask: ALL_RAYS,
        }),
    );
    let c = scene.commit();
    assert_eq!((c.live, c.rejected), (1, bad.len()));
    for (id, (_, _, why)) in bad.iter().enumerate() {
        assert_eq!(scene.rejection(id as u32), Some(*why));
    }
    let ray = Ray::new(DVec3::new(0.1, 0.2, 5.0), -DVec3::Z);
    assert_eq!(
        scene.intersect(&ray).map(|h| (h.instance, h.t)),
        Some((good, 4.0))
    );
    // A singular instance fixed becomes traced; removing it takes it out again.
    let fixed = Instance {
        geometry: 0,
        transform: DMat4::from_translation(DVec3::new(0.0, 0.0, 2.0)),
        mask: ALL_RAYS,
    };
    let c = scene.apply(Changes {
        instances: vec![(0, Some(fixed))],
        ..Changes::default()
    });
    assert_eq!(
        (c.tlas, c.live, c.rejected),
        (TlasUpdate::Rebuilt, 2, bad.len() - 1)
    );
    assert_eq!(
        scene.intersect(&ray).map(|h| (h.instance, h.t)),
        Some((0, 2.0))
    );
    scene.set_instance(0, None);
    assert_eq!(scene.commit().live, 1);
    assert_eq!(scene.intersect(&ray).unwrap().instance, good);
    // A geometry that appears later brings its waiting instance in.
    scene.set_geometry(
        7,
        Some(Arc::new(Blas::build(
            &m.positions,
            &m.triangles,
            BuildQuality::Fast,
        ))),
    );
    assert_eq!(scene.commit().live, 2);
}

#[test]
fn bad_rays_find_nothing() {
    let scene = scene_of(&cube(), DMat4::IDENTITY);
    let o = DVec3::new(0.1, 0.2, 5.0);
    let rays = [
        Ray::new(o, DVec3::ZERO),
        Ray::new(o, DVec3::new(f64::NAN, 0.0, -1.0)),
        Ray::new(DVec3::splat(f64::NAN), -DVec3::Z),
        Ray::new(DVec3::new(0.0, 0.0, f64::INFINITY), -DVec3::Z),
        Ray::new(DVec3::new(0.0, 0.0, 1e300), -DVec3::Z),
        Ray {
            tmin: f64::NAN,
            ..Ray::new(o, -DVec3::Z)
        },
        Ray {
            tmin: 5.0,
            tmax: 1.0,
            ..Ray::new(o, -DVec3::Z)
        },
    ];
    for r in rays {
        assert!(scene.intersect(&r).is_none(), "{r:?}");
        assert!(!scene.occluded(&r));
        assert!(scene.all_hits(&r).is_empty());
    }
    // Tiny and huge directions are fine: t scales with them.
    for s in [1e-30, 1e30] {
        let h = scene.intersect(&Ray::new(o, -DVec3::Z * s)).unwrap();
        assert!((h.t * s - 4.0).abs() < 1e-5, "{s}: {}", h.t);
    }
}

#[test]
fn refits_follow_the_points_and_reject_a_new_point_count() {
    let m = cube();
    let mut blas = Blas::build(&m.positions, &m.triangles, BuildQuality::High);
    assert_eq!(
        blas.refit(&m.positions[..9]).unwrap_err().got,
        3,
        "a different point count is a new topology"
    );
    let ray = Ray::new(DVec3::new(0.1, 0.2, 5.0), -DVec3::Z);
    let t_of = |b: &Blas| {
        let mut scene = Scene::new(BuildQuality::Fast);
        scene.set_geometry(0, Some(Arc::new(b.clone())));
        scene.set_instance(
            0,
            Some(Instance {
                geometry: 0,
                transform: DMat4::IDENTITY,
                mask: ALL_RAYS,
            }),
        );
        scene.commit();
        scene.intersect(&ray).map(|h| h.t)
    };
    let near = |t: Option<f64>, expect: f64| t.is_some_and(|t| (t - expect).abs() < 1e-6);
    assert!(near(t_of(&blas), 4.0));
    // Twice the size.
    let big: Vec<f32> = m.positions.iter().map(|p| p * 2.0).collect();
    assert_eq!(blas.refit(&big), Ok(Refit::Refitted));
    assert!(near(t_of(&blas), 3.0));
    // All points NaN: nothing to hit, no panic.
    assert_eq!(blas.refit(&[f32::NAN; 24]), Ok(Refit::Refitted));
    assert_eq!(t_of(&blas), None);
    assert_eq!(blas.bounds(), None);
    // Back to valid points.
    assert_eq!(blas.refit(&m.positions), Ok(Refit::Refitted));
    assert!(near(t_of(&blas), 4.0));
    // A BLAS built over NaN points rebuilds itself when they become valid.
    let mut late = Blas::build(&[f32::NAN; 24], &m.triangles, BuildQuality::Fast);
    assert_eq!(late.excluded_count(), 12);
    assert_eq!(late.refit(&m.positions), Ok(Refit::Rebuilt));
    assert_eq!(late.excluded_count(), 0);
    assert!(near(t_of(&late), 4.0));
}

#[test]
fn refitting_a_shared_blas_in_a_scene_moves_every_instance_of_it() {
    let m = cube();
    let mut scene = Scene::new(BuildQuality::Fast);
    scene.set_geometry(
        0,
        Some(Arc::new(Blas::build(
            &m.positions,
            &m.triangles,
            BuildQuality::Fast,
        ))),
    );
    for i in 0..8u32 {
        let t = DMat4::from_translation(DVec3::new(10.0 * i as f64, 0.0, 0.0));
        scene.set_instance(
            i,
            Some(Instance {
                geometry: 0,
                transform: t,
                mask: ALL_RAYS,
            }),
        );
    }
    scene.commit();
    let before = scene.clone();
    let big: Vec<f32> = m.positions.iter().map(|p| p * 2.0).collect();
    assert_eq!(
        scene.geometry_mut(0).unwrap().refit(&big),
        Ok(Refit::Refitted)
    );
    let c = scene.commit();
    assert_eq!(c.instances_updated, 8);
    for i in 0..8 {
        let ray = Ray::new(DVec3::new(10.0 * i as f64, 0.0, 5.0), -DVec3::Z);
        assert!((scene.intersect(&ray).unwrap().t - 3.0).abs() < 1e-6);
        // The clone taken before still traces the old BLAS (copy on write).
        assert!((before.intersect(&ray).unwrap().t - 4.0).abs() < 1e-6);
    }
}
