//! The therapist's own presets in the data directory (`--data-dir`): `presets/` holds those for
//! every patient, `presets/patients/<pseudonym>/` one patient's. The console saves, renames,
//! duplicates and deletes them; the shipped presets (`assets/exercises/`) are only read (a
//! duplicate of one is the therapist's own). Deleting moves the file into `presets/deleted/`
//! with the time it was deleted in its name: a wrong click loses nothing (take it back by moving
//! the file back). Names are the files' stems: letters, digits, spaces, `-` and `_`, 1 to 64
//! characters.

use rehab_games::exercise::Exercise;
use std::path::{Path, PathBuf};

/// The longest preset name.
const MAX_NAME: usize = 64;

/// The folder of the presets for every patient (`patient` `None`) or for one.
pub fn preset_folder(data_dir: &Path, patient: Option<&str>) -> PathBuf {
    let shared = data_dir.join("presets");
    match patient {
        Some(p) => shared.join("patients").join(p),
        None => shared,
    }
}

/// Whether `name` can name a preset file; why not.
pub fn check_name(name: &str) -> Result<(), String> {
    let ok = !name.trim().is_empty()
        && name.chars().count() <= MAX_NAME
        && name == name.trim()
        && name
            .chars()
            .all(|c| c.is_alphanumeric() || c == ' ' || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{name:?} cannot name a preset: use letters, digits, spaces, - and _ (1 to \
             {MAX_NAME} characters)"
        ))
    }
}

/// The file `name` has in `folder`, refused when the name is not one or the file exists.
fn new_file(folder: &Path, name: &str) -> Result<PathBuf, String> {
    check_name(name)?;
    let path = folder.join(format!("{name}.toml"));
    if path.exists() {
        return Err(format!(
            "{} already exists: choose another name",
            path.display()
        ));
    }
    Ok(path)
}

/// The path a new preset `name` is saved to in `folder` (refused as [`new_file`] does, except
/// that saving over an existing file of one's own is allowed).
pub fn save_path(folder: &Path, name: &str) -> Result<PathBuf, String> {
    check_name(name)?;
    Ok(folder.join(format!("{name}.toml")))
}

/// Renames the preset `file` to `name` in its folder; the new path.
pub fn rename(file: &Path, name: &str) -> Result<PathBuf, String> {
    let folder = file.parent().unwrap_or(Path::new("."));
    let to = new_file(folder, name)?;
    std::fs::rename(file, &to)
        .map_err(|e| format!("renaming {} to {}: {e}", file.display(), to.display()))?;
    Ok(to)
}

/// Writes `exercise` as the preset `name` in `folder` (a duplicate); the new path.
pub fn duplicate(exercise: &Exercise, folder: &Path, name: &str) -> Result<PathBuf, String> {
    let to = new_file(folder, name)?;
    super::save_preset(&to, exercise)?;
    Ok(to)
}

/// Deletes the preset `file` of the data directory `data_dir`: moves it into
/// `presets/deleted/`, named with the Unix time it was deleted; where it went.
pub fn delete(file: &Path, data_dir: &Path) -> Result<PathBuf, String> {
    let bin = preset_folder(data_dir, None).join("deleted");
    std::fs::create_dir_all(&bin).map_err(|e| format!("{}: {e}", bin.display()))?;
    let stem = file
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    #[allow(clippy::disallowed_methods)] // A file name's time stamp, not a measurement.
    let when = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let to = bin.join(format!("{stem}-{when}.toml"));
    std::fs::rename(file, &to)
        .map_err(|e| format!("deleting {} (to {}): {e}", file.display(), to.display()))?;
    Ok(to)
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn names_are_file_stems_a_person_can_type() {
        assert!(check_name("Mrs B clock-2").is_ok());
        for bad in ["", " x", "a/b", "../x", ".hidden", &"x".repeat(65)] {
            assert!(check_name(bad).is_err(), "{bad:?}");
        }
    }

    #[test]
    fn rename_duplicate_and_delete_keep_every_file() {
        let data = std::env::temp_dir().join(format!("rehab-presets-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&data);
        let folder = preset_folder(&data, Some("P-1"));
        let exercise: Exercise = toml::from_str("game = \"clock\"\nreach = 0.1\n").unwrap();
        let a = duplicate(&exercise, &folder, "a").unwrap();
        assert_eq!(a, data.join("presets/patients/P-1/a.toml"));
        let err = duplicate(&exercise, &folder, "a").unwrap_err();
        assert!(err.contains("already exists"), "{err}");
        let b = rename(&a, "b").unwrap();
        assert!(!a.exists() && b.exists());
        let gone = delete(&b, &data).unwrap();
        assert!(!b.exists());
        assert!(gone.starts_with(data.join("presets/deleted")));
        assert_eq!(Exercise::from_file(&gone).unwrap(), exercise);
        let _ = std::fs::remove_dir_all(&data);
    }
}
