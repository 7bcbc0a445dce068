//! Hostile input: numbers that no data file may hold, outputs that would overwrite their
//! inputs. Each is refused with exit 2, a message naming the file and the reason, and the
//! files left as they were.

use std::path::PathBuf;
use std::process::{Command, Output};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oris-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oris"))
        .args(args)
        .output()
        .unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn refused(o: &Output, needles: &[&str]) {
    assert_eq!(o.status.code(), Some(2), "{}", err(o));
    assert!(!err(o).contains("panicked"), "{}", err(o));
    for n in needles {
        assert!(err(o).contains(n), "'{n}' not in: {}", err(o));
    }
}

/// A copy of a repository file with one line replaced.
fn edited(rel: &str, from: &str, to: &str, name: &str) -> String {
    let text = std::fs::read_to_string(repo(rel)).unwrap();
    assert!(text.contains(from), "{from}");
    let p = tmp(name);
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn numbers_that_no_data_file_may_hold_are_refused_with_file_line_and_entry() {
    let visemes = edited(
        "crates/oris-speech/assets/visemes/dectalk.toml",
        "muscles = { jaw = 0.64,",
        "muscles = { jaw = nan,",
        "nan_visemes.toml",
    );
    refused(
        &run(&["measure", "--visemes", &visemes]),
        &["nan_visemes.toml", "line 42", "viseme.aa.muscles.jaw"],
    );
    let rig = edited(
        "crates/oris-face/assets/rigs/default.toml",
        "max_yaw_deg = 30",
        "max_yaw_deg = 1e30",
        "huge_rig.toml",
    );
    refused(
        &run(&["muscles", "--rig", &rig]),
        &["huge_rig.toml", "line 185", "max_yaw_deg"],
    );
    let desc = edited(
        "crates/oris-face/assets/mediapipe/face.toml",
        "radius = 1.25",
        "radius = nan",
        "nan_face.toml",
    );
    let mesh = repo("data/mediapipe/canonical_face_model.obj");
    refused(
        &run(&[
            "muscles",
            "--face",
            mesh.to_str().unwrap(),
            "--description",
            &desc,
        ]),
        &["nan_face.toml", "line 117", "radius"],
    );
    for v in ["ay:5", "ay:nan", "ay:-0.5"] {
        refused(&run(&["measure", "--viseme", v]), &["--viseme", v]);
    }
    refused(
        &run(&["measure", "-m", "jaw=nan"]),
        &["jaw=nan", "not a number"],
    );
}

#[test]
fn an_output_that_is_an_input_is_refused_and_the_input_kept() {
    let tg = tmp("t.TextGrid");
    std::fs::copy(repo("data/speech/bobby_phones.TextGrid"), &tg).unwrap();
    let before = std::fs::read(&tg).unwrap();
    let t = tg.to_str().unwrap();
    refused(
        &run(&["animate", "-t", t, "--curves", t]),
        &["this output is the input"],
    );
    // the same file by another spelling
    let other = format!("{}/./t.TextGrid", tg.parent().unwrap().display());
    refused(
        &run(&["animate", "-t", t, "-o", &other]),
        &["this output is the input"],
    );
    assert_eq!(std::fs::read(&tg).unwrap(), before);
    // two outputs that are one file
    let c = tmp("c.csv");
    let c = c.to_str().unwrap();
    refused(
        &run(&["animate", "-t", t, "--curves", c, "-o", c]),
        &["are one file"],
    );
    assert!(!std::path::Path::new(c).exists());
}
