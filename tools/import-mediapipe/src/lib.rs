//! Extracts the MediaPipe canonical face mesh from the `@mediapipe/face_mesh`
//! npm package and writes it as a Wavefront OBJ.
//!
//! Dependencies: none beyond `std`, on purpose. The inputs are one small
//! protobuf message (see [`pb`] for why no protobuf crate), one JSON object
//! literal inside a JS file and `package.json`, each read with a few lines of
//! scanning code; errors are a hand-written [`Error`] naming the file and the
//! reason. That keeps the import reproducible with nothing but a Rust
//! toolchain and `npm pack`.
//!
//! Where the mesh lives in the package:
//! - `face_mesh_solution_packed_assets.data` concatenates several files; the
//!   Emscripten loader `face_mesh_solution_packed_assets_loader.js` lists them
//!   as `{"filename": ..., "start": N, "end": M}` (half-open byte ranges).
//! - One of them is `.../face_geometry/data/geometry_pipeline_metadata_landmarks.binarypb`,
//!   a serialized `GeometryPipelineMetadata`. Its field 1 is the canonical
//!   `Mesh3d`: field 1 `vertex_type` (enum, 0 = `VERTEX_PT`: 5 floats per
//!   vertex, x y z u v), field 2 `primitive_type` (enum, 0 = `TRIANGLE`),
//!   field 3 `vertex_buffer` (repeated float), field 4 `index_buffer`
//!   (repeated uint32).

pub mod pb;

use std::fmt;
use std::fmt::Write as _;
use std::fs;
use std::io::Write as _;
use std::path::{Path, PathBuf};

pub const DATA_FILE: &str = "face_mesh_solution_packed_assets.data";
pub const LOADER_FILE: &str = "face_mesh_solution_packed_assets_loader.js";
pub const PACKAGE_JSON: &str = "package.json";
pub const MESH_FILE_SUFFIX: &str = "/geometry_pipeline_metadata_landmarks.binarypb";
pub const PACKAGE_NAME: &str = "@mediapipe/face_mesh";

/// An error naming the file it concerns (if any) and why.
#[derive(Debug)]
pub struct Error {
    pub file: Option<PathBuf>,
    pub reason: String,
}

impl Error {
    pub fn new(file: impl Into<PathBuf>, reason: impl Into<String>) -> Self {
        Error {
            file: Some(file.into()),
            reason: reason.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.file {
            Some(p) => write!(f, "{}: {}", p.display(), self.reason),
            None => f.write_str(&self.reason),
        }
    }
}

impl std::error::Error for Error {}

/// Where the mesh file sits inside the packed data file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PackedEntry {
    pub filename: String,
    pub start: usize,
    pub end: usize,
}

/// Find the entry whose filename ends with [`MESH_FILE_SUFFIX`] in the
/// loader's `files` list. Also returns `remote_package_size` when present.
pub fn find_packed_entry(js: &str) -> Result<(PackedEntry, Option<usize>), String> {
    let needle = MESH_FILE_SUFFIX;
    let hits: Vec<usize> = js.match_indices(needle).map(|(i, _)| i).collect();
    let at = match hits.as_slice() {
        [] => return Err(format!("no file entry ending in {needle:?} found")),
        [one] => *one,
        more => {
            return Err(format!(
                "{} entries ending in {needle:?} found, expected one",
                more.len()
            ))
        }
    };
    // The entry is the innermost `{ ... }` around the match.
    let open = js[..at]
        .rfind('{')
        .ok_or("no '{' before the mesh file name")?;
    let close = at
        + js[at..]
            .find('}')
            .ok_or("no '}' after the mesh file name")?;
    let obj = &js[open + 1..close];
    let filename = json_string_value(obj, "filename")
        .ok_or_else(|| format!("entry {{{obj}}} has no \"filename\" string"))?;
    if !filename.ends_with(needle) {
        return Err(format!(
            "entry {{{obj}}}: \"filename\" is {filename:?}, which does not end in {needle:?}"
        ));
    }
    let start = json_uint_value(obj, "start")
        .ok_or_else(|| format!("entry {{{obj}}} has no unsigned \"start\""))?;
    let end = json_uint_value(obj, "end")
        .ok_or_else(|| format!("entry {{{obj}}} has no unsigned \"end\""))?;
    if end <= start {
        return Err(format!(
            "entry {filename:?}: empty or reversed byte range {start}..{end}"
        ));
    }
    let size = json_uint_value(js, "remote_package_size");
    Ok((
        PackedEntry {
            filename,
            start,
            end,
        },
        size,
    ))
}

