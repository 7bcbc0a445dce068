//! Sinks: where a performance goes. Each sink writes one output from the character and the
//! performance; it knows nothing of where the speech came from.
//!
//! Contract: [`Sink::check`] looks at everything a sink can refuse (a file extension, a
//! setting) without writing, so a front end checks every sink before any work; then
//! [`Sink::write`] writes the whole output atomically (a temporary file renamed into place)
//! or fails naming the path. The sinks here: muscle [`Curves`] (CSV, JSON), the [`LipPlot`]
//! (SVG, PNG) and [`Video`] (MP4 and other containers through ffmpeg, or PNG frames).
//! Others (glTF, engine curves) implement the same trait.

use crate::character::Character;
use crate::curves;
use crate::error::{Error, Result, Staged};
use crate::performance::Performance;
use crate::plot::{self, LipTrack};
use crate::video::{VideoJob, VideoReport, VideoSettings};
use std::path::{Path, PathBuf};

/// An output of a performance.
pub trait Sink {
    /// The file (or folder) it writes.
    fn path(&self) -> &Path;

    /// Refuse what cannot be written, before any work. The default accepts everything.
    fn check(&self) -> Result<()> {
        Ok(())
    }

    /// Write the output's files into `staged`, to be renamed into place when the run
    /// commits ([`Staged::commit`]). The video cannot wait: its encoder renames its own file
    /// when it finishes, so a run stages every other output first and commits after it.
    fn stage(
        &mut self,
        character: &Character,
        performance: &Performance,
        staged: &mut Staged,
    ) -> Result<()>;

    /// Write the output now: [`Sink::stage`], then commit.
    fn write(&mut self, character: &Character, performance: &Performance) -> Result<()> {
        let mut staged = Staged::new();
        self.stage(character, performance, &mut staged)?;
        staged.commit()
    }
}

fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}

/// The format of a curves file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveFormat {
    /// `time` and one column per control.
    Csv,
    /// `fps`, `controls`, `frames`.
    Json,
}

/// Every control's value per frame.
#[derive(Clone, Debug)]
pub struct Curves {
    path: PathBuf,
    format: Option<CurveFormat>,
}

impl Curves {
    /// Curves to `path`, the format from its extension (.csv or .json).
    pub fn new(path: impl Into<PathBuf>) -> Curves {
        let path = path.into();
        let format = match extension(&path).as_deref() {
            Some("csv") => Some(CurveFormat::Csv),
            Some("json") => Some(CurveFormat::Json),
            _ => None,
        };
        Curves { path, format }
    }

    /// The curves as text.
    pub fn text(format: CurveFormat, character: &Character, performance: &Performance) -> String {
        match format {
            CurveFormat::Csv => curves::csv(&character.rig, &performance.animation),
            CurveFormat::Json => curves::json(&character.rig, &performance.animation),
        }
    }
}

impl Sink for Curves {
    fn path(&self) -> &Path {
        &self.path
    }

    fn check(&self) -> Result<()> {
        match self.format {
            Some(_) => Ok(()),
            None => Err(Error::input(format!(
                "{}: --curves must end in .csv or .json",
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
        let format = self.format.expect("checked");
        staged.bytes(
            &self.path,
            Curves::text(format, character, performance).as_bytes(),
        )
    }
}

/// The lip trajectory over time with the phones (the paper's figure 8), SVG or PNG.
#[derive(Clone, Debug)]
pub struct LipPlot {
    path: PathBuf,
}

impl LipPlot {
    /// A plot to `path` (.svg or .png).
    pub fn new(path: impl Into<PathBuf>) -> LipPlot {
        LipPlot { path: path.into() }
    }
}

impl Sink for LipPlot {
    fn path(&self) -> &Path {
        &self.path
    }

    fn check(&self) -> Result<()> {
        match extension(&self.path).as_deref() {
            Some("svg" | "png") => Ok(()),
            _ => Err(Error::input(format!(
                "{}: --plot must end in .svg or .png",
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
        let track = LipTrack::of(character, performance);
        let name = &performance.name;
        let short = Path::new(name)
            .file_name()
            .and_then(|f| f.to_str())
            .unwrap_or(name);
        let title = format!("oris: lip trajectory of {short}");
        if extension(&self.path).as_deref() == Some("svg") {
            staged.bytes(&self.path, plot::svg(&track, &title).as_bytes())
        } else {
            staged.png(&plot::png(&track, &title), &self.path)
        }
    }
}

/// The rendered performance: a video with the speech's audio (.mp4, .mov, .mkv, .m4v), or
/// PNG frames in a folder with the audio beside them as WAV (also when ffmpeg is missing).
pub struct Video<'a> {
    path: PathBuf,
    settings: VideoSettings,
    audio: Option<(&'a oris_media::Audio, &'a Path)>,
    progress: Box<dyn FnMut(usize) + 'a>,
    report: Option<VideoReport>,
    cancel: Option<&'a std::sync::atomic::AtomicBool>,
    started: Option<oris_media::VideoEncoder>,
}

impl<'a> Video<'a> {
    /// A video of the performance to `path`, drawn as the settings say, with this audio.
    pub fn new(
        path: impl Into<PathBuf>,
        settings: VideoSettings,
        audio: Option<(&'a oris_media::Audio, &'a Path)>,
    ) -> Video<'a> {
        Video {
            path: path.into(),
            settings,
            audio,
            progress: Box::new(|_| {}),
            report: None,
            cancel: None,
            started: None,
        }
    }

    /// Write into this encoder, started by [`crate::video::start_early`] while the speech
    /// was being made (one made for another video is stopped and a matching one started).
    pub fn started(mut self, encoder: Option<oris_media::VideoEncoder>) -> Video<'a> {
        self.started = encoder;
        self
    }

    /// Stop between frames, removing the unfinished output, once `flag` is set.
    pub fn cancel_on(mut self, flag: &'a std::sync::atomic::AtomicBool) -> Video<'a> {
        self.cancel = Some(flag);
        self
    }

    /// Call `f` with the number of frames written so far, as they are written.
    pub fn on_progress(mut self, f: impl FnMut(usize) + 'a) -> Video<'a> {
        self.progress = Box::new(f);
        self
    }

    /// What the last write did.
    pub fn report(&self) -> Option<&VideoReport> {
        self.report.as_ref()
    }
}

impl Sink for Video<'_> {
    fn path(&self) -> &Path {
        &self.path
    }

    fn check(&self) -> Result<()> {
        crate::video::check_output_path(&self.path)?;
        self.settings.check()
    }

    /// Renders and encodes at once (its file is renamed into place by the encoder); nothing
    /// goes into `staged`.
    fn stage(
        &mut self,
        character: &Character,
        performance: &Performance,
        _staged: &mut Staged,
    ) -> Result<()> {
        self.check()?;
        let mut job = VideoJob::new(character, &self.settings);
        if let Some(flag) = self.cancel {
            job = job.cancel_on(flag);
        }
        let report = match self.started.take() {
            Some(e) => job.write_started(
                &self.path,
                &performance.animation,
                self.audio,
                e,
                &mut self.progress,
            ),
            None => job.write(
                &self.path,
                &performance.animation,
                self.audio,
                &mut self.progress,
            ),
        }?;
        self.report = Some(report);
        Ok(())
    }
}
