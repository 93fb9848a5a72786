//! Makes sure MuJoCo 3.17.0 is there to link against, and that binaries find it at run time.
//!
//! `MUJOCO_DYNAMIC_LINK_DIR` is set by `.cargo/config.toml` to the project's `sims/mujoco/lib/`
//! unless the user exported their own. In the project's folder the real library
//! (`libmujoco.so.3.17.0`) is fetched from the official `mujoco==3.17.0` wheel on PyPI with pip
//! when it is missing; a user's folder is used as it is. Either way the folder is written into
//! the rpath of this package's test binaries (the `taskc` package's build script does the same
//! for the command and its tests).

use std::env;
use std::path::{Path, PathBuf};
use std::process::{Command, exit};

const MUJOCO_VERSION: &str = "3.17.0";
const LIB_DIR_VAR: &str = "MUJOCO_DYNAMIC_LINK_DIR";

fn main() {
    println!("cargo::rerun-if-env-changed={LIB_DIR_VAR}");
    println!("cargo::rerun-if-env-changed=TASKC_PYTHON");
    println!("cargo::rerun-if-changed=build.rs");
    if env::var_os("DOCS_RS").is_some() {
        return;
    }

    let manifest_dir = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let project_dir = manifest_dir.join("mujoco").join("lib");
    let lib_dir = match env::var_os(LIB_DIR_VAR) {
        Some(dir) => PathBuf::from(dir),
        None => fail(&format!(
            "{LIB_DIR_VAR} is not set; build taskc from inside its workspace (its .cargo/config.toml \
             sets it) or export {LIB_DIR_VAR}=/absolute/path/to/mujoco-{MUJOCO_VERSION}/lib"
        )),
    };

    let versioned = lib_dir.join(format!("libmujoco.so.{MUJOCO_VERSION}"));
    if same_dir(&lib_dir, &project_dir) {
        if !versioned.is_file() {
            fetch_from_pypi(&lib_dir, &versioned);
        }
        println!("cargo::rerun-if-changed={}", versioned.display());
    } else if !lib_dir.join("libmujoco.so").is_file() && !versioned.is_file() {
        fail(&format!(
            "{LIB_DIR_VAR}={} holds neither libmujoco.so nor libmujoco.so.{MUJOCO_VERSION}; point it \
             at the lib/ folder of a MuJoCo {MUJOCO_VERSION} install, or unset it to let taskc fetch \
             MuJoCo from PyPI",
            lib_dir.display()
        ));
    }

    println!("cargo::rustc-link-arg=-Wl,-rpath,{}", lib_dir.display());
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Downloads the `mujoco==3.17.0` wheel with pip and extracts `libmujoco.so.3.17.0` from it.
fn fetch_from_pypi(lib_dir: &Path, target: &Path) {
    let python = env::var("TASKC_PYTHON").unwrap_or_else(|_| "python3".to_owned());
    let out_dir = PathBuf::from(env::var_os("OUT_DIR").unwrap_or_default());
    let wheel_dir = out_dir.join("mujoco-wheel");
    let _ = std::fs::remove_dir_all(&wheel_dir);
    if let Err(err) = std::fs::create_dir_all(&wheel_dir) {
        fail(&format!("cannot create {}: {err}", wheel_dir.display()));
    }
    println!(
        "cargo::warning=fetching MuJoCo {MUJOCO_VERSION} from PyPI (the mujoco=={MUJOCO_VERSION} wheel) into {}",
        lib_dir.display()
    );

    let spec = format!("mujoco=={MUJOCO_VERSION}");
    let download = Command::new(&python)
        .args([
            "-m",
            "pip",
            "download",
            "--no-deps",
            "--only-binary=:all:",
            "--quiet",
        ])
        .arg("--dest")
        .arg(&wheel_dir)
        .arg(&spec)
        .output();
    match download {
        Ok(out) if out.status.success() => {}
        Ok(out) => fail(&format!(
            "`{python} -m pip download {spec}` failed:\n{}\nMuJoCo {MUJOCO_VERSION} is needed to build \
             taskc: let pip reach PyPI, or export {LIB_DIR_VAR}=/absolute/path/to/mujoco-{MUJOCO_VERSION}/lib",
            String::from_utf8_lossy(&out.stderr).trim()
        )),
        Err(err) => fail(&format!(
            "cannot run `{python}` ({err}); MuJoCo {MUJOCO_VERSION} is fetched with pip: install \
             Python 3 with pip (or set TASKC_PYTHON), or export {LIB_DIR_VAR}=/absolute/path/to/mujoco-{MUJOCO_VERSION}/lib"
        )),
    }

    let wheel = std::fs::read_dir(&wheel_dir)
        .ok()
        .and_then(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .find(|p| p.extension().is_some_and(|x| x == "whl"))
        })
        .unwrap_or_else(|| {
            fail(&format!(
                "pip reported success but left no wheel in {}",
                wheel_dir.display()
            ))
        });

    // Extract one member with Python's zipfile (pip guarantees a Python is there).
    let member = format!("mujoco/libmujoco.so.{MUJOCO_VERSION}");
    let tmp = lib_dir.join(format!(
        "libmujoco.so.{MUJOCO_VERSION}.{}.tmp",
        std::process::id()
    ));
    let script = "import sys, zipfile, shutil\n\
                  with zipfile.ZipFile(sys.argv[1]) as z, z.open(sys.argv[2]) as src, open(sys.argv[3], 'wb') as dst:\n\
                  \x20   shutil.copyfileobj(src, dst)\n";
    let extract = Command::new(&python)
        .arg("-c")
        .arg(script)
        .arg(&wheel)
        .arg(&member)
        .arg(&tmp)
        .output();
    match extract {
        Ok(out) if out.status.success() => {}
        Ok(out) => {
            let _ = std::fs::remove_file(&tmp);
            fail(&format!(
                "cannot extract {member} from {}: {}",
                wheel.display(),
                String::from_utf8_lossy(&out.stderr).trim()
            ))
        }
        Err(err) => fail(&format!("cannot run `{python}` to extract {member}: {err}")),
    }
    // Atomic: a concurrent build sees either no library or the whole one.
    if let Err(err) = std::fs::rename(&tmp, target) {
        let _ = std::fs::remove_file(&tmp);
        fail(&format!(
            "cannot move the library to {}: {err}",
            target.display()
        ));
    }
    let _ = std::fs::remove_dir_all(&wheel_dir);
}

fn fail(message: &str) -> ! {
    eprintln!("error: taskc-sims: {message}");
    exit(1)
}