/// Position just after `"key"` and the following `:` (whitespace allowed).
fn after_key<'a>(text: &'a str, key: &str) -> Option<&'a str> {
    let quoted = format!("\"{key}\"");
    let mut search = text;
    while let Some(i) = search.find(&quoted) {
        let rest = search[i + quoted.len()..].trim_start();
        if let Some(rest) = rest.strip_prefix(':') {
            return Some(rest.trim_start());
        }
        search = &search[i + quoted.len()..];
    }
    None
}

/// The first `"key": "value"` string value (no escapes other than `\"` and
/// `\\`, which is all these files need).
pub fn json_string_value(text: &str, key: &str) -> Option<String> {
    let rest = after_key(text, key)?.strip_prefix('"')?;
    let mut out = String::new();
    let mut chars = rest.chars();
    loop {
        match chars.next()? {
            '"' => return Some(out),
            '\\' => match chars.next()? {
                c @ ('"' | '\\' | '/') => out.push(c),
                _ => return None,
            },
            c => out.push(c),
        }
    }
}

/// The first `"key": 123` unsigned integer value.
pub fn json_uint_value(text: &str, key: &str) -> Option<usize> {
    let rest = after_key(text, key)?;
    let digits: &str = &rest[..rest
        .find(|c: char| !c.is_ascii_digit())
        .unwrap_or(rest.len())];
    if digits.is_empty() {
        return None;
    }
    digits.parse().ok()
}

/// The canonical mesh as decoded, plus what the wire looked like.
#[derive(Debug, Clone, PartialEq)]
pub struct CanonicalMesh {
    /// x y z per vertex.
    pub positions: Vec<[f32; 3]>,
    /// u v per vertex, exactly as stored.
    pub uvs: Vec<[f32; 2]>,
    pub triangles: Vec<[u32; 3]>,
    /// Wire types seen for vertex_buffer / index_buffer (for the log).
    pub vertex_wire: Vec<pb::WireType>,
    pub index_wire: Vec<pb::WireType>,
    /// Whether vertex_type / primitive_type were present on the wire (both
    /// default to 0 when absent).
    pub vertex_type_present: bool,
    pub primitive_type_present: bool,
}

fn push_unique(v: &mut Vec<pb::WireType>, w: pb::WireType) {
    if !v.contains(&w) {
        v.push(w);
    }
}

/// Decode a serialized `GeometryPipelineMetadata` and return its canonical mesh.
pub fn decode_metadata(bytes: &[u8]) -> Result<CanonicalMesh, String> {
    let mut r = pb::Reader::new(bytes);
    let mut mesh_bytes: Option<&[u8]> = None;
    while let Some(f) = r
        .next_field()
        .map_err(|e| format!("GeometryPipelineMetadata {e}"))?
    {
        if f.number == 1 {
            match f.value {
                pb::Value::LengthDelimited(b) => {
                    if mesh_bytes.is_some() {
                        return Err("field 1 (canonical_mesh) occurs more than once".into());
                    }
                    mesh_bytes = Some(b);
                }
                other => {
                    return Err(format!(
                        "field 1 (canonical_mesh) is {}, expected a nested message",
                        other.wire_type().name()
                    ))
                }
            }
        }
    }
    let mesh_bytes = mesh_bytes.ok_or("no field 1 (canonical_mesh) in the message")?;
    decode_mesh3d(mesh_bytes).map_err(|e| format!("canonical_mesh (field 1): {e}"))
}

