//! The simulated operator: its scripts parse, bad lines are errors naming their line, the
//! hand's force is the clamped spring-damper of the module docs (read back from the
//! simulation) and the wrist sensor sees it, release lets go, wrench CSVs apply as given, and
//! the ready-made operators run in their scenes.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use taskc_runtime::{PhysicalRobot, hold_posture};
use taskc_sims::operator::script::{HandCommand, Place, parse};
use taskc_sims::operator::{HandGains, clamp};
use taskc_sims::{ModelSource, Operator, OperatorError, Scene, Simulation};
use taskc_stdlib::tiago;

fn no_csv(name: &str) -> Result<String, String> {
    Err(format!("no file {name}"))
}

fn parse_text(text: &str) -> Result<taskc_sims::operator::Script, OperatorError> {
    parse(text, "t.op", &mut no_csv)
}

fn operator(text: &str) -> Operator {
    Operator::new(parse_text(text).unwrap())
}

/// A bundled TIAGo settled at home, holding it.
fn settled(scene: Scene) -> Simulation {
    let mut sim = Simulation::load(&ModelSource::Bundled, scene).unwrap();
    hold_posture(&mut sim, &tiago::HOME, 1.0).unwrap();
    sim
}

/// The wrist sensor's force in the world frame.
fn sensor_force_world(sim: &Simulation) -> [f64; 3] {
    let r = sim.ft_pose().rot;
    let f = sim.state().wrench.unwrap().force;
    [0, 1, 2].map(|i| r[3 * i] * f[0] + r[3 * i + 1] * f[1] + r[3 * i + 2] * f[2])
}

