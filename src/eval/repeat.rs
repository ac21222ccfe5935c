//! Repeatability of extracted symmetric components under perturbation (Sipiran & Bustos 2012,
//! as used in the paper's §V-E): for components `S_X = {X_i}` on the null shape and `S_Y =
//! {Y_j}` on the perturbed one, carried back to `X` by the ground-truth vertex map (`X'_j`),
//! the overlap `O(X_i, X'_j) = A(X_i ∩ X'_j) / A(X_i ∪ X'_j)` with `A` the surface area (here
//! the lumped vertex areas of `X`), and the repeatability at overlap `o`: the fraction of the
//! `Y_j` whose best overlap `max_i O(X_i, X'_j)` exceeds `o`.

/// `O(a, b)` for vertex masks `a`, `b` (`(n_verts,)`) and vertex areas `area`; 0 when both
/// are empty.
pub fn overlap(a: &[bool], b: &[bool], area: &[f64]) -> f64 {
    let (mut inter, mut union) = (0.0, 0.0);
    for ((&x, &y), &w) in a.iter().zip(b).zip(area) {
        if x && y {
            inter += w;
        }
        if x || y {
            union += w;
        }
    }
    if union > 0.0 {
        inter / union
    } else {
        0.0
    }
}

/// The best overlap of each `y` component with any `x` component.
pub fn best_overlaps(x: &[Vec<bool>], y: &[Vec<bool>], area: &[f64]) -> Vec<f64> {
    y.iter()
        .map(|yj| x.iter().map(|xi| overlap(xi, yj, area)).fold(0.0, f64::max))
        .collect()
}

/// `(o, R(o))` for each `o` of `grid`: the fraction of `best` (best overlaps) above `o`.
/// `R` is 0 when there is no `Y` component.
pub fn repeatability_curve(best: &[f64], grid: &[f64]) -> Vec<(f64, f64)> {
    grid.iter()
        .map(|&o| {
            let r = if best.is_empty() {
                0.0
            } else {
                best.iter().filter(|&&b| b > o).count() as f64 / best.len() as f64
            };
            (o, r)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlap_is_intersection_over_union_of_areas() {
        let area = [1.0, 2.0, 3.0, 4.0];
        let a = [true, true, false, false];
        let b = [false, true, true, false];
        assert!((overlap(&a, &b, &area) - 2.0 / 6.0).abs() < 1e-15);
        assert_eq!(overlap(&a, &a, &area), 1.0);
        assert_eq!(overlap(&a, &[false, false, true, true], &area), 0.0);
        let best = best_overlaps(
            &[a.to_vec(), b.to_vec()],
            &[b.to_vec(), vec![false, false, false, true]],
            &area,
        );
        assert_eq!(best, vec![1.0, 0.0]);
        let curve = repeatability_curve(&best, &[0.0, 0.5, 1.0]);
        assert_eq!(curve, vec![(0.0, 0.5), (0.5, 0.5), (1.0, 0.0)]);
    }
}
