//! The flags that drive other characters (`--gltf`, `--arkit`, `--oculus`, `--audio2face`,
//! `--rhubarb`, `pose --mesh-out`, `sheet basis`): what they write, and that bad ones are
//! refused before anything is written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn data(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/speech")
        .join(name)
        .display()
        .to_string()
}

fn oris(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_oris"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn every_export_is_written_and_no_video_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    let o = oris(
        &[
            "animate",
            "-t",
            &data("mary.TextGrid"),
            "-a",
            &data("mary.wav"),
            "-e",
            "sadness:0.5",
            "--gltf",
            "mary.glb",
            "--arkit",
            "mary.csv",
            "--oculus",
            "mary_oculus.json",
            "--audio2face",
            "mary_a2f.json",
            "--rhubarb",
            "mary.dat",
            "--dat-use-preston-blair",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(
        files(dir.path()),
        [
            "mary.csv",
            "mary.dat",
            "mary.glb",
            "mary.wav",
            "mary_a2f.json",
            "mary_oculus.json"
        ]
    );
    let e = err(&o);
    assert!(e.contains("arkit52 fit of 56 frames leaves"), "{e}");
    assert!(
        e.contains("the muscles cannot make jawForward, jawLeft, jawRight, cheekPuff"),
        "{e}"
    );
    let csv = std::fs::read_to_string(dir.path().join("mary.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 56);
    let dat = std::fs::read_to_string(dir.path().join("mary.dat")).unwrap();
    assert!(dat.starts_with("MohoSwitch1\n1 rest\n"), "{dat}");
    assert!(dat.lines().any(|l| l.ends_with(" MBP")), "{dat}");
    let a2f: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("mary_a2f.json")).unwrap())
            .unwrap();
    assert_eq!(a2f["numPoses"], 52);
    assert_eq!(a2f["numFrames"], 56);
    assert!(a2f["trackPath"].as_str().unwrap().ends_with("mary.wav"));
    let oc: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("mary_oculus.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(oc["basis"], "oculus15");
    assert_eq!(oc["frames"].as_array().unwrap().len(), 56);
    // the first frame is silence: the rest viseme holds most of the weight (visemes have
    // no sadness, so the fit spends a little on shapes that resemble its lowered lip)
    assert!(
        oc["frames"][0]["weights"]["sil"].as_f64().unwrap() > 0.75,
        "{}",
        oc["frames"][0]
    );
}

#[test]
fn a_gltf_beside_its_own_recording_leaves_the_recording_alone() {
    let dir = tempfile::tempdir().unwrap();
    let wav = dir.path().join("bobby.wav");
    std::fs::copy(data("bobby.wav"), &wav).unwrap();
    let before = std::fs::read(&wav).unwrap();
    let o = oris(
        &[
            "animate",
            "-t",
            &data("bobby_phones.TextGrid"),
            "-a",
            "bobby.wav",
            "--gltf",
            "bobby.glb",
            "-q",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::read(&wav).unwrap(), before);
    assert_eq!(files(dir.path()), ["bobby.glb", "bobby.wav"]);
}

#[test]
fn bad_export_options_exit_2_before_anything_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let t = data("bobby_phones.TextGrid");
    for (args, want) in [
        (vec!["--gltf", "x.fbx"], "--gltf must end in .glb or .gltf"),
        (
            vec!["--arkit", "x.txt"],
            "--arkit must end in .csv or .json",
        ),
        (vec!["--oculus", "x.csv"], "--oculus must end in .json"),
        (
            vec!["--rhubarb", "x.mp3"],
            "--rhubarb must end in .tsv, .json, .xml or .dat",
        ),
        (
            vec!["--rhubarb", "x.dat", "--dat-frame-rate", "12"],
            "between 24 and 100",
        ),
        (
            vec!["--rhubarb", "x.tsv", "--extended-shapes", "GQ"],
            "'Q' is not an extended shape",
        ),
        (
            vec!["--gltf", "x.glb", "--basis", "nosuch"],
            "unknown basis 'nosuch'",
        ),
        (
            vec!["--gltf", "x.glb", "--basis", "missing.toml"],
            "missing.toml: cannot read",
        ),
        (
            vec!["--arkit", "x.csv", "--oculus", "x.csv"],
            "are one file",
        ),
        (vec!["--gltf", "x.glb", "--curves", "x.wav"], "are one file"),
        (
            vec![
                "--curves",
                "c.csv",
                "--rhubarb",
                "r.tsv",
                "--cue-rules",
                "nosuch.toml",
            ],
            "nosuch.toml",
        ),
    ] {
        let mut a = vec!["animate", "-t", &t, "-q"];
        a.extend(args.iter().copied());
        let o = oris(&a, dir.path());
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", err(&o));
        assert!(err(&o).contains(want), "{args:?}: {}", err(&o));
        assert!(
            files(dir.path()).is_empty(),
            "{args:?} left {:?}",
            files(dir.path())
        );
    }
}

#[test]
fn a_users_basis_file_drives_the_gltf_and_its_errors_name_the_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("mine.toml"),
        "name = \"mine\"\n[[shape]]\nname = \"open\"\nmuscles = { jaw = 1 }\n[[shape]]\nname = \"smile\"\naus = \"12\"\n",
    )
    .unwrap();
    let o = oris(
        &[
            "animate",
            "-t",
            &data("bobby_phones.TextGrid"),
            "--gltf",
            "b.gltf",
            "--basis",
            "mine.toml",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", err(&o));
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("b.gltf")).unwrap()).unwrap();
    assert_eq!(
        v["meshes"][0]["extras"]["targetNames"],
        serde_json::json!(["open", "smile"])
    );
    std::fs::write(
        dir.path().join("bad.toml"),
        "name = \"bad\"\n[[shape]]\nname = \"open\"\nmuscles = { jaw = 1 }\n\n[[shape]]\nname = \"x\"\nmuscles = { nosuch = 1 }\n",
    )
    .unwrap();
    let o = oris(
        &[
            "animate",
            "-t",
            &data("bobby_phones.TextGrid"),
            "--gltf",
            "c.glb",
            "--basis",
            "bad.toml",
        ],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err(&o).contains("bad.toml: line 6: shape 'x': unknown control 'nosuch'"),
        "{}",
        err(&o)
    );
    assert!(!dir.path().join("c.glb").exists());
}

