//! Behaviour of `render` through the public API.

mod common;

use common::{canonical_face, close, covered, triangles};
use glam::Vec3;
use oris_mesh::Material;
use oris_render::{render, Camera, Look, Palette, RenderOptions, View};

/// Looking down -z at the origin from z = 10, 40 degrees vertical.
fn straight_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 10.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_deg: 40.0,
    }
}

fn flat(base: [u8; 3]) -> Look {
    Look {
        base,
        specular: 0.0,
        shininess: 1.0,
        lighting: 0.0,
    }
}

/// Options with flat (unlit) colours so pixel values are exact.
fn flat_opts(size: u32) -> RenderOptions {
    let palette = Palette::default()
        .with(Material::Skin, flat([40, 200, 60]))
        .with(Material::Lips, flat([220, 30, 40]))
        .with(Material::Teeth, flat([240, 240, 230]))
        .with(Material::Cavity, flat([20, 10, 160]));
    RenderOptions {
        width: size,
        height: size,
        supersample: 3,
        background: [1, 2, 3],
        palette,
        folds: None,
    }
}

/// A counter-clockwise (front-facing toward +z) triangle at depth z.
fn facing(z: f32, r: f32) -> [Vec3; 3] {
    [
        Vec3::new(-r, -r, z),
        Vec3::new(r, -r, z),
        Vec3::new(0.0, r, z),
    ]
}

#[test]
fn same_input_gives_identical_bytes() {
    let face = canonical_face();
    let opts = RenderOptions::new(160, 120);
    let cam = Camera::preset(View::ThreeQuarter, face.bounds(), opts.aspect());
    let a = render(&face, &face.positions, &cam, &opts);
    let b = render(&face, &face.positions, &cam, &opts);
    assert_eq!((a.width(), a.height()), (160, 120));
    assert_eq!(a.as_raw(), b.as_raw());
}

#[test]
fn facing_triangle_covers_expected_region() {
    let mesh = triangles(&[(facing(0.0, 2.0), Material::Skin)]);
    let opts = flat_opts(64);
    let img = render(&mesh, &mesh.positions, &straight_camera(), &opts);
    assert!(
        close(img.get_pixel(32, 32).0, [40, 200, 60], 1),
        "{:?}",
        img.get_pixel(32, 32)
    );
    for (x, y) in [(0, 0), (63, 0), (0, 63), (63, 63)] {
        assert_eq!(img.get_pixel(x, y).0, opts.background, "corner {x},{y}");
    }
    // Image half-height at the triangle's depth: 10 * tan(20 deg) = 3.64 cm,
    // so the triangle (4 cm wide at the bottom, 4 cm tall) spans about
    // 2 / 3.64 * 32 = 17.6 px either side of the centre.
    let (xs, ys): (Vec<u32>, Vec<u32>) = covered(&img, opts.background).unzip();
    let (x0, x1) = (*xs.iter().min().unwrap(), *xs.iter().max().unwrap());
    let (y0, y1) = (*ys.iter().min().unwrap(), *ys.iter().max().unwrap());
    assert!(
        (13..=15).contains(&x0) && (49..=50).contains(&x1),
        "x {x0}..{x1}"
    );
    assert!(
        (13..=15).contains(&y0) && (49..=50).contains(&y1),
        "y {y0}..{y1}"
    );
    // The apex is at the top: the top row is narrow, the bottom row wide.
    let row = |y| covered(&img, opts.background).filter(|p| p.1 == y).count();
    assert!(
        row(y0 + 1) < 6 && row(y1 - 1) > 30,
        "{} {}",
        row(y0 + 1),
        row(y1 - 1)
    );
}

