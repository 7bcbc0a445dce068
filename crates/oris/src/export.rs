//! Sinks for other characters and tools: glTF with morph targets, ARKit (Live Link Face
//! CSV, weights JSON), Oculus viseme weights, Audio2Face JSON and Rhubarb mouth cues.
//!
//! Contract: like every [`Sink`], each checks its path and settings before any work and
//! writes atomically. The blendshape sinks share one [`FittedBasis`] per basis, so a
//! performance is fitted once however many outputs read the weights. A glTF's audio is
//! written beside it (same stem, `.wav`) unless that file is the audio itself. They read
//! the performance and nothing of where its speech came from.

use crate::blendshapes::{CharacterBasis, Weights};
use crate::character::Character;
use crate::cues::{mouth_cues, CueRules, Extended};
use crate::error::{write_atomic, Error, Result, Staged};
use crate::performance::Performance;
use crate::sink::Sink;
use oris_export::curves::Frames;
use oris_export::gltf::{Animation, Look, Scene};
use oris_media::Audio;
use oris_mesh::Material;
use std::cell::OnceCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// A basis bound to the character, with the performance's weights once computed.
#[derive(Debug)]
pub struct FittedBasis {
    /// The basis.
    pub basis: CharacterBasis,
    weights: OnceCell<Weights>,
}

impl FittedBasis {
    /// Share a bound basis among sinks.
    pub fn new(basis: CharacterBasis) -> Rc<FittedBasis> {
        Rc::new(FittedBasis {
            basis,
            weights: OnceCell::new(),
        })
    }

    /// The performance's weights (fitted on first use).
    pub fn weights(&self, character: &Character, performance: &Performance) -> &Weights {
        self.weights
            .get_or_init(|| self.basis.weights(character, performance))
    }
}

fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .unwrap_or_default()
}

/// Linear from an sRGB byte.
fn linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The renderer's palette as glTF looks (roughness from the Blinn-Phong exponent).
fn looks() -> Vec<Look> {
    let palette = oris_render::Palette::default();
    let name = |m: Material| match m {
        Material::Skin => "skin",
        Material::Lips => "lips",
        Material::Teeth => "teeth",
        Material::Gums => "gums",
        Material::Tongue => "tongue",
        Material::Sclera => "sclera",
        Material::Iris => "iris",
        Material::Pupil => "pupil",
        Material::Cavity => "mouth_cavity",
        Material::Brow => "brows",
    };
    Material::ALL
        .iter()
        .map(|&m| {
            let l = palette.look(m);
            let [r, g, b] = l.base;
            Look {
                material: m,
                name: name(m),
                base_color: [linear(r), linear(g), linear(b), 1.0],
                roughness: (2.0 / (l.shininess.max(1.0) + 2.0)).sqrt().clamp(0.05, 1.0),
            }
        })
        .collect()
}

/// The glTF scene of a character's face at rest, with a basis as morph targets and,
/// if given, weights as its animation.
pub fn gltf_scene<'a>(
    character: &'a Character,
    basis: &'a CharacterBasis,
    looks: &'a [Look],
    animation: Option<Animation<'a>>,
) -> Scene<'a> {
    let face = &character.face;
    Scene {
        name: "oris_face",
        positions: &face.mesh.positions,
        triangles: &face.mesh.triangles,
        materials: &face.mesh.materials,
        looks,
        target_names: &basis.basis.names,
        targets: &basis.basis.targets,
        // face.scale is face units per reference centimetre
        metres_per_unit: 0.01 / face.scale.max(1e-9),
        animation,
        generator: concat!("oris ", env!("CARGO_PKG_VERSION")),
    }
}

/// A clip's name from the speech's name: its file stem when it is a path.
fn animation_name(speech: &str) -> String {
    Path::new(speech)
        .file_stem()
        .and_then(|s| s.to_str())
        .filter(|s| !s.is_empty())
        .unwrap_or("speech")
        .to_string()
}

/// glTF 2.0 (`.glb` or `.gltf`) of the face with the basis as morph targets and the
/// performance as a weights animation, and the audio beside it.
pub struct Gltf<'a> {
    path: PathBuf,
    fitted: Rc<FittedBasis>,
    audio: Option<(&'a Audio, &'a Path)>,
    written_audio: Option<PathBuf>,
}

