//! What both searches (forced alignment and phone recognition) do to a three-state phone
//! HMM and to their back-pointers, written once.
//!
//! Contract: a phone's state scores and tokens are `[f32; 3]` and `[u32; 3]` (a token is
//! the index of the back-pointer of the phone entry its path came through, [`NONE`] for
//! none); its transition matrix is the model's `[[f32; 4]; 3]` (log, column 3 the exit).
//! [`advance`] moves the states one frame (before the frame's senone scores are added),
//! [`step`] does a whole frame of a phone (advance, entry, senone scores),
//! [`exit`] gives the best way out of the phone, [`compact`] drops the back-pointers no
//! live state reaches and [`backtrace`] follows them from the end. Nothing here knows
//! graphs, language models or audio.

/// No score: an unreachable state.
pub(crate) const NEG: f32 = f32::NEG_INFINITY;
/// No back-pointer.
pub(crate) const NONE: u32 = u32::MAX;

/// A back-pointer record: the phone entry before it, [`NONE`] at the start.
pub(crate) trait Backpointer: Copy {
    fn prev(&self) -> u32;
    fn set_prev(&mut self, prev: u32);
}

/// The beams a search tries in turn when nothing survives: the one asked for, four times
/// it, then no pruning; each wider than the one before (an unpruned search runs once).
pub(crate) fn widening(beam: f32) -> impl Iterator<Item = f32> {
    let mut last = f32::NEG_INFINITY;
    [beam, beam * 4.0, f32::INFINITY]
        .into_iter()
        .filter(move |&b| {
            let wider = b > last;
            last = last.max(b);
            wider
        })
}

/// The states after one frame of transitions within the phone (self-loops, next state,
/// the skip where the matrix has one), each with the token of the state it came from.
pub(crate) fn advance(s: &[f32; 3], tk: &[u32; 3], tr: &[[f32; 4]; 3]) -> ([f32; 3], [u32; 3]) {
    let mut ns = [NEG; 3];
    let mut nt = [NONE; 3];
    for j in 0..3usize {
        for i in j.saturating_sub(2)..=j {
            let v = s[i] + tr[i][j];
            if v > ns[j] {
                ns[j] = v;
                nt[j] = tk[i];
            }
        }
    }
    (ns, nt)
}

/// One frame of a phone: [`advance`], then its entry (`entry`, the best score of coming in
/// this frame) into the first state where it beats what was there, `record` giving the
/// entry's back-pointer token, then the frame's senone scores of its three states. Returns
/// the states, their tokens and the best of them.
pub(crate) fn step(
    s: &[f32; 3],
    tk: &[u32; 3],
    tr: &[[f32; 4]; 3],
    entry: f32,
    senones: [f32; 3],
    record: impl FnOnce() -> u32,
) -> ([f32; 3], [u32; 3], f32) {
    let (mut ns, mut nt) = advance(s, tk, tr);
    if entry > ns[0] {
        ns[0] = entry;
        nt[0] = record();
    }
    let mut best = NEG;
    for j in 0..3 {
        if ns[j] > NEG {
            ns[j] += senones[j];
            best = best.max(ns[j]);
        }
    }
    (ns, nt, best)
}

/// The best score of leaving the phone after this frame, and its token ([`NEG`] when no
/// state can leave).
pub(crate) fn exit(s: &[f32; 3], tk: &[u32; 3], tr: &[[f32; 4]; 3]) -> (f32, u32) {
    let mut best = (NEG, NONE);
    for i in 0..3 {
        let v = s[i] + tr[i][3];
        if v > best.0 {
            best = (v, tk[i]);
        }
    }
    best
}

