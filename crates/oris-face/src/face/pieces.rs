//! Pieces of a user's mesh that are not joined to the face.
//!
//! Contract: given the raw mesh and its description, name every connected piece other
//! than the face's own (the one holding the `chin` landmark), for a warning. It changes
//! nothing.

use crate::description::FaceDescription;
use crate::mesh::TriMesh;
use glam::Vec3;
use std::collections::BTreeMap;

/// Pieces of the mesh not joined by edges to the face (the piece holding the `chin`
/// landmark): a head's own teeth, eyeballs, hair or body kept as separate meshes. Such a
/// piece is taken for skin: it does not turn rigidly with the jaw or the gaze as teeth and
/// eyeballs do, and only bends where a muscle's zone reaches it. Each is named with its
/// vertices and the landmark it lies nearest, for the user to remove or join.
pub(super) fn detached_pieces(mesh: &TriMesh, d: &FaceDescription) -> Vec<String> {
    let n = mesh.positions.len();
    let roots = crate::mesh::piece_roots(&mesh.triangles, n);
    let Some(chin) = d.landmark("chin") else {
        return vec![];
    };
    let face = roots[chin as usize];
    let mut used = vec![false; n];
    for t in &mesh.triangles {
        for &v in t {
            used[v as usize] = true;
        }
    }
    // pieces by root: (vertex count, lowest and highest vertex, sum of positions)
    let mut pieces: BTreeMap<u32, (usize, usize, usize, Vec3)> = BTreeMap::new();
    for (v, _) in used.iter().enumerate().filter(|(_, u)| **u) {
        // (a vertex of no triangle is never drawn)
        let r = roots[v];
        if r == face {
            continue;
        }
        let e = pieces.entry(r).or_insert((0, v, v, Vec3::ZERO));
        e.0 += 1;
        e.2 = v;
        e.3 += mesh.positions[v];
    }
    if pieces.is_empty() {
        return vec![];
    }
    let nearest = |c: Vec3| {
        d.landmarks
            .iter()
            .min_by(|a, b| {
                let da = mesh.positions[*a.1 as usize].distance_squared(c);
                let db = mesh.positions[*b.1 as usize].distance_squared(c);
                da.total_cmp(&db)
            })
            .map_or("?", |(name, _)| name.as_str())
    };
    let mut list: Vec<(usize, usize, usize, Vec3)> = pieces.into_values().collect();
    list.sort_by_key(|p| std::cmp::Reverse(p.0));
    let named: Vec<String> = list
        .iter()
        .take(6)
        .map(|&(count, lo, hi, sum)| {
            format!(
                "{count} vertices (ids {lo}..{hi}) nearest {}",
                nearest(sum / count as f32)
            )
        })
        .collect();
    vec![format!(
        "{} piece{} of the mesh {} not joined to the face (the piece holding the chin): {}{}. \
         oris takes them for skin: they do not turn with the jaw or the gaze as teeth and \
         eyeballs do, and bend only where a muscle reaches them. Remove them from the mesh (oris \
         builds its own teeth, tongue and eyeballs), or join them to the face by shared vertices",
        list.len(),
        if list.len() == 1 { "" } else { "s" },
        if list.len() == 1 { "is" } else { "are" },
        named.join("; "),
        if list.len() > 6 { "; ..." } else { "" }
    )]
}
