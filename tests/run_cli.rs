//! `taskc run` as a user runs it: outputs (summary, log, plots), run-time errors, and the
//! reproducibility of the demonstrations in `examples/demos/`.

#![allow(clippy::expect_used, clippy::unwrap_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn taskc(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_taskc"))
        .args(args)
        .current_dir(root())
        .env_remove("TASKC_MENAGERIE")
        .output()
        .expect("taskc runs")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("taskc-run-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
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
    // Table 3.1 is kinesthetic teaching (admittance from the F/T sensor): not `taskc run`'s job.
    let out = taskc(&["run", "examples/table_3_1.task", "--duration", "1s"]);
    assert_eq!(out.status.code(), Some(1));
    let e = stderr(&out);
    assert!(e.contains("error[task::run::unsupported]"), "{e}");
    assert!(e.contains("table_3_1.task:6:1"), "{e}");
    // Without a duration.
    let out = taskc(&["run", "examples/table_3_1.task"]);
    assert!(
        stderr(&out).contains("no `run { duration"),
        "{}",
        stderr(&out)
    );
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
    let committed = read(&root().join("examples/demos/grasp.dmp.json"));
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
