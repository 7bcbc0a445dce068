//! Poses and their evaluation into deformed vertex positions.
//!
//! Contract: a [`Pose`] holds one value per rig control; [`Pose::set`] checks names and
//! ranges. Evaluation follows Edge & Maddock 2.1.3: every function's displacement is taken
//! from the rest pose, each contraction clamped to its muscle's limit, and the displacements
//! summed (so the result does not depend on the order of the muscles); beyond the paper, each
//! muscle's pull into the head is taken off where the skin lies over bone ([`crate::bone`])
//! and the skin it squeezes bunches outward ([`crate::bulge`]), both per muscle at unit
//! contraction. Two paths give the same positions: [`evaluate_direct`] runs every muscle formula on every vertex (the
//! reference), [`PoseField`] precomputes each muscle's displacement field once per face,
//! exploiting that it is linear in the contraction, and evaluates a pose as a sparse sum;
//! the jaw, eyelids and eyeballs are rotations and stay exact per pose. Both read each
//! control's value rounded to a multiple of [`CONTROL_STEP`] (2^-16): values that differ by
//! less than the step and round alike give the same positions, bit for bit. It knows no
//! phonemes, timelines or renderer: it takes a face, a rig and values, and gives positions.

use crate::bone::Slide;
use crate::bulge::Bulge;
use crate::eye::{elevation_rotation, gaze_rotation, Eyelid};
use crate::face::{Face, Part};
use crate::muscle::LipMargin;
use crate::rig::{BoundLinear, BoundRing, ControlKind, Rig};
use glam::{Quat, Vec3};

/// One value per control of a rig, in [`Rig::controls`] order.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    /// The controls' values.
    pub values: Vec<f32>,
}

/// A control value that could not be set.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum PoseError {
    /// The rig has no control of this name.
    #[error("unknown control '{name}'{hint}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// Close names, or where to find the list.
        hint: String,
    },
    /// The value is outside the control's range (or not finite).
    #[error("{name} = {value}: out of range, allowed {min} to {max}")]
    OutOfRange {
        /// The control.
        name: String,
        /// The value refused.
        value: f32,
        /// The control's smallest value.
        min: f32,
        /// The control's largest value.
        max: f32,
    },
}

impl Pose {
    /// Every control at 0: the rest face.
    pub fn neutral(rig: &Rig) -> Pose {
        Pose {
            values: vec![0.0; rig.controls.len()],
        }
    }

    /// The value of the control named `name`.
    pub fn get(&self, rig: &Rig, name: &str) -> Option<f32> {
        rig.control(name).map(|i| self.values[i])
    }

    /// Set a control by name, refusing unknown names and values outside its range.
    pub fn set(&mut self, rig: &Rig, name: &str, value: f32) -> Result<(), PoseError> {
        let Some(i) = rig.control(name) else {
            let close: Vec<&str> = rig
                .controls
                .iter()
                .map(|c| c.name.as_str())
                .filter(|c| c.contains(name) || name.contains(*c) || shares_stem(c, name))
                .take(4)
                .collect();
            let hint = if close.is_empty() {
                " (see `oris muscles` for the list)".to_string()
            } else {
                format!(" (did you mean {}?)", close.join(", "))
            };
            return Err(PoseError::Unknown {
                name: name.to_string(),
                hint,
            });
        };
        let c = &rig.controls[i];
        if !value.is_finite() || value < c.min || value > c.max {
            return Err(PoseError::OutOfRange {
                name: name.to_string(),
                value,
                min: c.min,
                max: c.max,
            });
        }
        self.values[i] = value;
        Ok(())
    }

    /// The value each function receives: rounded to a multiple of [`CONTROL_STEP`], then
    /// clamped to the control's clamp (2.1.3).
    pub fn effective(&self, rig: &Rig, i: usize) -> f32 {
        let c = &rig.controls[i];
        to_step(self.values[i]).clamp(c.min, c.clamp)
    }
}

