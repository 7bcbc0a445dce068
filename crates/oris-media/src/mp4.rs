//! The edit list of an MP4/M4A file's sound track: which of its decoded samples are the
//! audio. AAC starts with the encoder's priming (1,024 samples from ffmpeg and Apple's
//! encoders, 64 ms at 16 kHz) and ends padded to a whole frame; the file's edit list
//! (`moov/trak/edts/elst`) says where the audio starts and how long it lasts. The decoder
//! (symphonia 0.5) reads the list but does not apply it, so every time in a voice memo would
//! be late by the priming.
//!
//! Contract: [`damage`] says why a file's boxes would make the MP4 reader misbehave (a
//! table announcing more entries than its box holds, a box past its parent), before it
//! sees them; [`sound_edit`] reads the boxes of a file (any reader that seeks) and gives the
//! first sound track's first non-empty edit, or `None` when there is none or the boxes do
//! not hold together; it never panics and reads at most [`MAX_MOOV`] bytes of them. What to
//! do with the edit is the decoder's business.

use std::io::{Read, Seek, SeekFrom};

/// The most bytes of a `moov` box read (its sample tables grow with the length: about
/// 8 bytes a packet, so 64 MiB covers days of AAC).
pub const MAX_MOOV: u64 = 64 << 20;

/// Where a sound track's audio lies among its decoded samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Edit {
    /// Samples to drop from the start, in the track's own timescale (`mdhd`).
    pub media_time: u64,
    /// The track's timescale (ticks per second; for audio, usually its sample rate).
    pub media_timescale: u32,
    /// How long the audio lasts, in the movie's timescale (`mvhd`); `None` for "to the end".
    pub duration: Option<u64>,
    /// The movie's timescale.
    pub movie_timescale: u32,
}

impl Edit {
    /// The frames to skip and (when the edit says) to keep at `rate` frames per second.
    pub fn frames_at(&self, rate: u32) -> (u64, Option<u64>) {
        let scale = |t: u64, ts: u32| (t as u128 * rate as u128 / ts.max(1) as u128) as u64;
        (
            scale(self.media_time, self.media_timescale),
            self.duration.map(|d| scale(d, self.movie_timescale)),
        )
    }
}

/// The first sound track's first non-empty edit (see the module's contract).
pub fn sound_edit(r: &mut (impl Read + Seek)) -> Option<Edit> {
    let tops = top_boxes(r).ok()?;
    let &(_, at, len) = tops.iter().find(|(k, _, _)| k == b"moov")?;
    edit_of_moov(&read_body(r, at, len).ok()?)
}

/// Why a file's boxes cannot be handed to the MP4 reader, or `None` when they can: every
/// box inside its parent and the file, and every sample table's entry count within its
/// box. The reader (symphonia 0.5) reserves memory for the count a table announces before
/// reading it, so a damaged count of four billion stopped the process for want of 33 GB
/// (found by `oris-fuzz`); a handler box shorter than its fixed fields made it reserve a
/// wrapped-around length.
pub fn damage(r: &mut (impl Read + Seek)) -> Option<String> {
    let tops = match top_boxes(r) {
        Ok(t) => t,
        Err(why) => return Some(why),
    };
    for (kind, at, len) in tops
        .into_iter()
        .filter(|(k, _, _)| matches!(k, b"moov" | b"moof"))
    {
        let body = match read_body(r, at, len) {
            Ok(body) => body,
            Err(why) => {
                return Some(format!(
                    "its '{}' box: {why}",
                    String::from_utf8_lossy(&kind)
                ))
            }
        };
        if let Some(why) = damage_inside(&body, 0, false) {
            return Some(why);
        }
    }
    None
}

