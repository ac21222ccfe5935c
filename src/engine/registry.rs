//! The one place that lists the stage kinds, and the object-safe wrapper the engine runs.

use std::fmt::Write as _;

use symflow_stages::adapters::{
    BdmStage, CharacterizeStage, EigsDenseStage, EigsStage, FmapStage, HksStage, LaplacianStage,
    LoadStage, SampleStage, VoteStage, WksStage,
};
use symflow_stages::stage::{Artifact, Port, Stage, StageCtx, StageError};

/// A stage behind an object-safe interface, with its params fingerprint.
pub trait DynStage: Send + Sync {
    /// `Stage::KIND`.
    fn kind(&self) -> &'static str;
    /// `Stage::VERSION`.
    fn version(&self) -> u32;
    /// Input ports.
    fn inputs(&self) -> &'static [Port];
    /// Output ports.
    fn outputs(&self) -> &'static [Port];
    /// The typed params with defaults filled in, re-serialized canonically (RON).
    fn canonical_params(&self) -> &str;
    /// Runs the stage.
    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError>;
}

struct Wrapped<S: Stage> {
    stage: S,
    canonical: String,
}

impl<S: Stage> DynStage for Wrapped<S> {
    fn kind(&self) -> &'static str {
        S::KIND
    }
    fn version(&self) -> u32 {
        S::VERSION
    }
    fn inputs(&self) -> &'static [Port] {
        S::INPUTS
    }
    fn outputs(&self) -> &'static [Port] {
        S::OUTPUTS
    }
    fn canonical_params(&self) -> &str {
        &self.canonical
    }
    fn run(&self, inputs: &[&Artifact], cx: &StageCtx<'_>) -> Result<Vec<Artifact>, StageError> {
        self.stage.run(inputs, cx)
    }
}

/// Why a stage could not be built from its params.
#[derive(Debug)]
pub enum BuildError {
    /// The params block does not fit the kind's type (RON's message, with its position inside
    /// the block).
    Deserialize(String, Option<(usize, usize)>),
    /// The stage rejected a value.
    Invalid(String),
}

fn build<S: Stage>(raw: Option<&ron::value::RawValue>) -> Result<Box<dyn DynStage>, BuildError> {
    let params: S::Params = match raw {
        Some(raw) => super::spec::ron_options()
            .from_str(raw.get_ron())
            .map_err(|e| {
                BuildError::Deserialize(
                    e.code.to_string(),
                    Some((e.span.start.line, e.span.start.col)),
                )
            })?,
        None => S::Params::default(),
    };
    let canonical = ron::to_string(&params).map_err(|e| BuildError::Invalid(e.to_string()))?;
    let stage = S::new(params).map_err(|e| BuildError::Invalid(e.to_string()))?;
    Ok(Box::new(Wrapped { stage, canonical }))
}

/// Builds a kind's stage from its params (`None`: the defaults).
type Builder = fn(Option<&ron::value::RawValue>) -> Result<Box<dyn DynStage>, BuildError>;

/// Metadata of a kind, for `symflow stages` and messages.
pub struct KindInfo {
    /// Kind name.
    pub kind: &'static str,
    /// One-line doc.
    pub doc: &'static str,
    /// Version.
    pub version: u32,
    /// Inputs.
    pub inputs: &'static [Port],
    /// Outputs.
    pub outputs: &'static [Port],
    /// The default params, canonical RON.
    pub defaults: String,
    builder: Builder,
}

fn info<S: Stage>() -> KindInfo {
    KindInfo {
        kind: S::KIND,
        doc: S::DOC,
        version: S::VERSION,
        inputs: S::INPUTS,
        outputs: S::OUTPUTS,
        defaults: ron::ser::to_string_pretty(
            &S::Params::default(),
            ron::ser::PrettyConfig::default(),
        )
        .unwrap_or_default(),
        builder: build::<S>,
    }
}

/// Every stage kind, in the order `symflow stages` lists them.
pub fn kinds() -> Vec<KindInfo> {
    vec![
        info::<LoadStage>(),
        info::<LaplacianStage>(),
        info::<EigsStage>(),
        info::<EigsDenseStage>(),
        info::<BdmStage>(),
        info::<WksStage>(),
        info::<HksStage>(),
        info::<SampleStage>(),
        info::<VoteStage>(),
        info::<FmapStage>(),
        info::<CharacterizeStage>(),
    ]
}

/// Builds a stage of `kind` from its raw params; `None` for an unknown kind.
pub fn build_stage(
    kind: &str,
    raw: Option<&ron::value::RawValue>,
) -> Option<Result<Box<dyn DynStage>, BuildError>> {
    kinds()
        .into_iter()
        .find(|k| k.kind == kind)
        .map(|k| (k.builder)(raw))
}

/// The known kind names, comma-separated.
pub fn known_kinds() -> String {
    kinds()
        .iter()
        .map(|k| k.kind)
        .collect::<Vec<_>>()
        .join(", ")
}

/// `symflow stages`: every kind with its ports and default params.
pub fn describe() -> String {
    let mut out = String::new();
    for k in kinds() {
        let ports = |ps: &[Port]| {
            ps.iter()
                .map(|p| format!("{}: {}", p.name, p.kind))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(out, "{} (version {}): {}", k.kind, k.version, k.doc);
        let _ = writeln!(
            out,
            "  inputs:  {}",
            if k.inputs.is_empty() {
                "(none: a source stage)".to_string()
            } else {
                ports(k.inputs)
            }
        );
        let _ = writeln!(out, "  outputs: {}", ports(k.outputs));
        let _ = writeln!(out, "  params (defaults):");
        for line in k.defaults.lines() {
            let _ = writeln!(out, "    {line}");
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    /// The `pipeline` fuzz target's dictionary names every param and enum variant of every
    /// kind, so that new params are reached by the fuzzer without being guessed byte by byte.
    #[test]
    fn the_fuzz_dictionary_names_every_param() {
        let dict = include_str!("../../fuzz/dicts/pipeline.dict");
        let words: std::collections::HashSet<&str> = dict
            .lines()
            .filter_map(|l| l.trim().strip_prefix('"')?.strip_suffix('"'))
            .collect();
        for k in super::kinds() {
            let text = &k.defaults;
            let mut missing = Vec::new();
            for (i, _) in text.match_indices(':') {
                let name: String = text[..i]
                    .chars()
                    .rev()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect::<Vec<_>>()
                    .into_iter()
                    .rev()
                    .collect();
                if !name.is_empty() && !words.contains(name.as_str()) {
                    missing.push(name);
                }
            }
            for word in text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
                if word.starts_with(|c: char| c.is_ascii_uppercase()) && !words.contains(word) {
                    missing.push(word.to_string());
                }
            }
            assert!(
                missing.is_empty(),
                "fuzz/dicts/pipeline.dict lacks {missing:?} of `{}`",
                k.kind
            );
        }
    }
}
