//! Do the emotions read? Each of them at full intensity, rendered front on, is read by an
//! expression classifier trained on photographs of people (face-api's FaceExpressionNet,
//! run by tools/expression-check/classify.js on nine crops of the face; see that script).
//! It needs node and that folder's packages: `.ci/run` installs them (`npm ci`) and sets
//! ORIS_REQUIRE_NODE, so there a missing tool fails instead of skipping.
//!
//! The classifier knows seven classes (neutral, happy, sad, angry, fearful, disgusted,
//! surprised): it has no contempt, and like most classifiers trained on FER-style photographs
//! it hardly ever answers "disgusted" (see docs/expressions.md), so disgust is held to
//! reading as a negative expression, not to its own class.
//!
//! A second classifier, trained on other photographs (fer's FER2013 model, run by
//! tools/expression-check/fer/classify.py with LiteRT in that folder's `.venv`, which
//! `.ci/run` makes; ORIS_REQUIRE_FER makes its absence a failure), is held to what the two
//! agree on: neutral, happiness, anger and surprise read as themselves, and fear reads as
//! fear or surprise (people's own commonest confusion), not as a smile.

use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;

fn repo(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn classifier() -> bool {
    let tools = repo("tools/expression-check");
    let ok = Command::new("node")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
        && tools.join("node_modules/@vladmandic/face-api").is_dir()
        && tools
            .join("node_modules/@tensorflow/tfjs-backend-wasm")
            .is_dir();
    if !ok && std::env::var_os("ORIS_REQUIRE_NODE").is_some() {
        panic!("node or the classifier's packages are missing and ORIS_REQUIRE_NODE is set (apt-get install nodejs npm; cd tools/expression-check && npm ci)");
    }
    if !ok {
        eprintln!("SKIPPED: node and tools/expression-check/node_modules (npm ci) are needed");
    }
    ok
}

/// Each posture's mean class probabilities and the number of crops each class tops.
type Reading = (BTreeMap<String, f64>, BTreeMap<String, u64>);

/// Renders each posture (512 x 512, from `view`) and reads them with `classifier` (a program
/// and its leading arguments; it gets the PNG paths and prints one JSON line per image).
fn read(classifier: &[PathBuf], postures: &[&str], view: &str) -> BTreeMap<String, Reading> {
    let dir = tempfile::tempdir().unwrap();
    let mut files = vec![];
    for p in postures {
        let file = dir.path().join(format!("{p}.png"));
        let mut args = vec!["pose", "--size", "512x512", "--view", view, "-o"];
        let f = file.display().to_string();
        args.push(&f);
        if *p != "neutral" {
            args.extend(["-e", p]);
        }
        let o = Command::new(env!("CARGO_BIN_EXE_oris"))
            .args(&args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        files.push(f);
    }
    let o = Command::new(&classifier[0])
        .args(&classifier[1..])
        .args(&files)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut out = BTreeMap::new();
    for line in String::from_utf8_lossy(&o.stdout).lines() {
        let v: Value = serde_json::from_str(line).unwrap();
        assert_eq!(v["crops"], 9);
        let name = PathBuf::from(v["file"].as_str().unwrap())
            .file_stem()
            .unwrap()
            .to_string_lossy()
            .into_owned();
        let map = |k: &str| {
            v[k].as_object()
                .unwrap()
                .iter()
                .map(|(c, p)| (c.clone(), p.as_f64().unwrap()))
                .collect::<BTreeMap<_, _>>()
        };
        let wins = map("wins")
            .into_iter()
            .map(|(c, n)| (c, n as u64))
            .collect();
        out.insert(name, (map("mean"), wins));
    }
    assert_eq!(out.len(), postures.len());
    out
}

fn top(mean: &BTreeMap<String, f64>) -> (&str, f64) {
    mean.iter()
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(c, p)| (c.as_str(), *p))
        .unwrap()
}

/// Every posture's mean probabilities, one line each, for a failure's message.
fn report(got: &BTreeMap<String, Reading>) -> String {
    got.iter()
        .map(|(p, (mean, _))| format!("{p}: {mean:?}\n"))
        .collect()
}

/// Each (posture, class) of `want` reads as its class: top-1 with at least `min`, 0.15 ahead
/// of the runner-up, and on at least 5 of the 9 crops, not by one lucky crop.
fn assert_reads_as(got: &BTreeMap<String, Reading>, want: &[(&str, &str)], min: f64) {
    let report = report(got);
    for &(posture, class) in want {
        let (mean, wins) = &got[posture];
        let (best, p) = top(mean);
        assert_eq!(best, class, "{posture} reads as {best} ({p:.2})\n{report}");
        let second = mean
            .iter()
            .filter(|(c, _)| c.as_str() != class)
            .map(|(_, p)| *p)
            .fold(0.0, f64::max);
        assert!(
            p >= min && p - second >= 0.15,
            "{posture}: {p:.2} against {second:.2}\n{report}"
        );
        assert!(
            wins[class] >= 5,
            "{posture} tops {} of 9 crops\n{report}",
            wins[class]
        );
    }
}

#[test]
fn every_emotion_at_full_intensity_reads_as_itself_to_a_classifier_trained_on_photographs() {
    if !classifier() {
        return;
    }
    let want = [
        ("neutral", "neutral"),
        ("happiness", "happy"),
        ("sadness", "sad"),
        ("anger", "angry"),
        ("fear", "fearful"),
        ("surprise", "surprised"),
    ];
    let mut postures: Vec<&str> = want.iter().map(|w| w.0).collect();
    postures.push("disgust");
    let face_api = [
        PathBuf::from("node"),
        repo("tools/expression-check/classify.js"),
    ];
    let got = read(&face_api, &postures, "front");
    assert_reads_as(&got, &want, 0.45);
    // disgust: a negative expression, not neutral, happy or surprised
    let (mean, _) = &got["disgust"];
    let negative: f64 = ["angry", "fearful", "sad", "disgusted"]
        .iter()
        .map(|c| mean[*c])
        .sum();
    assert!(negative >= 0.9, "disgust {mean:?}");
}

/// The second classifier's Python (the folder's venv), if it is there.
fn second_classifier() -> Option<PathBuf> {
    let fer = repo("tools/expression-check/fer");
    let python = fer.join(".venv/bin/python");
    let ok = fer.join("emotion_model_quantized.tflite").is_file()
        && Command::new(&python)
            .args(["-c", "import ai_edge_litert, numpy, PIL"])
            .output()
            .is_ok_and(|o| o.status.success());
    if !ok && std::env::var_os("ORIS_REQUIRE_FER").is_some() {
        panic!("the second classifier's venv is missing and ORIS_REQUIRE_FER is set (python3 -m venv tools/expression-check/fer/.venv && tools/expression-check/fer/.venv/bin/pip install -r tools/expression-check/fer/requirements.txt)");
    }
    if !ok {
        eprintln!("SKIPPED: tools/expression-check/fer/.venv (see tools/expression-check/fer/requirements.txt) is needed");
    }
    ok.then_some(python)
}

#[test]
fn the_emotions_two_classifiers_agree_on_read_as_themselves_to_the_second() {
    let Some(python) = second_classifier() else {
        return;
    };
    let want = [
        ("neutral", "neutral"),
        ("happiness", "happy"),
        ("anger", "angry"),
        ("surprise", "surprise"),
    ];
    let mut postures: Vec<&str> = want.iter().map(|w| w.0).collect();
    postures.push("fear");
    let fer = [python, repo("tools/expression-check/fer/classify.py")];
    let got = read(&fer, &postures, "front");
    assert_reads_as(&got, &want, 0.4);
    let report = report(&got);
    // fear: read as fear or as surprise, and more fear than a smile
    let (mean, _) = &got["fear"];
    let (best, p) = top(mean);
    assert!(
        best == "fear" || best == "surprise",
        "fear reads as {best} ({p:.2})\n{report}"
    );
    assert!(
        mean["fear"] + mean["surprise"] >= 2.0 * mean["happy"],
        "fear {mean:?}"
    );
}

#[test]
fn seen_from_three_quarters_the_emotions_both_classifiers_agree_on_read_as_themselves() {
    if !classifier() {
        return;
    }
    let Some(python) = second_classifier() else {
        return;
    };
    // both classifiers read these four as themselves from the front; turned 35 degrees they
    // must still (fear, sadness and disgust are weaker there: docs/expressions.md)
    let postures = ["neutral", "happiness", "anger", "surprise"];
    let face_api = [
        PathBuf::from("node"),
        repo("tools/expression-check/classify.js"),
    ];
    let got = read(&face_api, &postures, "three-quarter");
    let want = [
        ("neutral", "neutral"),
        ("happiness", "happy"),
        ("anger", "angry"),
        ("surprise", "surprised"),
    ];
    assert_reads_as(&got, &want, 0.45);
    let fer = [python, repo("tools/expression-check/fer/classify.py")];
    let got = read(&fer, &postures, "three-quarter");
    let want = [
        ("neutral", "neutral"),
        ("happiness", "happy"),
        ("anger", "angry"),
        ("surprise", "surprise"),
    ];
    assert_reads_as(&got, &want, 0.4);
}
