//! Comparing a rendered frame with its golden image in `tests/golden/` (shared by the tests that
//! render: `golden_games`, `recording_ci`). `REHAB_UPDATE_GOLDEN=1` rewrites the golden image
//! instead, on lavapipe only (the adapter CI renders on); look at it before committing.

use std::path::Path;

/// A channel may differ by this much (of 255) from the golden image…
pub const CHANNEL_TOLERANCE: u8 = 12;
/// On another adapter (a real GPU) the golden images are only a loose check: this fraction of
/// the pixels may differ by more.
pub const PIXEL_FRACTION_OTHER: f64 = 0.05;

/// Checks `got`, rendered on `adapter`, against the golden image at `path`: at most
/// `lavapipe_fraction` of its pixels (rasterisation at edges) may differ by more than
/// [`CHANNEL_TOLERANCE`] on lavapipe. On a mismatch the frame is saved beside the test's
/// scratch files and the panic names both.
pub fn assert_matches_golden(
    got: &image::RgbaImage,
    path: &Path,
    adapter: &str,
    lavapipe_fraction: f64,
) {
    let lavapipe = adapter.contains("llvmpipe");
    if std::env::var_os("REHAB_UPDATE_GOLDEN").is_some() && lavapipe {
        std::fs::create_dir_all(path.parent().expect("a golden folder"))
            .expect("the golden folder");
        got.save(path).expect("writing the golden image");
        return;
    }
    let expected = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgba8();
    let name = path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    assert_eq!(got.dimensions(), expected.dimensions(), "{name}");
    let off = got
        .pixels()
        .zip(expected.pixels())
        .filter(|(a, b)| (0..3).any(|i| a.0[i].abs_diff(b.0[i]) > CHANNEL_TOLERANCE))
        .count();
    let fraction = off as f64 / f64::from(got.width() * got.height());
    let allowed = if lavapipe {
        lavapipe_fraction
    } else {
        PIXEL_FRACTION_OTHER
    };
    if fraction > allowed {
        let seen = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("seen_{name}"));
        got.save(&seen).expect("saving the frame seen");
        panic!(
            "{name}: {off} pixels ({:.2} %) differ by more than {CHANNEL_TOLERANCE} from {} on \
             {adapter}; this frame: {}",
            fraction * 100.0,
            path.display(),
            seen.display()
        );
    }
}
