//! The vocabulary of voting: its options, the groups it finds and its outcome, shared by
//! the grouping (`group.rs`) and the seeded partial symmetries (`seeded.rs`).

use serde::{Deserialize, Serialize};

use super::candidates::CandidatePair;

/// Parameters of `vote`. Distances are fractions of the biharmonic diameter.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct VoteOptions {
    /// Descriptor-nearest partners considered per sample.
    pub per_sample: usize,
    /// Descriptor threshold, a multiple of the median nearest descriptor distance. 6 by
    /// default (3 before issue 29): the mirror halves of a less isometric object (SHREC'07's
    /// different objects, not poses of one) differ in their signatures by more than a
    /// posed body's do, and a looser threshold admits their pairs; on the five sets of
    /// poses it changes no mean by more than 0.5 % (`docs/sensitivity.md`, ×0.5 and ×2
    /// rows).
    pub descriptor_threshold: f64,
    /// Pairs closer than this are near-identity and excluded.
    pub min_separation: f64,
    /// Tolerance ε of the distance criterion.
    pub eps: f64,
    /// A pair is kept when its support is at least this fraction of the largest support.
    pub min_support: f64,
    /// A pair joins a group when it is consistent with this fraction of its members.
    pub consistency: f64,
    /// Groups with fewer pairs are dropped.
    pub min_pairs: usize,
    /// At most this many symmetries.
    pub max_symmetries: usize,
    /// Pairs of a partial group closer than this (both ends) belong to one component
    /// (`Spectral` grouping).
    pub link_radius: f64,
    /// How partial symmetries are found after the global group.
    pub partial: PartialGrouping,
    /// `Seeded`: an extremity has the largest mean distance to the samples within this radius.
    pub extremity_radius: f64,
    /// `Seeded`: a partial pair's signatures may differ by this multiple of the candidates'
    /// descriptor cut (the parts of a shape are less alike than its two mirror halves).
    pub partial_descriptor_factor: f64,
    /// `Seeded`: growth reaches samples within this multiple of the median distance between
    /// neighbouring samples of a pair end.
    pub reach: f64,
    /// `Seeded`: a seed agreeing with this fraction of the global group's pairs is part of the
    /// global symmetry and skipped.
    pub global_agreement: f64,
    /// `Seeded`: a grown group that this fraction of the global group's pairs agree with (each
    /// with half of its pairs) may be the global symmetry seen from one part, where the global
    /// group went wrong elsewhere: together with those pairs it becomes a further global
    /// candidate (its map is made like the first's, and `characterize` keeps the better one as
    /// id 0). 0 turns this off. At 0.15, SHREC'07 3 (whose global group keeps only 6 of 34
    /// pairs agreeing with the arms' reflection) is mapped; at 0.5 it was not.
    pub merge_global: f64,
    /// `Seeded`: at most this many further global candidates (each costs one more global map).
    pub max_global_candidates: usize,
    /// `Seeded`: also report each part of a grown group that holds several seeds (the
    /// front↔back correspondence of a cat's left legs that runs on into its right legs
    /// gives one partial symmetry per leg pair besides the whole).
    pub split_seeds: bool,
    /// `Seeded`: after the first group, further spectral extractions of the pairs it left
    /// become global candidates when they hold at least this fraction of its pairs and are
    /// not the first symmetry again (a table's second mirror, an octopus' further
    /// reflections); 0: off. From 0.15 to 0.6 the SHREC'07 rotation-orbit landmarks sent
    /// within their orbit by some symmetry go from 91 to 95 of 96 and no dataset's mean
    /// moves (`docs/sensitivity.md`); each further group costs one more global map, so the
    /// default is the largest of those (13 more global maps over the 83 shared shapes at
    /// 0.6, 62 at 0.3): a second mirror is about as well supported as the first.
    pub second_global: f64,
}

/// How `vote` finds partial symmetries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum PartialGrouping {
    /// Correspondences grown from pairs of extremities with alike signatures (one partial
    /// symmetry per seed not already covered).
    Seeded,
    /// Further spectral extractions of the kept pairs, split into spatial components.
    Spectral,
}

impl Default for VoteOptions {
    fn default() -> Self {
        Self {
            per_sample: 6,
            descriptor_threshold: 6.0,
            min_separation: 0.05,
            eps: 0.04,
            min_support: 0.05,
            consistency: 0.8,
            min_pairs: 3,
            max_symmetries: 8,
            link_radius: 0.15,
            partial: PartialGrouping::Seeded,
            extremity_radius: 0.1,
            partial_descriptor_factor: 1.5,
            reach: 3.0,
            global_agreement: 0.5,
            merge_global: 0.15,
            max_global_candidates: 2,
            split_seeds: true,
            second_global: 0.6,
        }
    }
}

/// One detected symmetry, as pairs of vertices.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VoteGroup {
    /// The candidate global symmetry (the first group, unsplit).
    pub global: bool,
    /// Vertex pairs `[x, x′]`.
    pub pairs: Vec<[u32; 2]>,
    /// Sum of the members' supports.
    pub support: u32,
}

/// The outcome of voting.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Votes {
    /// The samples voted over (vertex ids).
    pub samples: Vec<u32>,
    /// Every candidate pair with its support.
    pub candidates: Vec<CandidatePair>,
    /// Symmetries, the global candidate first, then partial ones by support.
    pub groups: Vec<VoteGroup>,
    /// Absolute ε used (biharmonic units).
    pub eps: f64,
    /// Diameter used (biharmonic units).
    pub diameter: f64,
}

/// Voting failed.
#[derive(Debug, thiserror::Error)]
pub enum VoteError {
    /// The inputs disagree.
    #[error("{0}")]
    Mismatch(String),
}