/// The file's top-level boxes: (type, payload offset, payload length), each checked to
/// lie within the file.
fn top_boxes(r: &mut (impl Read + Seek)) -> Result<Vec<([u8; 4], u64, u64)>, String> {
    let end = r
        .seek(SeekFrom::End(0))
        .map_err(|e| format!("cannot read it: {e}"))?;
    let mut out = Vec::new();
    let mut at = 0u64;
    while at + 8 <= end {
        let mut head = [0u8; 16];
        r.seek(SeekFrom::Start(at))
            .and_then(|_| r.read_exact(&mut head[..8]))
            .map_err(|e| format!("cannot read the box at byte {at}: {e}"))?;
        let kind = [head[4], head[5], head[6], head[7]];
        let (size, header) = match u32::from_be_bytes([head[0], head[1], head[2], head[3]]) {
            0 => (end - at, 8),
            1 => {
                r.read_exact(&mut head[8..16])
                    .map_err(|_| format!("the 64-bit size of the box at byte {at} is cut off"))?;
                (
                    u64::from_be_bytes(head[8..16].try_into().expect("8 bytes")),
                    16,
                )
            }
            s => (u64::from(s), 8),
        };
        if size < header || at.saturating_add(size) > end {
            return Err(format!(
                "box '{}' at byte {at} claims {size} bytes, past the end of the file ({end} bytes)",
                String::from_utf8_lossy(&kind)
            ));
        }
        out.push((kind, at + header, size - header));
        at += size;
    }
    Ok(out)
}

/// A top-level box's payload, at most [`MAX_MOOV`] bytes.
fn read_body(r: &mut (impl Read + Seek), at: u64, len: u64) -> Result<Vec<u8>, String> {
    if len > MAX_MOOV {
        return Err(format!("{len} bytes, more than {MAX_MOOV}"));
    }
    let mut body = vec![0u8; len as usize];
    r.seek(SeekFrom::Start(at))
        .and_then(|_| r.read_exact(&mut body))
        .map_err(|e| format!("cannot read it: {e}"))?;
    Ok(body)
}

/// Boxes holding boxes that the reader descends into (`meta` has version and flags first).
const CONTAINERS: [&[u8; 4]; 12] = [
    b"moov", b"trak", b"mdia", b"minf", b"stbl", b"edts", b"mvex", b"moof", b"traf", b"udta",
    b"dinf", b"ilst",
];

/// `items`: the boxes of `body` are the items of an `ilst`, each holding `data` boxes.
fn damage_inside(body: &[u8], depth: usize, items: bool) -> Option<String> {
    if depth > 16 {
        return Some("boxes nested too deep".into());
    }
    let mut at = 0usize;
    while at + 8 <= body.len() {
        let declared = be32(body, at)? as u64;
        let kind: [u8; 4] = body[at + 4..at + 8].try_into().ok()?;
        let (header, size) = match declared {
            0 => (8, (body.len() - at) as u64),
            1 => (16, be64(body, at + 8).unwrap_or(0)),
            s => (8, s),
        };
        let name = String::from_utf8_lossy(&kind).into_owned();
        if size < header || size > (body.len() - at) as u64 {
            return Some(format!(
                "box '{name}' claims {size} bytes, more than its parent holds"
            ));
        }
        let payload = &body[at + header as usize..at + size as usize];
        // (entry count offset, bytes per entry) of the tables read into reserved memory
        let table = match &kind {
            b"stco" | b"stss" => Some((4, 4)),
            b"co64" | b"stts" | b"ctts" => Some((4, 8)),
            b"stsc" => Some((4, 12)),
            b"stsz" if be32(payload, 4) == Some(0) => Some((8, 4)),
            _ => None,
        };
        if let Some((count_at, entry)) = table {
            let count = be32(payload, count_at).map_or(u64::MAX, u64::from);
            let room = (payload.len().saturating_sub(count_at + 4) / entry) as u64;
            if count > room {
                return Some(format!(
                    "its '{name}' table announces {count} entries; its box holds {room}"
                ));
            }
        }
        if (&kind == b"hdlr" && payload.len() < 24) || (&kind == b"data" && payload.len() < 8) {
            return Some(format!(
                "its '{name}' box is {} bytes, too short",
                payload.len()
            ));
        }
        if items || CONTAINERS.contains(&&kind) || &kind == b"meta" {
            let inner = if &kind == b"meta" {
                payload.get(4..).unwrap_or(&[])
            } else {
                payload
            };
            if let Some(why) = damage_inside(inner, depth + 1, &kind == b"ilst") {
                return Some(why);
            }
        }
        at += size as usize;
    }
    None
}

