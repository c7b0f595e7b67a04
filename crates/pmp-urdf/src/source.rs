//! Robots named as `pmp`'s `ROBOT` arguments, scenario bodies and Python name them: a built-in
//! model (`builtin:paper-arm`, `builtin:paper-arm-left`) or a URDF file (any other name).

use std::path::Path;

use pmp_chain::Model;

use crate::{Robot, UrdfError, Warning};

/// The names after `builtin:` that name a model built in code (pmp-chain).
pub const BUILTINS: [&str; 2] = ["paper-arm", "paper-arm-left"];

/// A robot loaded from its name: a URDF robot or a built-in model.
#[derive(Debug, Clone)]
pub enum RobotSource {
    /// A URDF robot, with its joint descriptions and collision shapes.
    Urdf(Robot),
    /// A model built in code (pmp-chain), which exposes frames and variables only.
    Builtin(Model),
}

/// A chain cut out of a [`RobotSource`], with what its file's loading warned about.
#[derive(Debug, Clone)]
pub struct RobotChain {
    /// The chain, as a model whose base is the chain's base.
    pub model: Model,
    /// The URDF's load warnings (none for a built-in model).
    pub warnings: Vec<Warning>,
}

impl RobotSource {
    /// Loads `builtin:NAME` or the URDF file `name` (relative to the working directory).
    pub fn parse(name: &str) -> Result<Self, UrdfError> {
        Self::parse_in(name, Path::new(""))
    }

    /// Loads `builtin:NAME`, or the URDF file `name` with a relative path resolved in `dir`.
    pub fn parse_in(name: &str, dir: &Path) -> Result<Self, UrdfError> {
        match name.strip_prefix("builtin:") {
            Some(builtin) => Ok(Self::Builtin(Self::builtin(builtin)?)),
            None => Ok(Self::Urdf(Robot::from_file(dir.join(name))?)),
        }
    }

    /// The built-in model `name` (one of [`BUILTINS`], without `builtin:`).
    pub fn builtin(name: &str) -> Result<Model, UrdfError> {
        match name {
            "paper-arm" => Ok(Model::paper_arm()),
            "paper-arm-left" => Ok(Model::paper_arm_left()),
            other => Err(UrdfError::UnknownBuiltin { name: other.to_owned() }),
        }
    }

    /// The robot's name (`<robot name>`, or the built-in model's).
    pub fn name(&self) -> &str {
        match self {
            Self::Urdf(r) => r.name(),
            Self::Builtin(m) => m.name(),
        }
    }

    /// The root link (a built-in model: its base frame, the only base it has).
    pub fn root(&self) -> &str {
        match self {
            Self::Urdf(r) => r.root(),
            Self::Builtin(m) => m.frames().next().unwrap_or_default(),
        }
    }

    /// Every link (a built-in model: every frame).
    pub fn links(&self) -> Vec<&str> {
        match self {
            Self::Urdf(r) => r.links().collect(),
            Self::Builtin(m) => m.frames().collect(),
        }
    }

    /// The leaf links, the usual chain tips (a built-in model: its last frame).
    pub fn tips(&self) -> Vec<&str> {
        match self {
            Self::Urdf(r) => r.tips(),
            Self::Builtin(m) => m.frames().last().into_iter().collect(),
        }
    }

    /// What loading the URDF warned about (nothing for a built-in model).
    pub fn warnings(&self) -> &[Warning] {
        match self {
            Self::Urdf(r) => r.warnings(),
            Self::Builtin(_) => &[],
        }
    }

    /// The chain from `base` (default: the root link) to `tip`, as a model whose base is
    /// `base`. A built-in model has one base, its own, and is used whole: another base is
    /// [`UrdfError::BuiltinBase`], and `tip` is left for the caller to look up.
    pub fn chain(&self, base: Option<&str>, tip: &str) -> Result<RobotChain, UrdfError> {
        match self {
            Self::Urdf(robot) => {
                let chain = robot.chain(base.unwrap_or(robot.root()), tip)?;
                let warnings = chain.warnings().to_vec();
                Ok(RobotChain { model: chain.into_model(), warnings })
            }
            Self::Builtin(model) => {
                let root = self.root();
                if let Some(base) = base.filter(|b| *b != root) {
                    return Err(UrdfError::BuiltinBase { base: base.to_owned(), root: root.to_owned() });
                }
                Ok(RobotChain { model: model.clone(), warnings: Vec::new() })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_load_by_name_and_keep_their_own_base() {
        let arm = RobotSource::parse("builtin:paper-arm").unwrap();
        assert_eq!(arm.root(), Model::paper_arm().frames().next().unwrap());
        assert!(arm.warnings().is_empty());
        let whole = arm.chain(None, "hand_tip").unwrap();
        assert_eq!(whole.model.dof(), 7);
        assert_eq!(arm.chain(Some(arm.root()), "hand_tip").unwrap().model.dof(), 7);
        let err = arm.chain(Some("forearm"), "hand_tip").unwrap_err();
        assert!(matches!(&err, UrdfError::BuiltinBase { base, .. } if base == "forearm"), "{err:?}");
        assert!(err.to_string().contains("only its own base"), "{err}");
        let err = RobotSource::parse("builtin:paper-leg").unwrap_err();
        assert_eq!(
            err.to_string(),
            "unknown built-in robot `paper-leg` (known: builtin:paper-arm, builtin:paper-arm-left)"
        );
        for name in BUILTINS {
            assert!(RobotSource::builtin(name).is_ok(), "{name}");
        }
    }

    #[test]
    fn other_names_are_urdf_files_relative_to_a_folder() {
        let robots = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots");
        let arm = RobotSource::parse_in("paper_arm.urdf", &robots).unwrap();
        assert!(matches!(arm, RobotSource::Urdf(_)));
        let chain = arm.chain(None, "forearm").unwrap();
        assert_eq!(chain.model.dof(), 4);
        let err = RobotSource::parse_in("no_such.urdf", &robots).unwrap_err();
        assert!(matches!(err, UrdfError::Io { .. }), "{err:?}");
    }
}
