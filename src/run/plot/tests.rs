//! Tests of the figures: files written, bound rules, decimation, odd data.

use super::super::record::{JointMeta, TaskRow, TickRow};
use super::*;

use taskc_stdlib::tiago::JOINTS;

/// A run of `n` ticks at 100 Hz: a Cartesian position task on 3 axes with a position bound
/// on x (near the data) and on z (`far`), and a joint task over the 8 joints.
fn run(n: usize, far: f64) -> (RunMeta, Vec<TickRow>) {
    let joints = JOINTS
        .iter()
        .enumerate()
        .map(|(j, name)| JointMeta {
            name: (*name).into(),
            unit: if j == 0 { "m" } else { "rad" },
            lower: if j == 0 { 0.0 } else { -2.0 },
            upper: if j == 0 { 0.35 } else { 0.3 + 0.2 * j as f64 },
            velocity: if j == 0 { 0.07 } else { 1.5 },
            acceleration: None,
        })
        .collect();
    let cart = TaskMeta {
        name: "reach".into(),
        kind: taskc_lang::ir::TaskKind::CartesianPosition,
        rank: 1,
        axes: vec!["x".into(), "y".into(), "z".into()],
        units: vec!["m"; 3],
        position_bounds: vec![Some((0.4, 0.56)), None, Some((-far, far))],
        velocity_bounds: vec![Some((-0.05, 0.05)), None, None],
        velocity_controlled: Vec::new(),
        world: Vec::new(),
        reach: None,
    };
    let posture = TaskMeta {
        name: "posture".into(),
        kind: taskc_lang::ir::TaskKind::JointPosition,
        rank: 2,
        axes: JOINTS.iter().map(|s| (*s).into()).collect(),
        units: std::iter::once("m").chain(["rad"; 7]).collect(),
        position_bounds: vec![None; 8],
        velocity_bounds: vec![None; 8],
        velocity_controlled: vec![true; 8],
        world: Vec::new(),
        reach: None,
    };
    let meta = RunMeta {
        spec: "examples/reach.task".into(),
        model: "bundled".into(),
        scene: "empty".into(),
        dt: 0.01,
        physics_timestep: 0.002,
        substeps: 5,
        objective: "coupled",
        tasks: vec![cart, posture],
        joints,
        ft: None,
        contact: false,
    };
    let rows = (0..n)
        .map(|i| {
            let t = i as f64 * meta.dt;
            let w = 2.0;
            let ref3: Vec<f64> = (0..3)
                .map(|a| 0.5 + 0.1 * a as f64 + 0.05 * (w * t + a as f64).sin())
                .collect();
            let lag = |v: &[f64], d: f64| v.iter().map(|x| x - d).collect::<Vec<_>>();
            let rate3: Vec<f64> = (0..3)
                .map(|a| 0.05 * w * (w * t + a as f64).cos())
                .collect();
            let q: Vec<f64> = (0..8)
                .map(|j| 0.1 + 0.05 * j as f64 + 0.2 * (t + j as f64).sin())
                .collect();
            let qd: Vec<f64> = (0..8).map(|j| 0.2 * (t + j as f64).cos()).collect();
            let x = ref3[0] - 0.002;
            // Deterministic noise, as a simulator's velocities have.
            let noise = |a: usize| 0.01 * ((i * 8 + a) as f64 * 12.9898).sin();
            let noisy: Vec<f64> = (0..3).map(|a| rate3[a] - 0.003 + noise(a)).collect();
            TickRow {
                time: t,
                tasks: vec![
                    TaskRow {
                        reference: ref3.clone(),
                        virtual_state: lag(&ref3, 0.002),
                        physical_state: lag(&ref3, 0.004),
                        reference_rate: rate3.clone(),
                        virtual_rate: lag(&rate3, 0.001),
                        physical_rate: noisy,
                        bound_active: x > 0.545,
                        rank: 3,
                    },
                    TaskRow {
                        reference: vec![0.2; 8],
                        virtual_state: q.clone(),
                        physical_state: lag(&q, 0.01),
                        reference_rate: vec![0.0; 8],
                        virtual_rate: qd.clone(),
                        physical_rate: lag(&qd, 0.01),
                        bound_active: false,
                        rank: 5,
                    },
                ],
                q_virtual: q.clone(),
                q_physical: lag(&q, 0.01),
                qd_virtual: qd.clone(),
                qd_physical: lag(&qd, 0.01),
                limit_active: (0..8).map(|j| j == 1 && q[1] > 0.24).collect(),
                qp: taskc_runtime::qp::QpStatus::ActiveSet { iterations: 0 },
                tick_us: 40.0 + 10.0 * (t * 7.0).sin().abs() + if i % 97 == 0 { 60.0 } else { 0.0 },
                contacts: Vec::new(),
                ..TickRow::default()
            }
        })
        .collect();
    (meta, rows)
}