/// The boxes directly inside `body`: (type, payload).
fn boxes(body: &[u8]) -> impl Iterator<Item = ([u8; 4], &[u8])> {
    let mut at = 0usize;
    std::iter::from_fn(move || {
        let size = be32(body, at)? as usize;
        let kind: [u8; 4] = body.get(at + 4..at + 8)?.try_into().ok()?;
        let (header, size) = match size {
            0 => (8, body.len() - at),
            1 => (16, usize::try_from(be64(body, at + 8)?).ok()?),
            s => (8, s),
        };
        let payload = body.get(at + header..at.checked_add(size)?)?;
        at += size;
        Some((kind, payload))
    })
}

fn child<'a>(body: &'a [u8], kind: &[u8; 4]) -> Option<&'a [u8]> {
    boxes(body).find(|(k, _)| k == kind).map(|(_, p)| p)
}

/// The timescale of an `mvhd` or `mdhd` payload (both put it after the version's dates).
fn timescale(payload: &[u8]) -> Option<u32> {
    let at = if *payload.first()? == 1 {
        4 + 16
    } else {
        4 + 8
    };
    be32(payload, at).filter(|&t| t > 0)
}

fn edit_of_moov(moov: &[u8]) -> Option<Edit> {
    let movie_timescale = timescale(child(moov, b"mvhd")?)?;
    let sound = boxes(moov)
        .filter(|(k, _)| k == b"trak")
        .find(|(_, trak)| {
            child(trak, b"mdia")
                .and_then(|m| child(m, b"hdlr"))
                .and_then(|h| h.get(8..12))
                == Some(b"soun".as_slice())
        })?;
    let trak = sound.1;
    let media_timescale = timescale(child(child(trak, b"mdia")?, b"mdhd")?)?;
    let elst = child(child(trak, b"edts")?, b"elst")?;
    let version = *elst.first()?;
    let count = be32(elst, 4)? as usize;
    let entry = if version == 1 { 20 } else { 12 };
    (0..count.min(elst.len() / entry)).find_map(|i| {
        let at = 8 + i * entry;
        let (duration, media_time) = if version == 1 {
            (be64(elst, at)?, be64(elst, at + 8)? as i64)
        } else {
            (be32(elst, at)? as u64, be32(elst, at + 4)? as i32 as i64)
        };
        // -1 is an empty edit (a pause before the track starts)
        (media_time >= 0).then_some(Edit {
            media_time: media_time as u64,
            media_timescale,
            duration: (duration > 0).then_some(duration),
            movie_timescale,
        })
    })
}

fn be32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_be_bytes(
        b.get(at..at.checked_add(4)?)?.try_into().ok()?,
    ))
}

