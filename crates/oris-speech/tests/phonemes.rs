//! The phoneme layer against the reference tables and real aligner output in the
//! repository's `data/` (see data/README.md for where each file came from).

use oris_speech::phoneme::{
    Alphabet, Alphabets, Articulation, Inventory, PhonemeClass, DEFAULT_INVENTORY, PAUSE, SILENCE,
};
use std::collections::HashMap;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data");

fn data(rel: &str) -> String {
    let path = format!("{DATA}/{rel}");
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read the reference file {path}: {e}"))
}

/// Rows of a TSV (comment lines skipped) as column-name -> cell maps.
fn tsv(rel: &str) -> Vec<HashMap<String, String>> {
    let text = data(rel);
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty());
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split('\t')
        .map(String::from)
        .collect();
    lines
        .map(|l| {
            let cells: Vec<&str> = l.split('\t').collect();
            assert_eq!(cells.len(), header.len(), "{rel}: row '{l}'");
            header
                .iter()
                .cloned()
                .zip(cells.iter().map(|c| c.to_string()))
                .collect()
        })
        .collect()
}

fn inv() -> &'static Inventory {
    Inventory::dectalk()
}

fn abc() -> &'static Alphabets {
    Alphabets::dectalk()
}

fn resolve(a: Alphabet, s: &str) -> Vec<&'static str> {
    abc().resolve(a, s).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn inventory_is_silence_the_55_and_pause_in_dectalk_order() {
    let rows = tsv("reference/dectalk-phonemes.tsv");
    assert_eq!(rows.len(), 57);
    let codes: Vec<&str> = inv().iter().map(|p| p.code.as_str()).collect();
    assert_eq!(codes.len(), 57);
    for (i, row) in rows[..56].iter().enumerate() {
        assert_eq!(row["idx"], i.to_string());
        let p = &inv().phonemes()[i];
        assert_eq!(p.code, row["arpabet"], "idx {i}");
        assert_eq!(p.ascky, row["ascky"].chars().next(), "idx {i}");
        assert_eq!(p.example, row["example"], "idx {i}");
    }
    assert_eq!(codes[0], SILENCE);
    assert_eq!(codes[56], PAUSE);
    assert_eq!(rows[56]["arpabet"], "df");
    assert_eq!(inv().canonical("df"), Some("dx"));
    assert_eq!(inv().aliases().collect::<Vec<_>>(), [("df", "dx")]);
}

#[test]
fn durations_match_dectalk_phonemes_tsv() {
    let mut checked = 0;
    for row in tsv("reference/dectalk-phonemes.tsv") {
        let p = inv().get(&row["arpabet"]).expect(&row["arpabet"]);
        let d = p.duration;
        if row["arpabet"] == "df" {
            // DECtalk 4.3 only: the alias's 4.3 durations are dx's.
            assert_eq!(
                (row["inhdr41"].as_str(), row["mindur41"].as_str()),
                ("", "")
            );
        } else {
            assert_eq!(d.inherent_41.to_string(), row["inhdr41"], "{}", p.code);
            assert_eq!(d.minimum_41.to_string(), row["mindur41"], "{}", p.code);
        }
        assert_eq!(d.inherent_43.to_string(), row["inhdr43"], "{}", p.code);
        assert_eq!(d.minimum_43.to_string(), row["mindur43"], "{}", p.code);
        checked += 1;
    }
    assert_eq!(checked, 57);
    let pause = inv().get(PAUSE).unwrap().duration;
    assert_eq!((pause.inherent_43, pause.minimum_43), (167, 7));
}

fn glide(cell: &str) -> (&str, &str) {
    cell.split_once("->").unwrap_or((cell, cell))
}

fn rank(target: &Articulation, col: &str) -> i8 {
    match col {
        "jaw" => target.jaw,
        "lip_open" => target.lip_open,
        "width" => target.width,
        _ => target.protrusion,
    }
}

