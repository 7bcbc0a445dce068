//! `oris evaluate stimuli --test emotions` and its scoring: the emotion recognition test
//! people take (stills of every emotion, optionally beside photographs), checked with
//! numbers: what is written, that it repeats itself, the photographs' pairing, the scores.

mod common;
use common::{oris, stderr};
use std::path::{Path, PathBuf};
use std::process::Output;

fn tmp(name: &str) -> PathBuf {
    common::scratch("emotion_test", name)
}

/// key.csv's rows: stimulus, class, intensity, view, photo.
fn key(dir: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(dir.join("key.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

/// Stand-ins for the experimenter's photographs: a PNG for happiness (100 x 50) and a JPEG
/// for anger (60 x 60, named in capitals as cameras do), and a text file that is not one of the emotions.
fn photographs(dir: &Path) {
    std::fs::create_dir_all(dir).unwrap();
    image::RgbImage::from_pixel(100, 50, image::Rgb([200, 40, 40]))
        .save(dir.join("happiness.png"))
        .unwrap();
    image::RgbImage::from_pixel(60, 60, image::Rgb([40, 40, 200]))
        .save(dir.join("anger.JPG"))
        .unwrap();
    std::fs::write(dir.join("notes.txt"), "not a photograph").unwrap();
}

fn score(dir: &Path, responses: &str, stem: &str) -> Output {
    let resp = dir.join(format!("{stem}-responses.csv"));
    std::fs::write(&resp, responses).unwrap();
    oris(&[
        "evaluate",
        "score",
        "--key",
        dir.join("key.csv").to_str().unwrap(),
        "--responses",
        resp.to_str().unwrap(),
        "-o",
        dir.join(stem).to_str().unwrap(),
    ])
}

#[test]
fn the_emotion_test_shows_every_emotion_and_scores_the_names_given() {
    let dir = tmp("plain");
    let _ = std::fs::remove_dir_all(&dir);
    let args = |out: &Path| -> Vec<String> {
        [
            "evaluate",
            "stimuli",
            "--test",
            "emotions",
            "--repeats",
            "1",
            "--views",
            "front,three-quarter",
            "--size",
            "80x60",
            "-o",
            out.to_str().unwrap(),
        ]
        .map(String::from)
        .to_vec()
    };
    let run = |out: &Path| {
        let a = args(out);
        let o = oris(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run(&dir);
    let rows = key(&dir);
    // eight emotions (neutral and contempt included) from two views, once each
    assert_eq!(rows.len(), 16);
    let classes = std::fs::read_to_string(dir.join("classes.txt")).unwrap();
    let classes: Vec<&str> = classes.lines().collect();
    assert_eq!(
        classes,
        [
            "anger",
            "contempt",
            "disgust",
            "fear",
            "happiness",
            "neutral",
            "sadness",
            "surprise"
        ]
    );
    for c in &classes {
        let views: Vec<&str> = rows
            .iter()
            .filter(|r| r[1] == *c)
            .map(|r| r[3].as_str())
            .collect();
        assert_eq!(views.len(), 2, "{c}");
        assert!(
            views.contains(&"front") && views.contains(&"three-quarter"),
            "{c}"
        );
    }
    for r in &rows {
        let img = image::open(dir.join(&r[0])).unwrap();
        assert_eq!((img.width(), img.height()), (80, 60), "{}", r[0]);
        assert_eq!(r[4], "", "no photographs asked for");
    }
    // the order is shuffled, and the same seed gives the same bytes
    let order: Vec<&str> = rows.iter().map(|r| r[1].as_str()).collect();
    let mut sorted = order.clone();
    sorted.sort();
    assert_ne!(order, sorted);
    let again = tmp("plain-again");
    let _ = std::fs::remove_dir_all(&again);
    run(&again);
    for f in [
        "key.csv",
        "responses.csv",
        "stimulus_01.png",
        "stimulus_16.png",
    ] {
        assert_eq!(
            std::fs::read(dir.join(f)).unwrap(),
            std::fs::read(again.join(f)).unwrap(),
            "{f}"
        );
    }
    // answers: all right but fear, named surprise twice; one row left unanswered
    let mut responses = String::from("subject,stimulus,answer,same\n");
    for (i, r) in rows.iter().enumerate() {
        let answer = match r[1].as_str() {
            _ if i == 0 => "",
            "fear" => "surprise",
            c => c,
        };
        responses += &format!("S1,{},{answer},\n", r[0]);
    }
    let o = score(&dir, &responses, "cm");
    assert!(o.status.success(), "{}", stderr(&o));
    let cm = std::fs::read_to_string(dir.join("cm.csv")).unwrap();
    let line = |c: &str| {
        cm.lines()
            .find(|l| l.starts_with(&format!("{c},")))
            .unwrap()
            .to_string()
    };
    // columns: anger, contempt, disgust, fear, happiness, neutral, sadness, surprise
    assert_eq!(line("fear"), "fear,0.0,0.0,0.0,0.0,0.0,0.0,0.0,100.0");
    assert_eq!(
        line("happiness"),
        "happiness,0.0,0.0,0.0,0.0,100.0,0.0,0.0,0.0"
    );
    assert!(String::from_utf8_lossy(&o.stdout).contains("fear 0%"));
    // the plot leaves room for the names: every circle right of the row labels' column
    // (the longest name, "happiness", needs about 70 pixels at 14 px)
    let svg = std::fs::read_to_string(dir.join("cm.svg")).unwrap();
    let leftmost = svg
        .split("<circle cx=\"")
        .skip(1)
        .map(|r| r.split('"').next().unwrap().parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(leftmost > 80.0 + 28.0, "{leftmost}");
    assert!(
        svg.contains("text-anchor=\"end\">happiness</text>"),
        "{svg}"
    );
    // an answer that is not an emotion names the file, the line and the classes
    let o = score(
        &dir,
        &format!("subject,stimulus,answer\nS1,{},joy\n", rows[0][0]),
        "bad",
    );
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("bad-responses.csv:2") && e.contains("'joy'") && e.contains("happiness"),
        "{e}"
    );
    // "same" without a photograph is refused
    let o = score(
        &dir,
        &format!(
            "subject,stimulus,answer,same\nS1,{},anger,yes\n",
            rows[0][0]
        ),
        "nophoto",
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("has no photograph"), "{}", stderr(&o));
}

#[test]
fn beside_photographs_half_the_stills_match_and_same_answers_are_tallied() {
    let (dir, photos) = (tmp("photos"), tmp("photos-in"));
    let _ = std::fs::remove_dir_all(&dir);
    photographs(&photos);
    let o = oris(&[
        "evaluate",
        "stimuli",
        "--test",
        "emotions",
        "--repeats",
        "4",
        "--size",
        "80x60",
        "--photos",
        photos.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = key(&dir);
    assert_eq!(rows.len(), 32);
    for r in &rows {
        let img = image::open(dir.join(&r[0])).unwrap();
        let width = match r[4].as_str() {
            "" => 80,
            // the render, 16 pixels, the photograph scaled to the render's height
            "happiness" => 80 + 16 + 120,
            "anger" => 80 + 16 + 60,
            p => panic!("photograph of {p}"),
        };
        assert_eq!((img.width(), img.height()), (width, 60), "{r:?}");
        let expected_photo = ["happiness", "anger"].contains(&r[1].as_str());
        assert_eq!(r[4].is_empty(), !expected_photo, "{r:?}");
    }
    // happiness and anger: 2 of their 4 stills beside their own photograph, 2 beside the
    // other's (the only other photograph)
    for (c, other) in [("happiness", "anger"), ("anger", "happiness")] {
        let own = rows.iter().filter(|r| r[1] == c && r[4] == c).count();
        let others = rows.iter().filter(|r| r[1] == c && r[4] == other).count();
        assert_eq!((own, others), (2, 2), "{c}");
    }
    // "same": yes beside every matching photograph, and yes once beside a different one
    let mut responses = String::from("subject,stimulus,answer,same\n");
    let mut said_yes_to_different = false;
    for r in &rows {
        let same = if r[4].is_empty() {
            ""
        } else if r[4] == r[1] {
            "yes"
        } else if r[1] == "happiness" && !said_yes_to_different {
            said_yes_to_different = true;
            "Yes"
        } else {
            "no"
        };
        responses += &format!("S1,{},{},{same}\n", r[0], r[1]);
    }
    let o = score(&dir, &responses, "cm");
    assert!(o.status.success(), "{}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        out.contains("happiness: same for 2 of 2 matching photographs, 1 of 2 different"),
        "{out}"
    );
    assert!(
        out.contains("anger: same for 2 of 2 matching photographs, 0 of 2 different"),
        "{out}"
    );
    let bad = responses.replacen(",yes\n", ",maybe\n", 1);
    let o = score(&dir, &bad, "maybe");
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("same must be yes or no, found 'maybe'"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_photograph_folder_without_photographs_of_the_emotions_is_refused_and_nothing_is_written() {
    let (dir, photos) = (tmp("refused"), tmp("refused-in"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&photos).unwrap();
    std::fs::write(photos.join("joy.png"), "x").unwrap();
    std::fs::write(photos.join("anger.png"), "not a png").unwrap();
    let run = || {
        oris(&[
            "evaluate",
            "stimuli",
            "--test",
            "emotions",
            "--size",
            "80x60",
            "--photos",
            photos.to_str().unwrap(),
            "-o",
            dir.to_str().unwrap(),
        ])
    };
    let o = run();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("anger.png: not a PNG or JPEG photograph"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.exists(), "the folder was left behind");
    // the viseme test takes no photographs
    let o = oris(&[
        "evaluate",
        "stimuli",
        "--photos",
        photos.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("are for --test emotions"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.exists());
    std::fs::remove_file(photos.join("anger.png")).unwrap();
    let o = run();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("found photographs for 0 of the emotions"),
        "{}",
        stderr(&o)
    );
    assert!(!dir.exists());
}
