//! The lip-trajectory plot of Edge & Maddock's figure 8: inner-lip opening and lip width over
//! time (face-relative), the phoneme labels along the time axis. SVG written by hand (a few
//! elements), PNG drawn with the same layout and the renderer's bitmap font.

use crate::character::Character;
use crate::performance::Performance;
use image::{Rgb, RgbImage};
use oris_face::measure::measure;

/// What the plot shows: the lips over time and the phones.
pub struct LipTrack {
    /// Frame times (seconds).
    pub times: Vec<f64>,
    /// Inner-lip opening per frame (face-relative).
    pub opening: Vec<f32>,
    /// Lip width per frame (face-relative).
    pub width: Vec<f32>,
    /// (start, end, label) of each phone.
    pub phones: Vec<(f64, f64, String)>,
    /// Seconds.
    pub duration: f64,
}

impl LipTrack {
    /// Measure the lips of every frame of a performance.
    pub fn of(character: &Character, performance: &Performance) -> LipTrack {
        let (face, rig, field) = (&character.face, &character.rig, &character.field);
        let anim = &performance.animation;
        let mut track = LipTrack {
            times: anim.times.clone(),
            opening: vec![],
            width: vec![],
            phones: vec![],
            duration: performance.duration,
        };
        let mut buf = Vec::new();
        for p in &anim.poses {
            field.evaluate_into(rig, p, &mut buf);
            let m = measure(face, rig, &buf);
            track.opening.push(m.lip_opening);
            track.width.push(m.lip_width);
        }
        track.phones = performance
            .phones
            .iter()
            .filter(|p| p.code != "_")
            .map(|p| (p.start, p.end, p.code.clone()))
            .collect();
        track
    }
}

const W: f64 = 1200.0;
const H: f64 = 420.0;
const LEFT: f64 = 70.0;
const RIGHT: f64 = 20.0;
const TOP: f64 = 40.0;
const BOTTOM: f64 = 80.0;

struct Axes {
    t1: f64,
    y_max: f64,
}

impl Axes {
    fn x(&self, t: f64) -> f64 {
        LEFT + (W - LEFT - RIGHT) * t / self.t1.max(1e-9)
    }
    fn y(&self, v: f64) -> f64 {
        TOP + (H - TOP - BOTTOM) * (1.0 - v / self.y_max)
    }
}

fn axes(track: &LipTrack) -> Axes {
    let m = track
        .opening
        .iter()
        .chain(&track.width)
        .copied()
        .fold(0.0f32, f32::max) as f64;
    Axes {
        t1: track.duration.max(1e-3),
        y_max: ((m * 1.15) / 0.05).ceil().max(1.0) * 0.05,
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The plot as SVG text.
pub fn svg(track: &LipTrack, title: &str) -> String {
    let ax = axes(track);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{W}\" height=\"{H}\" viewBox=\"0 0 {W} {H}\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{LEFT}\" y=\"22\" font-size=\"15\">{}</text>\n",
        escape(title)
    );
    let (x0, x1, yb) = (ax.x(0.0), ax.x(ax.t1), ax.y(0.0));
    s += &format!("<line x1=\"{x0:.1}\" y1=\"{yb:.1}\" x2=\"{x1:.1}\" y2=\"{yb:.1}\" stroke=\"black\"/>\n<line x1=\"{x0:.1}\" y1=\"{:.1}\" x2=\"{x0:.1}\" y2=\"{yb:.1}\" stroke=\"black\"/>\n", ax.y(ax.y_max));
    let mut v = 0.0;
    while v <= ax.y_max + 1e-9 {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">{v:.2}</text>\n",
            LEFT - 6.0,
            ax.y(v) + 4.0
        );
        v += 0.05;
    }
    for (a, b, label) in &track.phones {
        s += &format!(
            "<line x1=\"{0:.1}\" y1=\"{1:.1}\" x2=\"{0:.1}\" y2=\"{2:.1}\" stroke=\"#ccc\"/>\n",
            ax.x(*a),
            yb,
            yb + 18.0
        );
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n",
            ax.x(0.5 * (a + b)),
            yb + 16.0,
            escape(label)
        );
    }
    let mut t = 0.0;
    while t <= ax.t1 + 1e-9 {
        s += &format!(
            "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\" fill=\"#555\">{t:.1} s</text>\n",
            ax.x(t),
            yb + 40.0
        );
        t += if ax.t1 > 20.0 {
            5.0
        } else if ax.t1 > 4.0 {
            1.0
        } else {
            0.5
        };
    }
    for (series, colour, name, dy) in [
        (&track.opening, "#c0392b", "inner-lip opening", 0.0),
        (&track.width, "#2c6fbb", "lip width", 16.0),
    ] {
        let pts: Vec<String> = track
            .times
            .iter()
            .zip(series.iter())
            .map(|(t, v)| format!("{:.1},{:.1}", ax.x(*t), ax.y(*v as f64)))
            .collect();
        s += &format!(
            "<polyline fill=\"none\" stroke=\"{colour}\" stroke-width=\"2\" points=\"{}\"/>\n",
            pts.join(" ")
        );
        s += &format!("<text x=\"{:.1}\" y=\"{:.1}\" fill=\"{colour}\">{name} (fraction of face height)</text>\n", W - 330.0, TOP + dy);
    }
    s.push_str("</svg>\n");
    s
}

