//! Every example in `examples/` is valid `.task` syntax (no diagnostic at all) and checks against
//! TIAGo without an error. (Golden IR text comes with `taskc compile --emit ir`.)

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

#[test]
fn every_example_parses_cleanly() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "task") {
            continue;
        }
        let source = std::fs::read_to_string(&path).unwrap();
        let (ast, diagnostics) = taskc_lang::parse(0, &source);
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        assert!(
            diagnostics.is_empty(),
            "{}",
            taskc_lang::render(&diagnostics, &name, &source)
        );
        assert!(
            ast.is_some_and(|f| !f.items.is_empty()),
            "{name}: empty AST"
        );
        // Checked against TIAGo: no error (warnings allowed, and shown on failure).
        let (program, diagnostics) = taskc_lang::compile(0, &source);
        let errors: Vec<_> = diagnostics
            .iter()
            .filter(|d| d.severity == taskc_lang::Severity::Error)
            .cloned()
            .collect();
        assert!(
            errors.is_empty(),
            "{}",
            taskc_lang::render(&errors, &name, &source)
        );
        // The thesis's gains are well damped at its 500 Hz: no gains warning either.
        let gains: Vec<_> = diagnostics
            .iter()
            .filter(|d| d.code.ends_with("_gains"))
            .cloned()
            .collect();
        assert!(
            gains.is_empty(),
            "{}",
            taskc_lang::render(&gains, &name, &source)
        );
        let program = program.expect("a program when there is no error");
        assert!(program.tasks.len() >= 2, "{name}");
        count += 1;
    }
    // Tables 2.1, 3.1–3.5 and B.1–B.6, the soft-priority variant of Table 3.4, the grasp
    // generalized to a scene object, Table 3.1's admittance at the acceleration level, and the
    // teaching specs of `taskc teach` (teach.task: position; teach_pose.task: the full pose),
    // and wiping on the measured force (wipe_measured.task).
    assert_eq!(
        count, 18,
        "expected one example per thesis table, table_3_4_soft, grasp_object, admittance, teach, \
         teach_pose and wipe_measured"
    );
}
