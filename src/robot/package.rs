//! `package://NAME/rest` mesh paths of ROS description packages, resolved as published.
//!
//! A package NAME is looked for, in this order (the first place that has the file wins):
//! 1. an explicit mapping NAME → DIR (`--package NAME=DIR`, the robot file's `"packages"`);
//! 2. `ROS_PACKAGE_PATH` (roots separated by `:`): a root that is the package itself, a folder
//!    NAME directly under a root, or any folder below a root, down to [`ROS_SEARCH_DEPTH`]
//!    levels, whose `package.xml` says `<name>NAME</name>` (as rospack crawls: hidden folders,
//!    folders marked `CATKIN_IGNORE`, `COLCON_IGNORE` or `AMENT_IGNORE` and the insides of
//!    packages are skipped);
//! 3. `AMENT_PREFIX_PATH` (prefixes separated by `:`): `<prefix>/share/NAME`;
//! 4. the URDF's own folder and its parents: one named NAME, or one whose `package.xml` names
//!    NAME (a description package used in place, e.g. a checkout of example-robot-data);
//! 5. `<urdf dir>/../NAME`, `<urdf dir>/NAME` and `<urdf dir>` itself (for hand-made layouts).
//!
//! The environment is read in one place, [`PackageEnv::from_process`]; everything else takes
//! its values as arguments, so tests can give their own without touching the process's.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Component, Path, PathBuf};

/// How many folder levels below a `ROS_PACKAGE_PATH` root are searched for a `package.xml`.
pub const ROS_SEARCH_DEPTH: usize = 5;
/// At most this many folders are opened under one `ROS_PACKAGE_PATH` root.
const ROS_SEARCH_FOLDERS: usize = 20_000;

/// The environment variables that locate ROS packages (`None`: not set).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PackageEnv {
    /// `ROS_PACKAGE_PATH` (ROS 1): a list of folders searched for a package's `package.xml`, up
    /// to [`ROS_SEARCH_DEPTH`] levels down.
    pub ros_package_path: Option<String>,
    /// `AMENT_PREFIX_PATH` (ROS 2): a list of install prefixes, package NAME at
    /// `<prefix>/share/NAME`.
    pub ament_prefix_path: Option<String>,
}

impl PackageEnv {
    /// `ROS_PACKAGE_PATH` and `AMENT_PREFIX_PATH` of this process: the one place clamp reads
    /// them.
    pub fn from_process() -> Self {
        let var = |name: &str| std::env::var_os(name).map(|v| v.to_string_lossy().into_owned());
        PackageEnv {
            ros_package_path: var("ROS_PACKAGE_PATH"),
            ament_prefix_path: var("AMENT_PREFIX_PATH"),
        }
    }
}

/// Where to look for packages: the explicit mapping and the environment's paths.
#[derive(Clone, Copy, Debug)]
pub struct PackageSearch<'a> {
    /// NAME → the package's folder.
    pub mapping: &'a BTreeMap<String, PathBuf>,
    /// The ROS environment variables, searched after the mapping.
    pub env: &'a PackageEnv,
}

/// A mesh file a URDF names (`package://NAME/rest`, `file://PATH`, or a path relative to the
/// URDF's folder `urdf_dir`), or, when there is none, every place looked at (each once, in
/// the order tried).
pub fn resolve_mesh_path(
    filename: &str,
    urdf_dir: &Path,
    search: PackageSearch<'_>,
) -> Result<PathBuf, Vec<String>> {
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        return resolve_package_file(package, inner, urdf_dir, search);
    }
    let path = match filename.strip_prefix("file://") {
        Some(p) => PathBuf::from(p),
        None => urdf_dir.join(filename),
    };
    if path.is_file() {
        Ok(path)
    } else {
        Err(vec![path.display().to_string()])
    }
}

/// The file `rest` of package `package` (see the module notes for the order), or every place
/// looked at.
pub fn resolve_package_file(
    package: &str,
    rest: &str,
    urdf_dir: &Path,
    search: PackageSearch<'_>,
) -> Result<PathBuf, Vec<String>> {
    let mut tried = Tried::default();
    // Each step returns the file if it has it; the `tried` list grows as it goes.
    let found = from_mapping(package, rest, search.mapping, &mut tried)
        .or_else(|| from_ros_package_path(package, rest, search.env, &mut tried))
        .or_else(|| from_ament_prefix_path(package, rest, search.env, &mut tried))
        .or_else(|| from_parent_folders(package, rest, urdf_dir, &mut tried))
        .or_else(|| {
            [
                urdf_dir.join("..").join(package),
                urdf_dir.join(package),
                urdf_dir.to_path_buf(),
            ]
            .into_iter()
            .find_map(|dir| tried.file(&dir, rest, "beside the URDF"))
        });
    found.ok_or(tried.places)
}

