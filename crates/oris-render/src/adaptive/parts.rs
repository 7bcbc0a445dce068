//! The closed, consistently wound parts of a mesh ([`Parts`]) and which of their faces
//! a frame may skip ([`Cull`]). Contract: a pure function of the triangle list (cached
//! process-wide for the last mesh), no rendering state.

/// Which faces of a closed part cannot be seen this frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Cull {
    None,
    /// Outward-wound part: its back faces.
    Back,
    /// Inward-wound part: its front faces.
    Front,
}

/// The connected parts of a mesh (triangles linked by shared vertices) that are closed
/// and consistently wound: every directed edge `a -> b` of the part appears exactly once,
/// and so does `b -> a`. Seen from outside, such a surface hides the faces turned away
/// from the viewer behind the ones turned toward it (a ray from outside enters through a
/// face turned toward it first), so they need not be drawn: the teeth, gums, tongue and
/// eyeballs of the prepared face, about a quarter of its triangles each frame. A pure
/// function of the triangle list, cached by comparing the whole list.
#[derive(Default)]
pub(super) struct Parts {
    pub(super) triangles: Vec<[u32; 3]>,
    pub(super) vertices: usize,
    /// Per triangle and per vertex: the closed part's index (`< closed.len()`), or
    /// `u32::MAX` for open parts and unused vertices.
    pub(super) tri_part: Vec<u32>,
    pub(super) vertex_part: Vec<u32>,
    /// One entry per closed part.
    pub(super) closed: Vec<()>,
}

impl Parts {
    /// [`Parts::of`], through a process-wide cache of the last mesh analysed, so fresh
    /// renderers (one per thread, per call of `render_frames`) do not redo it.
    pub(super) fn shared(triangles: &[[u32; 3]], vertices: usize) -> std::sync::Arc<Parts> {
        use std::sync::{Arc, Mutex};
        static LAST: Mutex<Option<Arc<Parts>>> = Mutex::new(None);
        let mut last = LAST.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(p) = last.as_ref() {
            if p.vertices == vertices && p.triangles == triangles {
                return Arc::clone(p);
            }
        }
        let p = Arc::new(Parts::of(triangles, vertices));
        *last = Some(Arc::clone(&p));
        p
    }

    fn of(triangles: &[[u32; 3]], vertices: usize) -> Parts {
        let roots = oris_mesh::piece_roots(triangles, vertices);
        // Directed edges, sorted: closed and consistent iff each appears once and its
        // reverse once.
        let mut edges: Vec<u64> = triangles
            .iter()
            .flat_map(|t| (0..3).map(move |k| (t[k] as u64) << 32 | t[(k + 1) % 3] as u64))
            .collect();
        edges.sort_unstable();
        let count = |e: u64| {
            let lo = edges.partition_point(|&x| x < e);
            edges[lo..].iter().take_while(|&&x| x == e).count()
        };
        let mut open = vec![false; vertices];
        for t in triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let fine = a != b
                    && count((a as u64) << 32 | b as u64) == 1
                    && count((b as u64) << 32 | a as u64) == 1;
                if !fine {
                    open[roots[a as usize] as usize] = true;
                }
            }
        }
        let mut index = vec![u32::MAX; vertices];
        let mut closed = Vec::new();
        let mut used = vec![false; vertices];
        for t in triangles {
            used[roots[t[0] as usize] as usize] = true;
        }
        for r in 0..vertices {
            if used[r] && roots[r] as usize == r && !open[r] {
                index[r] = closed.len() as u32;
                closed.push(());
            }
        }
        let vertex_part = roots.iter().map(|&r| index[r as usize]).collect();
        let tri_part = triangles
            .iter()
            .map(|t| index[roots[t[0] as usize] as usize])
            .collect();
        Parts {
            triangles: triangles.to_vec(),
            vertices,
            tri_part,
            vertex_part,
            closed,
        }
    }
}
