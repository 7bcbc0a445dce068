//! Unit tests of the edge-adaptive renderer's internals: the AVX2 and portable paths
//! give the same bytes, and snapping matches `f32::round`.

use super::setup::snap;
use super::*;
use crate::{Camera, RenderOptions, View};
use oris_core::{Face, Pose, PoseField, Rig};
use std::sync::atomic::Ordering;

/// The AVX2 paths (spans, lighting) and the portable ones give the same bytes.
#[test]
fn vector_and_portable_paths_agree() {
    let face = Face::canonical();
    let rig = Rig::default_for(&face);
    let mut pose = Pose::neutral(&rig);
    pose.set(&rig, "jaw", 0.6).unwrap();
    let positions = PoseField::new(&face, &rig).evaluate(&rig, &pose);
    for (view, ss) in [
        (View::Front, 3),
        (View::ThreeQuarter, 2),
        (View::Profile, 4),
    ] {
        let opts = RenderOptions {
            supersample: ss,
            ..RenderOptions::new(320, 180)
        };
        let cam = Camera::preset(view, face.skin_bounds, opts.aspect());
        let fast = Renderer::new().render(&face.mesh, &positions, &cam, &opts);
        PORTABLE_ONLY.store(true, Ordering::Relaxed);
        let portable = Renderer::new().render(&face.mesh, &positions, &cam, &opts);
        PORTABLE_ONLY.store(false, Ordering::Relaxed);
        assert_eq!(fast.as_raw(), portable.as_raw(), "{view} ss{ss}");
    }
}

#[test]
fn snapping_matches_f32_round() {
    for x in [
        0.0f32,
        0.49,
        0.5,
        -0.5,
        1.25,
        -3.75,
        1023.998,
        -0.001,
        4096.5 / 256.0,
    ] {
        assert_eq!(snap(x), (x * SUB).round() as i64, "{x}");
    }
}