/// The places looked at so far, each once; a file's key is its lexically normalised absolute
/// path, so `a/urdf/../pkg/x` and `a/pkg/x` count as one.
#[derive(Default)]
struct Tried {
    places: Vec<String>,
    seen: BTreeSet<PathBuf>,
}

impl Tried {
    /// Looks for `dir/rest`; notes it (with `why`) unless that path was looked at before.
    fn file(&mut self, dir: &Path, rest: &str, why: &str) -> Option<PathBuf> {
        let path = if rest.is_empty() {
            dir.to_path_buf()
        } else {
            dir.join(rest)
        };
        if !self.seen.insert(normalize(&path)) {
            return None;
        }
        if path.is_file() {
            return Some(path);
        }
        self.places.push(format!("{} ({why})", path.display()));
        None
    }

    fn note(&mut self, what: String) {
        self.places.push(what);
    }
}

fn from_mapping(
    package: &str,
    rest: &str,
    mapping: &BTreeMap<String, PathBuf>,
    tried: &mut Tried,
) -> Option<PathBuf> {
    match mapping.get(package) {
        Some(dir) => tried.file(dir, rest, "--package / robot file \"packages\""),
        None => {
            tried.note(format!(
                "no --package or robot-file \"packages\" mapping for {package:?}"
            ));
            None
        }
    }
}

/// Non-empty entries of a `:`-separated path list.
fn path_list(value: &str) -> Vec<PathBuf> {
    std::env::split_paths(value)
        .filter(|p| !p.as_os_str().is_empty())
        .collect()
}

/// The non-empty entries of the environment variable `name` (whose value is `value`), or `None`
/// with a note that it is not set when it has none.
fn variable_paths(name: &str, value: Option<&str>, tried: &mut Tried) -> Option<Vec<PathBuf>> {
    let paths = value.map(path_list).filter(|p| !p.is_empty());
    if paths.is_none() {
        tried.note(format!("{name} is not set"));
    }
    paths
}

fn from_ros_package_path(
    package: &str,
    rest: &str,
    env: &PackageEnv,
    tried: &mut Tried,
) -> Option<PathBuf> {
    let roots = variable_paths("ROS_PACKAGE_PATH", env.ros_package_path.as_deref(), tried)?;
    for root in roots {
        let packages = ros_packages_named(&root, package);
        if packages.is_empty() {
            tried.note(format!(
                "ROS_PACKAGE_PATH root {}: no folder {package:?} and no package.xml naming it \
                 within {ROS_SEARCH_DEPTH} levels",
                root.display()
            ));
        }
        for dir in packages {
            if let Some(p) = tried.file(&dir, rest, "ROS_PACKAGE_PATH") {
                return Some(p);
            }
        }
    }
    None
}

/// The folders under one `ROS_PACKAGE_PATH` root that are package `name`, best first: the root
/// itself, `root/name`, then folders whose `package.xml` names it, breadth first.
fn ros_packages_named(root: &Path, name: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    if package_xml_name(root).as_deref() == Some(name) {
        return vec![root.to_path_buf()];
    }
    if root.join(name).is_dir() {
        found.push(root.join(name));
    }
    let mut level = vec![root.to_path_buf()];
    let mut opened = 0;
    for _ in 0..ROS_SEARCH_DEPTH {
        let mut next = Vec::new();
        for dir in &level {
            opened += 1;
            if opened > ROS_SEARCH_FOLDERS {
                return found;
            }
            let Ok(entries) = std::fs::read_dir(dir) else {
                continue;
            };
            let mut children: Vec<PathBuf> = entries
                .filter_map(|e| e.ok())
                .filter(|e| e.file_type().map(|t| t.is_dir()).unwrap_or(false))
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .map(|e| e.path())
                .collect();
            children.sort();
            for child in children {
                if ["CATKIN_IGNORE", "COLCON_IGNORE", "AMENT_IGNORE"]
                    .iter()
                    .any(|m| child.join(m).exists())
                {
                    continue;
                }
                match package_xml_name(&child) {
                    // A package: packages do not nest, so its insides are not searched.
                    Some(n) => {
                        if n == name && !found.contains(&child) {
                            found.push(child);
                        }
                    }
                    None => next.push(child),
                }
            }
        }
        level = next;
    }
    found
}

