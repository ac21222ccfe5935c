//! Plans: a pipeline spec checked and typed before anything runs (kinds, params, ports, port
//! types, cycles, unconnected inputs, duplicate ids), as immutable data.

use std::collections::BTreeMap;
use std::fmt;

use super::registry::{build_stage, known_kinds, BuildError, DynStage};
use super::spec::{ErrorStrategy, Keep, PipelineSpec, Pos, Source};

/// A checked node.
pub struct PlanNode {
    /// The node id.
    pub id: String,
    /// The built stage.
    pub stage: Box<dyn DynStage>,
    /// For each input port (in the stage's order): `(producer node index, its output port)`.
    pub inputs: Vec<(usize, usize)>,
    /// Worker threads.
    pub workers: usize,
    /// Failure handling.
    pub error_strategy: ErrorStrategy,
    /// Checkpoint retention.
    pub keep: Keep,
    /// Where the node is declared.
    pub pos: Pos,
}

/// A checked pipeline, nodes in topological order.
pub struct Plan {
    /// The file it came from.
    pub source: Source,
    /// Nodes, producers before consumers.
    pub nodes: Vec<PlanNode>,
    /// blake3 over every node's id, kind, version, canonical params and inputs.
    pub digest: String,
}

impl Plan {
    /// Indices of the nodes whose outputs no node consumes.
    pub fn sinks(&self) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&i| {
                !self
                    .nodes
                    .iter()
                    .any(|n| n.inputs.iter().any(|&(p, _)| p == i))
            })
            .collect()
    }
}

/// A pipeline that cannot run, with where and why.
#[derive(Debug)]
pub struct PlanError {
    /// The pipeline file.
    pub file: String,
    /// Where in it.
    pub pos: Pos,
    /// What is wrong, and what to do.
    pub message: String,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file, self.pos.line, self.pos.col, self.message
        )
    }
}

impl std::error::Error for PlanError {}

/// A `--set node.param=value` override.
#[derive(Clone, Debug)]
pub struct Override {
    /// Node id.
    pub node: String,
    /// Top-level param name.
    pub param: String,
    /// RON value text.
    pub value: String,
}

impl Override {
    /// Parses `node.param=value`.
    ///
    /// # Errors
    /// A malformed override.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (lhs, value) = s
            .split_once('=')
            .ok_or_else(|| format!("--set `{s}`: expected node.param=value"))?;
        let (node, param) = lhs
            .split_once('.')
            .ok_or_else(|| format!("--set `{s}`: expected node.param=value"))?;
        if node.is_empty() || param.is_empty() || value.is_empty() {
            return Err(format!("--set `{s}`: expected node.param=value"));
        }
        Ok(Self {
            node: node.trim().into(),
            param: param.trim().into(),
            value: value.trim().into(),
        })
    }
}

/// Splits a RON struct `(a: 1, b: (x: 2))` into top-level `(name, value)` text pairs.
pub fn split_struct(text: &str) -> Option<Vec<(String, String)>> {
    let t = text.trim();
    let inner = t.strip_prefix('(')?.strip_suffix(')')?;
    let mut fields = Vec::new();
    let (mut depth, mut in_str, mut start) = (0i32, false, 0usize);
    let bytes = inner.as_bytes();
    let mut push = |piece: &str| -> Option<()> {
        if piece.trim().is_empty() {
            return Some(());
        }
        let (k, v) = piece.split_once(':')?;
        fields.push((k.trim().to_string(), v.trim().to_string()));
        Some(())
    };
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'"' if i == 0 || bytes[i - 1] != b'\\' => in_str = !in_str,
            b'(' | b'[' | b'{' if !in_str => depth += 1,
            b')' | b']' | b'}' if !in_str => depth -= 1,
            b',' if !in_str && depth == 0 => {
                push(&inner[start..i])?;
                start = i + 1;
            }
            _ => {}
        }
        i += 1;
    }
    push(&inner[start..])?;
    Some(fields)
}

/// How a RON error is labelled: `syntax` when the text is not well-formed RON, `invalid
/// pipeline` when it is well-formed but not a `Pipeline(..)` as symflow reads it (a field
/// missing, unknown or repeated, a value of the wrong type or length, an unknown variant).
fn ron_error_kind(code: &ron::Error) -> &'static str {
    use ron::Error as E;
    match code {
        E::Message(_)
        | E::InvalidValueForType { .. }
        | E::ExpectedDifferentLength { .. }
        | E::NoSuchEnumVariant { .. }
        | E::NoSuchStructField { .. }
        | E::MissingStructField { .. }
        | E::DuplicateStructField { .. }
        | E::ExpectedDifferentStructName { .. } => "invalid pipeline",
        _ => "syntax",
    }
}

