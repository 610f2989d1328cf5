//! The convex hull of planar points (Andrew's monotone chain).

/// Twice the signed area of the triangle (o, a, b): positive when o → a → b turns left.
fn cross(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// One chain of the hull over `sorted` points: each kept point turns strictly left.
fn chain(sorted: impl Iterator<Item = [f64; 2]>, out: &mut Vec<[f64; 2]>) {
    let start = out.len();
    for p in sorted {
        while out.len() >= start + 2 && cross(out[out.len() - 2], out[out.len() - 1], p) <= 0.0 {
            out.pop();
        }
        out.push(p);
    }
    out.pop();
}

/// The vertices of the convex hull of finite planar points, counter-clockwise from the
/// lowest-x (then lowest-y) point; duplicates and collinear boundary points are dropped.
/// Fewer than 3 distinct points come back as they are (sorted, deduplicated); collinear
/// points give the two ends of their segment.
pub fn planar_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut sorted = points.to_vec();
    sorted.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    sorted.dedup();
    if sorted.len() < 3 {
        return sorted;
    }
    let mut hull = Vec::with_capacity(sorted.len() + 1);
    chain(sorted.iter().copied(), &mut hull);
    chain(sorted.iter().rev().copied(), &mut hull);
    hull
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn square_drops_interior_and_collinear_points() {
        let points = [
            [1.0, 1.0],
            [0.0, 0.0],
            [0.5, 0.5],
            [2.0, 0.0],
            [1.0, 0.0],
            [2.0, 2.0],
            [2.0, 1.0],
            [0.0, 2.0],
            [0.0, 1.0],
            [1.0, 2.0],
        ];
        let hull = planar_hull(&points);
        assert_eq!(hull, vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
    }

    #[test]
    fn triangle_is_counter_clockwise() {
        let hull = planar_hull(&[[0.0, 1.0], [1.0, 0.0], [-1.0, 0.0]]);
        assert_eq!(hull, vec![[-1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    }

    #[test]
    fn fewer_than_three_points() {
        assert!(planar_hull(&[]).is_empty());
        assert_eq!(planar_hull(&[[3.0, 4.0]]), vec![[3.0, 4.0]]);
        assert_eq!(planar_hull(&[[1.0, 0.0], [0.0, 0.0]]), vec![[0.0, 0.0], [1.0, 0.0]]);
    }

    #[test]
    fn duplicates_count_once() {
        let hull = planar_hull(&[[0.0, 0.0], [0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(hull, vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
        assert_eq!(planar_hull(&[[2.0, 2.0]; 5]), vec![[2.0, 2.0]]);
        assert_eq!(
            planar_hull(&[[0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [2.0, 2.0]]),
            vec![[0.0, 0.0], [2.0, 2.0]]
        );
    }

    fn on_segment(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
        cross(a, b, p) == 0.0
            && p[0] >= a[0].min(b[0])
            && p[0] <= a[0].max(b[0])
            && p[1] >= a[1].min(b[1])
            && p[1] <= a[1].max(b[1])
    }

    fn in_triangle(a: [f64; 2], b: [f64; 2], c: [f64; 2], p: [f64; 2]) -> bool {
        let signs = [cross(a, b, p), cross(b, c, p), cross(c, a, p)];
        cross(a, b, c) != 0.0 && (signs.iter().all(|&s| s >= 0.0) || signs.iter().all(|&s| s <= 0.0))
    }

    proptest! {
        /// Brute force: every input point lies left of or on every hull edge, every hull vertex
        /// is an input point, and every turn is strictly left (convex, counter-clockwise).
        #[test]
        fn hull_bounds_every_point(raw in proptest::collection::vec((-8i32..8, -8i32..8), 3..24)) {
            let points: Vec<[f64; 2]> = raw.iter().map(|&(x, y)| [f64::from(x), f64::from(y)]).collect();
            let hull = planar_hull(&points);
            let k = hull.len();
            prop_assume!(k >= 3);
            for (i, &a) in hull.iter().enumerate() {
                prop_assert!(points.contains(&a));
                let b = hull[(i + 1) % k];
                prop_assert!(cross(a, b, hull[(i + 2) % k]) > 0.0);
                for &p in &points {
                    prop_assert!(cross(a, b, p) >= 0.0);
                }
            }
            // Carathéodory: a point is a hull vertex exactly when no closed segment or
            // triangle of other points holds it.
            let distinct: Vec<[f64; 2]> = {
                let mut d = points.clone();
                d.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
                d.dedup();
                d
            };
            for &p in &distinct {
                let rest: Vec<[f64; 2]> = distinct.iter().copied().filter(|&q| q != p).collect();
                let held = rest.iter().enumerate().any(|(i, &a)| {
                    rest[i + 1..].iter().enumerate().any(|(j, &b)| {
                        on_segment(a, b, p)
                            || rest[i + j + 2..].iter().any(|&c| in_triangle(a, b, c, p))
                    })
                });
                prop_assert_eq!(hull.contains(&p), !held);
            }
        }
    }
}