#[test]
fn articulation_matches_articulation_tsv() {
    let rows = tsv("reference/articulation.tsv");
    assert_eq!(rows.len(), 57);
    let mut ranks_checked = 0;
    for (i, row) in rows.iter().enumerate() {
        let code = &row["dectalk"];
        let p = &inv().phonemes()[i];
        assert_eq!(
            &p.code, code,
            "articulation.tsv row {i} is in inventory order"
        );
        let glides = ["jaw", "lip_open", "width", "protrusion", "tongue"]
            .iter()
            .any(|c| row[*c].contains("->"));
        assert_eq!(
            glides,
            p.end.is_some(),
            "{code}: end target iff the table glides"
        );
        for col in ["jaw", "lip_open", "width", "protrusion"] {
            if row[col] == "-" {
                assert!(!p.own_target, "{code}: '-' ranks mean no target of its own");
                continue;
            }
            assert!(p.own_target, "{code}");
            let (a, b) = glide(&row[col]);
            assert_eq!(rank(&p.start, col).to_string(), a, "{code} {col} start");
            assert_eq!(rank(p.end_target(), col).to_string(), b, "{code} {col} end");
            ranks_checked += 1;
        }
        let (a, b) = glide(&row["tongue"]);
        assert_eq!(p.start.tongue.as_str(), a, "{code} tongue");
        assert_eq!(p.end_target().tongue.as_str(), b, "{code} tongue end");
        assert_eq!(p.contact.as_str(), row["contact"], "{code}");
        assert_eq!(p.dominance.as_str(), row["dominance"], "{code}");
        let table2 = p.table2.map(|t| t.as_str()).unwrap_or("-");
        assert_eq!(table2, row["table2_class"], "{code}");
    }
    assert_eq!(ranks_checked, 56 * 4);
}

#[test]
fn diphthongs_have_an_end_target_and_monophthongs_do_not() {
    let diphthongs = [
        "ey", "ay", "aw", "ow", "oy", "yu", "ir", "er", "ar", "or", "ur",
    ];
    let mut with_end: Vec<&str> = inv()
        .iter()
        .filter(|p| p.end.is_some())
        .map(|p| p.code.as_str())
        .collect();
    with_end.sort();
    let mut expected = diphthongs.to_vec();
    expected.sort();
    assert_eq!(with_end, expected);
    for p in inv() {
        assert_eq!(
            p.class == PhonemeClass::Diphthong,
            p.end.is_some(),
            "{}",
            p.code
        );
    }
    let classes = |c: PhonemeClass| inv().iter().filter(|p| p.class == c).count();
    assert_eq!(classes(PhonemeClass::Silence), 2);
    assert_eq!(classes(PhonemeClass::Diphthong), 11);
    assert_eq!(classes(PhonemeClass::Vowel), 12);
    assert_eq!(classes(PhonemeClass::Consonant), 32);
}

#[test]
fn every_dectalk_phoneme_resolves_to_itself() {
    for p in inv() {
        assert_eq!(resolve(Alphabet::Dectalk, &p.code), [p.code.as_str()]);
        assert_eq!(
            resolve(Alphabet::Dectalk, &p.code.to_uppercase()),
            [p.code.as_str()]
        );
    }
    assert_eq!(resolve(Alphabet::Dectalk, "df"), ["dx"]);
}

/// What one cell of phoneme-alphabets.tsv names: alternatives separated by '/', a stress digit
/// in parentheses ("AH(1)"), a TIMIT label in parentheses, or a qualifier (ignored).
fn cell_symbols(cell: &str) -> (Vec<String>, Option<String>) {
    if cell == "-" {
        return (vec![], None);
    }
    let (mut rest, mut timit) = (cell.to_string(), None);
    if let (Some(open), Some(close)) = (cell.find('('), cell.find(')')) {
        let inner = &cell[open + 1..close];
        let outer = cell[..open].trim().to_string();
        rest = outer.clone();
        if inner.chars().all(|c| c.is_ascii_digit()) {
            rest = format!("{outer}{inner}");
        } else if let Some(t) = inner.strip_prefix("TIMIT ") {
            timit = Some(t.to_string());
        }
    }
    let alternatives = rest
        .split('/')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    (alternatives, timit)
}