/// The evaluation reads control values to this step (2^-16). A control's largest
/// displacement is about 4.1 cm per unit (the jaw's chin), so rounding moves a vertex by at
/// most 3.2e-5 cm, 1/800 pixel at the default 1280 x 720 framing (about 38 pixels a cm).
/// Without it, curves that are meant to hold still (an expression's constant, a
/// coarticulation tail) drift by a few ulps or 1e-5 a frame, and every vertex of their
/// fields moves by a ten-thousandth of a pixel: the renderer's frame-to-frame coherence must
/// redraw each such change exactly, and on the say benchmark they were 11% of the redrawn
/// area (docs/performance.md, "Issue 10: seventh round").
pub const CONTROL_STEP: f32 = 1.0 / 65536.0;

/// `v` to the nearest multiple of [`CONTROL_STEP`] (exact in `f32`: both scalings are by a
/// power of two, and every value below 2^8 in magnitude has a step no coarser than 2^-16).
fn to_step(v: f32) -> f32 {
    (v / CONTROL_STEP).round() * CONTROL_STEP
}

fn shares_stem(a: &str, b: &str) -> bool {
    let stem = |s: &str| s.split('_').next().unwrap_or("").to_string();
    stem(a).len() >= 4 && stem(a) == stem(b)
}

/// What each control contributes at a pose, in evaluation terms.
struct Drive {
    linear: Vec<f32>,
    sphincter: f32,
    rings: Vec<f32>,
    margins: Vec<f32>,
    jaw_angle: f32,
    lids: Vec<f32>,
    tongue: Vec<f32>,
    gaze: Quat,
}

fn drive(rig: &Rig, pose: &Pose) -> Drive {
    let mut d = Drive {
        linear: vec![0.0; rig.linear.len()],
        sphincter: 0.0,
        rings: vec![0.0; rig.rings.len()],
        margins: vec![0.0; rig.lip_margins.len()],
        jaw_angle: 0.0,
        lids: vec![0.0; rig.eyelids.len()],
        tongue: vec![0.0; rig.tongue.len()],
        gaze: Quat::IDENTITY,
    };
    let (mut yaw, mut pitch) = (0.0, 0.0);
    for (i, c) in rig.controls.iter().enumerate() {
        let v = pose.effective(rig, i);
        match c.kind {
            ControlKind::Linear(k) => d.linear[k] = v,
            ControlKind::Sphincter => d.sphincter = v,
            ControlKind::Ring(k) => d.rings[k] = v,
            ControlKind::LipMargin(k) => d.margins[k] = v,
            ControlKind::Jaw => d.jaw_angle = v * rig.jaw.max_angle,
            ControlKind::Eyelid(k) => d.lids[k] = v,
            ControlKind::Tongue(k) => d.tongue[k] = v,
            ControlKind::GazeYaw => yaw = v * rig.max_yaw,
            ControlKind::GazePitch => pitch = v * rig.max_pitch,
        }
    }
    d.gaze = gaze_rotation(yaw, pitch);
    d
}

fn lid_displacement(lid: &Eyelid, a: f32, w: f32, closure: f32, rel: Vec3) -> Vec3 {
    let delta = lid.elevation_change(a, w, closure);
    if delta == 0.0 {
        return Vec3::ZERO;
    }
    elevation_rotation(delta) * rel - rel
}

