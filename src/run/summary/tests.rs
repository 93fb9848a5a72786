//! Tests of the summary's judgements on made-up runs: chattering, limit excesses, the late
//! window and the causes.

use super::super::record::{JointMeta, RunMeta, TaskMeta, TaskRow, TickRow};
use super::*;

/// Three revolute joints at 100 Hz (limits ±1 rad, 2 rad/s; joint 2 has no acceleration limit)
/// and one joint task on joint 0.
fn meta() -> RunMeta {
    let joint = |name: &str, acceleration| JointMeta {
        name: name.into(),
        unit: "rad",
        lower: -1.0,
        upper: 1.0,
        velocity: 2.0,
        acceleration,
    };
    RunMeta {
        spec: "made_up.task".into(),
        model: "kinematic".into(),
        scene: "empty".into(),
        dt: 0.01,
        physics_timestep: 0.01,
        substeps: 1,
        objective: "projected",
        tasks: vec![TaskMeta {
            name: "bend".into(),
            kind: taskc_lang::ir::TaskKind::JointPosition,
            rank: 1,
            axes: vec!["j0".into()],
            units: vec!["rad"],
            position_bounds: vec![None],
            velocity_bounds: vec![None],
            velocity_controlled: vec![false],
            world: Vec::new(),
            reach: None,
        }],
        joints: vec![
            joint("j0", Some(5.0)),
            joint("j1", Some(5.0)),
            joint("j2", None),
        ],
        ft: None,
        contact: false,
    }
}

/// `n` ticks; `qd(i)` the commanded velocities, the task's reference 0.5 rad and state `q0(i)`.
fn rows(n: usize, qd: impl Fn(usize) -> [f64; 3], q0: impl Fn(usize) -> f64) -> Vec<TickRow> {
    (0..n)
        .map(|i| TickRow {
            time: i as f64 * 0.01,
            tasks: vec![TaskRow {
                reference: vec![0.5],
                virtual_state: vec![q0(i)],
                physical_state: vec![q0(i)],
                reference_rate: vec![0.0],
                virtual_rate: vec![0.0],
                physical_rate: vec![0.0],
                bound_active: false,
                rank: 1,
            }],
            q_virtual: vec![q0(i), 0.0, 0.0],
            q_physical: vec![q0(i), 0.0, 0.0],
            qd_virtual: qd(i).to_vec(),
            qd_physical: qd(i).to_vec(),
            limit_active: vec![false; 3],
            qp: taskc_runtime::qp::QpStatus::Unconstrained,
            ..TickRow::default()
        })
        .collect()
}

#[test]
fn flips_above_the_floor_are_chattering_and_a_settling_joint_is_not() {
    let sign = |i: usize| if i.is_multiple_of(2) { 1.0 } else { -1.0 };
    // j0 flips every tick at 0.1 rad/s; j1 flips every tick but below the floor (2e-3 rad/s);
    // j2 reverses twice in 2 s.
    let r = rows(
        200,
        |i| {
            let j2 = if (50..150).contains(&i) { -0.5 } else { 0.5 };
            [0.1 * sign(i), 1e-3 * sign(i), j2]
        },
        |_| 0.5,
    );
    let c = chatter::chatter(&meta(), &r);
    assert_eq!(c.joints[0].flips, 199);
    assert!(c.joints[0].chattering);
    assert!((c.joints[0].peak_flips_per_s - 100.0).abs() < 1e-9);
    assert_eq!(c.joints[1].flips, 0);
    assert_eq!(c.joints[2].flips, 2);
    assert!(!c.joints[1].chattering && !c.joints[2].chattering);
    // A burst of 12 flips in one second of a 2 s run is chattering, 8 are not.
    for (burst, chatters) in [(12, true), (8, false)] {
        let r = rows(
            200,
            |i| [if i < burst { sign(i) } else { 1.0 }, 0.0, 0.0],
            |_| 0.5,
        );
        let c = chatter::chatter(&meta(), &r);
        assert_eq!(c.joints[0].chattering, chatters, "{burst} flips");
    }
}

