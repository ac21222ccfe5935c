//! Correspondence-space voting (paper §III-F/G, after Xu et al. 2012): candidate symmetric
//! pairs of samples, their global distance support, and their grouping into symmetries.

mod candidates;
mod group;
mod seeded;
mod types;

pub use candidates::{candidate_pairs, support, CandidatePair, Criteria};
pub use group::vote;
pub use types::{PartialGrouping, VoteError, VoteGroup, VoteOptions, Votes};