/// The reference path: every formula on every vertex, each pose.
pub fn evaluate_direct(face: &Face, rig: &Rig, pose: &Pose) -> Vec<Vec3> {
    let rest = &face.mesh.positions;
    let d = drive(rig, pose);
    let slide = Slide::of(face, &rig.bones);
    let bulge = Bulge::of(face);
    let mut disp = vec![Vec3::ZERO; rest.len()];
    // each muscle's formula at unit contraction, with the bunching it causes, times its
    // contraction (the bunching is taken per muscle: see `crate::bulge`)
    for (m, &k) in rig.linear.iter().zip(&d.linear) {
        if k > 0.0 {
            let unit = linear_unit(face, rig, &slide, &bulge, m);
            for (acc, u) in disp.iter_mut().zip(&unit) {
                *acc += *u * k;
            }
        }
    }
    if d.sphincter > 0.0 {
        let unit = sphincter_unit(face, rig, &slide);
        for (acc, u) in disp.iter_mut().zip(&unit) {
            *acc += *u * d.sphincter;
        }
    }
    if d.rings.iter().any(|&k| k > 0.0) {
        let normals = face.mesh.vertex_normals(rest);
        for (m, &k) in rig.rings.iter().zip(&d.rings) {
            if k > 0.0 {
                let unit = ring_unit(face, rig, &slide, &bulge, &normals, m);
                for (acc, u) in disp.iter_mut().zip(&unit) {
                    *acc += *u * k;
                }
            }
        }
    }
    for (m, &k) in rig.lip_margins.iter().zip(&d.margins) {
        if k > 0.0 {
            let unit = margin_unit(face, &slide, m);
            for (acc, u) in disp.iter_mut().zip(&unit) {
                *acc += *u * k;
            }
        }
    }
    for (i, p) in rest.iter().enumerate() {
        if face.parts[i] == Part::Tongue {
            for (t, &v) in rig.tongue.iter().zip(&d.tongue) {
                disp[i] += t.displacement(&face.tongue, *p, v);
            }
        }
    }
    if d.jaw_angle != 0.0 {
        let w = rig.jaw.weights(face);
        for (i, p) in rest.iter().enumerate() {
            // skin sums the jaw's displacement from rest (2.1.3); what the jaw carries
            // (the tongue, with its own controls) turns from where those put it
            let from = if face.parts[i] == Part::Tongue {
                *p + disp[i]
            } else {
                *p
            };
            disp[i] += rig.jaw.displacement(from, w[i], d.jaw_angle);
        }
    }
    for (lid, &a) in rig.eyelids.iter().zip(&d.lids) {
        if a == 0.0 {
            continue;
        }
        let c = face.eyes[lid.eye].centre;
        for (v, w, closure) in lid.weights(face) {
            disp[v as usize] += lid_displacement(lid, a, w, closure, rest[v as usize] - c);
        }
    }
    if d.gaze != Quat::IDENTITY {
        for eye in &face.eyes {
            for v in eye.eyeball_start..eye.eyeball_end {
                let rel = rest[v as usize] - eye.centre;
                disp[v as usize] += d.gaze * rel - rel;
            }
        }
    }
    rest.iter().zip(&disp).map(|(p, d)| *p + *d).collect()
}

/// A muscle's displacement field at unit contraction, sparse.
#[derive(Clone, Debug, Default)]
pub struct Field {
    /// The vertices that move, increasing.
    pub vertices: Vec<u32>,
    /// Each one's displacement at unit contraction.
    pub displacements: Vec<Vec3>,
}

impl Field {
    /// The sparse form of a dense field.
    fn from_dense(dense: &[Vec3]) -> Field {
        let mut field = Field::default();
        for (i, d) in dense.iter().enumerate() {
            if *d != Vec3::ZERO {
                field.vertices.push(i as u32);
                field.displacements.push(*d);
            }
        }
        field
    }

    /// How many vertices move.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Whether no vertex moves.
    pub fn is_empty(&self) -> bool {
        self.vertices.is_empty()
    }
}

/// A linear muscle's displacement of every vertex at unit contraction: its formula on the
/// skin of its lip side, slid over the bones, with the bunching it causes.
fn linear_unit(face: &Face, rig: &Rig, slide: &Slide, bulge: &Bulge, m: &BoundLinear) -> Vec<Vec3> {
    let thickness = rig.skin_thickness * m.bunching * face.scale;
    unit_field(face, Some((bulge, thickness)), |i, p| {
        if m.lips.admits(face.lip_side[i]) {
            slide.apply(i, m.muscle.displacement(p, 1.0))
        } else {
            Vec3::ZERO
        }
    })
}

/// The sphincter's displacement of every vertex at unit contraction (it does not bunch the
/// skin: its protrusion already gives the lips their volume).
fn sphincter_unit(face: &Face, rig: &Rig, slide: &Slide) -> Vec<Vec3> {
    unit_field(face, None, |i, p| {
        slide.apply(i, rig.sphincter.displacement(p, 1.0))
    })
}

