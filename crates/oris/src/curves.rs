//! Muscle curves per frame as CSV and JSON: every control of the rig by name, one row (or
//! object) per frame, six decimals. Deterministic text.

use oris_face::Rig;
use oris_speech::timeline::Animation;
use std::fmt::Write as _;

/// CSV: `time` then one column per control.
pub fn csv(rig: &Rig, a: &Animation) -> String {
    let mut s = String::from("time");
    for c in &rig.controls {
        s.push(',');
        s.push_str(&c.name);
    }
    s.push('\n');
    for (t, p) in a.times.iter().zip(&a.poses) {
        let _ = write!(s, "{t:.6}");
        for v in &p.values {
            let _ = write!(s, ",{v:.6}");
        }
        s.push('\n');
    }
    s
}

/// JSON: `fps`, `controls` (names) and `frames` of `time` and `values`.
pub fn json(rig: &Rig, a: &Animation) -> String {
    let names: Vec<String> = rig
        .controls
        .iter()
        .map(|c| format!("\"{}\"", c.name))
        .collect();
    let mut s = format!(
        "{{\n  \"fps\": {},\n  \"controls\": [{}],\n  \"frames\": [\n",
        a.fps,
        names.join(", ")
    );
    for (i, (t, p)) in a.times.iter().zip(&a.poses).enumerate() {
        let vals: Vec<String> = p.values.iter().map(|v| format!("{v:.6}")).collect();
        let _ = writeln!(
            s,
            "    {{\"time\": {t:.6}, \"values\": [{}]}}{}",
            vals.join(", "),
            if i + 1 < a.poses.len() { "," } else { "" }
        );
    }
    s.push_str("  ]\n}\n");
    s
}
