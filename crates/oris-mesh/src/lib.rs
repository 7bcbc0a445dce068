//! Plain triangle meshes and the Wavefront OBJ subset oris reads and writes.
//!
//! Contract: a [`TriMesh`] is positions, optional UVs (one per position),
//! triangles as index triples and one [`Material`] per triangle. Parsing never
//! panics on user input; errors name the source, the line and the reason. It knows no
//! faces, landmarks, muscles or renderer.

#![warn(missing_docs)]

pub mod folds;
pub use folds::{FoldMap, FoldVertex};

use glam::{Vec2, Vec3};
use std::fmt::Write as _;

/// What a triangle is made of; the renderer maps each to a shading material.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Material {
    /// The face's skin.
    Skin = 0,
    /// The lips (vermilion).
    Lips,
    /// Teeth.
    Teeth,
    /// Gums.
    Gums,
    /// The tongue.
    Tongue,
    /// The white of the eye.
    Sclera,
    /// The iris.
    Iris,
    /// The pupil.
    Pupil,
    /// The dark inside of the mouth.
    Cavity,
    /// Eyebrow hair over the brow skin (it moves as skin).
    Brow,
}

impl Material {
    /// Every material, in discriminant order.
    pub const ALL: [Material; 10] = [
        Material::Skin,
        Material::Lips,
        Material::Teeth,
        Material::Gums,
        Material::Tongue,
        Material::Sclera,
        Material::Iris,
        Material::Pupil,
        Material::Cavity,
        Material::Brow,
    ];
}

/// A triangle mesh with one material per triangle.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Empty, or one UV per position.
    pub uvs: Vec<Vec2>,
    /// Triangles as index triples into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// One per triangle.
    pub materials: Vec<Material>,
}

/// An OBJ face corner while parsing: position index and optional texcoord index.
type Corner = (usize, Option<usize>);

/// An OBJ text that could not be read.
#[derive(Debug, thiserror::Error)]
#[error("{source_name}:{line}: {reason}")]
pub struct ObjError {
    /// The file (or embedded source) it came from.
    pub source_name: String,
    /// The line at fault (1-based; 0 for the whole file).
    pub line: usize,
    /// Why it is refused.
    pub reason: String,
}

impl TriMesh {
    /// Axis-aligned bounds (min, max) of the positions; zero box when empty.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        bounds_of(&self.positions)
    }

    /// Append another mesh, offsetting its indices; returns the first new vertex index.
    pub fn append(&mut self, other: &TriMesh) -> u32 {
        let base = self.positions.len() as u32;
        let had_uvs = !self.uvs.is_empty() || self.positions.is_empty();
        self.positions.extend_from_slice(&other.positions);
        if had_uvs && other.uvs.len() == other.positions.len() {
            self.uvs.extend_from_slice(&other.uvs);
        } else {
            self.uvs.clear();
        }
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
        self.materials.extend_from_slice(&other.materials);
        base
    }

    /// Parse the OBJ subset: `v x y z`, `vt u v`, `f a b c` (with `a/t`, `a/t/n`,
    /// `a//n` forms; polygons are fanned; negative indices count from the end).
    /// UVs are kept when every position gets exactly one UV through the faces.
    pub fn from_obj(text: &str, source_name: &str) -> Result<TriMesh, ObjError> {
        let err = |line: usize, reason: String| ObjError {
            source_name: source_name.to_string(),
            line,
            reason,
        };
        let mut positions = Vec::new();
        let mut texcoords: Vec<Vec2> = Vec::new();
        // (line, corners as (position, texcoord))
        let mut faces: Vec<(usize, Vec<Corner>)> = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let lineno = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            let mut parts = line.split_whitespace();
            let Some(tag) = parts.next() else { continue };
            match tag {
                "v" => {
                    let xs: Vec<&str> = parts.collect();
                    if xs.len() < 3 {
                        return Err(err(
                            lineno,
                            format!("vertex needs 3 coordinates, found {}", xs.len()),
                        ));
                    }
                    let mut c = [0f32; 3];
                    for k in 0..3 {
                        c[k] = parse_finite(xs[k]).map_err(|r| err(lineno, r))?;
                    }
                    positions.push(Vec3::from(c));
                }
                "vt" => {
                    let xs: Vec<&str> = parts.collect();
                    if xs.len() < 2 {
                        return Err(err(lineno, "texture coordinate needs 2 values".into()));
                    }
                    let u = parse_finite(xs[0]).map_err(|r| err(lineno, r))?;
                    let v = parse_finite(xs[1]).map_err(|r| err(lineno, r))?;
                    texcoords.push(Vec2::new(u, v));
                }
                "f" => {
                    let mut corners = Vec::new();
                    for p in parts {
                        let mut fields = p.split('/');
                        let vi = fields.next().unwrap_or("");
                        let ti = fields.next().unwrap_or("");
                        let v = resolve_index(vi, positions.len()).map_err(|r| err(lineno, r))?;
                        let t = if ti.is_empty() {
                            None
                        } else {
                            Some(resolve_index(ti, texcoords.len()).map_err(|r| err(lineno, r))?)
                        };
                        corners.push((v, t));
                    }
                    if corners.len() < 3 {
                        return Err(err(
                            lineno,
                            format!("face needs at least 3 corners, found {}", corners.len()),
                        ));
                    }
                    faces.push((lineno, corners));
                }
                _ => {} // o, g, s, usemtl, mtllib, vn: not needed
            }
        }
        if positions.is_empty() {
            return Err(err(0, "no vertices".into()));
        }
        let mut uv_of: Vec<Option<usize>> = vec![None; positions.len()];
        let mut uv_consistent = !texcoords.is_empty();
        let mut triangles = Vec::new();
        for (lineno, corners) in &faces {
            for &(v, t) in corners {
                if v >= positions.len() {
                    return Err(err(*lineno, format!("vertex index {} out of range", v + 1)));
                }
                match (t, uv_of[v]) {
                    (None, _) => uv_consistent = false,
                    (Some(t), None) => uv_of[v] = Some(t),
                    (Some(t), Some(u)) if texcoords[t] != texcoords[u] => uv_consistent = false,
                    _ => {}
                }
            }
            for k in 1..corners.len() - 1 {
                let tri = [
                    corners[0].0 as u32,
                    corners[k].0 as u32,
                    corners[k + 1].0 as u32,
                ];
                if tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2] {
                    return Err(err(*lineno, "degenerate face repeats a vertex".into()));
                }
                triangles.push(tri);
            }
        }
        let uvs = if uv_consistent && uv_of.iter().all(|u| u.is_some()) {
            uv_of.iter().map(|u| texcoords[u.unwrap()]).collect()
        } else {
            Vec::new()
        };
        let materials = vec![Material::Skin; triangles.len()];
        Ok(TriMesh {
            positions,
            uvs,
            triangles,
            materials,
        })
    }

    /// Write as OBJ (positions, UVs if present, faces). Deterministic text.
    pub fn to_obj(&self, header: &str) -> String {
        let mut s = String::new();
        for line in header.lines() {
            let _ = writeln!(s, "# {line}");
        }
        for p in &self.positions {
            let _ = writeln!(s, "v {:.6} {:.6} {:.6}", p.x, p.y, p.z);
        }
        for t in &self.uvs {
            let _ = writeln!(s, "vt {:.6} {:.6}", t.x, t.y);
        }
        let with_uv = !self.uvs.is_empty();
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| i + 1);
            if with_uv {
                let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
            } else {
                let _ = writeln!(s, "f {a} {b} {c}");
            }
        }
        s
    }

    /// Area-weighted vertex normals (unit; zero for unused vertices).
    pub fn vertex_normals(&self, positions: &[Vec3]) -> Vec<Vec3> {
        let mut n = vec![Vec3::ZERO; positions.len()];
        for t in &self.triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let fnorm = (b - a).cross(c - a);
            for &i in t {
                n[i as usize] += fnorm;
            }
        }
        n.iter().map(|v| v.normalize_or_zero()).collect()
    }
}