/// Decode a serialized `Mesh3d`.
pub fn decode_mesh3d(bytes: &[u8]) -> Result<CanonicalMesh, String> {
    let mut r = pb::Reader::new(bytes);
    let mut vertex_type: Option<u64> = None;
    let mut primitive_type: Option<u64> = None;
    let mut floats = Vec::new();
    let mut indices = Vec::new();
    let mut vertex_wire = Vec::new();
    let mut index_wire = Vec::new();
    while let Some(f) = r.next_field().map_err(|e| e.to_string())? {
        match f.number {
            1 | 2 => {
                let pb::Value::Varint(v) = f.value else {
                    return Err(format!(
                        "field {} (enum) is {}, expected varint",
                        f.number,
                        f.value.wire_type().name()
                    ));
                };
                // proto2: the last occurrence wins.
                if f.number == 1 {
                    vertex_type = Some(v);
                } else {
                    primitive_type = Some(v);
                }
            }
            3 => {
                push_unique(&mut vertex_wire, f.value.wire_type());
                pb::push_floats(&f, &mut floats).map_err(|e| format!("vertex_buffer {e}"))?;
            }
            4 => {
                push_unique(&mut index_wire, f.value.wire_type());
                pb::push_u32s(&f, &mut indices).map_err(|e| format!("index_buffer {e}"))?;
            }
            _ => {} // unknown fields are skipped, as protobuf does
        }
    }
    // Mesh3d.VertexType: VERTEX_PT = 0 (position xyz + texture uv).
    match vertex_type.unwrap_or(0) {
        0 => {}
        v => {
            return Err(format!(
                "vertex_type is {v}, only 0 (VERTEX_PT, x y z u v) is known"
            ))
        }
    }
    // Mesh3d.PrimitiveType: TRIANGLE = 0.
    match primitive_type.unwrap_or(0) {
        0 => {}
        v => return Err(format!("primitive_type is {v}, only 0 (TRIANGLE) is known")),
    }
    if floats.is_empty() {
        return Err("vertex_buffer (field 3) is empty".into());
    }
    if floats.len() % 5 != 0 {
        return Err(format!(
            "vertex_buffer has {} floats, not a multiple of 5 (x y z u v)",
            floats.len()
        ));
    }
    if let Some(i) = floats.iter().position(|f| !f.is_finite()) {
        return Err(format!(
            "vertex_buffer float #{i} is not finite ({})",
            floats[i]
        ));
    }
    if indices.is_empty() {
        return Err("index_buffer (field 4) is empty".into());
    }
    if indices.len() % 3 != 0 {
        return Err(format!(
            "index_buffer has {} indices, not a multiple of 3 (triangles)",
            indices.len()
        ));
    }
    let n = floats.len() / 5;
    if let Some(&bad) = indices.iter().find(|&&i| i as usize >= n) {
        return Err(format!(
            "index_buffer refers to vertex {bad}, but there are only {n}"
        ));
    }
    let positions = floats.chunks_exact(5).map(|c| [c[0], c[1], c[2]]).collect();
    let uvs = floats.chunks_exact(5).map(|c| [c[3], c[4]]).collect();
    let triangles = indices
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Ok(CanonicalMesh {
        positions,
        uvs,
        triangles,
        vertex_wire,
        index_wire,
        vertex_type_present: vertex_type.is_some(),
        primitive_type_present: primitive_type.is_some(),
    })
}

/// Facts about the source, for the OBJ header.
#[derive(Debug, Clone)]
pub struct Provenance {
    pub package: String,
    pub version: String,
    pub license: String,
    pub entry: PackedEntry,
}

/// `{:.6}` without a sign on values that print as zero.
fn fmt6(x: f32) -> String {
    let s = format!("{x:.6}");
    if s == "-0.000000" {
        "0.000000".to_string()
    } else {
        s
    }
}

/// The OBJ text: header, `v`, `vt`, `f a/a b/b c/c` (1-based).
pub fn to_obj(mesh: &CanonicalMesh, prov: &Provenance) -> String {
    let mut s = String::new();
    let e = &prov.entry;
    let h = [
        "MediaPipe canonical face mesh".to_string(),
        format!(
            "{} vertices, {} triangles (Mesh3d VERTEX_PT, TRIANGLE)",
            mesh.positions.len(),
            mesh.triangles.len()
        ),
        format!("Source: npm package {}@{}", prov.package, prov.version),
        format!(
            "  file {DATA_FILE}, bytes [{}, {}) ({} bytes) = {}",
            e.start,
            e.end,
            e.end - e.start,
            e.filename
        ),
        format!("  (byte range as listed in {LOADER_FILE})"),
        "  message field 1 (canonical_mesh): field 3 vertex_buffer, field 4 index_buffer".into(),
        format!(
            "Copyright Google LLC / The MediaPipe Authors. License: {} (Apache License 2.0),",
            prov.license
        ),
        "  see LICENSE and NOTICE in this directory.".into(),
        "Values are written as stored, nothing transformed: vt is (u, v) from the".into(),
        "  vertex_buffer, with v measured from the top of the texture (image".into(),
        "  convention); MediaPipe's canonical_face_model.obj stores 1 - v instead.".into(),
        "Generated by tools/import-mediapipe.sh (crate oris-import-mediapipe).".into(),
    ];
    for line in h {
        let _ = writeln!(s, "# {line}");
    }
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", fmt6(p[0]), fmt6(p[1]), fmt6(p[2]));
    }
    for t in &mesh.uvs {
        let _ = writeln!(s, "vt {} {}", fmt6(t[0]), fmt6(t[1]));
    }
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| i + 1);
        let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
    }
    s
}

fn read(path: &Path) -> Result<Vec<u8>, Error> {
    fs::read(path).map_err(|e| Error::new(path, format!("cannot read: {e}")))
}

