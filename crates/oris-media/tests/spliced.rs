//! `VideoEncoder::push_spliced` hands ffmpeg the frames' pages instead of copies: a buffer
//! it gives back must have been read in full, so overwriting it at once changes nothing
//! ffmpeg gets. A stand-in ffmpeg (a shell script reading its stdin in small pieces with
//! `dd`) stores the stream; its own test binary because it sets ORIS_FFMPEG.

#[cfg(unix)]
#[test]
fn spliced_frames_reach_the_encoder_unchanged_though_every_returned_buffer_is_overwritten() {
    use oris_media::{PixelFormat, VideoEncoder, VideoSpec};
    use std::os::unix::fs::PermissionsExt;

    let dir = tempfile::tempdir().unwrap();
    let script = dir.path().join("ffmpeg");
    // the output is the last argument; 1000-byte reads lag far behind the writer
    std::fs::write(
        &script,
        "#!/bin/sh\nfor last; do :; done\nexec dd bs=1000 of=\"$last\" 2>/dev/null\n",
    )
    .unwrap();
    std::fs::set_permissions(&script, std::fs::Permissions::from_mode(0o755)).unwrap();
    std::env::set_var("ORIS_FFMPEG", &script);

    // 320x240 YUV 4:2:0 is 115,200 bytes: more than a default pipe (64 KiB) holds
    let (w, h, frames) = (320u32, 240u32, 40usize);
    let spec = VideoSpec {
        input: PixelFormat::Yuv420p,
        ..VideoSpec::new(w, h, 30, 1)
    };
    let n = spec.frame_bytes();
    let content = |i: usize| -> Vec<u8> {
        (0..n)
            .map(|k| (k.wrapping_mul(31) ^ i.wrapping_mul(97)) as u8)
            .collect()
    };
    let out = dir.path().join("v.mp4");
    let mut enc = VideoEncoder::start(spec, &out).unwrap();
    let mut spare: Vec<Vec<u8>> = Vec::new();
    let mut expected = Vec::new();
    for i in 0..frames {
        let mut buf = spare.pop().unwrap_or_default();
        buf.clear();
        buf.extend_from_slice(&content(i));
        expected.extend_from_slice(&buf);
        if let Some(mut back) = enc.push_spliced(buf).unwrap() {
            back.fill(0xAA); // reused at once, as the video workers do
            spare.push(back);
        }
    }
    assert!(spare.len() <= 1, "one buffer at a time comes back");
    enc.finish().unwrap();
    let got = std::fs::read(&out).unwrap();
    assert_eq!(got.len(), expected.len());
    assert!(
        got == expected,
        "the stored stream equals the frames pushed"
    );
}
