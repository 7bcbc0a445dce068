//! The `oris` binary end to end: outputs, determinism, exit codes and error messages.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn oris(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oris"))
        .args(args)
        .output()
        .expect("run oris")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("oris-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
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