#[test]
fn lit_triangle_keeps_its_material_hue() {
    let mesh = triangles(&[(facing(0.0, 2.0), Material::Lips)]);
    let opts = RenderOptions::new(32, 32);
    let img = render(&mesh, &mesh.positions, &straight_camera(), &opts);
    let [r, g, b] = img.get_pixel(16, 18).0;
    let base = Palette::default().look(Material::Lips).base;
    assert!(r > g + 40 && r > b + 30, "lips stay red: {r} {g} {b}");
    assert!((r as i32 - base[0] as i32).abs() < 60, "{r} vs {}", base[0]);
}

#[test]
fn back_facing_triangle_uses_cavity_look() {
    let mut p = facing(0.0, 2.0);
    p.swap(1, 2); // clockwise toward the viewer: we see its back
    let mesh = triangles(&[(p, Material::Skin)]);
    let opts = flat_opts(64);
    let img = render(&mesh, &mesh.positions, &straight_camera(), &opts);
    assert!(
        close(img.get_pixel(32, 32).0, [20, 10, 160], 1),
        "{:?}",
        img.get_pixel(32, 32)
    );

    // With the default palette the back is the dark cavity colour, barely lit.
    let opts = RenderOptions::new(64, 64);
    let img = render(&mesh, &mesh.positions, &straight_camera(), &opts);
    let cavity = Palette::default().look(Material::Cavity).base;
    let px = img.get_pixel(32, 32).0;
    assert!(close(px, cavity, 12), "{px:?} vs {cavity:?}");
}

#[test]
fn nearer_triangle_wins_in_either_order() {
    let near = (facing(1.0, 1.5), Material::Lips);
    let far = (facing(-1.0, 3.0), Material::Teeth);
    let opts = flat_opts(64);
    for mesh in [triangles(&[near, far]), triangles(&[far, near])] {
        let img = render(&mesh, &mesh.positions, &straight_camera(), &opts);
        assert!(close(img.get_pixel(32, 32).0, [220, 30, 40], 1));
        // Outside the small near one, inside the big far one.
        assert!(close(img.get_pixel(32, 52).0, [240, 240, 230], 1));
    }
}

#[test]
fn front_view_is_not_mirrored() {
    // A small triangle on the +x side shows on the right of the front view.
    let right = [
        Vec3::new(2.0, -0.5, 0.0),
        Vec3::new(3.0, -0.5, 0.0),
        Vec3::new(2.5, 0.5, 0.0),
    ];
    let up = right.map(|p| Vec3::new(p.y, p.x, p.z)); // mirrored to +y: wound clockwise
    let up = [up[0], up[2], up[1]];
    let mesh = triangles(&[(right, Material::Skin), (up, Material::Lips)]);
    let opts = flat_opts(64);
    let cam = Camera::preset(View::Front, (Vec3::splat(-3.0), Vec3::splat(3.0)), 1.0);
    let img = render(&mesh, &mesh.positions, &cam, &opts);
    let (mut on_right, mut on_top) = (0, 0);
    for (x, y) in covered(&img, opts.background) {
        let p = img.get_pixel(x, y).0;
        if close(p, [40, 200, 60], 1) {
            assert!(x > 40 && (28..36).contains(&y), "+x triangle at {x},{y}");
            on_right += 1;
        }
        if close(p, [220, 30, 40], 1) {
            assert!(y < 24 && (28..36).contains(&x), "+y triangle at {x},{y}");
            on_top += 1;
        }
    }
    assert!(on_right > 10 && on_top > 10, "{on_right} {on_top}");

    // Profile: the nose tip (largest z) lands on the image's left half.
    let face = canonical_face();
    let opts = RenderOptions::new(96, 96);
    let cam = Camera::preset(View::Profile, face.bounds(), 1.0);
    let img = render(&face, &face.positions, &cam, &opts);
    let (xs, _): (Vec<u32>, Vec<u32>) = covered(&img, opts.background).unzip();
    assert!(*xs.iter().min().unwrap() < 30, "nose toward the left edge");
}

