//! The emotion recognition test (beyond the paper's viseme test): stills of every emotion of
//! the character's library for people to name, each optionally beside a photograph of a
//! posed expression, so that the question "is the render recognisable next to a photograph
//! of the same posed expression?" can be put to people and scored.
//!
//! - Each emotion (neutral included) is rendered at one intensity from each view asked for,
//!   `repeats` times, in a seeded random order (`stimulus_NN.png`).
//! - With a folder of photographs (`<emotion>.png`, `.jpg` or `.jpeg`, in any case, e.g.
//!   `happiness.jpg`; the experimenter's own, oris ships none), every still of an emotion
//!   that has one is shown with a photograph on its right: of the same emotion on even
//!   repeats, of another emotion (drawn with the seed) on odd ones, so that "same
//!   expression?" has both answers.
//! - `key.csv` (stimulus, class, intensity, view, photo), `responses.csv` to fill in
//!   (subject, stimulus, answer, same), `classes.txt` (the names people may answer, one a
//!   line) and `instructions.txt`. [`crate::evaluate::score`] reads them back: the
//!   confusion matrix of the names, and per emotion how often "same" was answered for a
//!   matching photograph and for a different one.
//!
//! Contract: takes a character and the test's settings and writes the folder, all or
//! nothing. It renders with the character's own camera and options, like `oris pose`.

use crate::character::Character;
use crate::error::{write_atomic, write_png, Error, Result};
use crate::render::{render, View};
use crate::Framing;
use image::RgbImage;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The emotion test's settings.
#[derive(Clone, Debug)]
pub struct EmotionTest {
    /// Intensity of every emotion, 0..1.
    pub intensity: f32,
    /// The views each emotion is rendered from.
    pub views: Vec<View>,
    /// Stills of each emotion per view.
    pub repeats: usize,
    /// Seeds the order and the photographs of the non-matching trials.
    pub seed: u64,
    /// Size of a render, pixels.
    pub size: (u32, u32),
    /// A folder of photographs, `<emotion>.png`, `.jpg` or `.jpeg` (in any case).
    pub photos: Option<PathBuf>,
}

impl Default for EmotionTest {
    fn default() -> Self {
        EmotionTest {
            intensity: 1.0,
            views: vec![View::Front],
            repeats: 2,
            seed: 1,
            size: (640, 480),
            photos: None,
        }
    }
}

/// The extensions a photograph may have (in any case), in the order they are looked for.
const PHOTO_EXTENSIONS: [&str; 3] = ["png", "jpg", "jpeg"];

/// The photograph of each emotion found in `folder`, read and scaled to `height`.
fn photographs(
    folder: &Path,
    classes: &[String],
    height: u32,
) -> Result<BTreeMap<String, RgbImage>> {
    if !folder.is_dir() {
        return Err(Error::input(format!(
            "{}: --photos must be a folder of photographs named after the emotions",
            folder.display()
        )));
    }
    // the folder's files: stem, extension in lower case, path
    let files: Vec<(String, String, PathBuf)> = std::fs::read_dir(folder)
        .map_err(|e| Error::input(format!("{}: cannot read: {e}", folder.display())))?
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            let stem = path.file_stem()?.to_str()?.to_string();
            let ext = path.extension()?.to_str()?.to_ascii_lowercase();
            path.is_file().then_some((stem, ext, path))
        })
        .collect();
    let mut found = BTreeMap::new();
    for c in classes {
        let Some(path) = PHOTO_EXTENSIONS.iter().find_map(|e| {
            let mut named: Vec<&PathBuf> = files
                .iter()
                .filter(|(stem, ext, _)| stem == c && ext == e)
                .map(|f| &f.2)
                .collect();
            named.sort(); // happiness.JPG before happiness.jpg, whatever the folder's order
            named.first().map(|p| (*p).clone())
        }) else {
            continue;
        };
        let img = image::open(&path)
            .map_err(|e| {
                Error::input(format!(
                    "{}: not a PNG or JPEG photograph: {e}",
                    path.display()
                ))
            })?
            .to_rgb8();
        if img.width() == 0 || img.height() == 0 {
            return Err(Error::input(format!("{}: an empty image", path.display())));
        }
        let width = ((img.width() as f64 * height as f64 / img.height() as f64).round() as u32)
            .clamp(1, 4 * height);
        let scaled =
            image::imageops::resize(&img, width, height, image::imageops::FilterType::Triangle);
        found.insert(c.clone(), scaled);
    }
    if found.len() < 2 {
        return Err(Error::input(format!(
            "{}: found photographs for {} of the emotions; name at least two after them ({}), as .png or .jpg",
            folder.display(),
            found.len(),
            classes.join(", ")
        )));
    }
    Ok(found)
}

