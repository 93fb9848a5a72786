//! `taskc run` as a user runs it: outputs (summary, log, plots), run-time errors, and the
//! reproducibility of the demonstrations in `examples/demos/`.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};

mod common;
use common::{root, stderr, taskc};

fn temp(name: &str) -> PathBuf {
    common::temp("run-cli", name)
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

const HOLD: &str = "use std::tiago\nuse std::tasks\ntask hold: hold_pose\ntask rest: posture_damping\npriority hold > rest\nrun { duration 1 s }\n";

#[test]
fn a_run_prints_its_summary_and_writes_log_and_plots() {
    let dir = temp("outputs");
    let spec = write(&dir, "hold.task", HOLD);
    let log = dir.join("hold.csv").display().to_string();
    let plots = dir.join("plots").display().to_string();
    let out = taskc(&["run", &spec, "--log", &log, "--plot", &plots]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.starts_with("taskc run: "), "{text}");
    assert!(text.contains("500 ticks, 1.000 s simulated"), "{text}");
    assert!(
        text.contains("[1] hold") && text.contains("[2] rest"),
        "{text}"
    );
    let csv = std::fs::read_to_string(&log).unwrap();
    assert_eq!(csv.lines().count(), 501);
    for f in [
        "task_hold.png",
        "task_rest.svg",
        "joints.png",
        "joint_velocities.png",
    ] {
        let p = Path::new(&plots).join(f);
        assert!(
            std::fs::metadata(&p).unwrap().len() > 1000,
            "{}",
            p.display()
        );
    }
    // JSON, and --duration overrides the spec.
    let out = taskc(&[
        "run",
        &spec,
        "--summary",
        "json",
        "--duration",
        "200ms",
        "--model",
        "kinematic",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(s["ticks"], 100);
    assert_eq!(s["model"], "kinematic");
    // The kinematic robot follows the command exactly.
    assert_eq!(
        s["tasks"][0]["tracking"][0]["rms_physical"]
            .as_f64()
            .unwrap(),
        0.0
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_spec_with_errors_is_reported_and_not_run() {
    let dir = temp("errors");
    let spec = write(
        &dir,
        "bad.task",
        "use std::tiago\ndmp grasp from \"nowhere.dmp.json\"\ntask reach: cartesian.position { source dmp(grasp) gains K 10 }\nrun { duration 1 s }\n",
    );
    let out = taskc(&["run", &spec]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.contains("error[task::ir::dmp_file]"), "{e}");
    assert!(out.stdout.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn what_cannot_run_is_an_error_at_the_task() {
    // A constant on task-frame axes cannot run yet.
    let dir = temp("frame-axes");
    let spec = write(
        &dir,
        "frame.task",
        "use std::tiago\nuse std::tasks\ntask c: cartesian.position { axes frame.z  source 0.1 m  gains K 10 }\ntask rest: posture_damping\npriority c > rest\n",
    );
    let out = taskc(&["run", &spec, "--duration", "1s"]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.contains("error[task::run::unsupported]"), "{e}");
    assert!(e.contains("frame.task:3:1"), "{e}");
    // Without a duration, it is the first thing reported: the run checks come first.
    let out = taskc(&["run", &spec]);
    assert!(
        stderr(&out).contains("error[task::run::unsupported]"),
        "{}",
        stderr(&out)
    );
    std::fs::remove_dir_all(&dir).unwrap();
    // A spec that runs but has no duration.
    let dir = temp("no-duration");
    let spec = write(
        &dir,
        "hold.task",
        &HOLD.replace("run { duration 1 s }\n", ""),
    );
    let out = taskc(&["run", &spec]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        stderr(&out).contains("no `run { duration"),
        "{}",
        stderr(&out)
    );
    std::fs::remove_dir_all(&dir).unwrap();
    // A scene object that the scene does not have.
    let dir = temp("object");
    let spec = write(
        &dir,
        "obj.task",
        "use std::tiago\nuse std::tasks\ntask reach: cartesian.position { source object(cube_D, offset: [0, 0, 0.3] m) gains D 80, K 300 }\ntask rest: posture_damping\npriority reach > rest\nrun { duration 1 s }\n",
    );
    let out = taskc(&["run", &spec, "--scene", "grasp"]);
    let e = stderr(&out);
    assert!(
        e.contains("error[task::run::object]") && e.contains("cube_A"),
        "{e}"
    );
    // ... and with the scene that has it, it runs.
    let out = taskc(&["run", &spec, "--scene", "rectangle", "--summary", "json"]);
    assert!(out.status.success(), "{}", stderr(&out));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_value_that_is_not_a_number_stops_the_run_and_keeps_the_log() {
    let dir = temp("nan");
    // sqrt(1 - t) is not a number after 1 s.
    let spec = write(
        &dir,
        "nan.task",
        "use std::tiago\nuse std::tasks\ntask wave: joint.position { axes joints[arm_1_joint] source fn(t) 0.2 + sqrt(1 - t) rad gains D 10, K 10 }\ntask rest: posture_damping\npriority wave > rest\nrun { duration 2 s }\n",
    );
    let log = dir.join("nan.csv").display().to_string();
    let out = taskc(&["run", &spec, "--log", &log]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.contains("stopped early at 1.00"), "{e}");
    assert!(e.contains("task `wave`"), "{e}");
    let rows = std::fs::read_to_string(&log).unwrap().lines().count() - 1;
    assert!((500..=502).contains(&rows), "{rows} rows");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_dmp_goes_to_a_scene_object() {
    // examples/grasp_object.task: the grasp DMP's goal is cube A plus 25 cm. In the `rectangle`
    // scene cube A is at (0.65, 0.15, 0.625) m, 15 cm from where the grasp was demonstrated.
    let dir = temp("goal");
    let log = dir.join("goal.csv").display().to_string();
    let out = taskc(&[
        "run",
        "examples/grasp_object.task",
        "--scene",
        "rectangle",
        "--log",
        &log,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let mut reader = csv::Reader::from_path(&log).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let last = reader.records().last().unwrap().unwrap();
    let at = |name: &str| -> f64 {
        let c = header.iter().position(|h| h == name).unwrap();
        last[c].parse().unwrap()
    };
    let end = [at("ee.virtual.x"), at("ee.virtual.y"), at("ee.virtual.z")];
    let goal = [0.65, 0.15, 0.625 + 0.25];
    for k in 0..3 {
        assert!(
            (end[k] - goal[k]).abs() < 1e-3,
            "end {end:?}, goal {goal:?}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn table_3_5_wipes_the_table() {
    // The run starts with the gripper pointing down, fingers on the table (`run { start … }`);
    // the indirect force keeps them pressed while the pose task draws the circle.
    let out = taskc(&[
        "run",
        "examples/table_3_5.task",
        "--scene",
        "table",
        "--duration",
        "6s",
        "--summary",
        "json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let pairs = s["contacts"].as_array().unwrap();
    assert!(
        !pairs.is_empty()
            && pairs
                .iter()
                .all(|p| p[1] == "table" && p[0].as_str().unwrap().contains("finger")),
        "{pairs:?}"
    );
    assert!(s["contact_ticks"].as_u64().unwrap() > 2500, "{s}");
    let group = |task: usize, unit: &str| -> f64 {
        s["tasks"][task]["tracking"]
            .as_array()
            .unwrap()
            .iter()
            .find(|g| g["unit"] == unit)
            .unwrap()["rms_virtual"]
            .as_f64()
            .unwrap()
    };
    assert!(
        group(0, "N") < 0.3,
        "indirect force RMS {} N",
        group(0, "N")
    );
    // The measured force (the physical value of the indirect force task) is live, and far from
    // the reference: the indirect force ignores the actual force (thesis Fig. 3.24).
    let measured = s["tasks"][0]["tracking"][0]["rms_physical"]
        .as_f64()
        .unwrap();
    assert!(
        measured.is_finite() && measured > 0.5,
        "measured force RMS error {measured} N"
    );
    assert!(
        group(1, "m/s") < 0.015,
        "circle velocity RMS {} m/s",
        group(1, "m/s")
    );
    assert!(
        group(1, "rad") < 0.01,
        "orientation RMS {} rad",
        group(1, "rad")
    );
}

#[test]
fn contacts_with_the_scene_are_reported() {
    // From home (not above the table) the indirect force pushes the end-effector down to the
    // floor, and the summary says so.
    let dir = temp("contacts");
    let text = std::fs::read_to_string(root().join("examples/table_3_5.task")).unwrap();
    let at_home: String = text
        .lines()
        .filter(|l| !l.trim_start().starts_with("start"))
        .map(|l| format!("{l}\n"))
        .collect();
    let spec = write(&dir, "press_at_home.task", &at_home);
    let out = taskc(&[
        "run",
        &spec,
        "--scene",
        "empty",
        "--duration",
        "6s",
        "--summary",
        "json",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(s["contact_ticks"].as_u64().unwrap() > 100, "{s}");
    let pairs = s["contacts"].as_array().unwrap();
    assert!(
        pairs
            .iter()
            .any(|p| p[1] == "floor" && p[0].as_str().unwrap().contains("finger")),
        "{pairs:?}"
    );
    assert!(s["first_contact_s"].as_f64().unwrap() > 1.0);
    // Each pair with its timing: the earliest first contact is the run's, and no pair touches
    // for more ticks than the run has contact ticks.
    let timed = s["contact_pairs"].as_array().unwrap();
    assert_eq!(timed.len(), pairs.len());
    let first = timed
        .iter()
        .map(|p| p["first_s"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert_eq!(first, s["first_contact_s"].as_f64().unwrap());
    for p in timed {
        let ticks = p["ticks"].as_u64().unwrap();
        assert!(
            ticks >= 1 && ticks <= s["contact_ticks"].as_u64().unwrap(),
            "{p}"
        );
        assert!(p["last_s"].as_f64().unwrap() >= p["first_s"].as_f64().unwrap());
    }
    // The largest physical error is at least the final one.
    for t in s["tasks"].as_array().unwrap() {
        for g in t["tracking"].as_array().unwrap() {
            assert!(g["max_physical"].as_f64().unwrap() >= g["final_physical"].as_f64().unwrap());
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The committed grasp DMP is what its demonstration produces today: `taskc run` of the scripted
/// demonstration, then `taskc dmp fit` of the log's physical end-effector pose.
#[test]
fn the_grasp_demonstration_reproduces_its_dmp() {
    let dir = temp("demo");
    let log = dir.join("grasp_demo.csv").display().to_string();
    let out = taskc(&["run", "examples/demos/grasp_demo.task", "--log", &log]);
    assert!(out.status.success(), "{}", stderr(&out));
    let dmp = dir.join("grasp.dmp.json").display().to_string();
    let out = taskc(&[
        "dmp",
        "fit",
        &log,
        "--columns",
        "ee.physical.x,ee.physical.y,ee.physical.z",
        "--orientation",
        "ee.physical.qw,ee.physical.qx,ee.physical.qy,ee.physical.qz",
        "-o",
        &dmp,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let read = |p: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let fresh = read(Path::new(&dmp));
    let committed = read(&root().join("examples/demos/grasp_scripted.dmp.json"));
    let numbers = |v: &serde_json::Value| -> Vec<f64> {
        let mut out = Vec::new();
        for part in ["position", "orientation"] {
            for key in ["weights", "start", "goal"] {
                collect(&v[part][key], &mut out);
            }
        }
        out
    };
    let (a, b) = (numbers(&fresh), numbers(&committed));
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 100);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs() / (1.0 + y.abs()))
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-6,
        "the committed grasp DMP differs from a fresh fit by {worst}; regenerate it (examples/README.md)"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

fn collect(v: &serde_json::Value, out: &mut Vec<f64>) {
    match v {
        serde_json::Value::Number(n) => out.push(n.as_f64().unwrap()),
        serde_json::Value::Array(a) => a.iter().for_each(|x| collect(x, out)),
        _ => {}
    }
}

/// A spec of a reach to `target` over the joint damping, with `run { … }` settings.
fn reach_spec(target: &str, run: &str) -> String {
    format!(
        "use std::tiago\nuse std::tasks\ntask reach: cartesian.position {{ axes world.xyz source {target} m gains D 80, K 300 }}\ntask rest: posture_damping\npriority reach > rest\nrun {{ {run} }}\n"
    )
}

fn run_both(spec: &str) -> (String, serde_json::Value) {
    let text = taskc(&["run", spec, "--model", "kinematic"]);
    assert!(text.status.success(), "{}", stderr(&text));
    let json = taskc(&["run", spec, "--model", "kinematic", "--summary", "json"]);
    assert!(json.status.success(), "{}", stderr(&json));
    (
        String::from_utf8(text.stdout).unwrap(),
        serde_json::from_slice(&json.stdout).unwrap(),
    )
}

#[test]
fn an_unreachable_target_is_named_out_of_reach_with_its_numbers() {
    let dir = temp("reach");
    // 2 m in front of the shoulder (arm_1_joint, at x 0.09 m, y 0.01 m; the lift brings it to
    // z 0.8 m).
    let spec = write(
        &dir,
        "far.task",
        &reach_spec("[2.1, 0.0, 0.8]", "duration 1 s"),
    );
    let (text, s) = run_both(&spec);
    let causes = s["tasks"][0]["causes"].as_array().unwrap();
    let reach = causes
        .iter()
        .find(|c| c["cause"] == "out_of_reach")
        .unwrap_or_else(|| panic!("{causes:?}"));
    let distance = reach["distance_m"].as_f64().unwrap();
    let span = reach["span_m"].as_f64().unwrap();
    assert!((distance - 2.0).abs() < 0.02, "{reach}");
    assert!((0.8..1.2).contains(&span), "{reach}");
    assert_eq!(reach["shoulder_joint"], "arm_1_joint");
    assert_eq!(reach["target"][0], 2.1);
    assert!(s["tasks"][0]["tracking"][0]["large"].as_bool().unwrap());
    // The causes are listed in the order checked: joint limits first, reach last.
    assert_eq!(causes.last().unwrap()["cause"], "out_of_reach");
    let line = format!(
        "target out of reach: {distance:.2} m from the shoulder (arm_1_joint), arm span {span:.2} m"
    );
    assert!(text.contains(&line), "{text}");
    assert!(text.contains("error stays large"), "{text}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_settled_reach_says_nothing_of_chattering_or_causes() {
    let dir = temp("settled");
    let spec = write(
        &dir,
        "near.task",
        // 3 s: the lift (0.07 m/s) is still rising at 1 s.
        &reach_spec("[0.6, 0.1, 0.8]", "duration 3 s objective projected"),
    );
    let (text, s) = run_both(&spec);
    assert!(!text.contains("chattering"), "{text}");
    assert!(
        !text.contains("stays large") && !text.contains("cause"),
        "{text}"
    );
    assert!(text.contains("objective projected"), "{text}");
    assert_eq!(s["objective"], "projected");
    for t in s["tasks"].as_array().unwrap() {
        assert_eq!(t["causes"].as_array().unwrap().len(), 0, "{t}");
    }
    let joints = s["chatter"]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 8);
    assert!(
        joints.iter().all(|j| j["chattering"] == false),
        "{joints:?}"
    );
    // The limits of both robots: nothing outside its range, nothing over its speed.
    for robot in ["virtual", "physical"] {
        let l = &s["joint_limits"][robot];
        assert_eq!(l["position_excess"]["value"], 0.0, "{l}");
        assert!(l["position_excess"]["joint"].is_null(), "{l}");
        assert_eq!(l["velocity_excess"]["value"], 0.0, "{l}");
        assert!(l["acceleration_excess"]["value"].as_f64().is_some(), "{l}");
    }
    assert_eq!(s["max_limit_violation_virtual"], 0.0);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn gains_that_chatter_are_called_out_with_the_joints() {
    // A joint velocity task with D·Δt = 1.8 (D 900 at 500 Hz): when its reference velocity
    // stops (0.4 rad/s until 0.5 s, then 0), the commanded velocity flips sign every tick,
    // shrinking by 0.8 a tick.
    let dir = temp("chatter");
    let spec = write(
        &dir,
        "chatter.task",
        "use std::tiago\nuse std::tasks\ntask spin: joint.position { axes joints[arm_1_joint] source fn(t) 0.2 * (t + 0.5 - abs(t - 0.5)) rad gains D 900 }\ntask rest: posture_damping\npriority spin > rest\nrun { duration 1 s }\n",
    );
    let check = taskc(&["check", &spec]);
    assert!(check.status.success(), "{}", stderr(&check));
    let (text, s) = run_both(&spec);
    let line = text
        .lines()
        .find(|l| l.contains("chattering"))
        .unwrap_or_else(|| panic!("{text}"));
    assert!(line.contains("arm_1_joint"), "{line}");
    assert!(!line.contains("arm_2_joint"), "{line}");
    let joints = s["chatter"]["joints"].as_array().unwrap();
    let arm_1 = &joints[1];
    assert_eq!(arm_1["joint"], "arm_1_joint");
    assert_eq!(arm_1["chattering"], true);
    assert!(arm_1["flips"].as_u64().unwrap() > 10, "{arm_1}");
    assert_eq!(joints.iter().filter(|j| j["chattering"] == true).count(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_task_pushed_against_a_joint_limit_names_the_joint() {
    // arm_4_joint's upper limit is 2.356 rad; the task asks for 3 rad.
    let dir = temp("limit");
    let spec = write(
        &dir,
        "limit.task",
        "use std::tiago\nuse std::tasks\ntask bend: joint.position { axes joints[arm_4_joint] source 3 rad gains D 80, K 300 }\ntask rest: posture_damping\npriority bend > rest\nrun { duration 1 s }\n",
    );
    let (text, s) = run_both(&spec);
    let causes = s["tasks"][0]["causes"].as_array().unwrap();
    assert_eq!(causes[0]["cause"], "joint_limit", "{causes:?}");
    let joints = causes[0]["joints"].as_array().unwrap();
    assert_eq!(joints.len(), 1, "only the task's own joint: {joints:?}");
    assert_eq!(joints[0]["joint"], "arm_4_joint");
    assert_eq!(joints[0]["at"], "upper");
    assert!(joints[0]["share"].as_f64().unwrap() > 0.99);
    assert!(
        text.contains("at the upper limit: arm_4_joint 2.3562 rad 100 %"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_task_under_another_names_the_task_that_takes_its_directions() {
    // `reach` wants the end-effector elsewhere, but `hold`, above it, holds it where it is.
    let dir = temp("priority");
    let spec = write(
        &dir,
        "below.task",
        "use std::tiago\nuse std::tasks\ntask hold: hold_position\ntask reach: cartesian.position { axes world.xyz source [0.6, 0.1, 0.8] m gains D 80, K 300 }\ntask rest: posture_damping\npriority hold > reach > rest\nrun { duration 1 s }\n",
    );
    let (text, s) = run_both(&spec);
    assert!(s["tasks"][0]["causes"].as_array().unwrap().is_empty());
    let causes = s["tasks"][1]["causes"].as_array().unwrap();
    let c = causes
        .iter()
        .find(|c| c["cause"] == "higher_priority")
        .unwrap_or_else(|| panic!("{causes:?}"));
    assert_eq!(c["kept"], 0);
    assert_eq!(c["dimension"], 3);
    assert_eq!(c["tasks"], serde_json::json!(["hold"]));
    assert!(
        text.contains("0 of 3 kept in 100 % of the late ticks; above it: hold"),
        "{text}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_help_lists_every_scene_and_does_not_call_the_text_summary_one_line() {
    let out = taskc(&["run", "--help"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let help = String::from_utf8(out.stdout).unwrap();
    let scenes = help
        .split("--scene")
        .nth(1)
        .and_then(|s| s.split("--duration").next())
        .unwrap_or_default();
    for scene in ["grasp", "stack", "rectangle", "table", "empty"] {
        assert!(scenes.contains(scene), "--scene omits {scene}: {scenes}");
    }
    assert!(!help.to_lowercase().contains("one line"), "{help}");
}

#[test]
fn a_duration_that_runs_no_tick_is_a_usage_error() {
    let dir = temp("duration");
    let spec = write(&dir, "hold.task", HOLD);
    for bad in ["0s", "0", "-1s", "NaN"] {
        let out = taskc(&[
            "run",
            &spec,
            "--model",
            "kinematic",
            &format!("--duration={bad}"),
        ]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "--duration {bad}: {err}");
        assert!(err.contains("--duration"), "{err}");
    }
    let out = taskc(&["run", &spec, "--model", "kinematic", "--duration", "0s"]);
    assert!(stderr(&out).contains("positive"), "{}", stderr(&out));
}

#[test]
fn a_plot_folder_that_cannot_be_made_fails_before_the_run() {
    let dir = temp("plot-dir");
    let spec = write(&dir, "hold.task", HOLD);
    let file = write(&dir, "a_file", "not a folder");
    let bad = format!("{file}/plots");
    let log = dir.join("hold.csv");
    let _ = std::fs::remove_file(&log);
    let out = taskc(&[
        "run",
        &spec,
        "--model",
        "kinematic",
        "--plot",
        &bad,
        "--log",
        &log.display().to_string(),
    ]);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains(&bad), "the message names the path: {err}");
    assert!(out.stdout.is_empty(), "no summary: the run did not start");
    assert!(
        !log.exists(),
        "the run did not start, so no log was written"
    );
}

/// A CSV log: its header and its rows of numbers.
fn read_log(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn col(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"))
}

#[test]
fn every_column_of_a_log_row_describes_the_same_instant() {
    use taskc_runtime::RobotModel;
    use taskc_runtime::kinematics::Kinematics;
    use taskc_stdlib::tiago;

    let dir = temp("same-instant");
    let spec = write(
        &dir,
        "reach.task",
        &reach_spec("[0.6, 0.2, 0.9]", "duration 200 ms"),
    );
    let log = dir.join("reach.csv");
    let out = taskc(&[
        "run",
        &spec,
        "--model",
        "kinematic",
        "--log",
        &log.display().to_string(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, rows) = read_log(&log);
    assert_eq!(rows.len(), 100);
    let model = RobotModel::from_urdf_str(tiago::URDF).unwrap();
    let ee = Kinematics::from_chain(&model.chain(tiago::BASE_LINK, tiago::EE_LINK).unwrap());
    let joints = |r: &[f64], which: &str| -> Vec<f64> {
        tiago::JOINTS
            .iter()
            .map(|j| r[col(&h, &format!("{j}.{which}"))])
            .collect()
    };
    let mut moved = 0.0_f64;
    for (k, r) in rows.iter().enumerate() {
        let (qv, qp) = (joints(r, "q_virtual"), joints(r, "q_physical"));
        for robot in ["virtual", "physical"] {
            let q = if robot == "virtual" { &qv } else { &qp };
            let p = ee.pose(q).unwrap().translation.vector;
            for (c, fk) in ["x", "y", "z"].iter().zip([p.x, p.y, p.z]) {
                let logged = r[col(&h, &format!("ee.{robot}.{c}"))];
                assert!(
                    (logged - fk).abs() < 1e-9,
                    "row {k}: ee.{robot}.{c} {logged} but FK of its q_{robot} {fk}"
                );
                let task = r[col(&h, &format!("reach.{c}.{robot}"))];
                assert!((task - fk).abs() < 1e-9, "row {k}: reach.{c}.{robot}");
            }
        }
        // The kinematic robot is where it was commanded: at the same instant, both agree.
        for (v, p) in qv.iter().zip(&qp) {
            assert!(
                (v - p).abs() < 1e-12,
                "row {k}: q_virtual {v} q_physical {p}"
            );
        }
        if k > 0 {
            let prev = joints(&rows[k - 1], "q_virtual");
            moved = moved.max(qv.iter().zip(&prev).map(|(a, b)| (a - b).abs()).sum());
        }
    }
    assert!(
        moved > 1e-5,
        "the reach moves, so a lag would show: {moved}"
    );
}

#[test]
fn a_force_tasks_physical_rate_is_its_measured_value_differenced() {
    let dir = temp("force-rate");
    let log = dir.join("wipe.csv");
    let out = taskc(&[
        "run",
        "examples/table_3_5.task",
        "--scene",
        "table",
        "--duration",
        "1s",
        "--log",
        &log.display().to_string(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let (h, rows) = read_log(&log);
    let (value, rate) = (
        col(&h, "press.z.physical"),
        col(&h, "press.z.physical_rate"),
    );
    let dt = rows[1][0] - rows[0][0];
    assert_eq!(rows[0][rate], 0.0, "no previous tick to difference");
    let mut largest = 0.0_f64;
    for w in rows.windows(2) {
        let expected = (w[1][value] - w[0][value]) / dt;
        assert!(
            (w[1][rate] - expected).abs() <= 1e-6 * expected.abs().max(1.0),
            "at {} s: rate {} but the value changed at {expected}/s",
            w[1][0],
            w[1][rate]
        );
        largest = largest.max(w[1][rate].abs());
    }
    assert!(
        largest > 0.0,
        "the measured force changes, so its rate is not a flat 0"
    );
}

#[test]
fn the_readmes_main_command_is_a_run_and_its_pasted_summary_matches_a_real_one() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = readme
        .split("## Two commands")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("README has a Two commands section");
    let blocks: Vec<&str> = section.split("```").skip(1).step_by(2).collect();
    let command = blocks[0].trim();
    let args: Vec<&str> = command
        .strip_prefix("cargo run --release -- ")
        .unwrap_or_else(|| panic!("not a cargo run: {command}"))
        .split_whitespace()
        .collect();
    assert_eq!(args[0], "run", "the main command runs a spec: {command}");
    let out = taskc(&args);
    assert!(out.status.success(), "{}", stderr(&out));
    let real = String::from_utf8(out.stdout).unwrap();
    // Timings differ from run to run; the lines' labels (which tasks, axes and limits) do not.
    let labels = |text: &str| -> Vec<String> {
        text.lines()
            .map(|l| {
                l.split_whitespace()
                    .take_while(|w| !w.chars().next().is_some_and(|c| c.is_ascii_digit()))
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .collect()
    };
    let pasted = blocks[1].trim();
    assert!(pasted.starts_with("taskc run: "), "{pasted}");
    assert_eq!(labels(pasted), labels(real.trim()), "{real}");
}