/// A ring muscle's displacement of every vertex at unit contraction: its formula on the
/// skin (tangent to the rest surface, `normals`), slid over the bones, with the bunching
/// it causes.
fn ring_unit(
    face: &Face,
    rig: &Rig,
    slide: &Slide,
    bulge: &Bulge,
    normals: &[Vec3],
    m: &BoundRing,
) -> Vec<Vec3> {
    let thickness = rig.skin_thickness * m.bunching * face.scale;
    unit_field(face, Some((bulge, thickness)), |i, p| {
        slide.apply(i, m.muscle.displacement(p, normals[i], 1.0))
    })
}

/// A lip margin's displacement of every vertex at unit contraction: its formula on the skin
/// of its lip, slid over the bones; it does not bunch the skin (the red it squeezes turns in
/// instead).
fn margin_unit(face: &Face, slide: &Slide, m: &LipMargin) -> Vec<Vec3> {
    unit_field(face, None, |i, p| {
        slide.apply(i, m.displacement(p, face.lip_side[i], 1.0))
    })
}

/// A skin function's displacement of every vertex at unit contraction: `f` on the skin,
/// the bunching it causes (of the tissue thickness given, face units), then the vertices
/// that follow skin vertices.
fn unit_field(
    face: &Face,
    bulge: Option<(&Bulge, f32)>,
    f: impl Fn(usize, Vec3) -> Vec3,
) -> Vec<Vec3> {
    let mut dense: Vec<Vec3> = vec![Vec3::ZERO; face.mesh.positions.len()];
    for (i, p) in face.mesh.positions.iter().enumerate() {
        if face.parts[i] == Part::Skin {
            dense[i] = f(i, *p);
        }
    }
    if let Some((b, thickness)) = bulge {
        b.add(&mut dense, &face.mesh.positions, thickness);
    }
    for fl in &face.followers {
        let parent = dense[fl.parent as usize];
        dense[fl.vertex as usize] += parent * fl.factor;
    }
    dense
}

/// A rotation applied to a sparse set of vertices: (vertex, weight, closure, rest offset from the centre).
#[derive(Clone, Debug, Default)]
struct Turning {
    vertices: Vec<u32>,
    weights: Vec<f32>,
    closures: Vec<f32>,
    offsets: Vec<Vec3>,
}

/// Precomputed fields of one rig on one face: the fast path.
#[derive(Clone, Debug)]
pub struct PoseField {
    rest: Vec<Vec3>,
    /// One field per linear muscle, as in [`Rig::linear`].
    pub linear: Vec<Field>,
    /// The sphincter's field.
    pub sphincter: Field,
    /// One field per ring muscle, as in [`Rig::rings`].
    pub rings: Vec<Field>,
    /// One field per lip margin, as in [`Rig::lip_margins`].
    pub margins: Vec<Field>,
    /// One field per tongue control, as in [`Rig::tongue`].
    pub tongue: Vec<Field>,
    jaw: Turning,
    /// Vertices the jaw carries after their own controls moved them (the tongue).
    carried: Turning,
    lids: Vec<Turning>,
    eyeballs: Vec<(u32, u32, Vec3)>,
}

