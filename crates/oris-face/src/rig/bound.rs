//! The rig bound to one face: its controls and the muscle functions they drive.
//!
//! Contract: takes a [`RigSpec`] and a prepared [`Face`] and gives a [`Rig`]: every control
//! (name, range, clamp) and its function (linear muscle, sphincter, jaw, eyelid, tongue
//! movement, gaze) with landmarks resolved to positions and reference lengths scaled to the
//! face, or a [`RigError`] naming the file, the entry and the reason. Each kind of control
//! has its binder, which checks its parameters first; the controls keep the file's order.
//! It must not know how a pose is evaluated, phonemes or files on disk.

use super::ring::BoundRing;
use super::spec::{is_left, mirror_name};
use super::{
    BoneSpec, EyelidSpec, GazeSpec, JawSpec, LinearSpec, PointSpec, RigError, RigSpec,
    SphincterSpec, TongueSpec, DEFAULT_RIG,
};
use crate::bone::Bone;
use crate::eye::{Eyelid, Lid};
use crate::face::Face;
use crate::jaw::Jaw;
use crate::muscle::{LinearMuscle, LipMargin, LipSide, Sphincter};
use crate::tongue::TongueControl;
use glam::Vec3;

/// What kind of function a control drives, with its index in the rig's lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ControlKind {
    /// A linear muscle: its index in [`Rig::linear`].
    Linear(usize),
    /// The sphincter, [`Rig::sphincter`].
    Sphincter,
    /// A ring muscle: its index in [`Rig::rings`].
    Ring(usize),
    /// A lip margin: its index in [`Rig::lip_margins`].
    LipMargin(usize),
    /// The jaw's rotation, [`Rig::jaw`].
    Jaw,
    /// An eyelid: its index in [`Rig::eyelids`].
    Eyelid(usize),
    /// A tongue movement: its index in [`Rig::tongue`].
    Tongue(usize),
    /// Both eyeballs turning toward the subject's left (+) or right (-).
    GazeYaw,
    /// Both eyeballs turning up (+) or down (-).
    GazePitch,
}

/// One named value of a pose: its admissible range, its clamp and what it does.
#[derive(Clone, Debug, PartialEq)]
pub struct Control {
    /// The control's name, unique in the rig.
    pub name: String,
    /// The function it drives.
    pub kind: ControlKind,
    /// Smallest admissible value.
    pub min: f32,
    /// Largest admissible value.
    pub max: f32,
    /// Contractions beyond this are clamped (2.1.3); equal to `max` when none is set.
    pub clamp: f32,
    /// What it does, in words.
    pub does: String,
}

/// A linear muscle placed on a face.
#[derive(Clone, Debug, PartialEq)]
pub struct BoundLinear {
    /// The muscle function, in face units.
    pub muscle: LinearMuscle,
    /// Which side of the lip line it moves.
    pub lips: LipSide,
    /// Beyond the paper's 25 muscles.
    pub beyond_paper: bool,
    /// How much the skin it squeezes bunches, a factor on [`Rig::skin_thickness`].
    pub bunching: f32,
}

/// A rig resolved against one face.
#[derive(Clone, Debug)]
pub struct Rig {
    /// Every control in file order: the linear muscles (each mirror after its left side),
    /// the ring muscles, the sphincter, the jaw, the eyelids, the tongue, `gaze_yaw` and
    /// `gaze_pitch`, then the lip margins (added last, so earlier controls keep their places).
    pub controls: Vec<Control>,
    /// The linear muscles.
    pub linear: Vec<BoundLinear>,
    /// The orbicularis oris.
    pub sphincter: Sphincter,
    /// The ring muscles (beyond the paper: the orbital orbicularis oculi).
    pub rings: Vec<BoundRing>,
    /// The lip margins (beyond the paper: the pars marginalis of the orbicularis oris).
    pub lip_margins: Vec<LipMargin>,
    /// The jaw.
    pub jaw: Jaw,
    /// The eyelids.
    pub eyelids: Vec<Eyelid>,
    /// The tongue movements.
    pub tongue: Vec<TongueControl>,
    /// Gaze yaw at `gaze_yaw` = 1, radians.
    pub max_yaw: f32,
    /// Gaze pitch at `gaze_pitch` = 1, radians.
    pub max_pitch: f32,
    /// The bones the skin slides over (not controls: they do not move).
    pub bones: Vec<Bone>,
    /// The soft tissue's thickness, reference cm (0: skin a muscle squeezes stays flat; see
    /// [`crate::bulge`]).
    pub skin_thickness: f32,
    /// Where squeezed skin folds into fine wrinkles (drawn, not moved; see [`crate::folds`]).
    pub folds: Vec<crate::folds::Fold>,
}