#[test]
fn every_symbol_of_phoneme_alphabets_tsv_resolves_to_its_row() {
    // Where a cell does not mean the row's DECtalk phoneme by itself: two-symbol spellings of
    // DECtalk's single r-coloured vowels and yu, context-dependent allophones (CMUdict has no
    // rx, lx, dz, dx, tx), and the glottal stop shared by tx and q.
    let exceptions: HashMap<(&str, &str, &str), Vec<&str>> = [
        (("cmudict_arpabet", "yu", "Y UW"), vec!["yx", "uw"]),
        (("cmudict_arpabet", "ix", "IH0"), vec!["ih"]),
        (("cmudict_arpabet", "ir", "IH R"), vec!["ih", "r"]),
        (("cmudict_arpabet", "er", "EH R"), vec!["eh", "r"]),
        (("cmudict_arpabet", "ar", "AA R"), vec!["aa", "r"]),
        (("cmudict_arpabet", "or", "AO R"), vec!["ao", "r"]),
        (("cmudict_arpabet", "ur", "UH R"), vec!["uh", "r"]),
        (("cmudict_arpabet", "rx", "R"), vec!["r"]),
        (("cmudict_arpabet", "lx", "L"), vec!["l"]),
        (("cmudict_arpabet", "el", "AH0 L"), vec!["ax", "l"]),
        (("cmudict_arpabet", "dz", "D"), vec!["d"]),
        (("cmudict_arpabet", "en", "AH0 N"), vec!["ax", "n"]),
        (("cmudict_arpabet", "dx", "D"), vec!["d"]),
        (("cmudict_arpabet", "dx", "T"), vec!["t"]),
        (("cmudict_arpabet", "tx", "T"), vec!["t"]),
        (("cmudict_arpabet", "df", "T"), vec!["t"]),
        (("ipa", "yu", "ju"), vec!["yx", "uw"]),
        (("ipa", "ir", "ɪɹ"), vec!["ih", "r"]),
        (("ipa", "er", "ɛɹ"), vec!["eh", "r"]),
        (("ipa", "ar", "ɑɹ"), vec!["aa", "r"]),
        (("ipa", "or", "ɔɹ"), vec!["ao", "r"]),
        (("ipa", "ur", "ʊɹ"), vec!["uh", "r"]),
        (("ipa", "rx", "ɹ"), vec!["r"]),
        (("ipa", "rx", "ɚ"), vec!["rr"]),
        (("ipa", "tx", "ʔ"), vec!["q"]),
        (("xsampa", "yu", "ju"), vec!["yx", "uw"]),
        (("xsampa", "ir", "Ir\\"), vec!["ih", "r"]),
        (("xsampa", "er", "Er\\"), vec!["eh", "r"]),
        (("xsampa", "ar", "Ar\\"), vec!["aa", "r"]),
        (("xsampa", "or", "Or\\"), vec!["ao", "r"]),
        (("xsampa", "ur", "Ur\\"), vec!["uh", "r"]),
        (("xsampa", "rx", "r\\"), vec!["r"]),
        (("xsampa", "tx", "?"), vec!["q"]),
    ]
    .into_iter()
    .collect();
    // ascky symbols shared by several phonemes resolve to the documented one.
    let ascky_shared: HashMap<&str, &str> = [
        ("I", "ih"),
        ("R", "rr"),
        ("a", "aa"),
        ("c", "ao"),
        ("U", "uh"),
        ("Y", "yu"),
        ("l", "l"),
        ("D", "dh"),
    ]
    .into_iter()
    .collect();
    let columns = [
        ("cmudict_arpabet", Alphabet::Arpabet),
        ("ipa", Alphabet::Ipa),
        ("xsampa", Alphabet::Xsampa),
        ("ascky", Alphabet::DectalkAscky),
    ];
    let rows = tsv("reference/phoneme-alphabets.tsv");
    assert_eq!(rows.len(), 57);
    let (mut checked, mut used_exceptions, mut timit_checked) = (0, 0, 0);
    for row in &rows {
        let code = inv().canonical(&row["dectalk"]).expect(&row["dectalk"]);
        for (col, alphabet) in columns {
            let (alternatives, timit) = cell_symbols(&row[col]);
            for symbol in &alternatives {
                let got = resolve(alphabet, symbol);
                let expected = if alphabet == Alphabet::DectalkAscky {
                    vec![*ascky_shared.get(symbol.as_str()).unwrap_or(&code)]
                } else if let Some(e) = exceptions.get(&(col, row["dectalk"].as_str(), symbol)) {
                    used_exceptions += 1;
                    e.clone()
                } else {
                    vec![code]
                };
                assert_eq!(got, expected, "{col} '{symbol}' of row {}", row["dectalk"]);
                checked += 1;
            }
            if let Some(t) = timit {
                assert_eq!(resolve(Alphabet::Timit, &t), [code], "TIMIT {t}");
                timit_checked += 1;
            }
        }
    }
    assert_eq!(
        used_exceptions,
        exceptions.len(),
        "every exception is a cell of the table"
    );
    assert_eq!(timit_checked, 5);
    assert_eq!(checked, 229);
}