fn read_text(path: &Path) -> Result<String, Error> {
    let bytes = read(path)?;
    String::from_utf8(bytes).map_err(|e| Error::new(path, format!("not UTF-8: {e}")))
}

/// Read the package's name, version and licence from `package.json`.
pub fn read_package_json(path: &Path) -> Result<(String, String, String), Error> {
    let text = read_text(path)?;
    let get = |key: &str| {
        json_string_value(&text, key)
            .ok_or_else(|| Error::new(path, format!("no \"{key}\" string field")))
    };
    let (name, version, license) = (get("name")?, get("version")?, get("license")?);
    if name != PACKAGE_NAME {
        return Err(Error::new(
            path,
            format!("package is {name:?}, expected {PACKAGE_NAME:?}"),
        ));
    }
    if license != "Apache-2.0" {
        return Err(Error::new(
            path,
            format!("licence is {license:?}; the NOTICE written for this asset assumes Apache-2.0"),
        ));
    }
    Ok((name, version, license))
}

/// Everything the binary does: read the unpacked package, return the mesh,
/// its provenance and the OBJ text.
pub fn import(package_dir: &Path) -> Result<(CanonicalMesh, Provenance, String), Error> {
    if !package_dir.is_dir() {
        return Err(Error::new(
            package_dir,
            "not a directory (expected the unpacked npm `package/` folder)",
        ));
    }
    let (package, version, license) = read_package_json(&package_dir.join(PACKAGE_JSON))?;

    let loader_path = package_dir.join(LOADER_FILE);
    let js = read_text(&loader_path)?;
    let (entry, remote_size) = find_packed_entry(&js).map_err(|r| Error::new(&loader_path, r))?;

    let data_path = package_dir.join(DATA_FILE);
    let data = read(&data_path)?;
    if let Some(size) = remote_size {
        if size != data.len() {
            return Err(Error::new(
                &data_path,
                format!(
                    "is {} bytes, but {LOADER_FILE} says remote_package_size {size}",
                    data.len()
                ),
            ));
        }
    }
    let bytes = data.get(entry.start..entry.end).ok_or_else(|| {
        Error::new(
            &data_path,
            format!(
                "is {} bytes, too short for the byte range [{}, {}) of {}",
                data.len(),
                entry.start,
                entry.end,
                entry.filename
            ),
        )
    })?;
    let mesh = decode_metadata(bytes).map_err(|r| {
        Error::new(
            &data_path,
            format!(
                "bytes [{}, {}) ({}): {r}",
                entry.start, entry.end, entry.filename
            ),
        )
    })?;
    let prov = Provenance {
        package,
        version,
        license,
        entry,
    };
    let obj = to_obj(&mesh, &prov);
    Ok((mesh, prov, obj))
}

