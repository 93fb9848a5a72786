#![allow(missing_docs, clippy::expect_used)]
//! Compile time (parse + check to IR): every thesis example (target ≤ 1 ms each), and generated
//! specs of 10, 100, 1000 and 10 000 tasks in one chain (target ≤ 100 ms at 1000, growing
//! linearly), each also printed as IR text (`print_ir/N`, linear too: the priority matrix is
//! printed as its runs above 32 tasks).
//!
//! `cargo bench -p taskc-lang --bench compile`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use taskc_lang::compile;

const EXAMPLES: [(&str, &str); 12] = [
    ("table_2_1", include_str!("../../examples/table_2_1.task")),
    ("table_3_1", include_str!("../../examples/table_3_1.task")),
    ("table_3_2", include_str!("../../examples/table_3_2.task")),
    ("table_3_3", include_str!("../../examples/table_3_3.task")),
    ("table_3_4", include_str!("../../examples/table_3_4.task")),
    ("table_3_5", include_str!("../../examples/table_3_5.task")),
    ("table_b_1", include_str!("../../examples/table_b_1.task")),
    ("table_b_2", include_str!("../../examples/table_b_2.task")),
    ("table_b_3", include_str!("../../examples/table_b_3.task")),
    ("table_b_4", include_str!("../../examples/table_b_4.task")),
    ("table_b_5", include_str!("../../examples/table_b_5.task")),
    ("table_b_6", include_str!("../../examples/table_b_6.task")),
];

/// `n` tasks: alternating position and orientation tasks with bounds, a damping task, a chain.
fn generated(n: usize) -> String {
    let mut s = String::from("use std::tiago\n\n");
    let mut names = Vec::with_capacity(n);
    for i in 0..n - 1 {
        let name = format!("t{i}");
        if i % 2 == 0 {
            s += &format!(
                "task {name}: cartesian.position {{\n    axes    world.xyz\n    source  [0.5, 0.1, 0.8] m\n    gains   M 1, D 80, K 300\n    bound   velocity -0.5 m/s .. 0.5 m/s\n}}\n\n"
            );
        } else {
            s += &format!(
                "task {name}: cartesian.orientation {{\n    axes    world.rxryrz\n    source  init\n    gains   M 1, D 80, K 300\n}}\n\n"
            );
        }
        names.push(name);
    }
    s += "task rest: joint.position {\n    source  zero\n    gains   D 80\n    limits  joints\n}\n\n";
    names.push("rest".into());
    s += &format!(
        "priority {}\n\nrun {{\n    rate      500 Hz\n    duration  10 s\n}}\n",
        names.join(" > ")
    );
    s
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("compile/example");
    for (name, src) in EXAMPLES {
        group.bench_function(name, |b| b.iter(|| compile(0, std::hint::black_box(src))));
    }
    group.finish();
    let mut group = c.benchmark_group("compile/generated");
    group.sample_size(20);
    for n in [10, 100, 1000, 10_000] {
        let src = generated(n);
        assert!(
            compile(0, &src)
                .1
                .iter()
                .all(|d| d.severity != taskc_lang::Severity::Error),
            "generated spec must check"
        );
        group.bench_with_input(BenchmarkId::from_parameter(n), &src, |b, src| {
            b.iter(|| compile(0, src))
        });
        let program = compile(0, &src).0.expect("program");
        group.bench_with_input(BenchmarkId::new("print_ir", n), &program, |b, program| {
            b.iter(|| taskc_lang::print::print_ir(program))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
