//! Pipeline files as written (RON): nodes with kind, params, inputs and per-node options.
//! Parsed, not checked: [`super::plan`] turns a spec into a checked plan.

use std::collections::btree_map::Entry;
use std::collections::BTreeMap;

use serde::Deserialize;

/// What to do when a node fails on an item.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorStrategy {
    /// Stop admitting items; finish what runs; exit non-zero.
    #[default]
    Terminate,
    /// Skip the failed item downstream, go on with the others; exit non-zero at the end.
    KeepGoing,
    /// Try the node up to n more times, then terminate.
    Retry(u32),
}

/// Which checkpoints of a node to keep.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Keep {
    /// Checkpoint every output (default; resume and swap need it).
    #[default]
    All,
    /// Checkpoint only the nodes whose outputs nobody consumes.
    Final,
    /// Never checkpoint this node.
    None,
}

/// One node as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NodeSpec {
    /// Unique id (`"spec"`).
    pub id: String,
    /// Stage kind (`"eigs"`).
    pub kind: String,
    /// The stage's params, deserialized per kind at plan time.
    #[serde(default)]
    pub params: Option<Box<ron::value::RawValue>>,
    /// Input port → `"node.port"`. A port written twice is an error, not the last one kept.
    #[serde(default, deserialize_with = "unique_inputs")]
    pub inputs: BTreeMap<String, String>,
    /// Worker threads for this node.
    #[serde(default)]
    pub workers: Option<usize>,
    /// Failure handling.
    #[serde(default)]
    pub error_strategy: Option<ErrorStrategy>,
    /// Checkpoint retention.
    #[serde(default)]
    pub keep: Option<Keep>,
}

/// A node's `inputs` map, refusing a port given twice (serde's map would keep the last source
/// and drop the first without a word).
fn unique_inputs<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> Result<BTreeMap<String, String>, D::Error> {
    struct Inputs;
    impl<'de> serde::de::Visitor<'de> for Inputs {
        type Value = BTreeMap<String, String>;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a map of input port to \"node.port\"")
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            mut map: A,
        ) -> Result<Self::Value, A::Error> {
            let mut out = BTreeMap::new();
            while let Some((port, source)) = map.next_entry::<String, String>()? {
                match out.entry(port) {
                    Entry::Vacant(slot) => {
                        slot.insert(source);
                    }
                    Entry::Occupied(first) => {
                        return Err(serde::de::Error::custom(format!(
                            "input `{}` is given twice (\"{}\", then \"{source}\"); keep one",
                            first.key(),
                            first.get()
                        )));
                    }
                }
            }
            Ok(out)
        }
    }
    d.deserialize_map(Inputs)
}

/// A pipeline file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields, rename = "Pipeline")]
pub struct PipelineSpec {
    /// Format version (1).
    pub version: u32,
    /// The nodes.
    pub nodes: Vec<NodeSpec>,
}

/// A position in a pipeline file, 1-based.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Pos {
    /// Line.
    pub line: usize,
    /// Column.
    pub col: usize,
}

/// The source text of a pipeline, for positions in messages.
#[derive(Clone, Debug)]
pub struct Source {
    /// File name as given.
    pub name: String,
    /// The text.
    pub text: String,
}

impl Source {
    /// The position of byte `offset`.
    pub fn pos_of(&self, offset: usize) -> Pos {
        let before = &self.text[..offset.min(self.text.len())];
        let line = before.matches('\n').count() + 1;
        let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Pos { line, col }
    }

    /// The byte offset of node `id`'s declaration (its `id: "…"` string).
    fn node_offset(&self, id: &str) -> Option<usize> {
        let needle = format!("\"{id}\"");
        let mut from = 0;
        while let Some(i) = self.text[from..].find(&needle) {
            let at = from + i;
            let head = self.text[..at].trim_end();
            if head.ends_with(':') && head[..head.len() - 1].trim_end().ends_with("id") {
                return Some(at);
            }
            from = at + needle.len();
        }
        None
    }

    /// Where node `id` is declared (its `id: "…"` string), or the file start.
    pub fn node_pos(&self, id: &str) -> Pos {
        self.node_offset(id)
            .map_or(Pos { line: 1, col: 1 }, |at| self.pos_of(at))
    }

    /// The position of (`line`, `col`), both 1-based, inside `block`, a params block of node
    /// `id` as it stands in the file (a `RawValue` is a slice of the text it was read from):
    /// that position in the file. `None` when `block` is not found after the node's id.
    pub fn pos_in_block(&self, id: &str, block: &str, line: usize, col: usize) -> Option<Pos> {
        let start = self.node_offset(id).unwrap_or(0);
        let at = start + self.text[start..].find(block)?;
        let first = self.pos_of(at);
        Some(if line <= 1 {
            Pos {
                line: first.line,
                col: first.col + col.saturating_sub(1),
            }
        } else {
            Pos {
                line: first.line + line - 1,
                col,
            }
        })
    }

    /// Where `needle` first occurs after node `id`'s declaration.
    pub fn pos_after_node(&self, id: &str, needle: &str) -> Pos {
        let start = self
            .node_offset(id)
            .map_or(0, |at| self.text[..at].rfind('\n').map_or(0, |i| i + 1));
        match self.text[start..].find(needle) {
            Some(i) => self.pos_of(start + i),
            None => self.node_pos(id),
        }
    }
}

/// The RON options for pipeline files and params blocks: `implicit_some`, so that optional
/// fields are written as plain values (`degenerate_ratio: 1e-10`, not `Some(1e-10)`).
pub fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}
