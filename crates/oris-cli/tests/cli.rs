//! The `oris` binary end to end: outputs, determinism, exit codes and error messages.

mod common;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn oris(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oris"))
        .args(args)
        .output()
        .expect("run oris")
}

fn tmp(name: &str) -> PathBuf {
    common::scratch("cli", name)
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn png_size(path: &Path) -> (u32, u32) {
    let img = image::open(path).unwrap();
    (img.width(), img.height())
}

#[test]
fn pose_renders_the_same_bytes_twice() {
    let (a, b) = (tmp("a.png"), tmp("b.png"));
    for out in [&a, &b] {
        let o = oris(&[
            "pose",
            "--muscle",
            "zygomatic_major_left=0.8",
            "--muscle",
            "jaw=0.5",
            "--view",
            "three-quarter",
            "--size",
            "200x160",
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    assert_eq!(png_size(&a), (200, 160));
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // a different pose gives a different picture
    let c = tmp("c.png");
    assert!(oris(&[
        "pose",
        "--size",
        "200x160",
        "--view",
        "three-quarter",
        "-o",
        c.to_str().unwrap()
    ])
    .status
    .success());
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());
}

#[test]
fn bad_input_is_named_exits_2_and_writes_nothing() {
    let out = tmp("never.png");
    let o = oris(&[
        "pose",
        "--muscle",
        "zygomatic_major_lft=0.8",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("unknown control 'zygomatic_major_lft'")
            && stderr(&o).contains("zygomatic_major_left"),
        "{}",
        stderr(&o)
    );
    let o = oris(&["pose", "--muscle", "jaw=1.5", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("jaw = 1.5: out of range, allowed 0 to 1"),
        "{}",
        stderr(&o)
    );
    let o = oris(&["pose", "--muscle", "jaw", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("expected NAME=VALUE"));
    let o = oris(&["pose", "--view", "top", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("front") && stderr(&o).contains("profile"),
        "{}",
        stderr(&o)
    );
    // a malformed rig file names the file and the line
    let rig = tmp("broken.toml");
    std::fs::write(&rig, "[[linear]]\nname = \"x\"\nzone_deg = \"wide\"\n").unwrap();
    let o = oris(&[
        "pose",
        "--rig",
        rig.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains(&format!("{}: line 3", rig.display())),
        "{}",
        stderr(&o)
    );
    let o = oris(&[
        "pose",
        "--rig",
        "/nonexistent/rig.toml",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("/nonexistent/rig.toml: cannot read"));
    assert!(!out.exists(), "no output file after an error");
    // an unwritable output is a failure of the work (exit 1) and names the path
    let o = oris(&["pose", "--size", "32x32", "-o", "/nonexistent/dir/x.png"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("/nonexistent/dir/x.png"));
}

#[test]
fn muscles_lists_the_25_muscles_and_the_jaw() {
    let o = oris(&["muscles"]);
    assert!(o.status.success());
    let text = String::from_utf8(o.stdout).unwrap();
    let rows = |kind: &str| {
        text.lines()
            .filter(|l| l.split_whitespace().nth(1) == Some(kind))
            .count()
    };
    assert_eq!(rows("linear"), 24);
    assert_eq!(rows("sphincter"), 1);
    assert_eq!(rows("jaw"), 1);
    assert!(
        text.contains("levator_labii_superioris_right") && text.contains("raises the upper lip")
    );
    assert!(text.contains("bone (beyond the paper): brow_ridge: the supraorbital ridge"));
    assert!(
        text.contains("folds (beyond the paper, drawn): glabella: parallel, creases 0.45")
            && text.contains("folds (beyond the paper, drawn): crows_feet_right: fanning out"),
        "{text}"
    );
    assert!(text.contains("skin (beyond the paper): 0.3 cm of tissue bunches outward where a muscle squeezes it (not under frontalis_inner_left, frontalis_inner_right, frontalis_outer_left, frontalis_outer_right)"), "{text}");
}

#[test]
fn muscle_sheet_has_a_tile_per_muscle_and_neutral() {
    let out = tmp("sheet.png");
    let o = oris(&[
        "sheet",
        "muscles",
        "--tile",
        "64",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, h) = png_size(&out);
    // 27 tiles (neutral, 25 muscles, jaw) in 6 columns = 5 rows
    assert!(w >= 6 * 64 && h >= 5 * 64, "{w}x{h}");
    let o = oris(&["sheet", "everything", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn perceptual_evaluation_stimuli_scoring_and_model_observer() {
    let dir = tmp("stimuli");
    let o = oris(&[
        "evaluate",
        "stimuli",
        "-o",
        dir.to_str().unwrap(),
        "--repeats",
        "1",
        "--size",
        "64x48",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let key = std::fs::read_to_string(dir.join("key.csv")).unwrap();
    let rows: Vec<Vec<&str>> = key
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 8);
    let mut classes: Vec<&str> = rows.iter().map(|r| r[1]).collect();
    classes.sort();
    assert_eq!(classes, ["a", "b", "c", "d", "e", "f", "g", "h"]);
    // answers: every stimulus right except the class-h one, answered as f
    let mut responses = String::from("subject,stimulus,answer\n");
    for r in &rows {
        responses += &format!("S1,{},{}\n", r[0], if r[1] == "h" { "f" } else { r[1] });
    }
    let resp = dir.join("filled.csv");
    std::fs::write(&resp, responses).unwrap();
    let stem = dir.join("cm");
    let o = oris(&[
        "evaluate",
        "score",
        "--key",
        dir.join("key.csv").to_str().unwrap(),
        "--responses",
        resp.to_str().unwrap(),
        "-o",
        stem.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let cm = std::fs::read_to_string(dir.join("cm.csv")).unwrap();
    assert!(
        cm.lines()
            .any(|l| l == "a,100.0,0.0,0.0,0.0,0.0,0.0,0.0,0.0"),
        "{cm}"
    );
    assert!(
        cm.lines()
            .any(|l| l == "h,0.0,0.0,0.0,0.0,0.0,100.0,0.0,0.0"),
        "{cm}"
    );
    assert!(std::fs::read_to_string(dir.join("cm.svg"))
        .unwrap()
        .contains("<circle"));
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        format!("subject,stimulus,answer\nS1,{},z\n", rows[0][0]),
    )
    .unwrap();
    let o = oris(&[
        "evaluate",
        "score",
        "--key",
        dir.join("key.csv").to_str().unwrap(),
        "--responses",
        bad.to_str().unwrap(),
        "-o",
        stem.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("bad.csv:2") && stderr(&o).contains("'z'"),
        "{}",
        stderr(&o)
    );
    // the model observer recognises the classes well above chance (1/8) and repeats itself
    let m = dir.join("model");
    let run = || {
        let o = oris(&[
            "evaluate",
            "model",
            "--trials",
            "60",
            "-o",
            m.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read_to_string(dir.join("model.csv")).unwrap()
    };
    let first = run();
    assert_eq!(first, run());
    for (i, line) in first.lines().skip(1).enumerate() {
        let diag: f64 = line.split(',').nth(i + 1).unwrap().parse().unwrap();
        assert!(diag > 50.0, "class row {line}");
    }
}

#[test]
fn another_face_mesh_works_through_its_description_and_bad_ones_are_named() {
    let mesh = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/mediapipe/canonical_face_model.obj");
    assert!(
        mesh.exists(),
        "{} is missing from the repository",
        mesh.display()
    );
    let desc =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../oris-face/assets/mediapipe/face.toml");
    let out = tmp("other_face.png");
    let o = oris(&[
        "pose",
        "--face",
        mesh.to_str().unwrap(),
        "--description",
        desc.to_str().unwrap(),
        "-m",
        "jaw=0.6",
        "--size",
        "96x96",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(png_size(&out), (96, 96));
    let o = oris(&[
        "muscles",
        "--face",
        mesh.to_str().unwrap(),
        "--description",
        desc.to_str().unwrap(),
    ]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("orbicularis_oris"));
    // a description without a landmark face preparation needs, one without a landmark only
    // the rig needs (the embedded rig cannot bind: an input error, not a panic), and one
    // naming a vertex the mesh lacks
    let text = std::fs::read_to_string(&desc).unwrap();
    let with = |name: &str, body: String| {
        let p = tmp(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let rejects = |description: &Path, needles: &[&str]| {
        let o = oris(&[
            "pose",
            "--face",
            mesh.to_str().unwrap(),
            "--description",
            description.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        for n in needles {
            assert!(stderr(&o).contains(n), "'{n}' not in: {}", stderr(&o));
        }
    };
    rejects(
        &with(
            "no_corner.toml",
            text.replace("mouth_corner_left = 291\n", ""),
        ),
        &["no_corner.toml", "mouth_corner_left"],
    );
    rejects(
        &with("no_zygoma.toml", text.replace("zygoma_left = 352\n", "")),
        &["zygomatic_major_left", "zygoma_left", "no_zygoma.toml"],
    );
    rejects(
        &with(
            "far.toml",
            text.replace("nose_tip = 1\n", "nose_tip = 4680\n"),
        ),
        &["far.toml", "nose_tip", "4680"],
    );
    let obj = tmp("bad.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nf 1 2 3\n").unwrap();
    let o = oris(&[
        "pose",
        "--face",
        obj.to_str().unwrap(),
        "--description",
        desc.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("bad.obj:3"), "{}", stderr(&o));
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    use std::process::Stdio;
    // the reader goes away before oris writes (as `oris muscles | head -0`)
    let mut child = Command::new(env!("CARGO_BIN_EXE_oris"))
        .arg("muscles")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
    if Path::new("/dev/full").exists() {
        let o = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "'{}' muscles > /dev/full",
                env!("CARGO_BIN_EXE_oris")
            ))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("cannot write to standard output")
                && !stderr(&o).contains("panicked"),
            "{}",
            stderr(&o)
        );
    }
    // (a standard output closed before start, `oris muscles >&-`, cannot be told from
    // /dev/null: Rust's runtime reopens closed standard descriptors on /dev/null before main)
}

#[test]
fn an_io_reason_is_said_once() {
    let tg =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/speech/bobby_phones.TextGrid");
    let o = oris(&[
        "animate",
        "-t",
        tg.to_str().unwrap(),
        "--curves",
        "/nonexistent-oris-dir/c.csv",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(
        stderr(&o).matches("os error 2").count(),
        1,
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("/nonexistent-oris-dir/c.csv"),
        "{}",
        stderr(&o)
    );
}