fn viseme_names(cell: &str) -> Vec<&str> {
    cell.split(['/', '>'])
        .map(|s| s.trim_end_matches('-'))
        .filter(|s| !s.is_empty() && *s != "any")
        .collect()
}

#[test]
fn viseme_columns_resolve_and_representatives_belong_to_their_viseme() {
    let rows = tsv("reference/phoneme-alphabets.tsv");
    let by_code: HashMap<&str, &HashMap<String, String>> =
        rows.iter().map(|r| (r["dectalk"].as_str(), r)).collect();
    let sets = [
        (Alphabet::Rhubarb, "rhubarb", "A B C D E F G H X"),
        (
            Alphabet::Oculus,
            "oculus",
            "sil PP FF TH DD kk CH SS nn RR aa E ih oh ou",
        ),
    ];
    for (alphabet, col, names) in sets {
        let mut seen = 0;
        for row in &rows {
            for v in viseme_names(&row[col]) {
                assert_eq!(resolve(alphabet, v).len(), 1, "{col} '{v}'");
                seen += 1;
            }
        }
        assert!(seen > 40, "{col}: {seen}");
        for v in names.split(' ') {
            let rep = resolve(alphabet, v)[0];
            let cell = &by_code[rep][col];
            let listed = viseme_names(cell);
            let same = |n: &&str| resolve(alphabet, n) == resolve(alphabet, v);
            assert!(
                listed.iter().any(same),
                "{col} {v} -> {rep}, whose cell is '{cell}'"
            );
        }
    }
    assert_eq!(resolve(Alphabet::Rhubarb, "A"), ["m"]);
    assert_eq!(resolve(Alphabet::Rhubarb, "X"), [SILENCE]);
    assert_eq!(resolve(Alphabet::Oculus, "viseme_PP"), ["p"]);
}

#[test]
fn all_61_timit_phones_resolve() {
    let expected = "aa:aa ae:ae ah:ah ao:ao aw:aw ax:ax ax-h:ax axr:rr ay:ay b:b bcl:b ch:ch d:d \
        dcl:d dh:dh dx:dx eh:eh el:el em:m en:en eng:nx epi:pause er:rr ey:ey f:f g:g gcl:g h#:_ \
        hh:hx hv:hx ih:ih ix:ix iy:iy jh:jh k:k kcl:k l:l m:m n:n ng:nx nx:n ow:ow oy:oy p:p \
        pau:pause pcl:p q:q r:r s:s sh:sh t:t tcl:t th:th uh:uh uw:uw ux:uw v:v w:w y:yx z:z zh:zh";
    let pairs: Vec<(&str, &str)> = expected
        .split_whitespace()
        .map(|p| p.split_once(':').unwrap())
        .collect();
    assert_eq!(pairs.len(), 61);
    for (phone, code) in pairs {
        assert_eq!(resolve(Alphabet::Timit, phone), [code], "TIMIT {phone}");
    }
    // and the folded sets' generic closures cl and vcl
    assert_eq!(abc().symbols(Alphabet::Timit).len(), 63);
    assert_eq!(resolve(Alphabet::Timit, "vcl"), ["q"]);
}