/// The environment variable that sets how many threads oris works on.
pub const THREADS_ENV: &str = "ORIS_THREADS";

/// How many threads to work on: `ORIS_THREADS` when it is a number from 1 to 256, else
/// the machine's available parallelism. Every output is the same, byte for byte, on any
/// number; the variable is for limiting a run's cores and for testing exactly that.
pub fn threads() -> usize {
    std::env::var(THREADS_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<usize>().ok())
        .filter(|n| (1..=256).contains(n))
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// Each vertex's piece: the id of one vertex of the connected piece it belongs to (vertices
/// joined by triangles, by union-find), the same id for every vertex of a piece; a vertex of
/// no triangle is its own piece.
pub fn piece_roots(triangles: &[[u32; 3]], vertices: usize) -> Vec<u32> {
    let mut parent: Vec<u32> = (0..vertices as u32).collect();
    fn root(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let up = parent[parent[x as usize] as usize];
            parent[x as usize] = up;
            x = up;
        }
        x
    }
    for t in triangles {
        let a = root(&mut parent, t[0]);
        for &v in &t[1..] {
            let b = root(&mut parent, v);
            if a != b {
                parent[b as usize] = a;
            }
        }
    }
    (0..vertices as u32).map(|v| root(&mut parent, v)).collect()
}

/// Axis-aligned bounds (min, max) of `points`; zero box when empty.
pub fn bounds_of(points: &[Vec3]) -> (Vec3, Vec3) {
    if points.is_empty() {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    points.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

fn parse_finite(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(format!("number '{s}' is not finite")),
        Err(_) => Err(format!("'{s}' is not a number")),
    }
}

fn resolve_index(s: &str, count: usize) -> Result<usize, String> {
    let i: i64 = s.parse().map_err(|_| format!("'{s}' is not an index"))?;
    let idx = if i > 0 {
        i - 1
    } else if i < 0 {
        count as i64 + i
    } else {
        return Err("index 0 is not valid in OBJ (indices start at 1)".into());
    };
    if idx < 0 || idx as usize >= count {
        return Err(format!("index {i} out of range (have {count})"));
    }
    Ok(idx as usize)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pieces_are_the_vertices_joined_by_triangles() {
        // two triangles sharing an edge, one apart, and a vertex of no triangle
        let r = piece_roots(&[[0, 1, 2], [2, 1, 3], [4, 5, 6]], 8);
        assert!(r[0] == r[1] && r[1] == r[2] && r[2] == r[3]);
        assert!(r[4] == r[5] && r[5] == r[6] && r[4] != r[0]);
        assert!(r[7] == 7 && r[7] != r[0] && r[7] != r[4]);
    }

    #[test]
    fn parses_quads_and_uvs() {
        let m = TriMesh::from_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n", "t").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
        assert_eq!(m.uvs[2], Vec2::new(1.0, 1.0));
        let back = TriMesh::from_obj(&m.to_obj("x"), "t2").unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn errors_name_line_and_reason() {
        let e = TriMesh::from_obj("v 0 0 0\nv 1 0 0\nv 1 x 0\n", "face.obj").unwrap_err();
        assert_eq!(e.to_string(), "face.obj:3: 'x' is not a number");
        let e = TriMesh::from_obj("v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 9\n", "face.obj").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("face.obj:4: index 9 out of range"),
            "{e}"
        );
    }
}
