//! Cross-checks the committed asset (crates/oris-face/assets/mediapipe/canonical_face.obj,
//! made by tools/import-mediapipe.sh) against MediaPipe's own
//! canonical_face_model.obj as published, in the repository's data/mediapipe (see data/README.md).
//!
//! What was found to be true, and is asserted here:
//! - positions: same 468 vertices in the same order (within 1e-5; the shared
//!   file also prints 6 decimals);
//! - triangles: the same 898 vertex-index triples in the same order and with
//!   the same winding;
//! - texture coordinates: the shared file lists its `vt` lines in a different
//!   order (its faces use `f v/t` with t != v) and stores v flipped: for every
//!   vertex, shared (u, v) == asset (u, 1 - v) within 1e-5.
//!
//! The published file is required: if it is missing the test fails, naming the path.

use std::collections::HashMap;

const ASSET: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../crates/oris-face/assets/mediapipe/canonical_face.obj"
);
const SHARED: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../data/mediapipe/canonical_face_model.obj"
);

const TOL: f64 = 1e-5;

/// The OBJ subset both files use: `v`, `vt`, triangular `f` with `v/t` (or `v/t/n`) corners.
struct Obj {
    v: Vec<[f64; 3]>,
    vt: Vec<[f64; 2]>,
    /// 0-based (position index, texcoord index) per corner.
    f: Vec<[(usize, usize); 3]>,
    header: Vec<String>,
}

fn parse(path: &str) -> Obj {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {path}: {e} (the cross-check needs this file)"));
    let mut obj = Obj {
        v: vec![],
        vt: vec![],
        f: vec![],
        header: vec![],
    };
    for (i, line) in text.lines().enumerate() {
        let at = || format!("{path}:{}", i + 1);
        if let Some(c) = line.strip_prefix('#') {
            obj.header.push(c.trim().to_string());
            continue;
        }
        let mut parts = line.split_whitespace();
        let num = |s: Option<&str>| -> f64 {
            s.unwrap_or_else(|| panic!("{}: missing number", at()))
                .parse()
                .unwrap_or_else(|e| panic!("{}: {e}", at()))
        };
        match parts.next() {
            Some("v") => obj
                .v
                .push([num(parts.next()), num(parts.next()), num(parts.next())]),
            Some("vt") => obj.vt.push([num(parts.next()), num(parts.next())]),
            Some("f") => {
                let corners: Vec<(usize, usize)> = parts
                    .map(|c| {
                        let mut it = c.split('/');
                        let mut idx = |what: &str| -> usize {
                            let s = it.next().unwrap_or("");
                            let n: usize = s.parse().unwrap_or_else(|e| {
                                panic!("{}: bad {what} index {s:?}: {e}", at())
                            });
                            assert!(n >= 1, "{}: {what} index 0", at());
                            n - 1
                        };
                        (idx("vertex"), idx("texcoord"))
                    })
                    .collect();
                let tri: [(usize, usize); 3] = corners
                    .try_into()
                    .unwrap_or_else(|c: Vec<_>| panic!("{}: face with {} corners", at(), c.len()));
                obj.f.push(tri);
            }
            _ => {}
        }
    }
    for t in &obj.f {
        for &(v, vt) in t {
            assert!(
                v < obj.v.len() && vt < obj.vt.len(),
                "{path}: face index out of range"
            );
        }
    }
    obj
}

#[test]
fn asset_matches_mediapipe_canonical_face_model() {
    let ours = parse(ASSET);
    let theirs = parse(SHARED);

    for (name, o) in [("asset", &ours), ("shared", &theirs)] {
        assert_eq!(o.v.len(), 468, "{name}: vertex count");
        assert_eq!(o.vt.len(), 468, "{name}: texcoord count");
        assert_eq!(o.f.len(), 898, "{name}: triangle count");
    }

    // Provenance header.
    let header = ours.header.join("\n");
    for needle in [
        "@mediapipe/face_mesh@0.4.1657299874",
        "bytes [3737848, 3757224)",
        "Apache",
    ] {
        assert!(
            header.contains(needle),
            "asset header lacks {needle:?}:\n{header}"
        );
    }

    // Positions, index by index.
    for (i, (a, b)) in ours.v.iter().zip(&theirs.v).enumerate() {
        for k in 0..3 {
            assert!(
                (a[k] - b[k]).abs() <= TOL,
                "vertex {i} coordinate {k}: asset {a:?} vs shared {b:?}"
            );
        }
    }

    // Triangles: identical triples, same order, same winding.
    let tris = |o: &Obj| o.f.iter().map(|t| t.map(|c| c.0)).collect::<Vec<_>>();
    let (ta, tb) = (tris(&ours), tris(&theirs));
    if let Some(i) = (0..ta.len()).find(|&i| ta[i] != tb[i]) {
        panic!("triangle {i}: asset {:?} vs shared {:?}", ta[i], tb[i]);
    }

    // The asset pairs each vertex with the texcoord of the same index (f a/a b/b c/c).
    for t in &ours.f {
        for &(v, vt) in t {
            assert_eq!(
                v, vt,
                "asset face corner {v}/{vt} should use matching indices"
            );
        }
    }

    // The shared file maps vertex -> texcoord through its faces; that map must
    // be consistent and cover every vertex (it is a permutation, not the identity).
    let mut uv_of: HashMap<usize, usize> = HashMap::new();
    for t in &theirs.f {
        for &(v, vt) in t {
            let prev = *uv_of.entry(v).or_insert(vt);
            assert_eq!(
                prev, vt,
                "shared: vertex {v} uses texcoords {prev} and {vt}"
            );
        }
    }
    assert_eq!(uv_of.len(), 468, "shared: every vertex is used by a face");

    // UVs: shared (u, v) == asset (u, 1 - v).
    for v in 0..468 {
        let a = ours.vt[v];
        let b = theirs.vt[uv_of[&v]];
        assert!(
            (a[0] - b[0]).abs() <= TOL && ((1.0 - a[1]) - b[1]).abs() <= TOL,
            "vertex {v}: asset uv {a:?}, shared uv {b:?} (expected shared = (u, 1 - v))"
        );
    }
}
