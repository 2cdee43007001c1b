//! `rehab analyze`: the movement indicators of one recorded reach.
//!
//! Input today is a CSV file with a header `t,x,y[,z][,fx,fy[,fz]]` (SI units, t in s, any sample
//! rate); [`AnalysisInput`] leaves room for session recordings (MCAP) later. Every error names the
//! file, the line and the column.

use rehab_games::metrics::MetricError;
use rehab_games::metrics::hand::{HandIndicators, HandOptions, hand_indicators};
use rehab_games::metrics::trajectory::Trajectory;
use std::path::{Path, PathBuf};

/// Where the movement comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum AnalysisInput {
    /// One movement as CSV.
    Csv(PathBuf),
}

/// Errors of the analysis.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// A problem at a place in the file.
    #[error("{path}:{line}: {message}")]
    Csv {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: u64,
        /// What is wrong, naming the column.
        message: String,
    },
    /// The data does not allow a metric.
    #[error("{path}: {source}")]
    Metric {
        /// File.
        path: PathBuf,
        /// Cause.
        source: MetricError,
    },
    /// A bad argument.
    #[error("{0}")]
    Argument(String),
}

const KNOWN: [&str; 7] = ["t", "x", "y", "z", "fx", "fy", "fz"];

/// Reads a movement CSV.
pub fn read_csv(path: &Path) -> Result<Trajectory, AnalysisError> {
    let file = std::fs::File::open(path).map_err(|source| AnalysisError::Io {
        path: path.to_owned(),
        source,
    })?;
    let at = |line: u64, message: String| AnalysisError::Csv {
        path: path.to_owned(),
        line,
        message,
    };
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(file);
    let headers = reader
        .headers()
        .map_err(|e| at(1, format!("cannot read the header: {e}")))?
        .clone();
    let mut column = [None; 7];
    for (i, name) in headers.iter().enumerate() {
        match KNOWN.iter().position(|k| *k == name) {
            Some(k) if column[k].is_none() => column[k] = Some(i),
            Some(_) => return Err(at(1, format!("column {name:?} appears twice"))),
            None => {
                return Err(at(
                    1,
                    format!("unknown column {name:?} (expected t,x,y[,z][,fx,fy[,fz]])"),
                ));
            }
        }
    }
    for required in ["t", "x", "y"] {
        if column[KNOWN.iter().position(|k| *k == required).unwrap_or(0)].is_none() {
            return Err(at(
                1,
                format!("missing column {required:?} (header must be t,x,y[,z][,fx,fy[,fz]])"),
            ));
        }
    }
    let has_force = column[4].is_some() || column[5].is_some() || column[6].is_some();
    if has_force && (column[4].is_none() || column[5].is_none()) {
        return Err(at(1, "force needs at least the columns fx and fy".into()));
    }
    let (mut time, mut position, mut force) = (Vec::new(), Vec::new(), Vec::new());
    for record in reader.records() {
        let record =
            record.map_err(|e| at(e.position().map_or(0, csv::Position::line), e.to_string()))?;
        let line = record.position().map_or(0, csv::Position::line);
        let value = |k: usize| -> Result<f64, AnalysisError> {
            let Some(i) = column[k] else { return Ok(0.0) };
            let text = record
                .get(i)
                .ok_or_else(|| at(line, format!("column {} ({}) is missing", i + 1, KNOWN[k])))?;
            let v: f64 = text.parse().map_err(|_| {
                at(
                    line,
                    format!("column {} ({}): {text:?} is not a number", i + 1, KNOWN[k]),
                )
            })?;
            if !v.is_finite() {
                return Err(at(
                    line,
                    format!(
                        "column {} ({}): {text} is not a finite number",
                        i + 1,
                        KNOWN[k]
                    ),
                ));
            }
            Ok(v)
        };
        let t = value(0)?;
        if let Some(previous) = time.last()
            && t <= *previous
        {
            return Err(at(
                line,
                format!(
                    "column {} (t): time {t} s does not increase (previous {previous} s)",
                    column[0].map_or(1, |c| c + 1)
                ),
            ));
        }
        time.push(t);
        position.push([value(1)?, value(2)?, value(3)?]);
        if has_force {
            force.push([value(4)?, value(5)?, value(6)?]);
        }
    }
    Trajectory::new(time, position, has_force.then_some(force)).map_err(|source| {
        AnalysisError::Metric {
            path: path.to_owned(),
            source,
        }
    })
}

/// Parses `X,Y[,Z]` (m).
pub fn parse_point(text: &str, name: &str) -> Result<[f64; 3], AnalysisError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if !(2..=3).contains(&parts.len()) {
        return Err(AnalysisError::Argument(format!(
            "--{name} {text:?}: expected X,Y or X,Y,Z in m"
        )));
    }
    let mut p = [0.0; 3];
    for (i, s) in parts.iter().enumerate() {
        p[i] = s
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                AnalysisError::Argument(format!("--{name} {text:?}: {s:?} is not a number"))
            })?;
    }
    Ok(p)
}

/// Runs the analysis.
pub fn analyze(
    input: &AnalysisInput,
    start: [f64; 3],
    target: [f64; 3],
    options: &HandOptions,
) -> Result<HandIndicators, AnalysisError> {
    match input {
        AnalysisInput::Csv(path) => {
            let trajectory = read_csv(path)?;
            hand_indicators(&trajectory, start, target, options).map_err(|source| {
                AnalysisError::Metric {
                    path: path.clone(),
                    source,
                }
            })
        }
    }
}

/// The indicators as `(name, value)` rows for the table output (the JSON keys).
pub fn rows(h: &HandIndicators) -> Vec<(String, String)> {
    let value = serde_json::to_value(h).unwrap_or_default();
    let mut rows = Vec::new();
    if let Some(map) = value.as_object() {
        for (k, v) in map {
            let text = match v {
                serde_json::Value::Number(n) => n.as_f64().map_or_else(
                    || n.to_string(),
                    |f| {
                        if f.fract() == 0.0 && f.abs() < 1e9 {
                            format!("{f:.0}")
                        } else {
                            format!("{f:.6}")
                        }
                    },
                ),
                serde_json::Value::Null => "–".into(),
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            };
            rows.push((k.clone(), text));
        }
    }
    rows
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("rehab-analyze-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        path
    }

    #[test]
    fn bad_input_names_line_and_column() {
        let cases = [
            ("missing.csv", "t,x\n0,0\n", "missing column \"y\""),
            ("unknown.csv", "t,x,y,q\n", "unknown column \"q\""),
            (
                "nan.csv",
                "t,x,y\n0,0,0\n0.01,NaN,0\n",
                ":3: column 2 (x): NaN is not a finite number",
            ),
            (
                "text.csv",
                "t,x,y\n0,0,0\n0.01,abc,0\n",
                ":3: column 2 (x): \"abc\" is not a number",
            ),
            (
                "time.csv",
                "t,x,y\n0,0,0\n0.01,0,0\n0.005,0,0\n",
                ":4: column 1 (t): time 0.005 s does not increase",
            ),
            ("short.csv", "t,x,y\n0,0,0\n", "at least 2 samples"),
            ("ragged.csv", "t,x,y\n0,0,0\n0.01,0\n", ":3:"),
        ];
        for (name, text, expect) in cases {
            let e = read_csv(&write(name, text)).unwrap_err().to_string();
            assert!(e.contains(expect), "{name}: {e}");
        }
        assert!(parse_point("1,2,3,4", "start").is_err());
        assert_eq!(parse_point("0.1, 0.2", "start").unwrap(), [0.1, 0.2, 0.0]);
    }
}