fn from_ament_prefix_path(
    package: &str,
    rest: &str,
    env: &PackageEnv,
    tried: &mut Tried,
) -> Option<PathBuf> {
    let prefixes = variable_paths("AMENT_PREFIX_PATH", env.ament_prefix_path.as_deref(), tried)?;
    prefixes.into_iter().find_map(|prefix| {
        tried.file(
            &prefix.join("share").join(package),
            rest,
            "AMENT_PREFIX_PATH",
        )
    })
}

fn from_parent_folders(
    package: &str,
    rest: &str,
    urdf_dir: &Path,
    tried: &mut Tried,
) -> Option<PathBuf> {
    let start = absolute(urdf_dir);
    let mut any = false;
    for dir in start.ancestors() {
        let named = dir.file_name().is_some_and(|n| n == package);
        if named || package_xml_name(dir).as_deref() == Some(package) {
            any = true;
            if let Some(p) = tried.file(dir, rest, "a parent folder of the URDF") {
                return Some(p);
            }
        }
    }
    if !any {
        tried.note(format!(
            "no parent folder of {} is named {package:?} or has a package.xml naming it",
            start.display()
        ));
    }
    None
}

/// The `<name>` of `dir/package.xml`, if there is one.
pub fn package_xml_name(dir: &Path) -> Option<String> {
    let text = std::fs::read_to_string(dir.join("package.xml")).ok()?;
    name_in_package_xml(&text)
}

/// The first `<name>` element's text of a package manifest, outside comments.
fn name_in_package_xml(text: &str) -> Option<String> {
    let mut rest = text;
    let mut clean = String::with_capacity(text.len());
    while let Some(start) = rest.find("<!--") {
        clean.push_str(&rest[..start]);
        rest = match rest[start..].find("-->") {
            Some(end) => &rest[start + end + 3..],
            None => "",
        };
    }
    clean.push_str(rest);
    let open = clean.find("<name>")? + "<name>".len();
    let close = clean[open..].find("</name>")? + open;
    let name = clean[open..close].trim();
    (!name.is_empty()).then(|| name.to_string())
}

/// `path` made absolute against the current folder and normalised lexically (`.` dropped,
/// `..` cancelling the previous component); symbolic links are not followed.
fn absolute(path: &Path) -> PathBuf {
    let joined = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir()
            .map(|d| d.join(path))
            .unwrap_or_else(|_| path.to_path_buf())
    };
    normalize(&joined)
}

fn normalize(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            other => out.push(other.as_os_str()),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn package_xml_names_skip_comments_and_whitespace() {
        let xml = "<?xml version=\"1.0\"?>\n<package format=\"3\">\n<!-- <name>old</name> -->\n  \
                   <name>\n  my_robot_description </name>\n<version>1</version></package>";
        assert_eq!(
            name_in_package_xml(xml).as_deref(),
            Some("my_robot_description")
        );
        assert_eq!(
            name_in_package_xml("<package><name></name></package>"),
            None
        );
        assert_eq!(name_in_package_xml("<package/>"), None);
    }

    #[test]
    fn paths_normalise_lexically() {
        assert_eq!(
            normalize(Path::new("/a/b/../c/./d")),
            PathBuf::from("/a/c/d")
        );
        assert_eq!(absolute(Path::new("/x/y/..")), PathBuf::from("/x"));
    }

    #[test]
    fn unset_and_empty_environment_paths_are_both_not_set() {
        let dir = std::env::temp_dir();
        let mapping = BTreeMap::new();
        for env in [
            PackageEnv::default(),
            PackageEnv {
                ros_package_path: Some(String::new()),
                ament_prefix_path: Some(":".into()),
            },
        ] {
            let search = PackageSearch {
                mapping: &mapping,
                env: &env,
            };
            let tried =
                resolve_package_file("clamp_no_such_pkg", "m.stl", &dir, search).unwrap_err();
            assert!(
                tried.contains(&"ROS_PACKAGE_PATH is not set".to_string()),
                "{tried:?}"
            );
            assert!(
                tried.contains(&"AMENT_PREFIX_PATH is not set".to_string()),
                "{tried:?}"
            );
        }
    }
}