#[test]
fn limit_excesses_name_the_joint_and_the_time() {
    let m = meta();
    let mut r = rows(10, |_| [0.0; 3], |_| 0.0);
    r[4].q_physical[0] = 1.2; // 0.2 rad over the upper limit at 0.04 s
    r[6].qd_virtual[1] = -2.5; // 0.5 rad/s over at 0.06 s: 250 rad/s² from and back
    r[8].qd_virtual[2] = 0.3; // no acceleration limit: a peak of 30 rad/s²
    let l = limits::joint_limits(&m, &r);
    let p = &l.physical.position_excess;
    assert!((p.value - 0.2).abs() < 1e-12);
    assert_eq!((p.joint.as_deref(), p.time_s), (Some("j0"), Some(0.04)));
    assert_eq!(l.virtual_robot.position_excess, Worst::default());
    let v = &l.virtual_robot.velocity_excess;
    assert!((v.value - 0.5).abs() < 1e-12 && v.joint.as_deref() == Some("j1"));
    let a = l.virtual_robot.acceleration_excess.as_ref().unwrap();
    assert!((a.value - (250.0 - 5.0)).abs() < 1e-9, "{a:?}");
    assert_eq!(a.unit.as_deref(), Some("rad/s^2"));
    assert_eq!(a.time_s, Some(0.06), "the later tick of the two");
    let peak = l.virtual_robot.acceleration_peak.as_ref().unwrap();
    assert!((peak.value - 30.0).abs() < 1e-9 && peak.joint.as_deref() == Some("j2"));
}

#[test]
fn a_large_late_error_at_a_joint_limit_names_it_and_a_small_one_names_nothing() {
    let m = meta();
    // The joint stands at its upper limit, 1 rad, and the reference is 0.5 rad: the error stays
    // 0.5 rad; its limit row is active over the last quarter of the run.
    let mut r = rows(100, |_| [0.0; 3], |_| 1.0);
    for row in &mut r[75..] {
        row.limit_active[0] = true;
    }
    let s = summarize(&m, &r, 1.0, PhysicsRun::default(), None);
    assert_eq!(s.objective, "projected");
    assert!((s.late_from_s - 0.9).abs() < 1e-12);
    let g = &s.tasks[0].tracking[0];
    assert!(g.large && (g.late_virtual - 0.5).abs() < 1e-12);
    match s.tasks[0].causes.as_slice() {
        [Cause::JointLimit { joints }] => {
            assert_eq!(joints.len(), 1);
            assert_eq!(joints[0].joint, "j0");
            assert_eq!(joints[0].at, causes::LimitSide::Upper);
            assert!((joints[0].share - 1.0).abs() < 1e-12);
        }
        other => panic!("{other:?}"),
    }
    let shown = text(&s);
    assert!(
        shown.contains("at the upper limit: j0 1.0000 rad 100 %"),
        "{shown}"
    );
    // 0.04 rad off, under the 0.05 rad threshold: nothing to explain.
    let r = rows(100, |_| [0.0; 3], |_| 0.46);
    let s = summarize(&m, &r, 1.0, PhysicsRun::default(), None);
    assert!(!s.tasks[0].tracking[0].large && s.tasks[0].causes.is_empty());
    assert!(!text(&s).contains("stays large"));
}

/// The busiest-second count of the flips of `rows`, as a pass over all of them does it.
fn busiest_by_slices(meta: &RunMeta, rows: &[TickRow], j: usize) -> (u64, f64) {
    let pairs = rows.len().saturating_sub(1);
    let window = ((1.0 / meta.dt).round() as usize).clamp(1, pairs.max(1));
    let floor = chatter::SPEED_FLOOR * meta.joints[j].velocity;
    let flipped: Vec<bool> = rows
        .windows(2)
        .map(|w| {
            let (a, b) = (w[0].qd_virtual[j], w[1].qd_virtual[j]);
            a * b < 0.0 && a.abs().max(b.abs()) >= floor
        })
        .collect();
    let busiest = (0..=flipped.len().saturating_sub(window))
        .map(|s| {
            flipped[s..(s + window).min(flipped.len())]
                .iter()
                .filter(|f| **f)
                .count()
        })
        .max()
        .unwrap_or(0);
    (
        flipped.iter().filter(|f| **f).count() as u64,
        busiest as f64 / (window as f64 * meta.dt),
    )
}

