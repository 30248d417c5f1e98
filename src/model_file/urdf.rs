//! URDF import: a robot description (links, joints, inertials) as an smm model whose root link
//! is the free-floating base (`docs/models.md`, "URDF").
//!
//! The XML is read by roxmltree, which gives every element its line and column, so that each
//! refusal names the element and where it is ([`xml`]); [`tree`] turns links and joints into
//! bodies and joints. Meshes are looked up only to warn when one is missing: the dynamics never
//! need them.

mod chains;
pub(super) mod tree;
pub(super) mod xml;

use std::path::{Path, PathBuf};

use super::ModelFile;
use super::error::{Location, ModelFileError};

/// The environment variable holding extra directories (`:`-separated, `;` on Windows) where
/// `package://NAME/...` mesh paths are looked up, as `DIR/NAME/...`.
pub const PACKAGE_PATH_VAR: &str = "SMM_PACKAGE_PATH";

/// Where mesh files are looked up: `package://NAME/rest` in `DIR/NAME/rest` (or `DIR/rest` when
/// `DIR` is itself called `NAME`) for each directory, relative paths from the URDF's directory.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PackagePath(pub Vec<PathBuf>);

impl PackagePath {
    /// The directories of [`PACKAGE_PATH_VAR`] (none if unset).
    pub fn from_env() -> Self {
        let dirs = std::env::var_os(PACKAGE_PATH_VAR)
            .map(|v| {
                std::env::split_paths(&v)
                    .filter(|p| !p.as_os_str().is_empty())
                    .collect()
            })
            .unwrap_or_default();
        Self(dirs)
    }

    /// `extra` first, then these directories.
    pub fn with(&self, extra: &[PathBuf]) -> Self {
        Self(extra.iter().chain(&self.0).cloned().collect())
    }

    /// The file a URDF mesh `filename` names, if it exists: `package://` through these
    /// directories, `file://` as an absolute path, anything else relative to `dir`.
    pub fn resolve(&self, filename: &str, dir: &Path) -> Option<PathBuf> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (package, path) = rest.split_once('/').unwrap_or((rest, ""));
            return self.0.iter().find_map(|d| {
                let inside = d.join(package).join(path);
                let named = d.file_name().is_some_and(|n| n == package);
                let own = d.join(path);
                [Some(inside), named.then_some(own)]
                    .into_iter()
                    .flatten()
                    .find(|p| p.is_file())
            });
        }
        let path = match filename.strip_prefix("file://") {
            Some(abs) => PathBuf::from(abs),
            None => dir.join(filename),
        };
        path.is_file().then_some(path)
    }
}

/// The warning for the meshes of `robot` that `packages` does not find from `dir`, if any.
pub(super) fn missing_meshes(
    robot: &xml::Robot,
    dir: &Path,
    packages: &PackagePath,
) -> Option<String> {
    let missing: Vec<&(String, Location)> = robot
        .links
        .iter()
        .flat_map(|l| &l.meshes)
        .filter(|(file, _)| packages.resolve(file, dir).is_none())
        .collect();
    missing.first().map(|(file, at)| {
        format!(
            "{at}: {} mesh file(s) not found, e.g. `{file}` (needed for geometry only, never \
             for dynamics; add their directories to {PACKAGE_PATH_VAR} or --package-path)",
            missing.len()
        )
    })
}

/// Parses URDF `text` (named `origin` in errors) into a model; mesh paths resolve from `dir`
/// and `packages`, and a missing mesh only adds a warning.
pub fn parse_urdf(
    text: &str,
    origin: &str,
    dir: &Path,
    packages: &PackagePath,
) -> Result<ModelFile, ModelFileError> {
    let robot = xml::read(text, origin)?;
    if robot.links.is_empty() {
        return Err(ModelFileError::Format {
            at: Location::of(origin, text, 0),
            message: "the robot has no <link>".to_owned(),
        });
    }
    let assembled = tree::assemble(&robot)?;
    let mut warnings = assembled.warnings;
    warnings.extend(missing_meshes(&robot, dir, packages));
    Ok(ModelFile {
        name: robot.name,
        description: String::new(),
        model: assembled.model,
        reference_gamma: None,
        frames: assembled.frames,
        joint_limits: assembled.limits,
        mimics: assembled.mimics,
        warnings,
    })
}