fn line(img: &mut RgbImage, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3], width: f64) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()) * 2.0).ceil().max(1.0) as usize;
    for i in 0..=n {
        let t = i as f64 / n as f64;
        let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
        let r = width / 2.0;
        for yy in (y - r).floor() as i64..=(y + r).ceil() as i64 {
            for xx in (x - r).floor() as i64..=(x + r).ceil() as i64 {
                if xx >= 0 && yy >= 0 && (xx as u32) < img.width() && (yy as u32) < img.height() {
                    let d = ((xx as f64 + 0.5 - x).powi(2) + (yy as f64 + 0.5 - y).powi(2)).sqrt();
                    let a = (r + 0.5 - d).clamp(0.0, 1.0);
                    if a > 0.0 {
                        let p = img.get_pixel_mut(xx as u32, yy as u32);
                        for (v, &ck) in p.0.iter_mut().zip(&c) {
                            *v = (*v as f64 * (1.0 - a) + ck as f64 * a).round() as u8;
                        }
                    }
                }
            }
        }
    }
}

/// The plot as an image.
pub fn png(track: &LipTrack, title: &str) -> RgbImage {
    let ax = axes(track);
    let mut img = RgbImage::from_pixel(W as u32, H as u32, Rgb([255, 255, 255]));
    let text = |img: &mut RgbImage, s: &str, x: f64, y: f64| {
        oris_render::sheet::draw_text(img, s, x.max(0.0) as u32, y.max(0.0) as u32, 1150)
    };
    text(&mut img, title, LEFT, 8.0);
    let yb = ax.y(0.0);
    line(&mut img, (ax.x(0.0), yb), (ax.x(ax.t1), yb), [0, 0, 0], 1.0);
    line(
        &mut img,
        (ax.x(0.0), ax.y(ax.y_max)),
        (ax.x(0.0), yb),
        [0, 0, 0],
        1.0,
    );
    let mut v = 0.0;
    while v <= ax.y_max + 1e-9 {
        text(&mut img, &format!("{v:.2}"), 8.0, ax.y(v) - 8.0);
        v += 0.05;
    }
    for (a, b, label) in &track.phones {
        line(
            &mut img,
            (ax.x(*a), yb),
            (ax.x(*a), yb + 18.0),
            [200, 200, 200],
            1.0,
        );
        let w = 16.0 * label.chars().count() as f64 / 2.0;
        text(&mut img, label, ax.x(0.5 * (a + b)) - w / 2.0, yb + 22.0);
    }
    for (series, colour) in [
        (&track.opening, [192, 57, 43]),
        (&track.width, [44, 111, 187]),
    ] {
        for k in 1..track.times.len() {
            line(
                &mut img,
                (ax.x(track.times[k - 1]), ax.y(series[k - 1] as f64)),
                (ax.x(track.times[k]), ax.y(series[k] as f64)),
                colour,
                2.0,
            );
        }
    }
    text(
        &mut img,
        "red: inner-lip opening   blue: lip width   (fraction of face height)",
        LEFT,
        H - 30.0,
    );
    img
}