#[test]
fn streamed_chatter_counts_what_a_pass_over_the_rows_counts() {
    use rand::{Rng, SeedableRng};
    let m = meta();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
    // 100 ticks a second: runs shorter than, equal to and longer than one window.
    for n in [0, 1, 2, 50, 100, 101, 102, 350, 1000] {
        let signs: Vec<[f64; 3]> = (0..n)
            .map(|i| {
                let busy = if i > n / 2 { 0.9 } else { 0.05 };
                let mut v = [0.0; 3];
                for x in &mut v {
                    *x = if rng.random_bool(busy) { -0.1 } else { 0.1 };
                }
                v
            })
            .collect();
        let r = rows(n, |i| signs[i], |_| 0.0);
        let c = chatter::chatter(&m, &r);
        for j in 0..3 {
            let (flips, peak) = busiest_by_slices(&m, &r, j);
            assert_eq!(c.joints[j].flips, flips, "n {n} joint {j}");
            assert!(
                (c.joints[j].peak_flips_per_s - peak).abs() < 1e-9,
                "n {n} joint {j}: {} vs {peak}",
                c.joints[j].peak_flips_per_s
            );
        }
    }
}

#[test]
fn a_run_that_ends_early_has_its_late_window_exact_to_1024_ticks_then_within_a_block() {
    use late::{Late, late_ticks};
    let m = meta();
    // The error is the tick's index: the late mean says which ticks were summed.
    let r = rows(20_000, |_| [0.0; 3], |i| 0.5 - i as f64);
    let planned = Some(1_000_000);
    for n in [1usize, 7, 999, 1024, 1500, 4096, 20_000] {
        let mut late = Late::new(&m, &[1], planned);
        for row in &r[..n] {
            late.add(
                &m,
                row,
                &[vec![
                    row.tasks[0].reference[0] - row.tasks[0].virtual_state[0],
                ]],
            );
        }
        let w = late.window();
        let k = late_ticks(n as u64);
        let first = (n as u64 - w.ticks) as usize;
        assert!((w.first_time - r[first].time).abs() < 1e-12);
        let mean = w.error_sums[0][0] / w.ticks as f64;
        let exact_mean = (first..n).map(|i| i as f64).sum::<f64>() / (n - first) as f64;
        assert!((mean - exact_mean).abs() < 1e-9 * exact_mean.max(1.0));
        if n <= 1024 {
            assert_eq!(w.ticks, k, "n {n}: exact");
        } else {
            assert!(
                w.ticks >= k && w.ticks < k + (n as u64).div_ceil(512),
                "n {n}: {}",
                w.ticks
            );
        }
    }
    // A run that reaches its planned length: exact, whatever its length.
    let mut late = Late::new(&m, &[1], Some(20_000));
    for row in &r {
        late.add(&m, row, &[vec![0.0]]);
    }
    assert_eq!(late.window().ticks, 2000);
    assert!((late.window().first_time - r[18_000].time).abs() < 1e-12);
}