/// Write `text` to `out` through a temporary file in the same directory and a
/// rename, so a failed run never leaves a half-written asset.
pub fn write_atomically(out: &Path, text: &str) -> Result<(), Error> {
    let name = out
        .file_name()
        .ok_or_else(|| Error::new(out, "output path has no file name"))?;
    let dir = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(Error::new(
            out,
            format!("directory {} does not exist", dir.display()),
        ));
    }
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp-{}", std::process::id()));
    let tmp = dir.join(tmp_name);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        fs::rename(&tmp, out)
    })();
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        Error::new(out, format!("cannot write (via {}): {e}", tmp.display()))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOADER_SNIPPET: &str = r#"loadPackage({"files": [{"filename": "/a/x.tflite", "start": 0, "end": 10}, {"filename": "/third_party/mediapipe/modules/face_geometry/data/geometry_pipeline_metadata_landmarks.binarypb", "start": 10, "end": 42}, {"filename": "/b.tflite", "start": 42, "end": 50}], "remote_package_size": 50, "package_uuid": "x"})"#;

    #[test]
    fn finds_the_entry_in_the_loader() {
        let (e, size) = find_packed_entry(LOADER_SNIPPET).unwrap();
        assert_eq!((e.start, e.end), (10, 42));
        assert!(e.filename.ends_with(MESH_FILE_SUFFIX));
        assert_eq!(size, Some(50));
    }

    #[test]
    fn loader_errors() {
        assert!(find_packed_entry("loadPackage({})")
            .unwrap_err()
            .contains("no file entry"));
        let twice = format!("{LOADER_SNIPPET}{LOADER_SNIPPET}");
        assert!(find_packed_entry(&twice).unwrap_err().contains("2 entries"));
        let reversed = LOADER_SNIPPET.replace("\"start\": 10", "\"start\": 99");
        assert!(find_packed_entry(&reversed)
            .unwrap_err()
            .contains("reversed"));
        let no_end = LOADER_SNIPPET.replace("\"end\": 42", "\"size\": 42");
        assert!(find_packed_entry(&no_end).unwrap_err().contains("\"end\""));
    }

    fn mesh_bytes(vertex_type: u8, floats: &[f32], indices: &[u8]) -> Vec<u8> {
        let mut m = vec![0x08, vertex_type, 0x10, 0x00];
        for f in floats {
            m.push(0x1d);
            m.extend_from_slice(&f.to_le_bytes());
        }
        m.push(0x22);
        m.push(indices.len() as u8);
        m.extend_from_slice(indices);
        let mut outer = vec![0x0a, m.len() as u8];
        outer.extend_from_slice(&m);
        outer.extend_from_slice(&[0x18, 0x01]);
        outer
    }

    #[test]
    fn decodes_a_tiny_metadata_message() {
        let floats = [
            0.0, 0.0, 0.0, 0.0, 1.0, //
            1.0, 0.0, 0.0, 1.0, 1.0, //
            0.0, 1.0, -0.0, 0.0, 0.0,
        ];
        let mesh = decode_metadata(&mesh_bytes(0, &floats, &[0, 1, 2])).unwrap();
        assert_eq!(mesh.positions.len(), 3);
        assert_eq!(mesh.uvs[0], [0.0, 1.0]);
        assert_eq!(mesh.triangles, vec![[0, 1, 2]]);
        assert_eq!(mesh.vertex_wire, vec![pb::WireType::Fixed32]);
        assert_eq!(mesh.index_wire, vec![pb::WireType::LengthDelimited]);
        assert!(mesh.vertex_type_present && mesh.primitive_type_present);

        let prov = Provenance {
            package: PACKAGE_NAME.into(),
            version: "1".into(),
            license: "Apache-2.0".into(),
            entry: PackedEntry {
                filename: "/x/geometry_pipeline_metadata_landmarks.binarypb".into(),
                start: 10,
                end: 42,
            },
        };
        let obj = to_obj(&mesh, &prov);
        assert!(obj.contains("\nv 0.000000 1.000000 0.000000\n"), "{obj}");
        assert!(obj.contains("\nvt 1.000000 1.000000\n"));
        assert!(obj.ends_with("f 1/1 2/2 3/3\n"));
        assert!(obj.contains("bytes [10, 42) (32 bytes)"));
    }

    #[test]
    fn rejects_bad_meshes() {
        let floats = [0.0f32; 15];
        let e = decode_metadata(&mesh_bytes(1, &floats, &[0, 1, 2])).unwrap_err();
        assert!(e.contains("vertex_type"), "{e}");
        let e = decode_metadata(&mesh_bytes(0, &floats, &[0, 1, 3])).unwrap_err();
        assert!(e.contains("vertex 3"), "{e}");
        let e = decode_metadata(&mesh_bytes(0, &floats[..14], &[0, 1, 2])).unwrap_err();
        assert!(e.contains("multiple of 5"), "{e}");
        let e = decode_metadata(&mesh_bytes(0, &floats, &[0, 1])).unwrap_err();
        assert!(e.contains("multiple of 3"), "{e}");
        let e = decode_metadata(&[0x18, 0x01]).unwrap_err();
        assert!(e.contains("no field 1"), "{e}");
        // Truncated input is an error, not a panic.
        let good = mesh_bytes(0, &floats, &[0, 1, 2]);
        for cut in 1..good.len() - 2 {
            let _ = decode_metadata(&good[..cut]);
        }
    }

    #[test]
    fn json_scalars() {
        let t = r#"{ "name" : "@mediapipe/face_mesh", "version": "0.4.1", "n": 12 }"#;
        assert_eq!(
            json_string_value(t, "name").as_deref(),
            Some("@mediapipe/face_mesh")
        );
        assert_eq!(json_string_value(t, "version").as_deref(), Some("0.4.1"));
        assert_eq!(json_uint_value(t, "n"), Some(12));
        assert_eq!(json_uint_value(t, "name"), None);
        assert_eq!(json_string_value(t, "missing"), None);
    }

    #[test]
    fn atomic_write_replaces_and_reports_missing_dirs() {
        let dir = std::env::temp_dir().join(format!("oris-import-mp-test-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let out = dir.join("a.obj");
        write_atomically(&out, "one\n").unwrap();
        write_atomically(&out, "two\n").unwrap();
        assert_eq!(fs::read_to_string(&out).unwrap(), "two\n");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1, "no temp file left");
        let e = write_atomically(&dir.join("nope/a.obj"), "x").unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
        fs::remove_dir_all(&dir).unwrap();
    }
}
