//! testshade's renderer (`SimpleRenderer` in OSL's `src/testshade/simplerend.cpp`) and
//! its fixed scene: the shading globals of each grid point, the "shader", "object" and
//! "myspace" transforms, the camera, the attributes and userdata it answers.

use std::sync::Mutex;

use glam::{Mat4, Vec3};
use nodal_shadevm::noise::Dual2;
use nodal_shadevm::oso::BaseType;
use nodal_shadevm::texture::TextureSystem;
use nodal_shadevm::vm::{AttrDest, MessageKind, ParamValue, Services, ShaderGlobals, ray};

use super::args::Options;
use super::param::Param;

/// OSL's Imath matrix (row-vector convention, `m[row][col]`) as glam's matrix of the same
/// transform: glam's column i is Imath's row i.
fn imath(rows: [[f32; 4]; 4]) -> Mat4 {
    Mat4::from_cols_array_2d(&rows)
}

/// The "shader" space of `setup_transformations`: Imath `translate((1,0,0))` then
/// `rotate((0,0,π/4))` from identity, i.e. rotate 45° about z, then translate by x.
pub fn shader_to_common() -> Mat4 {
    Mat4::from_translation(Vec3::X) * Mat4::from_rotation_z(std::f32::consts::FRAC_PI_4)
}

/// The "object" space: rotate 90° about z, then translate by y.
pub fn object_to_common() -> Mat4 {
    Mat4::from_translation(Vec3::Y) * Mat4::from_rotation_z(std::f32::consts::FRAC_PI_2)
}

/// "myspace": `Mmyspace.scale((1,2,1))`.
pub fn myspace_to_common() -> Mat4 {
    Mat4::from_scale(Vec3::new(1.0, 2.0, 1.0))
}

/// A message from a shade, kept until the grid is done (testshade's journal).
pub struct Message {
    pub kind: MessageKind,
    pub text: String,
}