impl<'a> Gltf<'a> {
    /// A glTF to `path`, animated in `fitted`'s basis, with the speech's audio if any.
    pub fn new(
        path: impl Into<PathBuf>,
        fitted: Rc<FittedBasis>,
        audio: Option<(&'a Audio, &'a Path)>,
    ) -> Gltf<'a> {
        Gltf {
            path: path.into(),
            fitted,
            audio,
            written_audio: None,
        }
    }

    /// Where the audio goes: beside the glTF, same stem, `.wav`.
    pub fn audio_path(&self) -> Option<PathBuf> {
        self.audio.map(|_| self.path.with_extension("wav"))
    }

    /// The audio file written, if one was (not when the glTF sits beside its own audio).
    pub fn written_audio(&self) -> Option<&Path> {
        self.written_audio.as_deref()
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

impl Sink for Gltf<'_> {
    fn path(&self) -> &Path {
        &self.path
    }

    fn check(&self) -> Result<()> {
        match extension(&self.path).as_str() {
            "glb" | "gltf" => Ok(()),
            _ => Err(Error::input(format!(
                "{}: --gltf must end in .glb or .gltf",
                self.path.display()
            ))),
        }
    }

    fn stage(
        &mut self,
        character: &Character,
        performance: &Performance,
        staged: &mut Staged,
    ) -> Result<()> {
        self.check()?;
        let w = self.fitted.weights(character, performance);
        let looks = looks();
        let clip = animation_name(&performance.name);
        let scene = gltf_scene(
            character,
            &self.fitted.basis,
            &looks,
            Some(Animation {
                name: &clip,
                times: &w.times,
                frames: &w.frames,
            }),
        );
        let bytes = match extension(&self.path).as_str() {
            "glb" => scene.glb(),
            _ => scene.gltf().map(String::into_bytes),
        }
        .map_err(|e| Error::input(format!("{}: {e}", self.path.display())))?;
        staged.bytes(&self.path, &bytes)?;
        if let (Some((audio, source)), Some(beside)) = (self.audio, self.audio_path()) {
            if !same_file(source, &beside) {
                staged.wav(audio, &beside)?;
                self.written_audio = Some(beside);
            }
        }
        Ok(())
    }
}

/// What a weights file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WeightsFormat {
    /// Live Link Face CSV (ARKit names only).
    LiveLinkFace,
    /// Per-frame weights by name.
    Json,
    /// NVIDIA Audio2Face's blendshape JSON.
    Audio2Face,
}

/// Per-frame blendshape weights of a basis, as a file.
pub struct WeightsFile {
    path: PathBuf,
    fitted: Rc<FittedBasis>,
    format: Option<WeightsFormat>,
    flag: &'static str,
    track_path: String,
}

impl WeightsFile {
    /// `--arkit`: Live Link Face CSV (`.csv`) or weights JSON (`.json`).
    pub fn arkit(path: impl Into<PathBuf>, fitted: Rc<FittedBasis>) -> WeightsFile {
        let path = path.into();
        let format = match extension(&path).as_str() {
            "csv" => Some(WeightsFormat::LiveLinkFace),
            "json" => Some(WeightsFormat::Json),
            _ => None,
        };
        WeightsFile {
            path,
            fitted,
            format,
            flag: "--arkit",
            track_path: String::new(),
        }
    }

    /// `--oculus`: weights JSON of the Oculus visemes (`.json`).
    pub fn oculus(path: impl Into<PathBuf>, fitted: Rc<FittedBasis>) -> WeightsFile {
        let path = path.into();
        let format = (extension(&path) == "json").then_some(WeightsFormat::Json);
        WeightsFile {
            path,
            fitted,
            format,
            flag: "--oculus",
            track_path: String::new(),
        }
    }

    /// `--audio2face`: Audio2Face blendshape JSON (`.json`) naming the audio track.
    pub fn audio2face(
        path: impl Into<PathBuf>,
        fitted: Rc<FittedBasis>,
        track: Option<&Path>,
    ) -> WeightsFile {
        let path = path.into();
        let format = (extension(&path) == "json").then_some(WeightsFormat::Audio2Face);
        WeightsFile {
            path,
            fitted,
            format,
            flag: "--audio2face",
            track_path: track.map(|p| p.display().to_string()).unwrap_or_default(),
        }
    }
}

