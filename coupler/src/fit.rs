//! The least-squares line the run summaries and the benchmarks fit: the
//! early spreading law (`wetting`), the meniscus's final rate (`tip`) and
//! the scaling benchmark's log-log slopes (`bench::scaling`).

/// The least-squares slope of y against x over the pairs `(x, y)`; None
/// for fewer than two distinct x.
pub fn slope(points: impl IntoIterator<Item = (f64, f64)>) -> Option<f64> {
    let p: Vec<(f64, f64)> = points.into_iter().collect();
    let n = p.len() as f64;
    let (mx, my) = (p.iter().map(|q| q.0).sum::<f64>() / n, p.iter().map(|q| q.1).sum::<f64>() / n);
    let sxx: f64 = p.iter().map(|q| (q.0 - mx).powi(2)).sum();
    let sxy: f64 = p.iter().map(|q| (q.0 - mx) * (q.1 - my)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slope_of_a_line_is_its_slope() {
        let s = slope((0..5).map(|i| (i as f64, 3.0 - 0.5 * i as f64))).unwrap();
        assert!((s + 0.5).abs() < 1e-14, "{s}");
        // Scatter about the line leaves its least-squares slope.
        let s = slope([(0.0, 0.1), (1.0, 0.9), (2.0, 2.1), (3.0, 2.9)]).unwrap();
        assert!((s - 0.96).abs() < 1e-12, "{s}");
        assert_eq!(slope([(1.0, 2.0), (1.0, 3.0)]), None);
        assert_eq!(slope([]), None);
    }
}