/// Keeps only the entries that a live state of one of `nodes` reaches (in order, so an
/// entry's predecessor stays before it) and renumbers the tokens; the tokens of dead
/// states become [`NONE`].
pub(crate) fn compact<E: Backpointer>(
    entries: &mut Vec<E>,
    score: &[[f32; 3]],
    token: &mut [[u32; 3]],
    nodes: impl Iterator<Item = usize> + Clone,
) {
    let mut keep = vec![false; entries.len()];
    for b in nodes.clone() {
        for j in 0..3 {
            if score[b][j] == NEG {
                continue;
            }
            let mut k = token[b][j];
            while k != NONE && !keep[k as usize] {
                keep[k as usize] = true;
                k = entries[k as usize].prev();
            }
        }
    }
    let mut map = vec![NONE; entries.len()];
    let mut kept = 0usize;
    for i in 0..entries.len() {
        if keep[i] {
            map[i] = kept as u32;
            let mut e = entries[i];
            if e.prev() != NONE {
                e.set_prev(map[e.prev() as usize]);
            }
            entries[kept] = e;
            kept += 1;
        }
    }
    entries.truncate(kept);
    for b in nodes {
        for j in 0..3 {
            let t = token[b][j];
            token[b][j] = if score[b][j] == NEG || t == NONE {
                NONE
            } else {
                map[t as usize]
            };
        }
    }
}

/// The entries of the path whose last entry is `last`, first to last.
pub(crate) fn backtrace<E: Backpointer>(entries: &[E], last: u32) -> Vec<E> {
    let mut path = Vec::new();
    let mut k = last;
    while k != NONE {
        let e = entries[k as usize];
        path.push(e);
        k = e.prev();
    }
    path.reverse();
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Clone, Copy, Debug, PartialEq)]
    struct E(u32, u32);
    impl Backpointer for E {
        fn prev(&self) -> u32 {
            self.1
        }
        fn set_prev(&mut self, prev: u32) {
            self.1 = prev;
        }
    }

    #[test]
    fn beams_widen_and_an_unpruned_search_runs_once() {
        assert_eq!(
            widening(100.0).collect::<Vec<_>>(),
            [100.0, 400.0, f32::INFINITY]
        );
        assert_eq!(widening(f32::INFINITY).collect::<Vec<_>>(), [f32::INFINITY]);
    }

    #[test]
    fn states_move_right_and_leave_from_the_last() {
        let l = |p: f32| p.ln();
        // stay 0.6, move 0.4; the last state leaves with 0.4
        let tr = [
            [l(0.6), l(0.4), NEG, NEG],
            [NEG, l(0.6), l(0.4), NEG],
            [NEG, NEG, l(0.6), l(0.4)],
        ];
        let (s, t) = advance(&[0.0, NEG, NEG], &[7, NONE, NONE], &tr);
        assert_eq!(t, [7, 7, NONE]);
        assert!((s[0] - l(0.6)).abs() < 1e-6 && (s[1] - l(0.4)).abs() < 1e-6 && s[2] == NEG);
        assert_eq!(exit(&s, &t, &tr), (NEG, NONE));
        let (e, k) = exit(&[NEG, NEG, -1.0], &[NONE, NONE, 3], &tr);
        assert_eq!(k, 3);
        assert!((e - (-1.0 + l(0.4))).abs() < 1e-6);
    }

    #[test]
    fn compaction_keeps_what_live_states_reach_and_renumbers() {
        // 0 <- 1 <- 3 is live; 2 is garbage (its state died)
        let mut entries = vec![E(0, NONE), E(1, 0), E(2, 0), E(3, 1)];
        let score = [[0.0, NEG, NEG], [NEG, NEG, NEG]];
        let mut token = [[3, NONE, 2], [2, 2, 2]];
        compact(&mut entries, &score, &mut token, 0..2);
        assert_eq!(entries, vec![E(0, NONE), E(1, 0), E(3, 1)]);
        assert_eq!(token, [[2, NONE, NONE], [NONE, NONE, NONE]]);
        let path: Vec<u32> = backtrace(&entries, token[0][0])
            .iter()
            .map(|e| e.0)
            .collect();
        assert_eq!(path, [0, 1, 3]);
    }
}
