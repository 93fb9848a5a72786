//! What several test binaries of the `taskc` command share.

/// A cheap hierarchy at 50 Hz (a position hold over the joint damping) running for `duration`
/// (e.g. `10 s`).
pub fn cheap_spec(duration: &str) -> String {
    format!(
        "use std::tiago
task hold: cartesian.position {{
    axes    world.xyz
    source  init
    gains   D 20, K 100
}}
task rest: joint.position {{
    axes    joints.all
    source  zero
    gains   D 20
    limits  joints
}}
priority hold > rest
run {{
    rate      50 Hz
    duration  {duration}
}}
"
    )
}
