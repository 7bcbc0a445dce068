//! Blendshape bases made from the muscles, and the solver that expresses a pose in one.
//!
//! Contract: a [`Basis`] is a list of named shapes, each a pose of the rig (optionally
//! restricted to one [`Region`], e.g. one eyeball for ARKit's per-eye gaze shapes), turned
//! into its vertex displacement from the rest face: exactly what a morph target of that
//! name stores. A muscle shape's target is its posture's displacement; where the posture
//! turns something (the jaw, a lid, the eyes) the target is the straight line that best
//! follows the turn from rest to full, since a morph target can only move along a line. [`Basis::fit`] expresses any posed face in the basis by bounded
//! least squares: the weights `w` in 0..1 that minimise `|B w - d|²` over the vertices
//! any control moves (an even subsample of at most 3,000; the mouth's dark cavity left
//! out), with a tiny ridge term so
//! that near-duplicate shapes share weight the same way every time. The fit also reports
//! its residual: the share of the displacement (root of summed squares) the weights do not
//! capture, per [`Group`] (the face surface, the eyeballs, the tongue), since a face basis
//! is judged on the surface and eyes turn rigidly. Deterministic: the same poses give the same weights whatever the thread count.
//! It knows no phonemes, files or formats; the names and poses come from the caller.

use crate::face::{Face, Part};
use crate::pose::{Pose, PoseField};
use crate::rig::Rig;
use glam::Vec3;

/// Where a shape's displacement applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Region {
    /// Every vertex the pose moves.
    #[default]
    Whole,
    /// Only the subject's left eyeball (+x).
    LeftEye,
    /// Only the subject's right eyeball.
    RightEye,
}

impl Region {
    /// The region a data file names: `left_eye`, `right_eye` (absent means the whole face).
    pub fn from_name(name: &str) -> Option<Region> {
        match name {
            "whole" => Some(Region::Whole),
            "left_eye" => Some(Region::LeftEye),
            "right_eye" => Some(Region::RightEye),
            _ => None,
        }
    }

    fn admits(self, part: Part) -> bool {
        match self {
            Region::Whole => true,
            Region::LeftEye => part == Part::EyeballLeft,
            Region::RightEye => part == Part::EyeballRight,
        }
    }
}

/// One shape of a basis, as the caller defines it.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapePose {
    /// The shape's name (a morph target's name).
    pub name: String,
    /// The rig pose the shape is at weight 1 (all zero for a shape the rig cannot make).
    pub pose: Pose,
    /// Where its displacement applies.
    pub region: Region,
}

/// A basis bound to one face: every shape's displacement, dense, and the solver's data.
#[derive(Clone, Debug)]
pub struct Basis {
    /// Shape names, in basis order.
    pub names: Vec<String>,
    /// Per shape, the displacement of every vertex from the rest face (a morph target).
    pub targets: Vec<Vec<Vec3>>,
    /// The vertices the fit looks at (increasing).
    pub sample: Vec<u32>,
    /// Per shape, its displacement on `sample`, flattened xyz (row-major, shape by row).
    rows: Vec<Vec<f32>>,
    /// `BᵀB` plus the ridge, shape by shape (row-major).
    gram: Vec<f64>,
    /// Per group, `BᵀB` of its vertices alone (no ridge).
    group_gram: [Vec<f64>; GROUPS],
    /// Per group, its range in the flattened sample (sampled vertices are grouped).
    group_span: [(usize, usize); GROUPS],
    /// Shapes that move nothing (weight always 0).
    empty: Vec<bool>,
    rest: Vec<Vec3>,
}

/// What the fit's residual is reported over: the vertices fall in these groups.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Group {
    /// The face's surface: skin, lips, teeth and gums (what face capture sees).
    Face = 0,
    /// Both eyeballs (rigid turns, which a morph target follows only along a line).
    Eyes,
    /// The tongue.
    Tongue,
}

/// How many [`Group`]s.
pub const GROUPS: usize = 3;