fn err(source: &Source, pos: Pos, message: String) -> PlanError {
    PlanError {
        file: source.name.clone(),
        pos,
        message,
    }
}

/// Parses and checks a pipeline file's text, applying `overrides`.
///
/// # Errors
/// The first problem found, with its position and what to do.
pub fn plan(
    source: Source,
    overrides: &[Override],
    default_workers: usize,
) -> Result<Plan, PlanError> {
    let spec: PipelineSpec = super::spec::ron_options()
        .from_str(&source.text)
        .map_err(|e| {
            let pos = Pos {
                line: e.span.start.line,
                col: e.span.start.col,
            };
            err(
                &source,
                pos,
                format!("{}: {}", ron_error_kind(&e.code), e.code),
            )
        })?;
    if spec.version != 1 {
        return Err(err(
            &source,
            Pos { line: 1, col: 1 },
            format!(
                "unsupported pipeline version {} (this symflow reads version 1)",
                spec.version
            ),
        ));
    }
    // Ordered maps and plain vectors only: planning the same text twice takes the same
    // branches (a `HashMap`'s random seed would not; the fuzzer reads that as new coverage).
    let mut index = BTreeMap::new();
    for (i, n) in spec.nodes.iter().enumerate() {
        if index.insert(n.id.clone(), i).is_some() {
            // The second declaration's position.
            let mut count = 0;
            let needle = format!("\"{}\"", n.id);
            let mut pos = source.node_pos(&n.id);
            for (off, _) in source.text.match_indices(&needle) {
                count += 1;
                if count == 2 {
                    pos = source.pos_of(off);
                }
            }
            return Err(err(
                &source,
                pos,
                format!("duplicate node id `{}`; ids must be unique", n.id),
            ));
        }
    }
    for o in overrides {
        if !index.contains_key(&o.node) {
            return Err(err(
                &source,
                Pos { line: 1, col: 1 },
                format!(
                    "--set {}.{}: no node `{}` (nodes: {})",
                    o.node,
                    o.param,
                    o.node,
                    spec.nodes
                        .iter()
                        .map(|n| n.id.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    }
    // Build stages.
    let mut built = Vec::with_capacity(spec.nodes.len());
    for n in &spec.nodes {
        let pos = source.node_pos(&n.id);
        let kind_pos = source.pos_after_node(&n.id, &format!("\"{}\"", n.kind));
        let mut stage = match build_stage(&n.kind, n.params.as_deref()) {
            None => {
                return Err(err(
                    &source,
                    kind_pos,
                    format!(
                        "unknown stage kind `{}` (known kinds: {})",
                        n.kind,
                        known_kinds()
                    ),
                ))
            }
            Some(Err(e)) => {
                return Err(params_error(&source, &n.id, &e, None, n.params.as_deref()))
            }
            Some(Ok(s)) => s,
        };
        let mine: Vec<&Override> = overrides.iter().filter(|o| o.node == n.id).collect();
        if !mine.is_empty() {
            let mut fields = split_struct(stage.canonical_params()).unwrap_or_default();
            for o in &mine {
                match fields.iter_mut().find(|(k, _)| *k == o.param) {
                    Some(f) => f.1 = o.value.clone(),
                    None => fields.push((o.param.clone(), o.value.clone())),
                }
            }
            let text = format!(
                "({})",
                fields
                    .iter()
                    .map(|(k, v)| format!("{k}: {v}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            let raw = ron::value::RawValue::from_boxed_ron(text.into_boxed_str())
                .map_err(|e| err(&source, pos, format!("--set on `{}`: {}", n.id, e.code)))?;
            stage = match build_stage(&n.kind, Some(&raw)) {
                Some(Ok(s)) => s,
                Some(Err(e)) => return Err(params_error(&source, &n.id, &e, Some(&mine), None)),
                None => unreachable!("kind checked above"),
            };
        }
        built.push(stage);
    }
    // Wire inputs: resolve references first (structure), then cycles, then types.
    let mut inputs = vec![Vec::new(); spec.nodes.len()];
    let mut pending_types = Vec::new(); // (node, port index, producer, output, reference)
    let mut unconnected = Vec::new();
    for (i, n) in spec.nodes.iter().enumerate() {
        let ports = built[i].inputs();
        for name in n.inputs.keys() {
            if !ports.iter().any(|p| p.name == name) {
                let known = if ports.is_empty() {
                    "none".to_string()
                } else {
                    ports.iter().map(|p| p.name).collect::<Vec<_>>().join(", ")
                };
                return Err(err(
                    &source,
                    source.pos_after_node(&n.id, &format!("\"{name}\"")),
                    format!(
                        "node `{}` ({}) has no input port `{name}` (its inputs: {known})",
                        n.id, n.kind
                    ),
                ));
            }
        }
        for (pi, port) in ports.iter().enumerate() {
            let Some(reference) = n.inputs.get(port.name) else {
                unconnected.push((i, pi));
                continue;
            };
            let rpos = source.pos_after_node(&n.id, &format!("\"{reference}\""));
            let Some((target, out)) = reference.split_once('.') else {
                return Err(err(
                    &source,
                    rpos,
                    format!(
                        "input `{}` of node `{}`: `{reference}` is not of the form `node.port`",
                        port.name, n.id
                    ),
                ));
            };
            let Some(&t) = index.get(target) else {
                return Err(err(
                    &source,
                    rpos,
                    format!(
                        "input `{}` of node `{}` refers to unknown node `{target}`",
                        port.name, n.id
                    ),
                ));
            };
            let outs = built[t].outputs();
            let Some(o) = outs.iter().position(|p| p.name == out) else {
                let known = outs.iter().map(|p| p.name).collect::<Vec<_>>().join(", ");
                return Err(err(
                    &source,
                    rpos,
                    format!(
                        "node `{target}` ({}) has no output port `{out}` (its outputs: {known})",
                        built[t].kind()
                    ),
                ));
            };
            inputs[i].push((t, o));
            pending_types.push((i, pi, t, o, reference.clone(), rpos));
        }
    }
    // Topological order (Kahn); a leftover means a cycle, which we name.
    let n_nodes = spec.nodes.len();
    let mut indegree: Vec<usize> = inputs.iter().map(Vec::len).collect();
    let mut order = Vec::with_capacity(n_nodes);
    let mut ready: Vec<usize> = (0..n_nodes).filter(|&i| indegree[i] == 0).collect();
    while let Some(i) = ready.first().copied() {
        ready.remove(0);
        order.push(i);
        for (j, ins) in inputs.iter().enumerate() {
            for &(p, _) in ins {
                if p == i {
                    indegree[j] -= 1;
                    if indegree[j] == 0 {
                        ready.push(j);
                    }
                }
            }
        }
    }
    if order.len() < n_nodes {
        let mut cur = (0..n_nodes)
            .find(|i| !order.contains(i))
            .expect("a node outside the order");
        let mut path = vec![cur];
        loop {
            cur = inputs[cur]
                .iter()
                .map(|&(p, _)| p)
                .find(|p| !order.contains(p))
                .expect("cycle member has a cyclic input");
            if let Some(k) = path.iter().position(|&x| x == cur) {
                let mut cycle: Vec<&str> = path[k..]
                    .iter()
                    .rev()
                    .map(|&x| spec.nodes[x].id.as_str())
                    .collect();
                cycle.push(cycle[0]);
                let first = spec.nodes[path[k]].id.clone();
                return Err(err(
                    &source,
                    source.node_pos(&first),
                    format!(
                        "the pipeline has a cycle: {}; remove one of its edges",
                        cycle.join(" -> ")
                    ),
                ));
            }
            path.push(cur);
        }
    }
    for (i, pi, t, o, reference, rpos) in pending_types {
        let (port, n) = (built[i].inputs()[pi], &spec.nodes[i]);
        let given = built[t].outputs()[o].kind;
        if given != port.kind {
            return Err(err(&source, rpos, format!("type mismatch: input `{}` of node `{}` takes {}, but `{reference}` gives {given}", port.name, n.id, port.kind)));
        }
    }
    if let Some(&(i, pi)) = unconnected.first() {
        let (port, n) = (built[i].inputs()[pi], &spec.nodes[i]);
        return Err(err(&source, source.node_pos(&n.id), format!("input `{}` of node `{}` ({}) is not connected; add `inputs: {{\"{}\": \"NODE.PORT\"}}`", port.name, n.id, n.kind, port.name)));
    }
    if !built.iter().any(|s| s.inputs().is_empty()) {
        return Err(err(
            &source,
            Pos { line: 1, col: 1 },
            "the pipeline has no source node (e.g. kind \"load\")".into(),
        ));
    }
    // Assemble in topological order.
    let mut new_index = vec![0; n_nodes];
    for (new, &old) in order.iter().enumerate() {
        new_index[old] = new;
    }
    let mut slots: Vec<Option<Box<dyn DynStage>>> = built.into_iter().map(Some).collect();
    let mut nodes = Vec::with_capacity(n_nodes);
    let mut hasher = blake3::Hasher::new();
    for &old in &order {
        let n = &spec.nodes[old];
        let stage = slots[old].take().expect("each node once");
        let ins: Vec<(usize, usize)> = inputs[old]
            .iter()
            .map(|&(p, o)| (new_index[p], o))
            .collect();
        hasher.update(
            format!(
                "{}\0{}\0{}\0{}\0{:?}\n",
                n.id,
                stage.kind(),
                stage.version(),
                stage.canonical_params(),
                n.inputs
            )
            .as_bytes(),
        );
        nodes.push(PlanNode {
            id: n.id.clone(),
            stage,
            inputs: ins,
            workers: n.workers.unwrap_or(default_workers).max(1),
            error_strategy: n.error_strategy.unwrap_or_default(),
            keep: n.keep.unwrap_or_default(),
            pos: source.node_pos(&n.id),
        });
    }
    Ok(Plan {
        source,
        nodes,
        digest: hasher.finalize().to_hex().to_string(),
    })
}

/// A params error at its place: inside the params block as written (`block`, the node's raw
/// params) when RON gave a position there, else at `params`, else (after `--set`, whose
/// spliced text is nowhere in the file) at the node.
fn params_error(
    source: &Source,
    id: &str,
    e: &BuildError,
    overrides: Option<&[&Override]>,
    block: Option<&ron::value::RawValue>,
) -> PlanError {
    let node_pos = source.node_pos(id);
    match e {
        BuildError::Deserialize(msg, at) => {
            let pos = match (overrides, at) {
                (None, Some((line, col))) => block
                    .and_then(|b| source.pos_in_block(id, b.get_ron(), *line, *col))
                    .unwrap_or_else(|| source.pos_after_node(id, "params")),
                _ => node_pos,
            };
            let via = if overrides.is_some() {
                " (after --set)"
            } else {
                ""
            };
            err(source, pos, format!("params of node `{id}`{via}: {msg}"))
        }
        BuildError::Invalid(msg) => err(
            source,
            source.pos_after_node(id, "params"),
            format!("node `{id}`: {msg}"),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::{plan, split_struct, Source};

    fn message(text: &str) -> String {
        let source = Source {
            name: "t.ron".into(),
            text: text.into(),
        };
        match plan(source, &[], 1) {
            Err(e) => e.message,
            Ok(_) => panic!("{text:?} planned"),
        }
    }

    #[test]
    fn labels_malformed_ron_as_syntax_and_wrong_fields_as_invalid_pipeline() {
        for text in [
            "Pipeline(version: 1, nodes: [",
            "Pipeline(version: 1,, nodes: [])",
        ] {
            let m = message(text);
            assert!(m.starts_with("syntax: "), "{text:?} gave {m:?}");
        }
        for (text, says) in [
            ("Pipeline(version: 1, nodes: [], bogus: 3)", "bogus"),
            ("Pipeline(nodes: [])", "version"),
            ("Pipeline(version: 1, version: 1, nodes: [])", "version"),
        ] {
            let m = message(text);
            assert!(
                m.starts_with("invalid pipeline: ") && m.contains(says),
                "{text:?} gave {m:?}"
            );
        }
    }

    #[test]
    fn splits_nested_structs() {
        let f = split_struct("(k:100,mass:Lumped,inner:(a:1,b:\"x,y\"),list:[1,2])").unwrap();
        assert_eq!(
            f.iter().map(|(k, _)| k.as_str()).collect::<Vec<_>>(),
            ["k", "mass", "inner", "list"]
        );
        assert_eq!(f[2].1, "(a:1,b:\"x,y\")");
    }
}
