//! The stage contract: a typed, pure function of one item's inputs, declared before it runs.
//!
//! Authors implement [`Stage`]; the engine wraps it behind an object-safe interface, joins
//! inputs by item, caches outputs and schedules work. Nothing here knows about threads,
//! channels, files of the cache, or progress bars.

use std::fmt;
use std::sync::atomic::{AtomicBool, Ordering};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::bdm::Embedding;
use crate::characterize::SymmetryReport;
use crate::descriptors::Descriptor;
use crate::eigs::Spectrum;
use crate::fmap::Symmetries;
use crate::laplacian::Operators;
use crate::mesh::{Mesh, MeshReport};
use crate::sample::Samples;
use crate::vote::Votes;

/// The type of a port: what flows along an edge. The planner checks every edge against it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ArtifactKind {
    /// A cleaned mesh with its load report.
    Mesh,
    /// Stiffness and mass.
    Operators,
    /// Eigenvalues and eigenvectors.
    Spectrum,
    /// The biharmonic embedding.
    Embedding,
    /// Per-vertex signatures (WKS, HKS).
    Descriptor,
    /// Farthest-point samples.
    Samples,
    /// Voted pairs and their groups.
    Votes,
    /// Functional and vertex maps, one per symmetry.
    Symmetries,
    /// The characterized symmetries of a mesh (the pipeline's result).
    Report,
}

impl fmt::Display for ArtifactKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self, f)
    }
}

/// A named, typed input or output of a stage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Port {
    /// Port name, as written in pipeline files (`"mesh"`, `"spectrum"`).
    pub name: &'static str,
    /// What it carries.
    pub kind: ArtifactKind,
}

impl Port {
    /// A port.
    pub const fn new(name: &'static str, kind: ArtifactKind) -> Self {
        Self { name, kind }
    }
}

/// A mesh as it leaves `load`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoadedMesh {
    /// The cleaned mesh.
    pub mesh: Mesh,
    /// What loading found and repaired.
    pub report: MeshReport,
}

/// A value flowing between stages (shared by `Arc` on fan-out, checkpointed by the engine).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Artifact {
    /// See [`ArtifactKind::Mesh`].
    Mesh(LoadedMesh),
    /// See [`ArtifactKind::Operators`].
    Operators(Operators),
    /// See [`ArtifactKind::Spectrum`].
    Spectrum(Spectrum),
    /// See [`ArtifactKind::Embedding`].
    Embedding(Embedding),
    /// See [`ArtifactKind::Descriptor`].
    Descriptor(Descriptor),
    /// See [`ArtifactKind::Samples`].
    Samples(Samples),
    /// See [`ArtifactKind::Votes`].
    Votes(Votes),
    /// See [`ArtifactKind::Symmetries`].
    Symmetries(Symmetries),
    /// See [`ArtifactKind::Report`].
    Report(SymmetryReport),
}

impl Artifact {
    /// The kind of this artifact.
    pub fn kind(&self) -> ArtifactKind {
        match self {
            Self::Mesh(_) => ArtifactKind::Mesh,
            Self::Operators(_) => ArtifactKind::Operators,
            Self::Spectrum(_) => ArtifactKind::Spectrum,
            Self::Embedding(_) => ArtifactKind::Embedding,
            Self::Descriptor(_) => ArtifactKind::Descriptor,
            Self::Samples(_) => ArtifactKind::Samples,
            Self::Votes(_) => ArtifactKind::Votes,
            Self::Symmetries(_) => ArtifactKind::Symmetries,
            Self::Report(_) => ArtifactKind::Report,
        }
    }
}

/// Where a source stage's item comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ItemSource {
    /// A mesh file, with its bytes already read (the engine keys the item by them).
    File {
        /// The path, for messages.
        path: String,
        /// The file's content.
        bytes: std::sync::Arc<Vec<u8>>,
    },
    /// A built-in shape name (`builtin:creature`).
    Builtin(String),
}

/// A stage's parameters were rejected at plan time.
#[derive(Debug, thiserror::Error)]
#[error("params.{field} {reason}")]
pub struct ParamsError {
    /// The parameter.
    pub field: &'static str,
    /// Why (a fragment: "must be > 0").
    pub reason: String,
}

impl ParamsError {
    /// A rejected parameter.
    pub fn invalid(field: &'static str, reason: impl Into<String>) -> Self {
        Self {
            field,
            reason: reason.into(),
        }
    }
}

/// A stage failed on one item.
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    /// The numerics failed (the message says why).
    #[error("{0}")]
    Numerics(String),
    /// An input of the wrong kind reached the stage: a planner bug, not the user's fault.
    #[error("internal error: input `{port}` expected {expected}, got {found}")]
    Internal {
        /// The port.
        port: &'static str,
        /// Expected kind.
        expected: ArtifactKind,
        /// Kind received.
        found: ArtifactKind,
    },
    /// The run was cancelled while the stage ran.
    #[error("cancelled")]
    Cancelled,
}

impl StageError {
    /// A numerics error, from any error's message (`.map_err(StageError::numerics)`).
    pub fn numerics(e: impl fmt::Display) -> Self {
        Self::Numerics(e.to_string())
    }
}

/// What a running stage may see of the engine: which item, and whether to stop.
pub struct StageCtx<'a> {
    /// The item's name.
    pub item: &'a str,
    /// Set when the run is being cancelled; long stages may check it.
    pub cancel: &'a AtomicBool,
    /// The source of the item (for source stages).
    pub source: Option<&'a ItemSource>,
    /// Parallelism granted to this stage's numerics.
    pub par: faer::Par,
}

impl StageCtx<'_> {
    /// `Err(Cancelled)` once the run is being cancelled.
    pub fn check_cancelled(&self) -> Result<(), StageError> {
        if self.cancel.load(Ordering::Relaxed) {
            Err(StageError::Cancelled)
        } else {
            Ok(())
        }
    }
}

/// A unit of work: a pure function of one item's inputs.
pub trait Stage: Sized + Send + Sync + 'static {
    /// Name used in pipeline files (`kind: "eigs"`) and cache keys. Never rename; add a kind.
    const KIND: &'static str;
    /// Bump when outputs change for identical inputs and params (invalidates checkpoints).
    const VERSION: u32;
    /// One line for `symflow stages`.
    const DOC: &'static str;
    /// Input ports, in order.
    const INPUTS: &'static [Port];
    /// Output ports, in order.
    const OUTPUTS: &'static [Port];
    /// The node's `params: (...)` block.
    type Params: Serialize + DeserializeOwned + Default + fmt::Debug + Send + Sync;

    /// Validates params and builds the stage, at plan time.
    ///
    /// # Errors
    /// A rejected parameter.
    fn new(params: Self::Params) -> Result<Self, ParamsError>;

    /// Computes this stage's outputs (in [`Stage::OUTPUTS`] order) for one item.
    ///
    /// # Errors
    /// The numerics failed, or the run was cancelled.
    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError>;
}

/// Takes input `i` as the expected variant, or an internal error.
#[macro_export]
macro_rules! input {
    ($inputs:expr, $i:expr, $variant:ident, $port:expr) => {
        match $inputs[$i] {
            $crate::stage::Artifact::$variant(x) => x,
            other => {
                return Err($crate::stage::StageError::Internal {
                    port: $port,
                    expected: $crate::stage::ArtifactKind::$variant,
                    found: other.kind(),
                })
            }
        }
    };
}