/// The interval texts of the tier named `tier` of a Praat TextGrid, long or short format.
fn textgrid_tier(text: &str, tier: &str) -> Vec<String> {
    // Both formats hold the same values in the same order; keep quoted strings, numbers and
    // <exists>, drop the long format's labels.
    let mut values = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '"' {
            let mut s = String::new();
            while let Some(c) = chars.next() {
                if c == '"' {
                    if chars.peek() == Some(&'"') {
                        chars.next();
                    } else {
                        break;
                    }
                }
                s.push(c);
            }
            values.push(s);
        } else if !c.is_whitespace() {
            let mut word = c.to_string();
            while let Some(&c) = chars.peek() {
                if c.is_whitespace() || c == '"' {
                    break;
                }
                word.push(c);
                chars.next();
            }
            if word == "<exists>" || word.parse::<f64>().is_ok() {
                values.push(word);
            }
        }
    }
    let mut it = values.into_iter();
    let mut next = || it.next().expect("truncated TextGrid");
    let _ = (next(), next(), next(), next(), next()); // file type, class, xmin, xmax, <exists>
    let tiers: usize = next().parse().unwrap();
    for _ in 0..tiers {
        let (class, name, _, _) = (next(), next(), next(), next());
        let n: usize = next().parse().unwrap();
        let per = if class == "IntervalTier" { 3 } else { 2 };
        let mut texts = Vec::new();
        for _ in 0..n {
            let item: Vec<String> = (0..per).map(|_| next()).collect();
            texts.push(item[per - 1].clone());
        }
        if name == tier {
            return texts;
        }
    }
    panic!("no tier '{tier}'");
}

/// Phone labels of a pocketsphinx JSON alignment: "t" values at object depth 3.
fn pocketsphinx_phones(text: &str) -> Vec<String> {
    let (mut depth, mut in_string, mut phones) = (0, false, Vec::new());
    let bytes = text.as_bytes();
    for (i, &b) in bytes.iter().enumerate() {
        if !in_string && depth == 3 && text[i..].starts_with("\"t\":\"") {
            let rest = &text[i + 5..];
            phones.push(rest[..rest.find('"').unwrap()].to_string());
        }
        match b {
            b'"' if !(in_string && bytes[i - 1] == b'\\') => in_string = !in_string,
            b'{' if !in_string => depth += 1,
            b'}' if !in_string => depth -= 1,
            _ => {}
        }
    }
    phones
}

fn resolve_all(a: Alphabet, file: &str, labels: &[String]) -> usize {
    let mut n = 0;
    for (i, l) in labels.iter().enumerate() {
        let codes = abc()
            .resolve(a, l)
            .map_err(|e| e.at(format!("{file}:interval {}", i + 1)))
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(!codes.is_empty());
        n += codes.len();
    }
    n
}