/// Eye yaw (+ toward the subject's left) and pitch (+ down) in radians per frame.
fn eye_angles(character: &Character, performance: &Performance) -> Vec<(f32, f32)> {
    let rig = &character.rig;
    let (yaw, pitch) = (rig.control("gaze_yaw"), rig.control("gaze_pitch"));
    performance
        .animation
        .poses
        .iter()
        .map(|p| {
            let y = yaw.map_or(0.0, |i| p.effective(rig, i) * rig.max_yaw);
            let x = pitch.map_or(0.0, |i| p.effective(rig, i) * rig.max_pitch);
            (y, -x)
        })
        .collect()
}

impl Sink for WeightsFile {
    fn path(&self) -> &Path {
        &self.path
    }

    fn check(&self) -> Result<()> {
        let Some(format) = self.format else {
            let want = if self.flag == "--arkit" {
                ".csv or .json"
            } else {
                ".json"
            };
            return Err(Error::input(format!(
                "{}: {} must end in {want}",
                self.path.display(),
                self.flag
            )));
        };
        if format == WeightsFormat::LiveLinkFace {
            let names = &self.fitted.basis.basis.names;
            let arkit = oris_export::curves::LIVE_LINK_FACE_COLUMNS[..52]
                .iter()
                .filter(|c| names.iter().any(|n| n.eq_ignore_ascii_case(c)))
                .count();
            if arkit < 52 {
                return Err(Error::input(format!(
                    "{}: a Live Link Face CSV needs ARKit's 52 shapes; the basis '{}' has {arkit} of them",
                    self.path.display(),
                    self.fitted.basis.file.name
                )));
            }
        }
        Ok(())
    }

    fn stage(
        &mut self,
        character: &Character,
        performance: &Performance,
        staged: &mut Staged,
    ) -> Result<()> {
        self.check()?;
        let w = self.fitted.weights(character, performance);
        let eyes = eye_angles(character, performance);
        let frames = Frames {
            names: &w.names,
            fps: w.fps,
            times: &w.times,
            weights: &w.frames,
            eyes: &eyes,
            residuals: &w.residuals,
        };
        let text = match self.format.expect("checked") {
            WeightsFormat::LiveLinkFace => frames.live_link_face_csv(),
            WeightsFormat::Json => frames.weights_json(&w.basis, Some(w.residual)),
            WeightsFormat::Audio2Face => frames.audio2face_json(&self.track_path),
        };
        staged.bytes(&self.path, text.as_bytes())
    }
}

/// The format of a Rhubarb cues file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CueFormat {
    /// `start<TAB>shape`.
    Tsv,
    /// Rhubarb's JSON.
    Json,
    /// Rhubarb's XML.
    Xml,
    /// Moho switch data.
    Dat,
}

/// Rhubarb Lip Sync mouth cues of the performance, in Rhubarb's own formats.
pub struct RhubarbCues {
    path: PathBuf,
    format: Option<CueFormat>,
    rules: CueRules,
    extended: Extended,
    sound_file: String,
    dat_fps: f64,
    preston_blair: bool,
}

impl RhubarbCues {
    /// Cues to `path` (.tsv, .json, .xml, .dat), naming `sound_file` in the metadata.
    pub fn new(
        path: impl Into<PathBuf>,
        rules: CueRules,
        extended: Extended,
        sound_file: Option<&Path>,
    ) -> RhubarbCues {
        let path = path.into();
        let format = match extension(&path).as_str() {
            "tsv" | "txt" => Some(CueFormat::Tsv),
            "json" => Some(CueFormat::Json),
            "xml" => Some(CueFormat::Xml),
            "dat" => Some(CueFormat::Dat),
            _ => None,
        };
        // Rhubarb writes the sound file's absolute path
        let sound_file = sound_file
            .map(|p| {
                p.canonicalize()
                    .unwrap_or_else(|_| p.to_path_buf())
                    .display()
                    .to_string()
            })
            .unwrap_or_default();
        RhubarbCues {
            path,
            format,
            rules,
            extended,
            sound_file,
            dat_fps: 24.0,
            preston_blair: false,
        }
    }