fn norm(v: [f64; 3]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn diff(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[test]
fn a_script_with_every_statement_parses() {
    let text = "\
# a comment line
gains K 250 N/m, D 20 N·s/m, max 30 N, Kr 1.5 N*m/rad, Dr 0.1 N.m.s/rad, max 2 N·m

at 0.0 s  hold                       # hold where the gripper is
at 1.0 s  move to [0.55, 0.0, 0.85] m over 2 s
at 3.0 s  move by [0, 0, -0.10] m over 1.5 s
at 4.5 s  move to cube_A + [0, 0, 1e-1] m over 1 s
at 5.5 s  move to cube_B over 1 s
at 6.5 s  turn by [0, 0, 0.5] rad over 0.5 s
at 7.0 s  release
at 0.5 s  wrench [0, 0, -5] N, [0, 0.1, 0] N·m for 1 s
at 2 s    wrench [1, 2, 3] N for 0.25 s
csv \"push.csv\"
at 8 s csv \"push.csv\"
";
    let mut read = |name: &str| {
        assert_eq!(name, "push.csv");
        Ok("time,fx,fy,fz,tx,ty,tz\n0,0,0,0,0,0,0\n0.5,0,0,-10,0,0,0\n".to_owned())
    };
    let s = parse(text, "all.op", &mut read).unwrap();
    assert_eq!(s.hand.len(), 7);
    let gains = HandGains {
        k: 250.0,
        d: 20.0,
        k_rot: 1.5,
        d_rot: 0.1,
        max_force: 30.0,
        max_torque: 2.0,
    };
    assert!(s.hand.iter().all(|h| h.gains == gains));
    assert_eq!((s.hand[0].line, s.hand[0].at), (4, 0.0));
    assert_eq!(s.hand[0].command, HandCommand::Hold);
    assert_eq!(
        s.hand[1].command,
        HandCommand::MoveTo {
            place: Place::Point([0.55, 0.0, 0.85]),
            duration: 2.0
        }
    );
    assert_eq!(
        s.hand[2].command,
        HandCommand::MoveBy {
            delta: [0.0, 0.0, -0.10],
            duration: 1.5
        }
    );
    assert_eq!(
        s.hand[3].command,
        HandCommand::MoveTo {
            place: Place::Object {
                name: "cube_A".into(),
                offset: [0.0, 0.0, 0.1]
            },
            duration: 1.0
        }
    );
    assert_eq!(
        s.hand[5].command,
        HandCommand::TurnBy {
            rotation: [0.0, 0.0, 0.5],
            duration: 0.5
        }
    );
    assert_eq!(s.hand[6].command, HandCommand::Release);
    assert_eq!(s.wrenches.len(), 2);
    assert_eq!(s.wrenches[0].force, [0.0, 0.0, -5.0]);
    assert_eq!(s.wrenches[0].torque, [0.0, 0.1, 0.0]);
    assert_eq!(s.wrenches[1].torque, [0.0; 3]);
    assert_eq!(s.tables.len(), 2);
    assert_eq!((s.tables[0].at, s.tables[1].at), (0.0, 8.0));
    assert_eq!(s.tables[1].rows[1].force, [0.0, 0.0, -10.0]);
    assert!((s.duration() - 8.5).abs() < 1e-12);
    // Defaults without a gains line.
    let plain = parse_text("at 0 s hold\n").unwrap();
    assert_eq!(plain.hand[0].gains, HandGains::default());
}

#[test]
fn every_kind_of_bad_line_is_an_error_naming_its_line() {
    let cases: &[(&str, &str)] = &[
        ("jump to [0, 0, 1] m", "unknown statement"),
        ("at 1 hold", "expected the unit `s`"),
        (
            "at 1 s move to [0.5, 0, 0.8] over 2 s",
            "expected the unit `m`",
        ),
        (
            "at 1 s move to [500, 0, 0.8] mm over 2 s",
            "expected the unit `m`",
        ),
        (
            "at 1 s move to [1000, 0, 0] m over 2 s",
            "more than 3 m out",
        ),
        ("at 1 s move by [0, 0, 5] m over 2 s", "more than 2 m out"),
        (
            "at 1 s move to cube_A + [0, 0, 9] m over 2 s",
            "more than 2 m out",
        ),
        ("at 1 s move to [0.5, 0, 0.8] m over -2 s", "duration -2 s"),
        ("at 1 s move to [0.5, 0, 0.8] m over 0 s", "duration 0 s"),
        ("at 1 s move to [0.5, 0, 0.8] m", "expected `over`"),
        (
            "at 1 s move [0.5, 0, 0.8] m over 1 s",
            "expected `to` or `by`",
        ),
        ("at 1 s move to 7 over 1 s", "expected a target"),
        ("at 1 s move to [0.5, 0] m over 1 s", "expected `,`"),
        ("at 1 s move to [0.5, 0, x] m over 1 s", "found `x`"),
        ("at 1 s move to [0.5, 0, NaN] m over 1 s", "found `NaN`"),
        ("at -1 s hold", "outside 0–3600 s"),
        ("at 1e6 s hold", "outside 0–3600 s"),
        ("at 1 s hold now", "unexpected `now`"),
        (
            "at 1 s wave",
            "expected hold, release, move, turn, wrench or csv",
        ),
        (
            "at 3 s turn by [0, 0, 4] rad over 1 s",
            "more than half a turn",
        ),
        (
            "at 3 s turn by [0, 0, 90] deg over 1 s",
            "expected the unit `rad`",
        ),
        ("at 3 s turn [0, 0, 1] rad over 1 s", "expected `by`"),
        ("at 3 s turn by [0, 0, 1] rad", "expected `over`"),
        (
            "at 1 s wrench [0, 0, -10000] N for 1 s",
            "more than a person applies",
        ),
        (
            "at 1 s wrench [0, 0, -1] N, [0, 0, 100] N·m for 1 s",
            "more than the wrist takes",
        ),
        ("at 1 s wrench [0, 0, -1] N for -1 s", "duration -1 s"),
        ("at 1 s wrench [0, 0, -1] N", "expected `for`"),
        (
            "at 1 s wrench [0, 0, -1] N·m for 1 s",
            "expected the unit `N`",
        ),
        ("gains", "names no gain"),
        ("gains K 300", "expected the unit `N/m`"),
        ("gains K 1e6 N/m", "outside 0–5000 N/m"),
        ("gains D -1 N·s/m", "outside 0–500 N·s/m"),
        ("gains stiffness 300 N/m", "unknown gain"),
        ("gains max 0 N", "max force 0 N"),
        ("gains max 10000 N", "max force 10000 N"),
        ("gains max 5 kg", "expected `N` or `N·m`"),
        ("gains K 300 N/m D 30 N·s/m", "expected `,` between gains"),
        ("csv push.csv", "in double quotes"),
        ("csv \"push.csv", "closing `\"`"),
        ("csv \"missing.csv\"", "cannot read the wrench CSV"),
        ("at 0.5 s hold", "runs until 2 s"),
    ];
    for (bad, expected) in cases {
        // Line 1 is good; line 2 is a move running 0–2 s so that overlaps can be tested.
        let text = format!("at 0 s hold\nat 0 s move by [0, 0, 0.1] m over 2 s\n{bad}\n");
        let e = parse_text(&text).expect_err(bad);
        assert_eq!(e.line, 3, "{bad}: {e}");
        let shown = e.to_string();
        assert!(shown.starts_with("t.op:3: "), "{bad}: {shown}");
        assert!(
            shown.contains(expected),
            "{bad}: `{shown}` lacks `{expected}`"
        );
        assert!(!e.help.is_empty(), "{bad}: no help");
    }
}

#[test]
fn bad_csv_rows_are_errors_naming_the_csv_line() {
    let cases: &[(&str, usize, &str)] = &[
        ("t,fx\n", 1, "the header is"),
        ("time,fx,fy,fz,tx,ty,tz\n0,0,0,0,0,0\n", 2, "6 columns"),
        ("time,fx,fy,fz,tx,ty,tz\n0,0,0,zero,0,0,0\n", 2, "column fz"),
        (
            "time,fx,fy,fz,tx,ty,tz\n0,0,0,0,0,0,0\n# c\n0,0,0,1,0,0,0\n",
            4,
            "does not come after",
        ),
        (
            "time,fx,fy,fz,tx,ty,tz\n-1,0,0,0,0,0,0\n",
            2,
            "outside 0–3600 s",
        ),
        (
            "time,fx,fy,fz,tx,ty,tz\n0,0,0,-10000,0,0,0\n",
            2,
            "more than a person",
        ),
        ("time,fx,fy,fz,tx,ty,tz\n", 0, "no rows"),
    ];
    for (csv, line, expected) in cases {
        let mut read = |_: &str| Ok((*csv).to_owned());
        let e = parse("at 0 s hold\ncsv \"w.csv\"\n", "t.op", &mut read).unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("w.csv", *line), "{csv}: {e}");
        assert!(e.to_string().contains(expected), "{csv}: {e}");
    }
}

#[test]
fn under_a_move_the_applied_force_is_the_clamped_spring_damper_and_the_sensor_sees_it() {
    spring_damper_force_seen_by_the_sensor(ModelSource::Bundled);
    if std::env::var_os(taskc_sims::MENAGERIE_VAR).is_some() {
        spring_damper_force_seen_by_the_sensor(ModelSource::Menagerie);
    } else {
        eprintln!(
            "Menagerie skipped: {} is not set",
            taskc_sims::MENAGERIE_VAR
        );
    }
}

fn spring_damper_force_seen_by_the_sensor(source: ModelSource) {
    let mut sim = Simulation::load(&source, Scene::Empty).unwrap();
    hold_posture(&mut sim, &tiago::HOME, 1.0).unwrap();
    let baseline = sensor_force_world(&sim);
    let p0 = sim.ee_pose().pos;
    // Up 5 cm (15 N at the end), then 15 cm left: 45 N, clamped to 25 N. The servos hold the
    // arm, so the gripper moves only millimetres: the force is what the hand's spring makes.
    let (k, d, max) = (300.0, 30.0, 25.0);
    let text = format!(
        "gains K {k} N/m, D {d} N·s/m, max {max} N\n\
         at 0 s hold\n\
         at 0.2 s move by [0, 0, 0.05] m over 1 s\n\
         at 2 s move by [0, 0.15, 0] m over 1 s\n\
         at 4 s release\n"
    );
    sim.set_operator(Some(operator(&text))).unwrap();
    let dt = sim.timestep();
    let min_jerk = |s: f64| {
        let s = s.clamp(0.0, 1.0);
        s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
    };
    let target = |t: f64| {
        let up = 0.05 * min_jerk((t - 0.2) / 1.0);
        let left = 0.15 * min_jerk((t - 2.0) / 1.0);
        [p0[0], p0[1] + left, p0[2] + up]
    };
    let mut clamped_steps = 0;
    let mut max_sensor_error: f64 = 0.0;
    let steps = (4.5 / dt).round() as usize;
    for i in 0..steps {
        // The state the hand feels: the joint velocities before the step, with the kinematics
        // MuJoCo computed in it (mj_step1) for the grasp point and its Jacobian.
        let qd = sim.state().qd.clone();
        sim.step().unwrap();
        let p = sim.ee_pose().pos;
        let jac = sim.site_jacobian(sim.ee_site());
        let v = [0, 1, 2].map(|r| (0..tiago::DOF).map(|j| jac[r][j] * qd[j]).sum::<f64>());
        let w = *sim.operator_wrench().unwrap();
        assert!(
            (w.time - i as f64 * dt).abs() < 1e-9,
            "{} vs step {i}",
            w.time
        );
        let t = w.time;
        if t >= 4.0 {
            assert_eq!(w.hand_force, [0.0; 3], "released at 4 s, t = {t}");
            assert_eq!(w.target, None);
            continue;
        }
        let tgt = target(t);
        let spring = [0, 1, 2].map(|a| k * (tgt[a] - p[a]) - d * v[a]);
        let expected = clamp(spring, max);
        if norm(spring) > max {
            clamped_steps += 1;
        }
        let e = norm(diff(w.hand_force, expected));
        assert!(
            e < 1e-6 * (1.0 + norm(expected)),
            "t = {t}: {:?} vs {expected:?}",
            w.hand_force
        );
        assert!(norm(w.force) <= max + 1e-9);
        // At rest at the end of each hold, the sensor reads the applied force, negated.
        if (1.9..2.0).contains(&t) || (3.9..4.0).contains(&t) {
            let delta = diff(sensor_force_world(&sim), baseline);
            let err = norm([0, 1, 2].map(|a| delta[a] + w.force[a]));
            max_sensor_error = max_sensor_error.max(err / norm(w.force));
        }
    }
    assert!(
        clamped_steps > 100,
        "the clamp was tested: {clamped_steps} steps"
    );
    eprintln!("{source}: sensor vs −applied force: worst relative error {max_sensor_error:.2e}");
    assert!(max_sensor_error < 0.03, "{max_sensor_error}");
    // The gripper moved toward the target, a little (the servos hold).
    let p1 = sim.ee_pose().pos;
    assert!(
        p1[2] - p0[2] > 0.0 && (p1[2] - p0[2]).abs() < 0.01,
        "{p0:?} → {p1:?}"
    );
}

#[test]
fn release_and_removal_zero_the_force() {
    let mut sim = settled(Scene::Empty);
    let baseline = sensor_force_world(&sim);
    sim.set_operator(Some(operator(
        "at 0 s hold\nat 0 s move by [0, 0, 0.05] m over 0.5 s\nat 1 s release\n",
    )))
    .unwrap();
    for _ in 0..400 {
        sim.step().unwrap();
    }
    assert!(norm(sim.operator_wrench().unwrap().force) > 10.0);
    assert!(norm([0, 1, 2].map(|a| sim.hand_xfrc()[a])) > 10.0);
    for _ in 0..600 {
        sim.step().unwrap();
    }
    let w = sim.operator_wrench().unwrap();
    assert_eq!((w.force, w.torque), ([0.0; 3], [0.0; 3]));
    assert_eq!(sim.hand_xfrc(), [0.0; 6]);
    let delta = norm(diff(sensor_force_world(&sim), baseline));
    assert!(
        delta < 0.05,
        "after release the sensor is back at the gripper's weight: {delta}"
    );
    // Removing an operator mid-push clears xfrc_applied.
    sim.set_operator(Some(operator("at 0 s wrench [0, 0, 10] N for 10 s\n")))
        .unwrap();
    sim.step().unwrap();
    assert_eq!(sim.hand_xfrc()[2], 10.0);
    sim.set_operator(None).unwrap();
    assert_eq!(sim.hand_xfrc(), [0.0; 6]);
    assert!(sim.operator_wrench().is_none());
    sim.step().unwrap();
    assert_eq!(sim.hand_xfrc(), [0.0; 6]);
}

#[test]
fn csv_and_wrench_segments_are_applied_as_given_at_the_grasp_point() {
    let mut sim = settled(Scene::Empty);
    let csv =
        "time,fx,fy,fz,tx,ty,tz\n0.0,0,0,0,0,0,0\n0.1,1,-2,3,0.1,-0.2,0.3\n0.2,0,0,-6,0,0,0\n";
    let mut read = |_: &str| Ok(csv.to_owned());
    let script = parse(
        "at 0.1 s csv \"w.csv\"\nat 0.4 s wrench [0, 2, 0] N, [0, 0, 0.5] N·m for 0.1 s\n",
        "t.op",
        &mut read,
    )
    .unwrap();
    sim.set_operator(Some(Operator::new(script))).unwrap();
    for _ in 0..300 {
        sim.step().unwrap();
        let w = *sim.operator_wrench().unwrap();
        let t = w.time;
        if (t - 0.4).abs() < 1e-6 || (t - 0.5).abs() < 1e-6 {
            continue; // the segment's edges, where rounding picks a side
        }
        let local = t - 0.1;
        let (f, tau): ([f64; 3], [f64; 3]) = if (0.0..=0.1).contains(&local) {
            let s = local / 0.1;
            ([s, -2.0 * s, 3.0 * s], [0.1 * s, -0.2 * s, 0.3 * s])
        } else if (0.1..=0.2).contains(&local) {
            let s = (local - 0.1) / 0.1;
            (
                [1.0 - s, -2.0 + 2.0 * s, 3.0 - 9.0 * s],
                [0.1 - 0.1 * s, -0.2 + 0.2 * s, 0.3 - 0.3 * s],
            )
        } else if (0.4..0.5).contains(&t) {
            ([0.0, 2.0, 0.0], [0.0, 0.0, 0.5])
        } else {
            ([0.0; 3], [0.0; 3])
        };
        assert!(
            norm(diff(w.force, f)) < 1e-9,
            "t = {t}: {:?} vs {f:?}",
            w.force
        );
        assert!(
            norm(diff(w.torque, tau)) < 1e-9,
            "t = {t}: {:?} vs {tau:?}",
            w.torque
        );
        assert_eq!(w.hand_force, [0.0; 3]);
        // xfrc_applied holds the same wrench moved to the body's centre of mass.
        let x = sim.hand_xfrc();
        assert_eq!([x[0], x[1], x[2]], w.force);
        let moment = [x[3] - w.torque[0], x[4] - w.torque[1], x[5] - w.torque[2]];
        // moment = (p_ee − p_com) × F is perpendicular to F and to the lever.
        let dot: f64 = (0..3).map(|a| moment[a] * w.force[a]).sum();
        assert!(dot.abs() < 1e-9, "t = {t}");
    }
}

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/operators")
        .join(name)
}

