//! The language flags through the real `rehab` binary: a language the app has no texts in is
//! refused before anything starts, naming the flag and the languages there are; so is a window
//! size that is not one.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn refused(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(args)
        .output()
        .unwrap();
    assert!(!out.status.success(), "{args:?} was accepted");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_language_without_texts_is_refused_with_the_ones_there_are() {
    for (args, flag) in [
        (vec!["--language", "de"], "--language"),
        (vec!["--patient-language", "fr"], "--patient-language"),
        (
            vec![
                "ward",
                "view",
                "--config",
                "console-x.json5",
                "--language",
                "de",
            ],
            "--language",
        ),
    ] {
        let err = refused(&args);
        assert!(
            err.contains(flag) && err.contains("expected one of en, it"),
            "{args:?}: {err}"
        );
    }
    // A region is accepted and ignored: `it-IT` parses (the run then stops at `--help`).
    let ok = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(["--language", "it-IT", "--patient-language", "en", "--help"])
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
}

#[test]
fn a_window_size_that_is_not_one_is_refused_before_the_window_opens() {
    for size in ["800", "0x600", "800x600x2", "wide"] {
        let err = refused(&["--window-size", size]);
        assert!(
            err.contains("--window-size") && err.contains(size),
            "{size}: {err}"
        );
    }
}
