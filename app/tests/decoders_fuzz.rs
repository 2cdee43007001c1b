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
