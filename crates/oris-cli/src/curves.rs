//! Muscle curves per frame as CSV and JSON (deterministic text, written atomically).

use oris_speech::timeline::Animation;
use oris_face::Rig;
use std::fmt::Write as _;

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

/// Write text to `path` through a temporary file in the same directory, then rename.
pub fn write_atomic(path: &std::path::Path, text: &str) -> anyhow::Result<()> {
    use anyhow::Context;
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let mut tmp = oris_media::output_temp_builder()
        .tempfile_in(dir)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    std::io::Write::write_all(&mut tmp, text.as_bytes())
        .with_context(|| format!("{}: cannot write", path.display()))?;
    tmp.persist(path)
        .map_err(|e| e.error)
        .with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(())
}
