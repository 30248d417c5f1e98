//! URDF import: a robot description (links, joints, inertials) as an smm model whose root link
//! is the free-floating base (`docs/models.md`, "URDF").
//!
//! The XML is read by roxmltree, which gives every element its line and column, so that each
//! refusal names the element and where it is (the `xml` module); the `tree` module turns links
//! and joints into bodies and joints. Meshes are looked up only to warn when one is missing: the dynamics never
//! need them.

mod chains;
pub(super) mod lock;
pub(super) mod tree;
pub(super) mod xml;

use std::path::{Path, PathBuf};

use nalgebra::Isometry3;

use super::ModelFile;
use super::annotations::{Shape, Visual};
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

/// A visual placed on a body `B`: the body, the shape's pose in its frame, shape, colour.
pub(super) type Placed<B> = (B, Isometry3<f64>, Shape, Option<[f64; 4]>);

/// The `<visual>`s of `robot`'s links, each on the body its link's frame is on: `frame_of`
/// gives a link's (body, pose in that body's frame), `None` for a link without a fixed frame
/// (inside a merged chain), whose visuals are dropped. Mesh files are resolved from `dir`
/// through `packages` to `file://` URLs, or kept as written.
pub(super) fn link_visuals<B>(
    robot: &xml::Robot,
    frame_of: impl Fn(&str) -> Option<(B, Isometry3<f64>)>,
    dir: &Path,
    packages: &PackagePath,
) -> Vec<Placed<B>> {
    let mut out = Vec::new();
    for link in &robot.links {
        for (origin, shape, color) in &link.visuals {
            let Some((body, pose)) = frame_of(&link.name) else {
                continue;
            };
            let shape = match shape {
                Shape::Mesh { url, scale } => Shape::Mesh {
                    url: packages
                        .resolve(url, dir)
                        .and_then(|p| std::path::absolute(p).ok())
                        .map_or_else(|| url.clone(), |p| format!("file://{}", p.display())),
                    scale: *scale,
                },
                other => other.clone(),
            };
            out.push((body, pose * origin, shape, *color));
        }
    }
    out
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
    let frames = &assembled.frames;
    let frame_of = |link: &str| {
        let f = frames.iter().find(|f| f.name == link)?;
        Some((f.body, Isometry3::from(f.pose)))
    };
    let visuals = link_visuals(&robot, frame_of, dir, packages)
        .into_iter()
        .map(|(body, pose, shape, color)| Visual {
            body,
            pose: pose.into(),
            shape,
            color,
        })
        .collect();
    Ok(ModelFile {
        visuals,
        name: robot.name,
        description: String::new(),
        model: assembled.model,
        reference_gamma: None,
        frames: assembled.frames,
        joint_limits: assembled.limits,
        mimics: assembled.mimics,
        warnings,
        source: text.to_owned(),
        origin: origin.to_owned(),
    })
}