fn be64(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_be_bytes(
        b.get(at..at.checked_add(8)?)?.try_into().ok()?,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Cursor;

    fn bx(kind: &[u8; 4], payload: &[u8]) -> Vec<u8> {
        let mut v = ((payload.len() + 8) as u32).to_be_bytes().to_vec();
        v.extend_from_slice(kind);
        v.extend_from_slice(payload);
        v
    }

    /// version 0 `mvhd`/`mdhd`: flags, two dates, the timescale, a duration
    fn header(timescale: u32) -> Vec<u8> {
        let mut v = vec![0u8; 12];
        v.extend(timescale.to_be_bytes());
        v.extend([0u8; 4]);
        v
    }

    fn trak(handler: &[u8; 4], timescale: u32, edits: &[(u32, i32)]) -> Vec<u8> {
        let mut hdlr = vec![0u8; 8];
        hdlr.extend_from_slice(handler);
        hdlr.extend([0u8; 12]);
        let mdia = [bx(b"mdhd", &header(timescale)), bx(b"hdlr", &hdlr)].concat();
        let mut elst = vec![0u8; 4];
        elst.extend((edits.len() as u32).to_be_bytes());
        for (d, t) in edits {
            elst.extend(d.to_be_bytes());
            elst.extend(t.to_be_bytes());
            elst.extend([0, 1, 0, 0]);
        }
        bx(
            b"trak",
            &[bx(b"edts", &bx(b"elst", &elst)), bx(b"mdia", &mdia)].concat(),
        )
    }

    fn file(traks: &[Vec<u8>]) -> Vec<u8> {
        let moov = [vec![bx(b"mvhd", &header(1000))], traks.to_vec()]
            .concat()
            .concat();
        [
            bx(b"ftyp", b"M4A \0\0\0\0"),
            bx(b"mdat", &[0u8; 100]),
            bx(b"moov", &moov),
        ]
        .concat()
    }

    #[test]
    fn the_sound_tracks_first_edit_past_a_video_track_and_an_empty_edit() {
        let f = file(&[
            trak(b"vide", 15360, &[(11367, 0)]),
            trak(b"soun", 16000, &[(500, -1), (11350, 1024)]),
        ]);
        let e = sound_edit(&mut Cursor::new(&f)).unwrap();
        assert_eq!(
            e,
            Edit {
                media_time: 1024,
                media_timescale: 16000,
                duration: Some(11350),
                movie_timescale: 1000
            }
        );
        assert_eq!(e.frames_at(16000), (1024, Some(181_600)));
        assert_eq!(e.frames_at(48000), (3072, Some(544_800)));
        // no sound track, or no edit list: none
        assert_eq!(
            sound_edit(&mut Cursor::new(file(&[trak(b"vide", 1, &[(1, 0)])]))),
            None
        );
        assert_eq!(
            sound_edit(&mut Cursor::new(file(&[trak(b"soun", 16000, &[])]))),
            None
        );
    }

    #[test]
    fn a_table_announcing_more_entries_than_its_box_holds_is_damage() {
        let real = include_bytes!("../../../data/speech/bobby.m4a");
        assert_eq!(damage(&mut Cursor::new(&real[..])), None);
        let e = sound_edit(&mut Cursor::new(&real[..])).unwrap();
        assert_eq!((e.media_time, e.media_timescale), (1024, 48000));
        // every table's count, then every hdlr, made impossible
        for (kind, offset, value) in [
            (b"stsc", 12, u32::MAX),
            (b"stco", 12, 0x4000_0000),
            (b"stsz", 16, 1_000_000),
            (b"stts", 12, 70_000),
            (b"hdlr", 0, 20),
        ] {
            let at = real.windows(4).position(|w| w == kind).unwrap() - 4;
            let mut g = real.to_vec();
            g[at + offset..at + offset + 4].copy_from_slice(&value.to_be_bytes());
            let why = damage(&mut Cursor::new(&g)).unwrap_or_else(|| panic!("{kind:?}"));
            let name = String::from_utf8_lossy(kind).into_owned();
            assert!(
                why.contains(&name) || why.contains("claims"),
                "{name}: {why}"
            );
        }
    }

    #[test]
    fn cut_or_damaged_boxes_give_none_and_never_panic() {
        let f = file(&[trak(b"soun", 16000, &[(11350, 1024)])]);
        for n in 0..f.len() {
            let _ = sound_edit(&mut Cursor::new(&f[..n]));
        }
        for i in 0..f.len() {
            for b in [0u8, 1, 0xff] {
                let mut g = f.clone();
                g[i] = b;
                let _ = sound_edit(&mut Cursor::new(&g));
            }
        }
        assert!(sound_edit(&mut Cursor::new(&f[..f.len() - 1])).is_none());
    }
}
