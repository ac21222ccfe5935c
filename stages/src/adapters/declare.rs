//! `stage!`: the part every options-driven adapter has in common, written once.
//!
//! An adapter whose state is its params struct gives the macro its kind, version, ports and
//! one-line doc, and writes the two functions it names:
//! - `check: fn(&mut Params) -> Result<(), ParamsError>`, at plan time: refuse bad values
//!   (or normalize them);
//! - `compute: fn(&Params, &In1, &In2, …, &StageCtx<'_>) -> Result<Out, StageError>`, per
//!   item: the inputs arrive as the payloads of their ports' kinds, in port order, and the
//!   one output is wrapped as its port's kind.
//!
//! The macro writes the struct, the [`crate::stage::Stage`] impl, the port checks (an input
//! of the wrong kind is an internal error naming the port) and the output wrapping.

/// Declares `pub struct $name { opts: $params }` and its `Stage` impl (see the module doc):
/// `stage!(Name(Params) = "kind" v1, [port: Kind, …] -> out: Kind, check, compute, "doc");`
macro_rules! stage {
    (
        $(#[$meta:meta])*
        $name:ident($params:ty) = $kind:literal v $version:literal,
        [$($in:ident: $in_kind:ident),*] -> $out:ident: $out_kind:ident,
        $check:path, $compute:path, $doc:literal $(,)?
    ) => {
        $(#[$meta])*
        pub struct $name {
            opts: $params,
        }

        impl $crate::stage::Stage for $name {
            const KIND: &'static str = $kind;
            const VERSION: u32 = $version;
            const DOC: &'static str = $doc;
            const INPUTS: &'static [$crate::stage::Port] = &[$(
                $crate::stage::Port::new(stringify!($in), $crate::stage::ArtifactKind::$in_kind)
            ),*];
            const OUTPUTS: &'static [$crate::stage::Port] = &[$crate::stage::Port::new(
                stringify!($out),
                $crate::stage::ArtifactKind::$out_kind,
            )];
            type Params = $params;

            fn new(mut opts: $params) -> Result<Self, $crate::stage::ParamsError> {
                $check(&mut opts)?;
                Ok(Self { opts })
            }

            fn run(
                &self,
                inputs: &[&$crate::stage::Artifact],
                cx: &$crate::stage::StageCtx<'_>,
            ) -> Result<Vec<$crate::stage::Artifact>, $crate::stage::StageError> {
                let mut at = 0..;
                $(let $in = $crate::input!(inputs, at.next().unwrap(), $in_kind, stringify!($in));)*
                let out = $compute(&self.opts, $($in,)* cx)?;
                Ok(vec![$crate::stage::Artifact::$out_kind(out)])
            }
        }
    };
}