impl PoseField {
    /// Precompute every field of `rig` on `face`.
    pub fn new(face: &Face, rig: &Rig) -> PoseField {
        let slide = Slide::of(face, &rig.bones);
        let bulge = Bulge::of(face);
        let linear = rig
            .linear
            .iter()
            .map(|m| Field::from_dense(&linear_unit(face, rig, &slide, &bulge, m)))
            .collect();
        let sphincter = Field::from_dense(&sphincter_unit(face, rig, &slide));
        let normals = face.mesh.vertex_normals(&face.mesh.positions);
        let rings = rig
            .rings
            .iter()
            .map(|m| Field::from_dense(&ring_unit(face, rig, &slide, &bulge, &normals, m)))
            .collect();
        let margins = rig
            .lip_margins
            .iter()
            .map(|m| Field::from_dense(&margin_unit(face, &slide, m)))
            .collect();
        let tongue = rig
            .tongue
            .iter()
            .map(|t| {
                let mut f = Field::default();
                for (i, p) in face.mesh.positions.iter().enumerate() {
                    if face.parts[i] == Part::Tongue {
                        let d = t.displacement(&face.tongue, *p, 1.0);
                        if d != Vec3::ZERO {
                            f.vertices.push(i as u32);
                            f.displacements.push(d);
                        }
                    }
                }
                f
            })
            .collect();
        let (mut jaw, mut carried) = (Turning::default(), Turning::default());
        for (i, w) in rig.jaw.weights(face).into_iter().enumerate() {
            if w != 0.0 {
                let t = if face.parts[i] == Part::Tongue {
                    &mut carried
                } else {
                    &mut jaw
                };
                t.vertices.push(i as u32);
                t.weights.push(w);
                t.offsets.push(face.mesh.positions[i] - rig.jaw.pivot);
            }
        }
        let lids = rig
            .eyelids
            .iter()
            .map(|lid| {
                let c = face.eyes[lid.eye].centre;
                let mut t = Turning::default();
                for (v, w, closure) in lid.weights(face) {
                    t.vertices.push(v);
                    t.weights.push(w);
                    t.closures.push(closure);
                    t.offsets.push(face.mesh.positions[v as usize] - c);
                }
                t
            })
            .collect();
        let eyeballs = face
            .eyes
            .iter()
            .map(|e| (e.eyeball_start, e.eyeball_end, e.centre))
            .collect();
        PoseField {
            rest: face.mesh.positions.clone(),
            linear,
            sphincter,
            rings,
            margins,
            tongue,
            jaw,
            carried,
            lids,
            eyeballs,
        }
    }

    /// The face's vertex count.
    pub fn vertex_count(&self) -> usize {
        self.rest.len()
    }

    /// Evaluate a pose into `out` (resized to the vertex count).
    pub fn evaluate_into(&self, rig: &Rig, pose: &Pose, out: &mut Vec<Vec3>) {
        let d = drive(rig, pose);
        out.clear();
        out.extend_from_slice(&self.rest);
        let muscles = self
            .linear
            .iter()
            .zip(&d.linear)
            .chain(std::iter::once((&self.sphincter, &d.sphincter)))
            .chain(self.rings.iter().zip(&d.rings))
            .chain(self.margins.iter().zip(&d.margins));
        for (field, &k) in muscles.chain(self.tongue.iter().zip(&d.tongue)) {
            if k == 0.0 {
                continue;
            }
            for (&v, &disp) in field.vertices.iter().zip(&field.displacements) {
                out[v as usize] += disp * k;
            }
        }
        if d.jaw_angle != 0.0 {
            let axis = rig.jaw.axis;
            let rodrigues = |rel: Vec3, w: f32| {
                let (s, c) = (w * d.jaw_angle).sin_cos();
                rel * c + axis.cross(rel) * s + axis * (axis.dot(rel) * (1.0 - c)) - rel
            };
            let t = &self.jaw;
            for ((&v, &w), &rel) in t.vertices.iter().zip(&t.weights).zip(&t.offsets) {
                out[v as usize] += rodrigues(rel, w);
            }
            for (&v, &w) in self.carried.vertices.iter().zip(&self.carried.weights) {
                let rel = out[v as usize] - rig.jaw.pivot;
                out[v as usize] += rodrigues(rel, w);
            }
        }
        for ((lid, t), &a) in rig.eyelids.iter().zip(&self.lids).zip(&d.lids) {
            if a == 0.0 {
                continue;
            }
            for i in 0..t.vertices.len() {
                out[t.vertices[i] as usize] +=
                    lid_displacement(lid, a, t.weights[i], t.closures[i], t.offsets[i]);
            }
        }
        if d.gaze != Quat::IDENTITY {
            for &(start, end, c) in &self.eyeballs {
                for v in start..end {
                    let rel = self.rest[v as usize] - c;
                    out[v as usize] += d.gaze * rel - rel;
                }
            }
        }
    }

    /// Evaluate a pose into new positions.
    pub fn evaluate(&self, rig: &Rig, pose: &Pose) -> Vec<Vec3> {
        let mut out = Vec::with_capacity(self.rest.len());
        self.evaluate_into(rig, pose, &mut out);
        out
    }
}