#[test]
fn a_script_naming_an_object_its_scene_lacks_is_refused_at_attach() {
    let mut sim = Simulation::load(&ModelSource::Bundled, Scene::Grasp).unwrap();
    let op = Operator::load(&example("rectangle.op")).unwrap();
    let e = sim.set_operator(Some(op)).unwrap_err();
    let shown = e.to_string();
    assert!(shown.contains("rectangle.op:7: "), "{shown}");
    assert!(
        shown.contains("cube_B") && shown.contains("cube_A"),
        "{shown}"
    );
    assert!(sim.operator().is_none());
}

#[test]
fn ready_made_operators_run_in_their_scenes_and_end_released_at_rest() {
    for (file, scene) in [
        ("grasp_a.op", Scene::Grasp),
        ("stack_trace.op", Scene::Stack),
        ("rectangle.op", Scene::Rectangle),
    ] {
        let op = Operator::load(&example(file)).unwrap();
        let end = op.script().duration();
        let mut sim = settled(scene);
        sim.set_operator(Some(op)).unwrap();
        let steps = ((end + 1.5) / sim.timestep()).round() as usize;
        let mut peak: f64 = 0.0;
        for _ in 0..steps {
            sim.step().unwrap();
            peak = peak.max(norm(sim.operator_wrench().unwrap().force));
        }
        let w = sim.operator_wrench().unwrap();
        assert_eq!(w.force, [0.0; 3], "{file}: released at the end");
        assert!(!sim.operator().unwrap().holding(), "{file}");
        assert!(peak > 30.0 && peak <= 40.0 + 1e-9, "{file}: peak {peak} N");
        let speed = sim.state().qd.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(speed < 0.01, "{file}: at rest at the end, |q̇| ≤ {speed}");
        eprintln!("{file}: {end} s, peak hand force {peak:.1} N");
    }
}

