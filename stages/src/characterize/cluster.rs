//! Clustering in the 1-D symmetry space. Points are the off-diagonality scores; the metric is
//! `|s_a − s_b|`. In one dimension single-linkage clustering with a distance cut is exact and
//! simple: sort, and start a new cluster wherever consecutive scores differ by more than `gap`.
//! Cluster ids are numbered by increasing score (0 = the simplest symmetries).

/// Cluster id of each score, `(scores.len(),)`.
pub fn cluster_1d(scores: &[f64], gap: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..scores.len()).collect();
    order.sort_by(|&a, &b| scores[a].total_cmp(&scores[b]).then(a.cmp(&b)));
    let mut out = vec![0; scores.len()];
    let mut id = 0;
    for w in 0..order.len() {
        if w > 0 && scores[order[w]] - scores[order[w - 1]] > gap {
            id += 1;
        }
        out[order[w]] = id;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::cluster_1d;

    #[test]
    fn clusters_split_at_gaps_larger_than_the_cut_and_are_numbered_by_score() {
        let s = [0.80, 0.02, 0.05, 0.83, 0.40];
        assert_eq!(cluster_1d(&s, 0.1), vec![2, 0, 0, 2, 1]);
        assert_eq!(cluster_1d(&s, 1.0), vec![0; 5]);
        assert!(cluster_1d(&[], 0.1).is_empty());
    }
}
