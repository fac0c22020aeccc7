//! Compiles the C++ factor library (`cpp/`, `include/clamp/`) and the cxx bridge against the
//! system's GTSAM, Eigen and Boost when the `gtsam` feature is on (the default). Without the
//! feature nothing here runs and the crate needs no C++ at all.

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=GTSAM_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=GTSAM_LIB_DIR");
    println!("cargo:rerun-if-env-changed=EIGEN_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=FCL_INCLUDE_DIR");
    println!("cargo:rerun-if-env-changed=CLAMP_LINT_ONLY");
    // `make lint` sets CLAMP_LINT_ONLY=1 for clippy and rustdoc, which link nothing and need only
    // the bridge's Rust half: the C++ library (minutes on two cores) is then compiled once, by
    // the build that links it, instead of also for clippy (whose wrapper gives it a build-script
    // run of its own). Anything built with it set fails to link.
    #[cfg(feature = "gtsam")]
    if std::env::var_os("CLAMP_LINT_ONLY").is_none_or(|v| v != "1") {
        cpp::build();
    }
}

#[cfg(feature = "gtsam")]
mod cpp {
    use std::path::{Path, PathBuf};

    /// The `#[cxx::bridge]` modules: `src/ffi/<name>.rs` is the Rust half of
    /// `cpp/bridge/<name>.cc`.
    const BRIDGE_RUST: &[&str] = &[
        "src/ffi/collision.rs",
        "src/ffi/field.rs",
        "src/ffi/graph.rs",
        "src/ffi/kinematics.rs",
        "src/ffi/replan.rs",
    ];

    /// Library sources no bridge function reaches: the GPMP2-compatible batch planner and its
    /// helpers, and GPMP2's dataset generator, which serve C++ users. `cpp/CMakeLists.txt` builds
    /// and tests them (ctest); compiling them here too would only add a minute of C++ to every
    /// Rust build. A bridge that starts to call one must take it off this list (the link fails
    /// until it does).
    const CPP_ONLY: &[&str] = &[
        "cpp/obstacle/Datasets.cpp",
        "cpp/planner/BatchTrajOptimizer.cpp",
        "cpp/planner/TrajOptimizerSetting.cpp",
        "cpp/planner/TrajUtils.cpp",
    ];

    /// Every `.cpp` under `dir`, recursively, sorted, skipping the folders in `skip`.
    /// `cpp/CMakeLists.txt` globs the same library sources for C++ users.
    fn sources(dir: &Path, ext: &str, skip: &[&str], out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
        paths.sort();
        for path in paths {
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if path.is_dir() {
                if !skip.contains(&name) {
                    sources(&path, ext, skip, out);
                }
            } else if path.extension().and_then(|e| e.to_str()) == Some(ext) {
                out.push(path);
            }
        }
    }

    /// Stops the build with one clear message instead of a page of compiler errors.
    fn missing(what: &str, looked: &[PathBuf]) -> ! {
        let places: Vec<String> = looked.iter().map(|p| p.display().to_string()).collect();
        eprintln!(
            "\nerror: clamp's `gtsam` feature needs {what}, which was not found (looked in: {}).\n\
             Install the system dependencies with:\n\n    scripts/install-deps.sh\n\n\
             or point GTSAM_INCLUDE_DIR / GTSAM_LIB_DIR / EIGEN_INCLUDE_DIR at an installation, or build \
             the pure-Rust parts only with `cargo build --no-default-features`.\n",
            places.join(", ")
        );
        std::process::exit(1);
    }

    fn find_dir(env: &str, candidates: &[&str], marker: &str, what: &str) -> PathBuf {
        // A directory named in the environment is the only place looked at: pointing the build
        // somewhere explicitly and silently getting the system copy would hide the mistake.
        let looked: Vec<PathBuf> = match std::env::var_os(env) {
            Some(dir) => vec![PathBuf::from(dir)],
            None => candidates.iter().map(PathBuf::from).collect(),
        };
        looked
            .iter()
            .find(|dir| dir.join(marker).exists())
            .cloned()
            .unwrap_or_else(|| missing(what, &looked))
    }

    pub fn build() {
        let gtsam_include = find_dir(
            "GTSAM_INCLUDE_DIR",
            &["/usr/include", "/usr/local/include"],
            "gtsam/config.h",
            "GTSAM 4.2's headers (gtsam/config.h)",
        );
        let eigen_include = find_dir(
            "EIGEN_INCLUDE_DIR",
            &["/usr/include/eigen3", "/usr/local/include/eigen3"],
            "Eigen/Core",
            "Eigen 3.4's headers (Eigen/Core)",
        );
        let gtsam_lib = find_dir(
            "GTSAM_LIB_DIR",
            &[
                "/usr/lib/x86_64-linux-gnu",
                "/usr/lib/aarch64-linux-gnu",
                "/usr/lib",
                "/usr/local/lib",
            ],
            "libgtsam.so",
            "the GTSAM library (libgtsam.so)",
        );
        let fcl_include = find_dir(
            "FCL_INCLUDE_DIR",
            &["/usr/include", "/usr/local/include"],
            "fcl/config.h",
            "FCL 0.7's headers (fcl/config.h), for the exact collision check",
        );
        let boost_marker = gtsam_include.join("boost/optional.hpp");
        if !boost_marker.exists() && !Path::new("/usr/include/boost/optional.hpp").exists() {
            missing(
                "Boost's headers (boost/optional.hpp), which GTSAM's headers include",
                &[boost_marker],
            );
        }

        // The factor library (cpp/<concept>/*.cpp) and the bridge's C++ half (cpp/bridge/*.cc).
        let mut library = Vec::new();
        sources(
            Path::new("cpp"),
            "cpp",
            &["tests", "bridge", "cmake"],
            &mut library,
        );
        library.retain(|p| !CPP_ONLY.iter().any(|skip| p == Path::new(skip)));
        let mut bridge = Vec::new();
        sources(Path::new("cpp/bridge"), "cc", &[], &mut bridge);

        let mut build = cxx_build::bridges(BRIDGE_RUST);
        build
            .files(&library)
            .files(&bridge)
            .include("include")
            .include(&eigen_include)
            .include(&gtsam_include)
            .include(&fcl_include)
            .std("c++17")
            .flag_if_supported("-Wno-deprecated-declarations")
            .flag_if_supported("-Wno-unused-parameter")
            .flag_if_supported("-Wno-maybe-uninitialized")
            // GTSAM is built with NDEBUG; matching it keeps inline code identical on both sides.
            .define("NDEBUG", None)
            .opt_level(2)
            // cc turns any debuginfo into a full -g, which over GTSAM's templates made
            // libclamp_cpp.a 230 MB and every test binary slow to link; line tables (-g1) match
            // the dev profile's `debug = "line-tables-only"` and keep C++ frames in backtraces.
            .debug(false);
        if std::env::var("DEBUG").is_ok_and(|v| v != "false" && v != "0") {
            build.flag_if_supported("-g1");
        }
        build.compile("clamp_cpp");

        println!("cargo:rustc-link-search=native={}", gtsam_lib.display());
        // Debian's GTSAM CMake config names a libCppUnitLite.a it does not ship, so link directly.
        println!("cargo:rustc-link-lib=dylib=gtsam");
        println!("cargo:rustc-link-lib=dylib=tbb");
        println!("cargo:rustc-link-lib=dylib=fcl");
        for path in BRIDGE_RUST {
            println!("cargo:rerun-if-changed={path}");
        }
        println!("cargo:rerun-if-changed=cpp");
        println!("cargo:rerun-if-changed=include/clamp");
    }
}