    /// Moho switch files: frames per second (Rhubarb allows 24 to 100; default 24) and
    /// Preston Blair shape names.
    pub fn moho(mut self, fps: f64, preston_blair: bool) -> RhubarbCues {
        self.dat_fps = fps;
        self.preston_blair = preston_blair;
        self
    }
}

impl Sink for RhubarbCues {
    fn path(&self) -> &Path {
        &self.path
    }

    fn check(&self) -> Result<()> {
        if self.format.is_none() {
            return Err(Error::input(format!(
                "{}: --rhubarb must end in .tsv, .json, .xml or .dat",
                self.path.display()
            )));
        }
        if !(24.0..=100.0).contains(&self.dat_fps) {
            return Err(Error::input(format!(
                "--dat-fps {}: Rhubarb's Moho frame rate must be between 24 and 100",
                self.dat_fps
            )));
        }
        Ok(())
    }

    fn stage(
        &mut self,
        character: &Character,
        performance: &Performance,
        staged: &mut Staged,
    ) -> Result<()> {
        self.check()?;
        let cues = mouth_cues(character, performance, &self.rules, self.extended)?;
        let rest = self.extended.rest();
        let d = performance.duration;
        let text = match self.format.expect("checked") {
            CueFormat::Tsv => oris_transcript::write_rhubarb_tsv(&cues, d, rest),
            CueFormat::Json => {
                oris_transcript::write_rhubarb_json(&cues, &self.sound_file, d, rest)
            }
            CueFormat::Xml => oris_transcript::write_rhubarb_xml(&cues, &self.sound_file, d, rest),
            CueFormat::Dat => {
                oris_transcript::write_moho_dat(&cues, d, self.dat_fps, rest, self.preston_blair)
            }
        };
        staged.bytes(&self.path, text.as_bytes())
    }
}

/// The face at `positions` (a posed face, one position per vertex) as a mesh file: `.obj`
/// (the face's own units, a `usemtl` group per material) or `.glb`/`.gltf` (metres, one
/// material each, no morph targets), written atomically.
pub fn write_mesh(character: &Character, positions: &[glam::Vec3], path: &Path) -> Result<()> {
    let face = &character.face;
    let looks = looks();
    match extension(path).as_str() {
        "obj" => {
            let mut s = format!(
                "# posed by oris {}\n# {} vertices, {} triangles; one usemtl group per material\no oris_face\n",
                env!("CARGO_PKG_VERSION"),
                positions.len(),
                face.mesh.triangles.len()
            );
            for p in positions {
                s.push_str(&format!("v {:.6} {:.6} {:.6}\n", p.x, p.y, p.z));
            }
            for m in Material::ALL {
                let name = looks
                    .iter()
                    .find(|l| l.material == m)
                    .map_or("material", |l| l.name);
                let mut first = true;
                for (t, tm) in face.mesh.triangles.iter().zip(&face.mesh.materials) {
                    if *tm != m {
                        continue;
                    }
                    if first {
                        s.push_str(&format!("usemtl {name}\n"));
                        first = false;
                    }
                    let [a, b, c] = t.map(|i| i + 1);
                    s.push_str(&format!("f {a} {b} {c}\n"));
                }
            }
            write_atomic(path, s.as_bytes())
        }
        "glb" | "gltf" => {
            let scene = Scene {
                name: "oris_face",
                positions,
                triangles: &face.mesh.triangles,
                materials: &face.mesh.materials,
                looks: &looks,
                target_names: &[],
                targets: &[],
                metres_per_unit: 0.01 / face.scale.max(1e-9),
                animation: None,
                generator: concat!("oris ", env!("CARGO_PKG_VERSION")),
            };
            let bytes = if extension(path) == "glb" {
                scene.glb()
            } else {
                scene.gltf().map(String::into_bytes)
            }
            .map_err(|e| Error::input(format!("{}: {e}", path.display())))?;
            write_atomic(path, &bytes)
        }
        _ => Err(Error::input(format!(
            "{}: --mesh-out must end in .obj, .glb or .gltf",
            path.display()
        ))),
    }
}
