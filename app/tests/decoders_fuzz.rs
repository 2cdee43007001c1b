//! Property tests of every decoder a file reaches in the app: arbitrary bytes and single-byte
//! mutations of a real recording never panic the MCAP reader (a mutation is refused, reported as
//! cut or corrupt, or reads back unchanged where it hit bytes no reader uses — never a changed
//! state without a word); arbitrary CSV text never panics the movement reader; arbitrary TOML
//! never panics the exercise loader.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use rehab_app::recording::reader::Recording;
use std::path::{Path, PathBuf};

fn golden() -> (PathBuf, Vec<u8>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/clock_golden.mcap");
    let bytes = std::fs::read(&path).unwrap();
    (path, bytes)
}

/// Where each chunk record of an MCAP file starts: the records after the magic are an opcode
/// (1 byte), a length (u64) and the body.
fn chunk_offsets(bytes: &[u8]) -> Vec<usize> {
    let mut at = 8;
    let mut chunks = Vec::new();
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        if bytes[at] == 0x06 {
            chunks.push(at);
        }
        at += 9 + len;
    }
    chunks
}

/// A file cut exactly between two records (a crash right after a chunk was written: no error
/// while reading it) is reported as cut, not taken for a whole session.
#[test]
fn a_file_cut_between_two_records_is_reported_as_cut() {
    let (path, bytes) = golden();
    let chunks = chunk_offsets(&bytes);
    let cut = &bytes[..chunks[2]];
    let r = Recording::from_bytes(cut, &path).unwrap();
    let why = r.truncated.as_deref().expect("the cut is reported");
    assert!(why.contains("ends early"), "{why}");
    assert!(r.corrupt.is_none());
    assert!(!r.states.is_empty());
}

/// A chunk whose opcode is flipped to another record kind (found by the property below: a
/// summary-offset record in the data section, which a reader skips) is reported, not dropped
/// silently: the summary's counts of chunks and messages no longer match what was read.
#[test]
fn a_chunk_turned_into_another_record_is_reported() {
    let (path, bytes) = golden();
    let whole = Recording::from_bytes(&bytes, &path).unwrap();
    assert!(whole.incomplete().is_none());
    let chunks = chunk_offsets(&bytes);
    assert!(chunks.len() > 2, "{} chunks", chunks.len());
    for opcode in [0x0E, 0x0C, 0x7F] {
        let mut mutated = bytes.clone();
        mutated[chunks[1]] = opcode;
        let r = Recording::from_bytes(&mutated, &path).unwrap();
        let why = r
            .incomplete()
            .unwrap_or_else(|| panic!("opcode {opcode:#x}: not reported"));
        // A kind whose body does not parse ends the reading there; an unknown kind, which readers
        // skip, is caught by the summary's counts.
        if opcode == 0x7F {
            assert!(why.contains("summary counts"), "{why}");
        }
        assert!(r.states.len() < whole.states.len());
    }
    // The case the property found: the chunk at byte 373 222 read as a summary offset.
    assert!(chunks.contains(&373_222));
    let mut mutated = bytes.clone();
    mutated[373_222] = 14;
    let r = Recording::from_bytes(&mutated, &path).unwrap();
    assert!(r.incomplete().is_some(), "not reported");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arbitrary_bytes_never_panic_the_recording_reader(
        mut bytes in proptest::collection::vec(any::<u8>(), 0..2000),
        magic in any::<bool>(),
    ) {
        if magic && bytes.len() >= 8 {
            bytes[..8].copy_from_slice(b"\x89MCAP0\r\n");
        }
        let _ = Recording::from_bytes(&bytes, Path::new("fuzz.mcap"));
    }

    #[test]
    fn a_mutated_recording_never_changes_its_states_silently(at in any::<usize>(), byte in any::<u8>()) {
        let (path, bytes) = golden();
        let whole = Recording::from_bytes(&bytes, &path).unwrap();
        let mut mutated = bytes.clone();
        let at = at % mutated.len();
        prop_assume!(mutated[at] != byte);
        mutated[at] = byte;
        if let Ok(r) = Recording::from_bytes(&mutated, &path)
            && r.incomplete().is_none()
        {
            prop_assert_eq!(&r.states, &whole.states, "byte {} changed the states unreported", at);
            prop_assert_eq!(&r.scenes, &whole.scenes, "byte {} changed the scenes unreported", at);
        }
    }

    #[test]
    fn arbitrary_csv_never_panics_the_movement_reader(text in "[-0-9txyzf,. \\n]{0,300}") {
        let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("decoders_fuzz");
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join(format!("{}.csv", std::process::id()));
        std::fs::write(&file, &text).unwrap();
        if let Ok(t) = rehab_app::analysis::reach::read_csv(&file) {
            prop_assert!(t.time().iter().all(|x| x.is_finite()));
            prop_assert!(t.position().iter().flatten().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn arbitrary_toml_never_panics_the_exercise_loader(text in "\\PC{0,300}") {
        let _ = rehab_games::exercise::Exercise::from_toml(&text, Path::new("fuzz.toml"));
    }
}