#[test]
fn pose_writes_the_posed_mesh_and_sheet_shows_a_basis() {
    let dir = tempfile::tempdir().unwrap();
    let o = oris(
        &["pose", "--viseme", "aa", "--mesh-out", "aa.obj"],
        dir.path(),
    );
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(files(dir.path()), ["aa.obj"], "no PNG unless asked");
    let obj = std::fs::read_to_string(dir.path().join("aa.obj")).unwrap();
    let rest = {
        let o = oris(&["pose", "--mesh-out", "rest.obj"], dir.path());
        assert!(o.status.success());
        std::fs::read_to_string(dir.path().join("rest.obj")).unwrap()
    };
    let verts = |s: &str| -> Vec<[f32; 3]> {
        s.lines()
            .filter_map(|l| l.strip_prefix("v "))
            .map(|l| {
                let v: Vec<f32> = l.split(' ').map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2]]
            })
            .collect()
    };
    let (a, r) = (verts(&obj), verts(&rest));
    assert_eq!(a.len(), r.len());
    // the jaw dropped: the lowest point of the posed face is below the rest face's
    let low = |v: &[[f32; 3]]| v.iter().map(|p| p[1]).fold(f32::INFINITY, f32::min);
    assert!(low(&a) < low(&r) - 0.1, "{} vs {}", low(&a), low(&r));
    for m in ["skin", "lips", "teeth", "tongue", "sclera", "iris"] {
        assert!(obj.contains(&format!("usemtl {m}\n")), "{m}");
    }
    let o = oris(
        &["pose", "--viseme", "aa", "--mesh-out", "aa.fbx"],
        dir.path(),
    );
    assert_eq!(o.status.code(), Some(2));
    let o = oris(
        &[
            "sheet",
            "basis",
            "oculus15",
            "--tile",
            "64",
            "--columns",
            "5",
            "-o",
            "oc.png",
        ],
        dir.path(),
    );
    assert!(o.status.success(), "{}", err(&o));
    let img = image::open(dir.path().join("oc.png")).unwrap();
    assert!(img.width() >= 5 * 64);
}

#[test]
fn every_output_is_the_same_bytes_on_one_thread_and_on_three() {
    let tg = data("bobby_phones.TextGrid");
    let wav = data("bobby.wav");
    let have_ffmpeg = Command::new("ffmpeg")
        .arg("-version")
        .output()
        .is_ok_and(|o| o.status.success());
    let video = if have_ffmpeg { "v.mp4" } else { "frames" };
    let mut made: Vec<Vec<(String, Vec<u8>)>> = Vec::new();
    for threads in ["1", "3"] {
        let dir = tempfile::tempdir().unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_oris"))
            .args([
                "animate",
                "-t",
                &tg,
                "--audio",
                &wav,
                "--emotion",
                "surprise:0.4",
                "--curves",
                "c.csv",
                "--plot",
                "p.svg",
                "--gltf",
                "g.glb",
                "--arkit",
                "a.csv",
                "--oculus",
                "o.json",
                "--audio2face",
                "f.json",
                "--rhubarb",
                "r.tsv",
                "--size",
                "160x120",
                "-o",
                video,
                "-q",
            ])
            .env("ORIS_THREADS", threads)
            .current_dir(dir.path())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", err(&o));
        let mut out = Vec::new();
        for name in files(dir.path()) {
            let p = dir.path().join(&name);
            if p.is_dir() {
                for f in files(&p) {
                    out.push((format!("{name}/{f}"), std::fs::read(p.join(&f)).unwrap()));
                }
            } else {
                out.push((name.clone(), std::fs::read(&p).unwrap()));
            }
        }
        made.push(out);
    }
    let names: Vec<&String> = made[0].iter().map(|(n, _)| n).collect();
    assert!(names.len() >= 9, "{names:?}");
    assert_eq!(names, made[1].iter().map(|(n, _)| n).collect::<Vec<_>>());
    for ((name, a), (_, b)) in made[0].iter().zip(&made[1]) {
        assert!(a == b, "{name} differs between 1 and 3 threads");
    }
}