#[test]
fn real_aligner_labels_resolve_and_are_detected() {
    let bobby = textgrid_tier(&data("speech/bobby_phones.TextGrid"), "phone");
    assert_eq!(bobby.len(), 15);
    assert_eq!(bobby[2], "AA1");
    let refs: Vec<&str> = bobby.iter().map(String::as_str).collect();
    assert_eq!(abc().detect(&refs), Some(Alphabet::Arpabet));
    // "PT" (ripped) is one interval holding two phones.
    assert_eq!(
        resolve_all(Alphabet::Arpabet, "bobby_phones.TextGrid", &bobby),
        16
    );
    let codes: Vec<&str> = refs
        .iter()
        .flat_map(|l| resolve(Alphabet::Arpabet, l))
        .collect();
    assert_eq!(codes.join(" "), "_ b aa b iy r ih p t dh ax l eh jh rr _");

    let mary = textgrid_tier(&data("speech/mary.TextGrid"), "phone");
    assert_eq!(mary.len(), 16);
    let refs: Vec<&str> = mary.iter().map(String::as_str).collect();
    assert_eq!(abc().detect(&refs), Some(Alphabet::Ipa));
    assert_eq!(resolve_all(Alphabet::Ipa, "mary.TextGrid", &mary), 16);
    let codes: Vec<&str> = refs
        .iter()
        .flat_map(|l| resolve(Alphabet::Ipa, l))
        .collect();
    assert_eq!(codes.join(" "), "_ m ax r iy r ow l d th ax b ao r l _");

    for (file, count) in [("librivox-0870", 80), ("librivox-0880", 28)] {
        let json = data(&format!("speech/{file}.phone.json"));
        let phones = pocketsphinx_phones(&json);
        assert_eq!(phones.len(), count, "{file}");
        let refs: Vec<&str> = phones.iter().map(String::as_str).collect();
        assert_eq!(abc().detect(&refs), Some(Alphabet::Arpabet), "{file}");
        assert_eq!(resolve_all(Alphabet::Arpabet, file, &phones), phones.len());
        assert_eq!(resolve(Alphabet::Arpabet, refs[0]), [SILENCE]);
    }

    assert_eq!(
        abc().detect(&["h#", "bcl", "b", "iy"]),
        Some(Alphabet::Timit)
    );
    assert_eq!(abc().detect(&["ˈtʃiːz"]), Some(Alphabet::Ipa));
}

#[test]
fn unknown_symbols_name_symbol_alphabet_and_location() {
    let e = abc().resolve(Alphabet::Arpabet, "QX").unwrap_err();
    assert_eq!((e.symbol.as_str(), e.alphabet), ("QX", Alphabet::Arpabet));
    let near = format!(" (nearest known: {})", e.nearest.join(", "));
    assert!(e.nearest.iter().any(|n| n == "AX"), "{:?}", e.nearest);
    assert_eq!(e.to_string(), format!("unknown arpabet symbol 'QX'{near}"));
    let e = e.at("bobby_phones.TextGrid:42");
    assert_eq!(e.location.as_deref(), Some("bobby_phones.TextGrid:42"));
    assert_eq!(
        e.to_string(),
        format!("unknown arpabet symbol 'QX' at bobby_phones.TextGrid:42{near}")
    );
    let e = abc().resolve(Alphabet::Xsampa, "tS!").unwrap_err();
    assert!(
        e.to_string().starts_with("unknown x-sampa symbol 'tS!'"),
        "{e}"
    );
    assert!(
        abc().resolve(Alphabet::Timit, "bclb").is_err(),
        "TIMIT labels are not split"
    );
}

#[test]
fn user_files_replace_the_embedded_tables() {
    let edited = DEFAULT_INVENTORY.replace("example = \"bEAn\"", "example = \"sEE\"");
    let mine = Inventory::parse(&edited, "my-inventory.toml").unwrap();
    assert_eq!(mine.get("iy").unwrap().example, "sEE");
    assert_eq!(mine.len(), 57);
    let text = "[arpabet.symbols]\nIY = \"iy\"\nXX = \"iy\"\n";
    let mine = Alphabets::parse(text, "my-alphabets.toml", inv()).unwrap();
    assert_eq!(mine.resolve(Alphabet::Arpabet, "XX").unwrap(), ["iy"]);
    assert!(mine.resolve(Alphabet::Arpabet, "AA").is_err());
    assert_eq!(mine.resolve(Alphabet::Dectalk, "df").unwrap(), ["dx"]);
    let small = "[[phoneme]]\ncode = \"_\"\nclass = \"silence\"\ndominance = \"high\"\n\
        duration = { inherent_41 = 1, minimum_41 = 1, inherent_43 = 1, minimum_43 = 1 }\n\
        start = { jaw = 0, lip_open = 0, width = 0, protrusion = 0, tongue = \"rest\" }\n";
    let small = Inventory::parse(small, "small.toml").unwrap();
    let e =
        Alphabets::parse(oris_speech::phoneme::DEFAULT_ALPHABETS, "a.toml", &small).unwrap_err();
    assert!(e.to_string().contains("unknown phoneme"), "{e}");
}