impl Group {
    fn of(part: Part) -> Group {
        match part {
            Part::EyeballLeft | Part::EyeballRight => Group::Eyes,
            Part::Tongue => Group::Tongue,
            _ => Group::Face,
        }
    }

    /// Every group, in order.
    pub const ALL: [Group; GROUPS] = [Group::Face, Group::Eyes, Group::Tongue];

    /// Its name in reports.
    pub fn name(self) -> &'static str {
        match self {
            Group::Face => "face",
            Group::Eyes => "eyes",
            Group::Tongue => "tongue",
        }
    }
}

/// A pose expressed in a basis.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// One weight per shape, 0..1.
    pub weights: Vec<f32>,
    /// Per [`Group`], the root of the summed squared displacement the weights leave (face
    /// units).
    pub residual: [f64; GROUPS],
    /// Per [`Group`], the root of the summed squared displacement of the pose.
    pub displacement: [f64; GROUPS],
}

fn share(r2: f64, d2: f64) -> f64 {
    if d2 <= 1e-18 {
        0.0
    } else {
        (r2 / d2).sqrt()
    }
}

impl Fit {
    /// The share of the face surface's displacement not captured (0 when nothing moved).
    pub fn residual_share(&self) -> f64 {
        self.share_of(&[Group::Face])
    }

    /// The share not captured over the given groups together.
    pub fn share_of(&self, groups: &[Group]) -> f64 {
        let r2: f64 = groups
            .iter()
            .map(|g| self.residual[*g as usize].powi(2))
            .sum();
        let d2: f64 = groups
            .iter()
            .map(|g| self.displacement[*g as usize].powi(2))
            .sum();
        share(r2, d2)
    }
}

/// The share of the displacement of many fits, over the given groups, that they leave
/// (root of summed squares).
pub fn overall_residual(fits: &[Fit], groups: &[Group]) -> f64 {
    let (mut r2, mut d2) = (0.0, 0.0);
    for f in fits {
        for g in groups {
            r2 += f.residual[*g as usize].powi(2);
            d2 += f.displacement[*g as usize].powi(2);
        }
    }
    share(r2, d2)
}

/// Ridge weight relative to the mean diagonal of `BᵀB`.
const RIDGE: f64 = 1e-5;
/// Sweeps of the coordinate descent at most, and the weight change that ends it.
const MAX_SWEEPS: usize = 400;
const TOLERANCE: f64 = 1e-5;
/// The most vertices the fit compares (an even subsample of the moving ones beyond it).
const MAX_SAMPLE: usize = 3000;
/// Frames per independent run of warm-started fits (fixed, so results do not depend on the
/// thread count).
const CHUNK: usize = 32;

