//! placeholder
#[cfg(test)]
mod tests {
    #[test]
    fn loads_urdf() {
        let mut spec = mujoco_rs::prelude::MjSpec::from_xml(taskc_stdlib::tiago::URDF_PATH).unwrap();
        let model = spec.compile().unwrap();
        println!("nq={} nbody={}", model.ffi().nq, model.ffi().nbody);
    }
}