impl Rig {
    /// The embedded default rig on a face.
    pub fn default_for(face: &Face) -> Rig {
        RigSpec::parse(DEFAULT_RIG, "<embedded default rig>")
            .and_then(|s| s.bind(face, "<embedded default rig>"))
            .expect("embedded rig binds to the canonical face")
    }

    /// The index of the control named `name` in [`Rig::controls`].
    pub fn control(&self, name: &str) -> Option<usize> {
        self.controls.iter().position(|c| c.name == name)
    }

    /// Number of the paper's muscles (linear and sphincter): 25 in the default rig.
    pub fn muscle_count(&self) -> usize {
        self.linear.iter().filter(|m| !m.beyond_paper).count() + 1
    }
}

impl RigSpec {
    /// Resolve landmarks and check every parameter.
    pub fn bind(&self, face: &Face, source_name: &str) -> Result<Rig, RigError> {
        let mut b = Binder {
            face,
            source_name,
            controls: Vec::new(),
        };
        let linear = b.linear(&self.linear)?;
        // the rings before the sphincter: the orbicularis oculi keeps its place among the
        // controls (it was the last pair of linear muscles), so curve columns stay put
        let rings = b.rings(&self.ring)?;
        let sphincter = b.sphincter(&self.sphincter)?;
        let jaw = b.jaw(&self.jaw)?;
        let eyelids = b.eyelids(&self.eyelid)?;
        let tongue = b.tongue(&self.tongue)?;
        let (max_yaw, max_pitch) = b.gaze(&self.gaze)?;
        // the lip margins after every other control: curve columns and exports made before
        // they existed keep their positions
        let lip_margins = b.lip_margins(&self.lip_margin)?;
        let bones = self
            .bone
            .iter()
            .map(|s| b.bone(s))
            .collect::<Result<_, _>>()?;
        let t = self.skin.thickness;
        if !(t.is_finite() && t >= 0.0) {
            return Err(b.invalid(
                "skin",
                format!("thickness must be 0 or a positive number, found {t}"),
            ));
        }
        Ok(Rig {
            controls: b.controls,
            linear,
            sphincter,
            rings,
            lip_margins,
            jaw,
            eyelids,
            tongue,
            max_yaw,
            max_pitch,
            bones,
            skin_thickness: t,
            folds: crate::folds::bind(&self.fold, face, source_name)?,
        })
    }
}

impl PointSpec {
    /// The point's position on `face`: its landmarks' mean plus the offset scaled to the face.
    pub(crate) fn resolve(&self, face: &Face) -> Result<Vec3, String> {
        let get = |n: &str| {
            face.landmark_position(n)
                .ok_or_else(|| format!("unknown landmark '{n}'"))
        };
        match self {
            PointSpec::Landmark(n) => get(n),
            PointSpec::Full {
                at,
                between,
                offset,
            } => {
                let mut names: Vec<&str> = between.iter().map(|s| s.as_str()).collect();
                if let Some(a) = at {
                    names.push(a);
                }
                if names.is_empty() {
                    return Err("a point needs `at` or `between`".into());
                }
                let mut sum = Vec3::ZERO;
                for n in &names {
                    sum += get(n)?;
                }
                Ok(sum / names.len() as f32 + Vec3::from(*offset) * face.scale)
            }
        }
    }
}

/// Binds one rig file to one face: the face, the file's name for errors, and the controls
/// bound so far.
pub(super) struct Binder<'a> {
    pub(super) face: &'a Face,
    pub(super) source_name: &'a str,
    pub(super) controls: Vec<Control>,
}

/// A linear muscle's side: its name, attachment and insertion.
type LinearSide = (String, PointSpec, PointSpec);