#[test]
fn a_wrench_acts_at_the_grasp_point_as_the_wrist_torque_sensor_shows() {
    let mut sim = settled(Scene::Empty);
    let world = |sim: &Simulation, v: [f64; 3]| {
        let r = sim.ft_pose().rot;
        [0, 1, 2].map(|i| r[3 * i] * v[0] + r[3 * i + 1] * v[1] + r[3 * i + 2] * v[2])
    };
    let torque0 = world(&sim, sim.state().wrench.unwrap().torque);
    let (force, torque) = ([0.0, 15.0, 5.0], [0.0, 0.0, 0.3]);
    sim.set_operator(Some(operator(&format!(
        "at 0 s wrench {force:?} N, {torque:?} N·m for 5 s\n"
    ))))
    .unwrap();
    for _ in 0..1000 {
        sim.step().unwrap();
    }
    // At rest: the sensor carries the pushed wrench moved to its own origin, negated.
    let lever = diff(sim.ee_pose().pos, sim.ft_pose().pos);
    let moment = taskc_sims::operator::cross(lever, force);
    let expected = [0, 1, 2].map(|a| -(moment[a] + torque[a]));
    let delta = diff(world(&sim, sim.state().wrench.unwrap().torque), torque0);
    let err = norm(diff(delta, expected));
    eprintln!(
        "torque at the sensor: Δτ = {delta:?} N·m, −(r × F + τ) = {expected:?} N·m, |error| {err:.2e}"
    );
    assert!(err < 0.02 * norm(expected), "{delta:?} vs {expected:?}");
}