/// The render with the photograph on its right, 16 pixels apart on the render's background.
fn beside(render: &RgbImage, photo: &RgbImage) -> RgbImage {
    let gap = 16;
    let bg = *render.get_pixel(0, 0);
    let mut out = RgbImage::from_pixel(render.width() + gap + photo.width(), render.height(), bg);
    image::imageops::replace(&mut out, render, 0, 0);
    image::imageops::replace(&mut out, photo, (render.width() + gap) as i64, 0);
    out
}

/// One trial: the emotion shown, its view, and the photograph's emotion beside it.
struct Trial {
    class: String,
    view: View,
    photo: Option<String>,
}

/// Write the emotion test into `folder` (see the module's description). Returns the number
/// of stills and the names people answer with.
pub fn emotion_stimuli(
    character: &Character,
    folder: &Path,
    test: &EmotionTest,
) -> Result<(usize, Vec<String>)> {
    if !(0.0..=1.0).contains(&test.intensity) || test.views.is_empty() || test.repeats == 0 {
        return Err(Error::input(
            "the emotion test needs an intensity 0..1, at least one view and one repeat",
        ));
    }
    let expressions = &character.expressions;
    let classes: Vec<String> = expressions.emotions.keys().cloned().collect();
    let photos = match &test.photos {
        Some(dir) => photographs(dir, &classes, test.size.1)?,
        None => BTreeMap::new(),
    };
    let mut rng = oris_speech::timeline::rng::Rng::new(test.seed);
    let mut trials = Vec::new();
    for class in &classes {
        for &view in &test.views {
            for r in 0..test.repeats {
                let photo = if !photos.contains_key(class) {
                    None
                } else if r % 2 == 0 {
                    Some(class.clone())
                } else {
                    let others: Vec<&String> = photos.keys().filter(|k| *k != class).collect();
                    let k = ((rng.uniform() * others.len() as f64) as usize).min(others.len() - 1);
                    Some(others[k].clone())
                };
                trials.push(Trial {
                    class: class.clone(),
                    view,
                    photo,
                });
            }
        }
    }
    for i in (1..trials.len()).rev() {
        let j = ((rng.uniform() * (i + 1) as f64) as usize).min(i);
        trials.swap(i, j);
    }
    let (w, h) = test.size;
    let opts = character.render_options(w, h);
    crate::evaluate::all_or_nothing(folder, |written| {
        let mut key = String::from("stimulus,class,intensity,view,photo\n");
        let mut sheet = String::from("subject,stimulus,answer,same\n");
        for (n, t) in trials.iter().enumerate() {
            let posture = expressions.emotion(&t.class, test.intensity)?;
            let positions = character
                .field
                .evaluate(&character.rig, &posture.to_pose(&character.rig));
            let camera = character.camera(t.view, opts.aspect(), Framing::Face);
            let mut img = render(&character.face.mesh, &positions, &camera, &opts);
            if let Some(p) = &t.photo {
                img = beside(&img, &photos[p]);
            }
            let name = format!("stimulus_{:02}.png", n + 1);
            let path = folder.join(&name);
            write_png(&img, &path)?;
            written.push(path);
            key += &format!(
                "{name},{},{},{},{}\n",
                t.class,
                test.intensity,
                t.view.name(),
                t.photo.as_deref().unwrap_or("")
            );
            sheet += &format!("S1,{name},,\n");
        }
        let files = [
            ("key.csv", key),
            ("responses.csv", sheet),
            ("classes.txt", classes.join("\n") + "\n"),
            (
                "instructions.txt",
                instructions(&classes, !photos.is_empty()),
            ),
        ];
        for (file, text) in files {
            let path = folder.join(file);
            write_atomic(&path, text.as_bytes())?;
            written.push(path);
        }
        Ok((trials.len(), classes.clone()))
    })
}

fn instructions(classes: &[String], photos: bool) -> String {
    let mut s = format!(
        "Emotion recognition test (oris evaluate stimuli --test emotions)\n\n\
         Show each stimulus_NN.png in turn, in the order of their numbers. For each, the subject \
         names the expression of the rendered face (on the left) with one of these words:\n  {}\n\
         and writes it in the `answer` column of responses.csv (one row per subject and \
         stimulus; copy the rows for each subject and change the subject column).\n",
        classes.join(", ")
    );
    if photos {
        s +=
            "\nWhere a photograph stands on the right, the subject also says whether it shows the \
              same expression as the render: `yes` or `no` in the `same` column (leave it empty \
              where there is no photograph).\n";
    }
    s += "\nThen: oris evaluate score --key key.csv --responses responses.csv\n";
    s
}