impl Basis {
    /// Bind `shapes` to the face: evaluate each pose, keep its displacement (restricted to
    /// its region), and choose the vertices the fit compares: those any control of the rig
    /// moves at either end of its range, outside the tongue and the mouth's cavity.
    pub fn new(face: &Face, rig: &Rig, field: &PoseField, shapes: &[ShapePose]) -> Basis {
        let rest = face.mesh.positions.clone();
        let n = rest.len();
        let mut targets = Vec::with_capacity(shapes.len());
        for s in shapes {
            let mut d = sweep_line(rig, field, &s.pose, &rest);
            for (i, d) in d.iter_mut().enumerate() {
                if !s.region.admits(face.parts[i]) {
                    *d = Vec3::ZERO;
                }
            }
            targets.push(d);
        }
        // what any control can move, so that a pose's motion outside the basis counts
        let eps = 1e-6 * face.height.max(1e-6);
        let mut moves = vec![false; n];
        for (i, c) in rig.controls.iter().enumerate() {
            for v in [c.min, c.max] {
                if v == 0.0 {
                    continue;
                }
                let mut pose = Pose::neutral(rig);
                pose.values[i] = v;
                for (k, (p, r)) in field.evaluate(rig, &pose).iter().zip(&rest).enumerate() {
                    if (*p - *r).length() > eps {
                        moves[k] = true;
                    }
                }
            }
        }
        for t in &targets {
            for (k, d) in t.iter().enumerate() {
                if d.length() > eps {
                    moves[k] = true;
                }
            }
        }
        let cavity = cavity_vertices(face);
        let candidates: Vec<u32> = (0..n)
            .filter(|&k| moves[k] && !cavity[k])
            .map(|k| k as u32)
            .collect();
        // a even subsample keeps the fit fast on dense meshes; grouped for the report
        let stride = candidates.len().div_ceil(MAX_SAMPLE).max(1);
        let mut sample: Vec<u32> = candidates.into_iter().step_by(stride).collect();
        sample.sort_by_key(|&v| (Group::of(face.parts[v as usize]) as usize, v));
        let groups: Vec<Group> = sample
            .iter()
            .map(|&v| Group::of(face.parts[v as usize]))
            .collect();
        let mut group_span = [(0usize, 0usize); GROUPS];
        for g in Group::ALL {
            let first = groups.iter().position(|x| *x == g).unwrap_or(groups.len());
            let count = groups.iter().filter(|x| **x == g).count();
            group_span[g as usize] = (3 * first, 3 * (first + count));
        }
        let rows: Vec<Vec<f32>> = targets
            .iter()
            .map(|t| {
                sample
                    .iter()
                    .flat_map(|&v| t[v as usize].to_array())
                    .collect()
            })
            .collect();
        let k = shapes.len();
        let gram_of = |lo: usize, hi: usize| {
            let mut gram = vec![0.0f64; k * k];
            for a in 0..k {
                for b in a..k {
                    let g = dot64(&rows[a][lo..hi], &rows[b][lo..hi]);
                    gram[a * k + b] = g;
                    gram[b * k + a] = g;
                }
            }
            gram
        };
        let group_gram = Group::ALL.map(|g| {
            let (lo, hi) = group_span[g as usize];
            gram_of(lo, hi)
        });
        let mut gram = vec![0.0f64; k * k];
        for gg in &group_gram {
            for (a, b) in gram.iter_mut().zip(gg) {
                *a += b;
            }
        }
        let empty: Vec<bool> = (0..k).map(|a| gram[a * k + a] <= 1e-18).collect();
        let live = empty.iter().filter(|e| !**e).count().max(1);
        let mean_diag = (0..k).map(|a| gram[a * k + a]).sum::<f64>() / live as f64;
        for a in 0..k {
            gram[a * k + a] += RIDGE * mean_diag;
        }
        Basis {
            names: shapes.iter().map(|s| s.name.clone()).collect(),
            targets,
            sample,
            rows,
            gram,
            group_gram,
            group_span,
            empty,
            rest,
        }
    }

    /// How many shapes.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether the basis has no shapes.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The shapes that move nothing on this face (the rig cannot make them).
    pub fn unreachable(&self) -> Vec<&str> {
        self.names
            .iter()
            .zip(&self.empty)
            .filter(|(_, e)| **e)
            .map(|(n, _)| n.as_str())
            .collect()
    }

    /// The face at these weights: the rest plus the weighted targets (what an engine shows).
    pub fn blend(&self, weights: &[f32]) -> Vec<Vec3> {
        let mut out = self.rest.clone();
        for (t, &w) in self.targets.iter().zip(weights) {
            if w != 0.0 {
                for (o, d) in out.iter_mut().zip(t) {
                    *o += *d * w;
                }
            }
        }
        out
    }

