//! Where a mesh's skin may fold, as plain per-vertex data: a face rig's fold regions
//! (forehead lines, the frown's furrows, crow's feet, ...) resolved to its vertices, for a
//! renderer to draw as fine wrinkles where the skin is squeezed. Contract: data only; it
//! does not move vertices and knows nothing of muscles or of how the folds are drawn.

use glam::Vec3;

/// One vertex's folds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FoldVertex {
    /// How much this vertex may fold, 0..1 (0: never).
    pub weight: f32,
    /// Where it lies across the folds, in folds: one crease at every whole number.
    pub phase: f32,
    /// The direction across the folds at rest (the direction the skin is squeezed in to
    /// fold; unit, in the mesh's space).
    pub across: Vec3,
}

/// Per vertex of a mesh, its [`FoldVertex`] (empty: nothing folds).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FoldMap {
    /// One entry per mesh vertex, or none.
    pub vertices: Vec<FoldVertex>,
}

impl FoldMap {
    /// Nothing folds.
    pub fn is_empty(&self) -> bool {
        self.vertices.iter().all(|v| v.weight <= 0.0)
    }
}