impl Binder<'_> {
    /// The error for entry `what` of this file.
    pub(super) fn invalid(&self, what: &str, reason: String) -> RigError {
        RigError::Invalid {
            source_name: self.source_name.to_string(),
            what: what.to_string(),
            reason,
        }
    }

    /// Checks that `field` of entry `what` is a positive finite number.
    pub(super) fn positive(&self, what: &str, field: &str, v: f32) -> Result<(), RigError> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(self.invalid(
                what,
                format!("{field} must be a positive number, found {v}"),
            ))
        }
    }

    /// Resolves point `which` (attachment, centre, pivot...) of entry `what` on the face.
    pub(super) fn point(&self, what: &str, which: &str, p: &PointSpec) -> Result<Vec3, RigError> {
        p.resolve(self.face)
            .map_err(|r| self.invalid(what, format!("{which}: {r}")))
    }

    /// Refuses a symmetric entry whose name is not its left side's.
    pub(super) fn written_for_the_left(&self, name: &str) -> Result<(), RigError> {
        if is_left(name) {
            Ok(())
        } else {
            Err(self.invalid(
                name,
                "a symmetric muscle is written for the left side: its name must end in _left"
                    .into(),
            ))
        }
    }

    /// Adds a control, refusing a name already taken.
    pub(super) fn push(&mut self, c: Control) -> Result<(), RigError> {
        if self.controls.iter().any(|o| o.name == c.name) {
            return Err(self.invalid(&c.name, "defined twice".into()));
        }
        self.controls.push(c);
        Ok(())
    }

    /// Binds the linear muscles, each symmetric one followed by its right-side mirror.
    fn linear(&mut self, specs: &[LinearSpec]) -> Result<Vec<BoundLinear>, RigError> {
        let mut linear = Vec::new();
        for spec in specs {
            for (name, att, ins) in self.linear_sides(spec)? {
                self.check_linear(&name, spec)?;
                linear.push(self.place_linear(&name, spec, &att, &ins)?);
                self.push(Control {
                    name,
                    kind: ControlKind::Linear(linear.len() - 1),
                    min: 0.0,
                    max: 1.0,
                    clamp: spec.clamp,
                    does: spec.does.clone(),
                })?;
            }
        }
        Ok(linear)
    }

    /// The sides a linear entry makes: itself and, when symmetric, its mirror.
    fn linear_sides(&self, spec: &LinearSpec) -> Result<Vec<LinearSide>, RigError> {
        let mut sides = vec![(
            spec.name.clone(),
            spec.attachment.clone(),
            spec.insertion.clone(),
        )];
        if spec.symmetric {
            self.written_for_the_left(&spec.name)?;
            sides.push((
                mirror_name(&spec.name),
                spec.attachment.mirrored(),
                spec.insertion.mirrored(),
            ));
        }
        Ok(sides)
    }

    /// Checks a linear muscle's zone, fall-off, displacement and clamp (for side `name`).
    fn check_linear(&self, name: &str, spec: &LinearSpec) -> Result<(), RigError> {
        self.positive(name, "zone_deg", spec.zone_deg)?;
        self.positive(name, "max_displacement", spec.max_displacement)?;
        self.positive(name, "clamp", spec.clamp)?;
        if spec.zone_deg >= 180.0 {
            return Err(self.invalid(name, "zone_deg must be below 180".into()));
        }
        if !(spec.falloff_start > 0.0 && spec.falloff_end > spec.falloff_start) {
            return Err(self.invalid(
                name,
                format!(
                    "need 0 < falloff_start < falloff_end, found {} and {}",
                    spec.falloff_start, spec.falloff_end
                ),
            ));
        }
        if !(spec.bunching.is_finite() && spec.bunching >= 0.0) {
            return Err(self.invalid(
                name,
                format!(
                    "bunching must be 0 or a positive number, found {}",
                    spec.bunching
                ),
            ));
        }
        if spec.clamp > 1.0 {
            return Err(self.invalid(
                name,
                format!(
                    "clamp must be at most 1 (the full contraction), found {}",
                    spec.clamp
                ),
            ));
        }
        Ok(())
    }

    /// Places a linear muscle from its attachment to its insertion, fall-off radii in
    /// multiples of its length and its displacement scaled to the face.
    fn place_linear(
        &self,
        name: &str,
        spec: &LinearSpec,
        att: &PointSpec,
        ins: &PointSpec,
    ) -> Result<BoundLinear, RigError> {
        let face = self.face;
        let attachment = self.point(name, "attachment", att)?;
        let insertion = self.point(name, "insertion", ins)?;
        let len = (insertion - attachment).length();
        if len < 1e-4 * face.scale {
            return Err(self.invalid(name, "attachment and insertion coincide".into()));
        }
        Ok(BoundLinear {
            muscle: LinearMuscle {
                attachment,
                insertion,
                zone: spec.zone_deg.to_radians(),
                rs: spec.falloff_start * len,
                rf: spec.falloff_end * len,
                max_displacement: spec.max_displacement * face.scale,
            },
            lips: spec.lips,
            beyond_paper: spec.beyond_paper,
            bunching: spec.bunching,
        })
    }

    /// Checks the sphincter's semi-axes, clamp, shield ramp and travels.
    fn check_sphincter(&self, s: &SphincterSpec) -> Result<(), RigError> {
        for (f, v) in [
            (
                "semi_axes",
                s.semi_axes[0].min(s.semi_axes[1]).min(s.semi_axes[2]),
            ),
            ("clamp", s.clamp),
        ] {
            self.positive(&s.name, f, v)?;
        }
        if s.clamp > 1.0
            || s.shield_ramp < 0.0
            || s.max_displacement < 0.0
            || s.max_protrusion < 0.0
        {
            return Err(self.invalid(&s.name, "clamp must be in (0, 1]; shield_ramp, max_displacement and max_protrusion must not be negative".into()));
        }
        Ok(())
    }

    /// Binds the sphincter (orbicularis oris): its centre placed, its lengths scaled.
    fn sphincter(&mut self, s: &SphincterSpec) -> Result<Sphincter, RigError> {
        self.check_sphincter(s)?;
        let scale = self.face.scale;
        let sphincter = Sphincter {
            centre: self.point(&s.name, "centre", &s.centre)?,
            semi_axes: Vec3::from(s.semi_axes) * scale,
            shield_ramp: s.shield_ramp,
            max_displacement: s.max_displacement * scale,
            max_protrusion: s.max_protrusion * scale,
            forward: Vec3::Z,
        };
        self.push(Control {
            name: s.name.clone(),
            kind: ControlKind::Sphincter,
            min: 0.0,
            max: 1.0,
            clamp: s.clamp,
            does: s.does.clone(),
        })?;
        Ok(sphincter)
    }

    /// Checks the jaw's angle, clamp and lateral weight.
    fn check_jaw(&self, j: &JawSpec) -> Result<(), RigError> {
        self.positive(&j.name, "max_angle_deg", j.max_angle_deg)?;
        self.positive(&j.name, "clamp", j.clamp)?;
        if !(0.0..=20.0).contains(&j.reach) {
            return Err(self.invalid(&j.name, "need reach in 0..20 (reference cm)".into()));
        }
        if j.clamp > 1.0 || j.max_angle_deg > 45.0 || !(0.0..=1.0).contains(&j.lateral_weight) {
            return Err(self.invalid(
                &j.name,
                "need clamp <= 1, max_angle_deg <= 45 and lateral_weight in 0..1".into(),
            ));
        }
        Ok(())
    }

    /// Binds a bone: its points placed, its reach scaled.
    fn bone(&self, s: &BoneSpec) -> Result<Bone, RigError> {
        self.positive(&s.name, "reach", s.reach)?;
        if s.along.is_empty() {
            return Err(self.invalid(&s.name, "`along` needs at least one point".into()));
        }
        let along = s
            .along
            .iter()
            .enumerate()
            .map(|(i, p)| self.point(&s.name, &format!("along[{i}]"), p))
            .collect::<Result<_, _>>()?;
        Ok(Bone {
            name: s.name.clone(),
            along,
            reach: s.reach * self.face.scale,
            does: s.does.clone(),
        })
    }

    /// Binds the jaw: its pivot placed, turning about x, its bands scaled.
    fn jaw(&mut self, j: &JawSpec) -> Result<Jaw, RigError> {
        self.check_jaw(j)?;
        let scale = self.face.scale;
        let jaw = Jaw {
            pivot: self.point(&j.name, "pivot", &j.pivot)?,
            axis: Vec3::X,
            max_angle: j.max_angle_deg.to_radians(),
            cheek_band: j.cheek_band * scale,
            lateral_weight: j.lateral_weight,
            lateral_falloff: j.lateral_falloff * scale,
            chin_y: self
                .face
                .landmark_position("chin")
                .ok_or_else(|| self.invalid(&j.name, "the face names no 'chin' landmark".into()))?
                .y,
            reach: j.reach * scale,
        };
        self.push(Control {
            name: j.name.clone(),
            kind: ControlKind::Jaw,
            min: 0.0,
            max: 1.0,
            clamp: j.clamp,
            does: j.does.clone(),
        })?;
        Ok(jaw)
    }

    /// Binds the eyelids, each symmetric one followed by the right eye's; an upper lid's
    /// control goes down to -1 (shut).
    fn eyelids(&mut self, specs: &[EyelidSpec]) -> Result<Vec<Eyelid>, RigError> {
        let mut eyelids = Vec::new();
        for spec in specs {
            for (name, eye) in self.eyelid_sides(spec)? {
                let lid = self.eyelid(&name, &eye, spec)?;
                let min = if lid.lid == Lid::Upper { -1.0 } else { 0.0 };
                eyelids.push(lid);
                self.push(Control {
                    name,
                    kind: ControlKind::Eyelid(eyelids.len() - 1),
                    min,
                    max: 1.0,
                    clamp: 1.0,
                    does: spec.does.clone(),
                })?;
            }
        }
        Ok(eyelids)
    }

    /// The (name, eye) sides an eyelid entry makes: itself and, when symmetric, the right eye's.
    fn eyelid_sides(&self, spec: &EyelidSpec) -> Result<Vec<(String, String)>, RigError> {
        let mut sides = vec![(spec.name.clone(), spec.eye.clone())];
        if spec.symmetric {
            if !is_left(&spec.name) || spec.eye != "left" {
                return Err(self.invalid(&spec.name, "a symmetric eyelid is written for the left eye (name ending in _left, eye = \"left\")".into()));
            }
            sides.push((mirror_name(&spec.name), "right".into()));
        }
        Ok(sides)
    }

    /// One eyelid (side `name` on `eye`): its eye and lid checked, its angles in radians.
    fn eyelid(&self, name: &str, eye: &str, spec: &EyelidSpec) -> Result<Eyelid, RigError> {
        let eye = match eye {
            "left" => 0,
            "right" => 1,
            other => {
                return Err(self.invalid(
                    name,
                    format!("eye must be \"left\" or \"right\", found \"{other}\""),
                ))
            }
        };
        let lid = match spec.lid.as_str() {
            "upper" => Lid::Upper,
            "lower" => Lid::Lower,
            other => {
                return Err(self.invalid(
                    name,
                    format!("lid must be \"upper\" or \"lower\", found \"{other}\""),
                ))
            }
        };
        self.positive(name, "band_deg", spec.band_deg)?;
        Ok(Eyelid {
            eye,
            lid,
            band: spec.band_deg.to_radians(),
            max_raise: spec.max_raise_deg.to_radians(),
            raise_fraction: spec.raise_fraction.clamp(0.0, 1.0),
        })
    }

    /// Binds the tongue movements, their travel scaled to the face.
    fn tongue(&mut self, specs: &[TongueSpec]) -> Result<Vec<TongueControl>, RigError> {
        let mut tongue = Vec::new();
        for spec in specs {
            self.positive(&spec.name, "max", spec.max)?;
            let control = TongueControl {
                action: spec.action,
                max: spec.max * self.face.scale,
            };
            let (min, max) = control.range();
            tongue.push(control);
            self.push(Control {
                name: spec.name.clone(),
                kind: ControlKind::Tongue(tongue.len() - 1),
                min,
                max,
                clamp: max,
                does: spec.does.clone(),
            })?;
        }
        Ok(tongue)
    }

    /// Binds gaze: the `gaze_yaw` and `gaze_pitch` controls and their angles in radians.
    fn gaze(&mut self, g: &GazeSpec) -> Result<(f32, f32), RigError> {
        self.positive("gaze", "max_yaw_deg", g.max_yaw_deg)?;
        self.positive("gaze", "max_pitch_deg", g.max_pitch_deg)?;
        self.push(Control {
            name: "gaze_yaw".into(),
            kind: ControlKind::GazeYaw,
            min: -1.0,
            max: 1.0,
            clamp: 1.0,
            does: "turns both eyes toward the subject's left (+) or right (-)".into(),
        })?;
        self.push(Control {
            name: "gaze_pitch".into(),
            kind: ControlKind::GazePitch,
            min: -1.0,
            max: 1.0,
            clamp: 1.0,
            does: "turns both eyes up (+) or down (-)".into(),
        })?;
        Ok((g.max_yaw_deg.to_radians(), g.max_pitch_deg.to_radians()))
    }
}