    /// Express posed positions in the basis, starting the descent from `start` (zeros when
    /// `None`).
    pub fn fit(&self, posed: &[Vec3], start: Option<&[f32]>) -> Fit {
        let d: Vec<f32> = self
            .sample
            .iter()
            .flat_map(|&v| (posed[v as usize] - self.rest[v as usize]).to_array())
            .collect();
        let k = self.len();
        let hg: Vec<[f64; GROUPS]> = self
            .rows
            .iter()
            .map(|r| {
                Group::ALL.map(|g| {
                    let (lo, hi) = self.group_span[g as usize];
                    dot64(&r[lo..hi], &d[lo..hi])
                })
            })
            .collect();
        let h: Vec<f64> = hg.iter().map(|x| x.iter().sum()).collect();
        let mut w: Vec<f64> = match start {
            Some(s) => s.iter().map(|&x| x as f64).collect(),
            None => vec![0.0; k],
        };
        for (x, e) in w.iter_mut().zip(&self.empty) {
            if *e {
                *x = 0.0;
            }
        }
        // projected coordinate descent on ½wᵀGw - hᵀw, keeping the gradient g = Gw - h
        // current: a coordinate held at a bound by its gradient costs nothing
        let mut g: Vec<f64> = (0..k)
            .map(|a| {
                let row = &self.gram[a * k..(a + 1) * k];
                row.iter().zip(&w).map(|(x, y)| x * y).sum::<f64>() - h[a]
            })
            .collect();
        for sweep in 0..MAX_SWEEPS {
            let mut change: f64 = 0.0;
            for a in 0..k {
                if self.empty[a] {
                    continue;
                }
                let diag = self.gram[a * k + a];
                let next = (w[a] - g[a] / diag).clamp(0.0, 1.0);
                let step = next - w[a];
                if step == 0.0 {
                    continue;
                }
                w[a] = next;
                change = change.max(step.abs());
                for (gb, col) in g.iter_mut().zip(&self.gram[a * k..(a + 1) * k]) {
                    *gb += step * col;
                }
            }
            if change < TOLERANCE && sweep > 0 {
                break;
            }
        }
        // per group, |Bw - d|² = wᵀBᵀBw - 2 wᵀh + dᵀd
        let mut residual = [0.0; GROUPS];
        let mut displacement = [0.0; GROUPS];
        for g in Group::ALL {
            let gi = g as usize;
            let (lo, hi) = self.group_span[gi];
            let dd = dot64(&d[lo..hi], &d[lo..hi]);
            let gram = &self.group_gram[gi];
            let mut wgw = 0.0;
            for a in 0..k {
                if w[a] == 0.0 {
                    continue;
                }
                for b in 0..k {
                    wgw += w[a] * w[b] * gram[a * k + b];
                }
            }
            let wh: f64 = w.iter().zip(&hg).map(|(a, h)| a * h[gi]).sum();
            residual[gi] = (wgw - 2.0 * wh + dd).max(0.0).sqrt();
            displacement[gi] = dd.sqrt();
        }
        Fit {
            weights: w.iter().map(|&x| x as f32).collect(),
            residual,
            displacement,
        }
    }