/// A press on world z at 100 Hz: the hand touches at 0.5 s, loses contact for two ticks at
/// 1.0 s and for one at 3.0 s; from 2.0 s (first contact + 1.5 s) the force the task reads is
/// 0.5 N off its −5 N reference, 1.5 N off on 10 of the 200 ticks, and the solver's force is
/// the reference exactly. Counted by hand.
#[test]
fn contact_lost_ticks_and_the_force_band_are_counted_from_the_first_touch() {
    let mut m = meta();
    m.contact = true;
    m.tasks = vec![TaskMeta {
        name: "press".into(),
        kind: taskc_lang::ir::TaskKind::ForceMeasured,
        rank: 1,
        axes: vec!["z".into()],
        units: vec!["N"],
        position_bounds: vec![None],
        velocity_bounds: vec![None],
        velocity_controlled: vec![false],
        world: vec![true],
        reach: None,
    }];
    let rows: Vec<TickRow> = (0..400)
        .map(|i| {
            let t = i as f64 * 0.01;
            let touching = i >= 50 && !matches!(i, 100 | 101 | 300);
            let off = if (250..260).contains(&i) { 1.5 } else { 0.5 };
            TickRow {
                time: t,
                tasks: vec![TaskRow {
                    reference: vec![-5.0],
                    virtual_state: vec![-5.0],
                    physical_state: vec![-5.0 + off],
                    reference_rate: vec![0.0],
                    virtual_rate: vec![0.0],
                    physical_rate: vec![0.0],
                    bound_active: false,
                    rank: 1,
                }],
                q_virtual: vec![0.0; 3],
                q_physical: vec![0.0; 3],
                qd_virtual: vec![0.0; 3],
                qd_physical: vec![0.0; 3],
                limit_active: vec![false; 3],
                qp: taskc_runtime::qp::QpStatus::Unconstrained,
                // The scene's force on the hand: up, 5 N, while touching.
                contact_force: Some(if touching { [0.0, 0.0, 5.0] } else { [0.0; 3] }),
                ..TickRow::default()
            }
        })
        .collect();
    let s = summarize(&m, &rows, 1.0, PhysicsRun::default(), None);
    let h = s.hand_contact.as_ref().unwrap();
    assert_eq!(h.first_s, Some(0.5));
    assert_eq!((h.lost_ticks, h.longest_gap_ticks), (3, 2));
    assert_eq!(h.first_lost_s, Some(1.0));
    let b = s.tasks[0].force_band.as_ref().unwrap();
    assert!((b.from_s - 2.0).abs() < 1e-12);
    assert_eq!(b.ticks, 200);
    let rms = ((190.0 * 0.25 + 10.0 * 2.25) / 200.0f64).sqrt();
    assert!((b.rms_n - rms).abs() < 1e-12, "{}", b.rms_n);
    assert!((b.peak_n - 1.5).abs() < 1e-12);
    assert!((b.within_percent - 95.0).abs() < 1e-12);
    // The tick at 3.0 s had no contact force: the solver's force is 5 N off there.
    assert!((b.solver_peak_n.unwrap() - 5.0).abs() < 1e-12);
    assert!((b.solver_within_percent.unwrap() - 99.5).abs() < 1e-12);
    let text = text(&s);
    assert!(text.contains("first at 0.500 s, lost in 3 ticks"), "{text}");
    assert!(text.contains("within ±1 N 95.0 %"), "{text}");
    // The kinematic robot reports no contact force: no hand contact, no band.
    let s = summarize(&meta(), &rows, 1.0, PhysicsRun::default(), None);
    assert!(s.hand_contact.is_none() && s.tasks[0].force_band.is_none());
}

/// The controller tick's and the loop step's statistics: the maxima exact, the medians within
/// the histogram's 0.5 %, the text line giving both maxima.
#[test]
fn tick_and_loop_step_times_give_median_p99_and_max() {
    let m = meta();
    let mut r = rows(101, |_| [0.0; 3], |_| 0.5);
    for (i, row) in r.iter_mut().enumerate() {
        row.tick_us = 10.0 + i as f64;
    }
    let mut s = stream::Summarizer::new(&m, Some(101));
    for (i, row) in r.iter().enumerate() {
        s.add(&m, row);
        s.add_step_time(if i == 40 { 2500.0 } else { 30.0 + i as f64 });
    }
    let s = s.finish(&m, 1.0, PhysicsRun::default(), None);
    assert_eq!(s.tick_max_us, 110.0);
    assert!(
        (s.tick_median_us - 60.0).abs() <= 0.005 * 60.0,
        "{}",
        s.tick_median_us
    );
    assert_eq!(s.step_max_us, 2500.0);
    // 30–130 µs but 70 (tick 40 took 2.5 ms): rank 50 is 81, rank 99 is 130.
    assert!(
        (s.step_median_us - 81.0).abs() <= 0.005 * 81.0,
        "{}",
        s.step_median_us
    );
    assert!(
        (s.step_p99_us - 130.0).abs() <= 0.005 * 130.0,
        "{}",
        s.step_p99_us
    );
    let text = text(&s);
    assert!(text.contains("max 110 us; loop step max 2500 us"), "{text}");
}
