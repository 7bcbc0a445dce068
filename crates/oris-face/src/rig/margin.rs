//! Binding the lip margins (`[[lip_margin]]`, beyond the paper) to a face.
//!
//! Contract: takes the lip margin entries of a rig file and gives each half's [`LipMargin`]
//! placed in face units with its control, or a [`RigError`] naming the file, the entry and
//! the reason. The vermilion border is found on the face (where its lip triangles meet the
//! skin); the entry names the midline and the corner. A symmetric entry makes its right
//! half's mirror after it. It must not know how a pose is evaluated.

use super::bound::{Binder, Control, ControlKind};
use super::spec::{mirror_name, LipMarginSpec};
use super::RigError;
use crate::face::openings::Profile;
use crate::face::Part;
use crate::mesh::Material;
use crate::muscle::{LipMargin, LipSide};

impl Binder<'_> {
    /// Binds the lip margins, each symmetric one followed by its right half's mirror.
    pub(super) fn lip_margins(
        &mut self,
        specs: &[LipMarginSpec],
    ) -> Result<Vec<LipMargin>, RigError> {
        let mut margins = Vec::new();
        for spec in specs {
            self.check_margin(spec)?;
            let mut sides = vec![(spec.name.clone(), spec.corner.clone())];
            if spec.symmetric {
                self.written_for_the_left(&spec.name)?;
                sides.push((mirror_name(&spec.name), spec.corner.mirrored()));
            }
            for (name, corner) in sides {
                margins.push(self.place_margin(&name, spec, &corner)?);
                self.push(Control {
                    name,
                    kind: ControlKind::LipMargin(margins.len() - 1),
                    min: 0.0,
                    max: 1.0,
                    clamp: spec.clamp,
                    does: spec.does.clone(),
                })?;
            }
        }
        Ok(margins)
    }

    /// One half (side `name`, its corner given) placed on the face.
    fn place_margin(
        &self,
        name: &str,
        s: &LipMarginSpec,
        corner: &super::PointSpec,
    ) -> Result<LipMargin, RigError> {
        let face = self.face;
        let scale = face.scale;
        let upper = s.lip == LipSide::Upper;
        let midline = self.point(name, "midline", &s.midline)?.x;
        let corner = self.point(name, "corner", corner)?.x;
        let reach = (corner - midline).abs();
        if reach < 0.1 * scale {
            return Err(self.invalid(
                name,
                "the corner must lie beside the midline (at least 1 mm across from it)".into(),
            ));
        }
        let border = self.vermilion_border(upper).ok_or_else(|| {
            self.invalid(
                name,
                format!(
                    "the face has no vermilion border {} the lip line (no lip triangles meet the skin there)",
                    if upper { "above" } else { "below" }
                ),
            )
        })?;
        let positions = &face.mesh.positions;
        Ok(LipMargin {
            upper,
            line: face.lip_line.clone(),
            border,
            front: Profile::of(positions, &face.mouth.upper, |p| p.z),
            midline,
            side: (corner - midline).signum(),
            reach,
            corner_fade: s.corner_fade,
            midline_blend: s.midline_blend * scale,
            compression: s.compression,
            roll: s.roll,
            skin_band: s.skin_band,
            depth: s.depth * scale,
            min_height: 0.05 * scale,
        })
    }

    /// The vermilion border of one lip: its height from the lip line over x, from the skin
    /// vertices where the lip's triangles meet the skin's; None with fewer than two.
    fn vermilion_border(&self, upper: bool) -> Option<Profile> {
        let face = self.face;
        let n = face.mesh.positions.len();
        let (mut lips, mut skin) = (vec![false; n], vec![false; n]);
        for (t, m) in face.mesh.triangles.iter().zip(&face.mesh.materials) {
            for &v in t {
                match m {
                    Material::Lips => lips[v as usize] = true,
                    Material::Skin => skin[v as usize] = true,
                    _ => {}
                }
            }
        }
        let sign = if upper { 1.0 } else { -1.0 };
        let chain: Vec<u32> = (0..n)
            .filter(|&i| {
                face.parts[i] == Part::Skin && lips[i] && skin[i] && face.lip_side[i] * sign > 0.0
            })
            .map(|i| i as u32)
            .collect();
        (chain.len() >= 2).then(|| {
            Profile::of(&face.mesh.positions, &chain, |p| {
                (sign * face.lip_line.height_above(p)).max(0.0)
            })
        })
    }

    /// Checks a lip margin's lip, travels, bands and clamp.
    fn check_margin(&self, s: &LipMarginSpec) -> Result<(), RigError> {
        let n = &s.name;
        self.positive(n, "compression", s.compression)?;
        self.positive(n, "skin_band", s.skin_band)?;
        self.positive(n, "corner_fade", s.corner_fade)?;
        self.positive(n, "midline_blend", s.midline_blend)?;
        self.positive(n, "depth", s.depth)?;
        self.positive(n, "clamp", s.clamp)?;
        let checks = [
            (
                s.lip != LipSide::Both,
                "lip must be \"upper\" or \"lower\" (one lip's margin)",
            ),
            (
                s.compression <= 0.9,
                "compression must be at most 0.9 (at 1 the red would collapse onto the lip line)",
            ),
            ((0.0..=1.0).contains(&s.roll), "roll must be in 0..1"),
            (s.corner_fade <= 1.0, "corner_fade must be at most 1"),
            (
                s.clamp <= 1.0,
                "clamp must be at most 1 (the full contraction)",
            ),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, reason)) => Err(self.invalid(n, (*reason).to_string())),
            None => Ok(()),
        }
    }
}