#[test]
fn front_view_coverage_is_symmetric() {
    let face = canonical_face();
    let opts = RenderOptions::new(256, 256);
    let cam = Camera::preset(View::Front, face.bounds(), opts.aspect());
    let img = render(&face, &face.positions, &cam, &opts);
    let (mut left, mut right) = (0usize, 0usize);
    for (x, _) in covered(&img, opts.background) {
        if x < 128 {
            left += 1;
        } else {
            right += 1;
        }
    }
    let total = (left + right) as f64;
    assert!(total > 0.3 * 256.0 * 256.0, "face fills the frame: {total}");
    let rel = (left as f64 - right as f64).abs() / total;
    assert!(rel < 0.01, "left {left} right {right}");
}

#[test]
fn profile_is_narrower_than_tall() {
    let face = canonical_face();
    let opts = RenderOptions::new(128, 128);
    let cam = Camera::preset(View::Profile, face.bounds(), opts.aspect());
    let img = render(&face, &face.positions, &cam, &opts);
    let (xs, ys): (Vec<u32>, Vec<u32>) = covered(&img, opts.background).unzip();
    let w = xs.iter().max().unwrap() - xs.iter().min().unwrap() + 1;
    let h = ys.iter().max().unwrap() - ys.iter().min().unwrap() + 1;
    assert!(w * 10 < h * 8, "profile {w} x {h}");
    // The preset fits the box: nothing touches the image border.
    assert!(*ys.iter().min().unwrap() > 0 && *ys.iter().max().unwrap() < 127);
}

#[test]
fn presets_frame_identically_for_the_same_box() {
    let face = canonical_face();
    let mut moved = face.positions.clone();
    for p in &mut moved {
        p.y -= 0.5; // e.g. a jaw-open frame; framing follows the rest bounds
    }
    let a = Camera::preset(View::Front, face.bounds(), 1.0);
    let b = Camera::preset(View::Front, face.bounds(), 1.0);
    assert_eq!(a, b);
    let opts = RenderOptions::new(64, 64);
    let img = render(&face, &moved, &a, &opts);
    assert_eq!((img.width(), img.height()), (64, 64));
}

#[test]
fn triangle_through_the_camera_is_clipped_not_wrapped() {
    // One vertex behind the eye: only the part in front of the near plane
    // is drawn, and it stays where the in-front part projects.
    let p = [
        Vec3::new(-1.0, -1.0, 0.0),
        Vec3::new(1.0, -1.0, 0.0),
        Vec3::new(0.0, -1.0, 20.0),
    ];
    let mesh = triangles(&[(p, Material::Skin)]);
    let opts = flat_opts(64);
    let img = render(&mesh, &mesh.positions, &straight_camera(), &opts);
    let n = covered(&img, opts.background).count();
    assert!(n > 0);
    assert!(
        covered(&img, opts.background).all(|(_, y)| y > 32),
        "below the horizon only"
    );
}

#[test]
fn degenerate_inputs_do_not_panic() {
    let mesh = triangles(&[([Vec3::ZERO; 3], Material::Skin)]);
    let opts = RenderOptions {
        supersample: 0,
        ..RenderOptions::new(8, 8)
    };
    let img = render(&mesh, &mesh.positions, &straight_camera(), &opts);
    assert!(img.pixels().all(|p| p.0 == opts.background));
    let img = render(
        &mesh,
        &mesh.positions,
        &straight_camera(),
        &RenderOptions::new(0, 5),
    );
    assert_eq!((img.width(), img.height()), (0, 5));
    let nan = [Vec3::splat(f32::NAN); 3];
    let img = render(&mesh, &nan, &straight_camera(), &opts);
    assert!(img.pixels().all(|p| p.0 == opts.background));
}

#[test]
fn bad_view_name_lists_the_choices() {
    let e = "side".parse::<View>().unwrap_err().to_string();
    for choice in ["front", "three-quarter", "profile"] {
        assert!(e.contains(choice), "{e}");
    }
    assert!(e.contains("'side'"), "{e}");
}
