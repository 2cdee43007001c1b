//! `rehab analyze` on CSV files: the JSON keys and values for a minimum-jerk reach, the table, and
//! a clear error naming line and column for bad input.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn write_reach(name: &str, header: &str, row: impl Fn(f64) -> String) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("rehab-analyze-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let mut text = format!("{header}\n");
    for i in 0..=2000 {
        text.push_str(&row(f64::from(i) / 1000.0));
        text.push('\n');
    }
    std::fs::write(&path, text).unwrap();
    path
}

fn minimum_jerk(t: f64) -> f64 {
    let tau = (t / 2.0).clamp(0.0, 1.0);
    0.14 * (10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5))
}

#[test]
fn json_output_of_a_minimum_jerk_reach() {
    let csv = write_reach("reach.csv", "t,x,y,fx,fy", |t| {
        format!("{t},{},{},{},0", minimum_jerk(t), 0.0, 2.0)
    });
    let out = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(["analyze", "--csv"])
        .arg(&csv)
        .args(["--start", "0,0", "--target", "0.14,0", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let num = |k: &str| {
        json.get(k)
            .and_then(serde_json::Value::as_f64)
            .unwrap_or_else(|| panic!("missing {k}: {json}"))
    };
    for key in [
        "sparc",
        "ldlj",
        "movement_duration_s",
        "peak_speed_m_s",
        "aiming_angle_rad",
        "path_length_ratio",
        "speed_metric",
        "mapr",
        "drv",
    ] {
        assert!(num(key).is_finite(), "{key}");
    }
    assert_eq!(
        json.get("n_speed_peaks")
            .and_then(serde_json::Value::as_u64),
        Some(1)
    );
    assert!((num("speed_metric") - 0.638).abs() < 1e-3);
    assert!((num("peak_speed_m_s") - 0.13125).abs() < 1e-4);
    assert!(num("aiming_angle_rad").abs() < 1e-6);
    assert!((num("useful_mean_force_n") - 2.0).abs() < 1e-9);
    assert_eq!(
        json.get("success").and_then(serde_json::Value::as_bool),
        Some(true)
    );

    let table = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(["analyze", "--csv"])
        .arg(&csv)
        .args(["--start", "0,0", "--target", "0.14,0"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&table.stdout);
    assert!(
        text.contains("sparc") && text.contains("movement_duration_s"),
        "{text}"
    );
}

#[test]
fn bad_input_fails_with_line_and_column() {
    let csv = write_reach("bad.csv", "t,x,y", |t| {
        if (t - 1.0).abs() < 1e-9 {
            "1.0,oops,0".into()
        } else {
            format!("{t},{},0", minimum_jerk(t))
        }
    });
    let out = Command::new(env!("CARGO_BIN_EXE_rehab"))
        .args(["analyze", "--csv"])
        .arg(&csv)
        .args(["--start", "0,0", "--target", "0.14,0"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.csv:1002: column 2 (x): \"oops\" is not a number"),
        "{err}"
    );
}
