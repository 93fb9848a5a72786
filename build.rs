//! Links the `taskc` command and its tests with an rpath to MuJoCo's library folder, so they run
//! without LD_LIBRARY_PATH. The library itself is fetched by `sims/build.rs`.

fn main() {
    println!("cargo::rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    if let Some(dir) = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR") {
        println!(
            "cargo::rustc-link-arg=-Wl,-rpath,{}",
            std::path::Path::new(&dir).display()
        );
    }
}