/// testshade's `SimpleRenderer` for one grid.
pub struct SimpleRenderer {
    xres: i32,
    yres: i32,
    fov: f32,
    hither: f32,
    yon: f32,
    pixelaspect: f32,
    shutter: [f32; 2],
    screen_window: [f32; 4],
    /// common → camera, screen, NDC, raster (OSL's `get_inverse_matrix`).
    world_to: [(&'static str, Mat4); 4],
    userdata: Vec<Param>,
    textures: TextureSystem,
    pub messages: Mutex<Vec<Message>>,
}

impl SimpleRenderer {
    /// `camera_params(identity, "perspective", 90, 0.1, 1000, xres, yres)`.
    pub fn new(opts: &Options) -> Self {
        let (xres, yres) = (opts.xres, opts.yres);
        let (fov, hither, yon) = (90.0f32, 0.1f32, 1000.0f32);
        let pixelaspect = 1.0f32;
        let frame_aspect = xres as f32 / yres as f32 * pixelaspect;
        let world_to_camera = Mat4::IDENTITY;
        let depthrange = (yon as f64 - hither as f64) as f32;
        let tanhalffov = (0.5f32 * fov * std::f32::consts::PI / 180.0).tan();
        let camera_to_screen = imath([
            [1.0 / tanhalffov, 0.0, 0.0, 0.0],
            [0.0, 1.0 / tanhalffov, 0.0, 0.0],
            [0.0, 0.0, yon / depthrange, 1.0],
            [0.0, 0.0, -yon * hither / depthrange, 0.0],
        ]);
        // SimpleRenderer's screen is always [-1,1]², whatever its screen_window says.
        let (left, width, bottom, height) = (-1.0f32, 2.0f32, -1.0f32, 2.0f32);
        let screen_to_ndc = imath([
            [1.0 / width, 0.0, 0.0, 0.0],
            [0.0, 1.0 / height, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [-left / width, -bottom / height, 0.0, 1.0],
        ]);
        let ndc_to_raster = imath([
            [xres as f32, 0.0, 0.0, 0.0],
            [0.0, yres as f32, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        // Imath A*B (A first) is glam B*A.
        let to_screen = camera_to_screen * world_to_camera;
        let to_ndc = screen_to_ndc * to_screen;
        let to_raster = ndc_to_raster * to_ndc;
        SimpleRenderer {
            xres,
            yres,
            fov,
            hither,
            yon,
            pixelaspect,
            shutter: [0.0, 1.0],
            screen_window: [-frame_aspect, -1.0, frame_aspect, 1.0],
            world_to: [
                ("camera", world_to_camera),
                ("screen", to_screen),
                ("NDC", to_ndc),
                ("raster", to_raster),
            ],
            userdata: opts.userdata.clone(),
            textures: TextureSystem::new(512 << 20),
            messages: Mutex::new(Vec::new()),
        }
    }

    /// `get_userdata`: s, t, red, green, blue as testshade computes them, then `--userdata`
    /// values of exactly the asked type (with zero derivatives).
    fn userdata(&self, sg: &ShaderGlobals, name: &str, dest: AttrDest<'_>) -> bool {
        if let AttrDest::Float {
            base: BaseType::Float,
            value,
            dx,
            dy,
        } = dest
        {
            if value.len() != 1 {
                return self.userdata_list(
                    name,
                    AttrDest::Float {
                        base: BaseType::Float,
                        value,
                        dx,
                        dy,
                    },
                );
            }
            let (u, v, p) = (sg.u, sg.v, sg.p.val);
            let got = match name {
                "s" => Some(u),
                "t" => Some(v),
                "red" if p.x > 0.5 => Some(u),
                "green" if p.x < 0.5 => Some(v),
                "blue" if ((p.y * 12.0) as i32) % 2 == 0 => {
                    Some(Dual2::new(1.0 - u.val, -u.dx, -u.dy))
                }
                _ => None,
            };
            if let Some(d) = got {
                value[0] = d.val;
                if let Some(dx) = dx {
                    dx[0] = d.dx;
                }
                if let Some(dy) = dy {
                    dy[0] = d.dy;
                }
                return true;
            }
            return self.userdata_list(
                name,
                AttrDest::Float {
                    base: BaseType::Float,
                    value,
                    dx,
                    dy,
                },
            );
        }
        self.userdata_list(name, dest)
    }

    fn userdata_list(&self, name: &str, dest: AttrDest<'_>) -> bool {
        let Some(p) = self.userdata.iter().find(|p| {
            p.name == name
                && match (&dest, &p.value) {
                    (AttrDest::Int(d), ParamValue::Int(v)) => d.len() == v.len(),
                    (AttrDest::Float { base, value, .. }, ParamValue::Float(v)) => {
                        *base == p.base && value.len() == v.len()
                    }
                    (AttrDest::Str(_), ParamValue::Str(v)) => v.len() == 1,
                    _ => false,
                }
        }) else {
            return false;
        };
        match (dest, &p.value) {
            (AttrDest::Int(d), ParamValue::Int(v)) => d.copy_from_slice(v),
            (AttrDest::Float { value, dx, dy, .. }, ParamValue::Float(v)) => {
                value.copy_from_slice(v);
                dx.into_iter().for_each(|d| d.fill(0.0));
                dy.into_iter().for_each(|d| d.fill(0.0));
            }
            (AttrDest::Str(d), ParamValue::Str(v)) => {
                d.clear();
                d.push(v[0].as_str().into());
            }
            _ => return false,
        }
        true
    }
}

fn put_floats(dest: AttrDest<'_>, want: usize, vals: &[f32]) -> bool {
    match dest {
        AttrDest::Float {
            base: BaseType::Float,
            value,
            dx,
            dy,
        } if value.len() == want => {
            value.copy_from_slice(vals);
            dx.into_iter().for_each(|d| d.fill(0.0));
            dy.into_iter().for_each(|d| d.fill(0.0));
            true
        }
        _ => false,
    }
}

impl Services for SimpleRenderer {
    /// "myspace", and (as the inverses of what `get_inverse_matrix` answers) "camera",
    /// "screen", "NDC" and "raster".
    fn get_matrix(&self, _sg: &ShaderGlobals, space: &str) -> Option<Mat4> {
        if space == "myspace" {
            return Some(myspace_to_common());
        }
        self.world_to
            .iter()
            .find(|(n, _)| *n == space)
            .map(|(_, m)| m.inverse())
    }

    fn get_attribute(
        &self,
        sg: &ShaderGlobals,
        object: Option<&str>,
        name: &str,
        index: Option<usize>,
        dest: AttrDest<'_>,
    ) -> bool {
        // The camera getters do not look at the object name.
        match name {
            "camera:resolution" => {
                return match dest {
                    AttrDest::Int(d) if d.len() == 2 => {
                        d.copy_from_slice(&[self.xres, self.yres]);
                        true
                    }
                    _ => false,
                };
            }
            "camera:projection" => {
                return match dest {
                    AttrDest::Str(d) => {
                        d.clear();
                        d.push("perspective".into());
                        true
                    }
                    _ => false,
                };
            }
            "camera:fov" => return put_floats(dest, 1, &[self.fov]),
            "camera:pixelaspect" => return put_floats(dest, 1, &[self.pixelaspect]),
            "camera:clip" => return put_floats(dest, 2, &[self.hither, self.yon]),
            "camera:clip_near" => return put_floats(dest, 1, &[self.hither]),
            "camera:clip_far" => return put_floats(dest, 1, &[self.yon]),
            "camera:shutter" => return put_floats(dest, 2, &self.shutter),
            "camera:shutter_open" => return put_floats(dest, 1, &self.shutter[..1]),
            "camera:shutter_close" => return put_floats(dest, 1, &self.shutter[1..]),
            "camera:screen_window" => return put_floats(dest, 4, &self.screen_window),
            _ => {}
        }
        if object == Some("options") && name == "blahblah" {
            // testshade's literal, not π.
            #[allow(clippy::approx_constant)]
            return put_floats(dest, 1, &[3.14159]);
        }
        if object.is_none() && name == "shading:index" {
            return match dest {
                AttrDest::Int(d) if d.len() == 1 => {
                    d[0] = sg.object as i32;
                    true
                }
                _ => false,
            };
        }
        if object.is_none() && index.is_none() {
            return self.userdata(sg, name, dest);
        }
        false
    }

    fn textures(&self) -> Option<&TextureSystem> {
        Some(&self.textures)
    }

    fn message(&self, kind: MessageKind, text: &str) {
        self.messages
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(Message {
                kind,
                text: text.to_string(),
            });
    }
}

/// testshade's `setup_shaderglobals` for grid point (x, y).
pub fn shader_globals(o: &Options, x: i32, y: i32) -> ShaderGlobals {
    let (xres, yres) = (o.xres, o.yres);
    let (u, v, mut dudx, mut dvdy);
    let (mut dudy, mut dvdx) = (0.0f32, 0.0f32);
    if o.center {
        u = o.uscale * (x as f32 + 0.5) / xres as f32 + o.uoffset;
        v = o.vscale * (y as f32 + 0.5) / yres as f32 + o.voffset;
        dudx = o.uscale / xres as f32;
        dvdy = o.vscale / yres as f32;
    } else {
        u = o.uscale
            * if xres == 1 {
                0.5
            } else {
                x as f32 / (xres - 1) as f32
            }
            + o.uoffset;
        v = o.vscale
            * if yres == 1 {
                0.5
            } else {
                y as f32 / (yres - 1) as f32
            }
            + o.voffset;
        dudx = o.uscale / (xres - 1).max(1) as f32;
        dvdy = o.vscale / (yres - 1).max(1) as f32;
    }
    if o.vary_udxdy {
        dudx = 1.0 - u;
        dudy = u;
    }
    if o.vary_vdxdy {
        dvdx = 1.0 - v;
        dvdy = v;
    }
    let (dpdx, dpdy) = if o.vary_pdxdy {
        (
            Vec3::new(1.0 - u, 1.0 - v, u * 0.5),
            Vec3::new(1.0 - v, 1.0 - u, v * 0.5),
        )
    } else {
        // testshade writes these from the scales, not from dudx/dvdy: with --center they
        // stay 1/(res-1) while Dx(u) is 1/res.
        (
            Vec3::new(o.uscale / (xres - 1).max(1) as f32, 0.0, 0.0),
            Vec3::new(0.0, o.vscale / (yres - 1).max(1) as f32, 0.0),
        )
    };
    ShaderGlobals {
        p: Dual2::new(Vec3::new(u, v, 1.0), dpdx, dpdy),
        i: Dual2::<Vec3>::constant(Vec3::ZERO),
        n: Vec3::Z,
        ng: Vec3::Z,
        u: Dual2::new(u, dudx, dudy),
        v: Dual2::new(v, dvdx, dvdy),
        dpdu: Vec3::X,
        dpdv: Vec3::Y,
        ps: Dual2::<Vec3>::constant(Vec3::ZERO),
        time: 0.0,
        dtime: 0.0,
        dpdtime: Vec3::ZERO,
        surfacearea: 1.0,
        raytype: ray::bits(&o.raytype),
        backfacing: false,
        flip_handedness: false,
        object2common: object_to_common(),
        shader2common: shader_to_common(),
        // The shade index, which "shading:index" answers.
        object: (y * xres + x) as u64,
    }
}
