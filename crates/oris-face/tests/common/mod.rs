//! What the face tests share: the prepared canonical face, its default rig and their fields,
//! made once per test process.

use oris_face::{Face, PoseField, Rig};
use std::sync::OnceLock;

/// The canonical face, the default rig and the rig's precomputed fields.
pub fn setup() -> &'static (Face, Rig, PoseField) {
    static S: OnceLock<(Face, Rig, PoseField)> = OnceLock::new();
    S.get_or_init(|| {
        let face = Face::canonical();
        let rig = Rig::default_for(&face);
        let field = PoseField::new(&face, &rig);
        (face, rig, field)
    })
}
