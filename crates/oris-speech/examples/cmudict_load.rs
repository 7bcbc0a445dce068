//! Builds the embedded CMUdict once and looks one word up: for counting the build's
//! instructions (`valgrind --tool=callgrind target/release/examples/cmudict_load`).

fn main() {
    let l = oris_speech::pronounce::Lexicon::cmudict();
    println!(
        "{} words; spring: {:?}",
        l.len(),
        l.pronunciations("spring")
    );
}