    /// Fit every pose, on up to `threads` threads (0: all cores). Each run of frames starts
    /// from zero weights and warms each fit with the previous one's, in runs of a fixed
    /// length, so the result is the same on any number of threads.
    pub fn fit_all(
        &self,
        rig: &Rig,
        field: &PoseField,
        poses: &[Pose],
        threads: usize,
    ) -> Vec<Fit> {
        let chunks: Vec<&[Pose]> = poses.chunks(CHUNK).collect();
        let threads = match threads {
            0 => oris_mesh::threads(),
            t => t,
        }
        .min(chunks.len().max(1));
        let run = |chunk: &[Pose]| -> Vec<Fit> {
            let mut posed = Vec::new();
            let mut fits: Vec<Fit> = Vec::with_capacity(chunk.len());
            for p in chunk {
                field.evaluate_into(rig, p, &mut posed);
                let start = fits.last().map(|f| f.weights.as_slice());
                let fit = self.fit(&posed, start);
                fits.push(fit);
            }
            fits
        };
        if threads <= 1 {
            return chunks.iter().flat_map(|c| run(c)).collect();
        }
        let next = std::sync::atomic::AtomicUsize::new(0);
        let mut results: Vec<Option<Vec<Fit>>> = vec![None; chunks.len()];
        let done: Vec<Vec<(usize, Vec<Fit>)>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|_| {
                    s.spawn(|| {
                        let mut mine = Vec::new();
                        loop {
                            let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                            if i >= chunks.len() {
                                break;
                            }
                            mine.push((i, run(chunks[i])));
                        }
                        mine
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a fit thread panicked"))
                .collect()
        });
        for (i, fits) in done.into_iter().flatten() {
            results[i] = Some(fits);
        }
        results.into_iter().flatten().flatten().collect()
    }
}

/// Steps of the sweep from rest to a shape's posture.
const SWEEP_STEPS: usize = 16;

/// The straight line through the rest face that best follows a posture swept from rest to
/// full (least squares over `a = 1/16 .. 1` of `D(a·pose) ≈ a·T`): for muscles, which are
/// linear in their contraction, exactly the posture's displacement; for rotations (jaw,
/// lids, gaze) a line that misses small openings far less than the chord to the full
/// posture does (the chord of a 22° jaw points 11° off the start of its arc).
fn sweep_line(rig: &Rig, field: &PoseField, pose: &Pose, rest: &[Vec3]) -> Vec<Vec3> {
    let mut sum = vec![Vec3::ZERO; rest.len()];
    let mut norm = 0.0f32;
    let mut posed = Vec::new();
    for step in 1..=SWEEP_STEPS {
        let a = step as f32 / SWEEP_STEPS as f32;
        let p = Pose {
            values: pose.values.iter().map(|v| v * a).collect(),
        };
        field.evaluate_into(rig, &p, &mut posed);
        for ((s, q), r) in sum.iter_mut().zip(&posed).zip(rest) {
            *s += (*q - *r) * a;
        }
        norm += a * a;
    }
    sum.iter().map(|s| *s / norm).collect()
}

/// The vertices of the dark inside of the mouth (triangles of material Cavity only).
fn cavity_vertices(face: &Face) -> Vec<bool> {
    use crate::mesh::Material;
    let n = face.mesh.positions.len();
    let mut other = vec![false; n];
    let mut cavity = vec![false; n];
    for (t, m) in face.mesh.triangles.iter().zip(&face.mesh.materials) {
        for &v in t {
            if *m == Material::Cavity {
                cavity[v as usize] = true;
            } else {
                other[v as usize] = true;
            }
        }
    }
    cavity.iter().zip(&other).map(|(c, o)| *c && !*o).collect()
}

fn dot64(a: &[f32], b: &[f32]) -> f64 {
    // eight lanes in f32 (vectorised), summed in f64
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ra
        .iter()
        .zip(rb)
        .map(|(x, y)| (*x as f64) * (*y as f64))
        .sum();
    acc.iter().map(|&x| x as f64).sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup() -> (Face, Rig, PoseField) {
        let face = Face::canonical();
        let rig = Rig::default_for(&face);
        let field = PoseField::new(&face, &rig);
        (face, rig, field)
    }

    fn shape(rig: &Rig, name: &str, controls: &[(&str, f32)], region: Region) -> ShapePose {
        let mut pose = Pose::neutral(rig);
        for (c, v) in controls {
            pose.set(rig, c, *v).unwrap();
        }
        ShapePose {
            name: name.into(),
            pose,
            region,
        }
    }

    #[test]
    fn a_pose_made_of_basis_shapes_is_recovered_with_its_weights() {
        let (face, rig, field) = setup();
        let shapes = vec![
            shape(
                &rig,
                "smileL",
                &[("zygomatic_major_left", 1.0)],
                Region::Whole,
            ),
            shape(
                &rig,
                "smileR",
                &[("zygomatic_major_right", 1.0)],
                Region::Whole,
            ),
            shape(&rig, "pucker", &[("orbicularis_oris", 1.0)], Region::Whole),
            shape(
                &rig,
                "browsUp",
                &[
                    ("frontalis_inner_left", 1.0),
                    ("frontalis_inner_right", 1.0),
                ],
                Region::Whole,
            ),
            shape(&rig, "cheekPuff", &[], Region::Whole),
        ];
        let basis = Basis::new(&face, &rig, &field, &shapes);
        assert_eq!(basis.unreachable(), vec!["cheekPuff"]);
        let mut pose = Pose::neutral(&rig);
        pose.set(&rig, "zygomatic_major_left", 0.6).unwrap();
        pose.set(&rig, "orbicularis_oris", 0.25).unwrap();
        let fit = basis.fit(&field.evaluate(&rig, &pose), None);
        let w = &fit.weights;
        assert!((w[0] - 0.6).abs() < 0.01, "{w:?}");
        assert!(w[1] < 0.01 && w[3] < 0.01 && w[4] == 0.0, "{w:?}");
        assert!((w[2] - 0.25).abs() < 0.01, "{w:?}");
        assert!(fit.residual_share() < 0.01, "{}", fit.residual_share());
    }

    #[test]
    fn weights_stay_within_0_and_1_and_what_the_basis_lacks_is_residual() {
        let (face, rig, field) = setup();
        let shapes = vec![shape(
            &rig,
            "smileL",
            &[("zygomatic_major_left", 0.5)],
            Region::Whole,
        )];
        let basis = Basis::new(&face, &rig, &field, &shapes);
        let mut pose = Pose::neutral(&rig);
        pose.set(&rig, "zygomatic_major_left", 1.0).unwrap();
        let fit = basis.fit(&field.evaluate(&rig, &pose), None);
        assert_eq!(fit.weights, vec![1.0]);
        // half the smile is beyond the bound: half the displacement is left
        assert!(
            (fit.residual_share() - 0.5).abs() < 0.01,
            "{}",
            fit.residual_share()
        );
        let mut brow = Pose::neutral(&rig);
        brow.set(&rig, "corrugator_supercilii_left", 1.0).unwrap();
        let fit = basis.fit(&field.evaluate(&rig, &brow), None);
        assert!(fit.weights[0] < 0.01);
        assert!(fit.residual_share() > 0.99, "{}", fit.residual_share());
    }

    #[test]
    fn a_region_keeps_one_eyeball_only() {
        let (face, rig, field) = setup();
        let shapes = vec![
            shape(&rig, "lookUpL", &[("gaze_pitch", 1.0)], Region::LeftEye),
            shape(&rig, "lookUpR", &[("gaze_pitch", 1.0)], Region::RightEye),
        ];
        let basis = Basis::new(&face, &rig, &field, &shapes);
        let moved = |t: &Vec<Vec3>, part: Part| {
            t.iter()
                .zip(&face.parts)
                .filter(|(d, p)| **p == part && d.length() > 0.0)
                .count()
        };
        assert!(moved(&basis.targets[0], Part::EyeballLeft) > 10);
        assert_eq!(moved(&basis.targets[0], Part::EyeballRight), 0);
        assert_eq!(moved(&basis.targets[1], Part::EyeballLeft), 0);
        let mut pose = Pose::neutral(&rig);
        pose.set(&rig, "gaze_pitch", 0.5).unwrap();
        let fit = basis.fit(&field.evaluate(&rig, &pose), None);
        for w in &fit.weights {
            assert!((w - 0.5).abs() < 0.03, "{:?}", fit.weights);
        }
    }

    #[test]
    fn fits_do_not_depend_on_the_thread_count() {
        let (face, rig, field) = setup();
        let shapes = vec![
            shape(&rig, "jawOpen", &[("jaw", 1.0)], Region::Whole),
            shape(&rig, "pucker", &[("orbicularis_oris", 1.0)], Region::Whole),
        ];
        let basis = Basis::new(&face, &rig, &field, &shapes);
        let poses: Vec<Pose> = (0..100)
            .map(|i| {
                let mut p = Pose::neutral(&rig);
                p.set(&rig, "jaw", (i as f32 * 0.07).sin().abs()).unwrap();
                p.set(&rig, "orbicularis_oris", (i as f32 * 0.05).cos().abs())
                    .unwrap();
                p
            })
            .collect();
        let one = basis.fit_all(&rig, &field, &poses, 1);
        let three = basis.fit_all(&rig, &field, &poses, 3);
        assert_eq!(one, three);
        assert_eq!(one.len(), 100);
        // a jaw rotation is near a straight line over its range: the chord captures most
        assert!(overall_residual(&one, &[Group::Face]) < 0.1);
    }
}