#[test]
fn under_a_turn_the_applied_torque_is_the_clamped_rotational_spring_damper() {
    use taskc_sims::operator::{rotation_exp, rotation_vector};
    let mut sim = settled(Scene::Empty);
    let (kr, dr, max) = (4.0, 0.2, 1.5);
    let turn = [0.0, 0.0, 0.5];
    sim.set_operator(Some(operator(&format!(
        "gains Kr {kr} N·m/rad, Dr {dr} N·m·s/rad, max {max} N·m\n\
         at 0 s hold\n\
         at 0.2 s turn by {turn:?} rad over 1 s\n\
         at 2 s release\n"
    ))))
    .unwrap();
    let mat_mul = |a: &[f64; 9], b: &[f64; 9], bt: bool| {
        let mut out = [0.0; 9];
        for r in 0..3 {
            for c in 0..3 {
                out[3 * r + c] = (0..3)
                    .map(|k| a[3 * r + k] * if bt { b[3 * c + k] } else { b[3 * k + c] })
                    .sum();
            }
        }
        out
    };
    let mut r0 = None;
    let mut clamped = 0;
    let mut peak: f64 = 0.0;
    for _ in 0..1000 {
        let qd = sim.state().qd.clone();
        sim.step().unwrap();
        let w = *sim.operator_wrench().unwrap();
        let rot = sim.ee_pose().rot;
        let r0 = *r0.get_or_insert(rot); // the hold at 0 s takes the gripper's orientation
        let t = w.time;
        if t >= 2.0 {
            assert_eq!(w.hand_torque, [0.0; 3]);
            continue;
        }
        let jac = sim.site_jacobian(sim.ee_site());
        let omega = [3, 4, 5].map(|r| (0..tiago::DOF).map(|j| jac[r][j] * qd[j]).sum::<f64>());
        let s = ((t - 0.2) / 1.0).clamp(0.0, 1.0);
        let s = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
        let target = mat_mul(&rotation_exp(turn.map(|x| x * s)), &r0, false);
        let err = rotation_vector(&mat_mul(&target, &rot, true));
        let spring = [0, 1, 2].map(|a| kr * err[a] - dr * omega[a]);
        if norm(spring) > max {
            clamped += 1;
        }
        let expected = clamp(spring, max);
        assert!(
            norm(diff(w.hand_torque, expected)) < 1e-6 * (1.0 + norm(expected)),
            "t = {t}: {:?} vs {expected:?}",
            w.hand_torque
        );
        peak = peak.max(norm(w.hand_torque));
    }
    assert!(clamped > 50, "the clamp was tested: {clamped} steps");
    assert!((peak - max).abs() < 1e-9, "{peak}");
}
