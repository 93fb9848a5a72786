//! Wrench CSVs: `time,fx,fy,fz,tx,ty,tz`, then rows of numbers.

use super::{OperatorError, WrenchSample, err, limits};

/// Parses a wrench CSV: a header `time,fx,fy,fz,tx,ty,tz`, then rows of numbers (s, N, N·m).
pub fn parse_csv(text: &str, file: &str) -> Result<Vec<WrenchSample>, OperatorError> {
    const HEADER: [&str; 7] = ["time", "fx", "fy", "fz", "tx", "ty", "tz"];
    let mut rows: Vec<WrenchSample> = Vec::new();
    let mut header_seen = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let code = raw.trim();
        if code.is_empty() || code.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = code.split(',').map(str::trim).collect();
        if !header_seen {
            if cells != HEADER {
                return Err(err(
                    file,
                    line,
                    format!("the header is `{code}`"),
                    "the first line must be `time,fx,fy,fz,tx,ty,tz` (s, N, N·m, world frame)",
                ));
            }
            header_seen = true;
            continue;
        }
        if rows.len() >= limits::MAX_ROWS {
            return Err(err(
                file,
                line,
                format!("more than {} rows", limits::MAX_ROWS),
                "resample the profile to fewer rows (rows are interpolated linearly)",
            ));
        }
        if cells.len() != 7 {
            return Err(err(
                file,
                line,
                format!("{} columns, expected 7", cells.len()),
                "write time,fx,fy,fz,tx,ty,tz on every row",
            ));
        }
        let mut v = [0.0; 7];
        for (k, cell) in cells.iter().enumerate() {
            v[k] = match cell.parse::<f64>() {
                Ok(x) if x.is_finite() => x,
                _ => {
                    return Err(err(
                        file,
                        line,
                        format!("`{cell}` in column {} is not a finite number", HEADER[k]),
                        "write plain decimal numbers, e.g. 0.25 or -1.5e-2",
                    ));
                }
            };
        }
        let sample = WrenchSample {
            time: v[0],
            force: [v[1], v[2], v[3]],
            torque: [v[4], v[5], v[6]],
        };
        if !(0.0..=limits::MAX_TIME).contains(&sample.time) {
            return Err(err(
                file,
                line,
                format!("time {} s is outside 0–{} s", sample.time, limits::MAX_TIME),
                "times count from the csv statement's start and are not negative",
            ));
        }
        if let Some(prev) = rows.last()
            && sample.time <= prev.time
        {
            return Err(err(
                file,
                line,
                format!(
                    "time {} s does not come after the previous row's {} s",
                    sample.time, prev.time
                ),
                "sort the rows by time, without repeats",
            ));
        }
        check_wrench(sample.force, sample.torque).map_err(|(m, h)| err(file, line, m, h))?;
        rows.push(sample);
    }
    if rows.is_empty() {
        return Err(err(
            file,
            0,
            "the CSV has no rows",
            "write a header `time,fx,fy,fz,tx,ty,tz` and at least one row",
        ));
    }
    Ok(rows)
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

pub(super) fn check_wrench(
    force: [f64; 3],
    torque: [f64; 3],
) -> Result<(), (String, &'static str)> {
    if norm(force) > limits::MAX_FORCE {
        return Err((
            format!(
                "a force of {:.1} N is more than a person applies (at most {} N)",
                norm(force),
                limits::MAX_FORCE
            ),
            "forces are in newtons; a person guiding a robot pushes up to about 50 N",
        ));
    }
    if norm(torque) > limits::MAX_TORQUE {
        return Err((
            format!(
                "a torque of {:.1} N·m is more than the wrist takes (at most {} N·m)",
                norm(torque),
                limits::MAX_TORQUE
            ),
            "torques are in N·m; the wrist servos give at most 6.6 N·m",
        ));
    }
    Ok(())
}