fn temp_dir(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    std::env::temp_dir().join(format!("taskc-plot-{name}-{}-{nanos}", std::process::id()))
}

fn check_files(dir: &Path, written: &[PathBuf]) {
    let stems = [
        "task_reach",
        "task_posture",
        "joints",
        "joint_velocities",
        "tick_time",
    ];
    for stem in stems {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{stem}.{ext}"));
            assert!(written.contains(&path), "{} not returned", path.display());
            let bytes = std::fs::read(&path).unwrap_or_default();
            assert!(bytes.len() > 1000, "{} is empty or tiny", path.display());
            if ext == "png" {
                assert!(
                    bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
                    "{}",
                    path.display()
                );
            } else {
                assert!(String::from_utf8_lossy(&bytes).contains("<svg"));
            }
        }
    }
    assert_eq!(written.len(), 2 * stems.len());
}

#[test]
fn writes_every_figure_as_png_and_svg() {
    let (meta, rows) = run(1000, 0.9);
    let dir = temp_dir("all");
    let written = write_plots(&meta, &History::of_rows(&meta, &rows), &dir);
    assert!(written.is_ok(), "{written:?}");
    check_files(&dir, &written.unwrap_or_default());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_off_scale_bound_is_named_not_drawn() {
    let (meta, rows) = run(1000, 3.0);
    let dir = temp_dir("offscale");
    let written = write_plots(&meta, &History::of_rows(&meta, &rows), &dir);
    assert!(written.is_ok(), "{written:?}");
    check_files(&dir, &written.unwrap_or_default());
    let svg = std::fs::read_to_string(dir.join("task_reach.svg")).unwrap_or_default();
    assert!(
        svg.contains("(bounds -3, 3 off-scale)"),
        "no off-scale note in the caption"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bounds_near_the_data_widen_the_axis_far_ones_do_not() {
    let panel = |bounds: Vec<f64>| Panel {
        caption: String::new(),
        y_label: String::new(),
        series: vec![(Line::Virtual, vec![0.50, 0.52])],
        bounds,
        active: Vec::new(),
        band: None,
        from_zero: false,
    };
    let near = y_range(&panel(vec![0.515, 0.529, f64::NEG_INFINITY]));
    assert_eq!(near.shown, vec![0.515, 0.529]);
    assert!(near.off.is_empty());
    assert!(near.hi > 0.529 && near.hi < 0.531);
    let far = y_range(&panel(vec![-3.0, 3.0]));
    assert!(far.shown.is_empty());
    assert_eq!(far.off, vec![-3.0, 3.0]);
    assert!(far.lo > 0.49 && far.hi < 0.53);
}

#[test]
fn curves_drop_repeated_pixels_and_split_where_they_turn_back() {
    let pixel = |p: &(f64, f64)| (p.0 as i32, p.1 as i32);
    let zigzag = [
        (0.0, 0.0),
        (0.2, 0.1),
        (10.0, 0.0),
        (11.0, 10.0),
        (12.0, 0.0),
    ];
    let svg = pixel_runs(&zigzag, false, pixel);
    assert_eq!(
        svg,
        vec![vec![(0.0, 0.0), (10.0, 0.0), (11.0, 10.0), (12.0, 0.0)]]
    );
    let png = pixel_runs(&zigzag, true, pixel);
    assert_eq!(
        png,
        vec![
            vec![(0.0, 0.0), (10.0, 0.0), (11.0, 10.0)],
            vec![(11.0, 10.0), (12.0, 0.0)]
        ]
    );
}

#[test]
fn short_runs_keep_every_tick_and_long_ones_keep_their_spikes_in_bounded_size() {
    use history::MAX_BUCKETS;
    // Up to 2·MAX_BUCKETS ticks: every value, at its time.
    let (meta, rows) = run(2 * MAX_BUCKETS, 0.9);
    let h = History::of_rows(&meta, &rows);
    let times: Vec<f64> = rows.iter().map(|r| r.time).collect();
    assert_eq!(h.times(), times);
    let q: Vec<f64> = rows.iter().map(|r| r.q_virtual[2]).collect();
    assert_eq!(h.joint_curve(2, 1), q);
    // 100,001 ticks with one spike up and one down: at most 2·MAX_BUCKETS points, both spikes,
    // the first and the last tick.
    let (meta, mut rows) = run(100_001, 0.9);
    rows[31_337].q_virtual[2] = 50.0;
    rows[77_777].q_virtual[2] = -50.0;
    let h = History::of_rows(&meta, &rows);
    assert!(h.buckets().len() <= MAX_BUCKETS);
    let times = h.times();
    assert!(times.len() <= 2 * MAX_BUCKETS);
    assert_eq!(times.first(), Some(&rows[0].time));
    assert_eq!(times.last(), Some(&rows[100_000].time));
    let curve = h.joint_curve(2, 1);
    assert_eq!(curve.len(), times.len());
    let up = curve
        .iter()
        .position(|v| *v == 50.0)
        .expect("the spike up is kept");
    let down = curve
        .iter()
        .position(|v| *v == -50.0)
        .expect("the spike down is kept");
    assert!(up < down, "in their order");
    assert!((times[up] - rows[31_337].time).abs() < 100.0 * meta.dt);
    // Every tick is in one bucket.
    assert_eq!(h.buckets().iter().map(|b| b.ticks).sum::<u64>(), 100_001);
}

#[test]
fn odd_data_is_drawn_without_a_panic() {
    let (mut meta, mut rows) = run(20_000, 1.0);
    let pose = TaskMeta {
        name: "hand/pose".into(),
        kind: taskc_lang::ir::TaskKind::CartesianPose,
        rank: 3,
        axes: ["x", "y", "z", "rx", "ry", "rz"].map(String::from).to_vec(),
        units: vec!["m", "m", "m", "rad", "rad", "rad"],
        position_bounds: vec![
            Some((f64::NEG_INFINITY, 0.5)),
            Some((f64::NAN, 1e300)),
            None,
        ],
        velocity_bounds: Vec::new(),
        velocity_controlled: Vec::new(),
        world: Vec::new(),
        reach: None,
    };
    meta.tasks.push(pose);
    meta.tasks.push(TaskMeta {
        name: "empty".into(),
        kind: taskc_lang::ir::TaskKind::JointPosition,
        rank: 4,
        axes: Vec::new(),
        units: Vec::new(),
        position_bounds: Vec::new(),
        velocity_bounds: Vec::new(),
        velocity_controlled: Vec::new(),
        world: Vec::new(),
        reach: None,
    });
    meta.joints[3].lower = f64::NEG_INFINITY;
    meta.joints[3].upper = f64::INFINITY;
    for (i, row) in rows.iter_mut().enumerate() {
        let step = if i < 5000 { 0.0 } else { 1.0 };
        let wild = if i % 1000 == 7 { 1e12 } else { step };
        row.tasks.push(TaskRow {
            reference: vec![step, f64::NAN, 0.0, 0.1, 0.2, 0.3],
            virtual_state: vec![wild; 6],
            physical_state: vec![step; 3],
            ..TaskRow::default()
        });
        if i % 500 == 3 {
            row.q_physical.clear();
            row.tick_us = f64::NAN;
        }
    }
    rows[17].time = f64::NAN;
    let dir = temp_dir("odd");
    let written = write_plots(&meta, &History::of_rows(&meta, &rows), &dir);
    assert!(written.is_ok(), "{written:?}");
    let written = written.unwrap_or_default();
    assert!(written.contains(&dir.join("task_hand_pose.png")));
    assert!(written.contains(&dir.join("task_empty.svg")));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn no_ticks_is_an_error_not_a_panic() {
    let (meta, _) = run(1, 1.0);
    let err = write_plots(&meta, &History::new(&meta), &temp_dir("empty"));
    assert!(err.is_err_and(|e| e.contains("no ticks")));
}

#[test]
fn velocity_controlled_axes_have_no_position_reference() {
    let (meta, rows) = run(100, 0.9);
    let history = History::of_rows(&meta, &rows);
    let lines = |k: usize| -> Vec<Vec<Line>> {
        let fig = task_figure(k, &meta.tasks[k], &history, "1");
        fig.panels
            .iter()
            .flatten()
            .map(|p| p.series.iter().map(|(l, _)| *l).collect())
            .collect()
    };
    // The posture task is velocity-controlled on every joint: its position panels (the first
    // row of each block) draw no reference, its velocity panels do.
    let posture = lines(1);
    let cols = MAX_COLS;
    let position: Vec<_> = posture.chunks(cols).step_by(2).flatten().cloned().collect();
    assert!(!position.is_empty());
    for p in &position {
        assert!(
            !p.contains(&Line::Reference),
            "a position reference is drawn"
        );
    }
    let velocity: Vec<_> = posture.chunks(cols).skip(1).step_by(2).flatten().collect();
    assert!(velocity.iter().all(|p| p.contains(&Line::Reference)));
    // The Cartesian task tracks its positions: every panel has its reference.
    assert!(lines(0).iter().all(|p| p.contains(&Line::Reference)));
}

/// A force task's panel draws the summary's band about a constant reference, and none about a
/// varying one (the band would not be two lines).
#[test]
fn a_constant_force_reference_gets_the_band_and_a_varying_one_none() {
    assert_eq!(
        super::force_band(&[-5.0, f64::NAN, -5.0]),
        Some((-6.0, -4.0))
    );
    assert_eq!(super::force_band(&[-5.0, -4.0]), None);
    assert_eq!(super::force_band(&[f64::NAN]), None);
}
