//! Irvine's elastic catenary against published numbers: the fully suspended cases of MoorPy's
//! catenary test suite (NREL MoorPy, `tests/test_catenary.py`, https://github.com/NREL/MoorPy;
//! M. Hall et al., "MoorPy: Quasi-Static Mooring Analysis in Python", NREL 2021,
//! doi:10.11578/dc.20210726.1), whose solver is adapted from J. Jonkman's FAST v7 catenary
//! routine. Only the inputs and the expected end forces are taken; the cases with seabed
//! contact (LBot > 0) or negative weight (buoyant lines) are outside this model and left out.
//!
//! MoorPy's line runs from the anchor A (the lower end, this project's platform end, s = 0) to
//! the fairlead B at (XF, ZF); (fAH, fAV) and (fBH, fBV) are the forces of the line on A and B.
//! Here (fx, fz) is the force of the support on the line at the upper end, so fx = −fBH,
//! fz = −fBV, and the line pulls the lower end with (fx, fz − w·L0) = (fAH, fAV).

use cdpr::cables::{catenary, solve_catenary};

/// (XF, ZF, L, EA, w) and the expected (fAH, fAV, fBH, fBV), from MoorPy's `indata`/`desired`.
const CASES: [([f64; 5], [f64; 4]); 5] = [
    (
        [400.0, 200.0, 500.0, 7510000000000.0, 200.0],
        [
            43694.580989249596,
            -22365.599350216216,
            -43694.580989249596,
            -77634.40064978378,
        ],
    ),
    (
        [89.9, 59.2, 130.0, 751000000.0, 881.05],
        [
            31373.229006023103,
            -26650.341270116318,
            -31373.229006023103,
            -87886.15872988368,
        ],
    ),
    // Near-taut cases, published to six digits. MoorPy's middle one (L equal to the chord, its
    // "hardest") is left out: its expected forces have fAV = −fBV, so they carry no weight (a
    // taut-line result, not an elastic catenary); `the_exactly_taut_case_carries_its_weight`
    // checks this model there instead.
    (
        [
            246.22420940032947,
            263.55766330843164,
            360.63566262396927 - 0.01,
            700e6,
            3.08735,
        ],
        [71116.8, 75567.3, -71116.8, -76680.6],
    ),
    (
        [
            246.22420940032947,
            263.55766330843164,
            360.63566262396927 + 0.01,
            700e6,
            3.08735,
        ],
        [46077.1, 48765.2, -46077.1, -49878.6],
    ),
    (
        [
            119.3237383002058,
            52.49668849178113,
            130.36140355177318,
            700000000.0,
            34.91060469991227,
        ],
        [72694.145, 29715.173, -72694.145, -34266.168],
    ),
];

#[test]
fn catenary_reproduces_moorpy_test_cases() {
    for (k, ([x, z, l0, ea, w], [fah, fav, fbh, fbv])) in CASES.iter().enumerate() {
        let (fx, fz, ok) = solve_catenary(*l0, *x, *z, 1.0 / ea, *w, None);
        assert!(ok, "case {k}: no convergence");
        // The solution closes the span (an identity, independent of the reference).
        let (cx, cz, _) = catenary(fx, fz, *l0, 1.0 / ea, *w);
        assert!(
            (cx - x).abs() < 1e-9 * x && (cz - z).abs() < 1e-9 * x.max(*z),
            "case {k}"
        );
        let got = [fx, fz - w * l0, -fx, -fz];
        let expected = [*fah, *fav, *fbh, *fbv];
        let scale = expected.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // MoorPy asserts rtol 1e-5 on its own solution (its Tol 1e-4).
        let rtol = 1e-5;
        let worst = got
            .iter()
            .zip(&expected)
            .map(|(g, e)| (g - e).abs() / scale)
            .fold(0.0, f64::max);
        println!("case {k}: max relative difference {worst:.1e}");
        for (g, e) in got.iter().zip(&expected) {
            assert!(
                (g - e).abs() <= rtol * scale,
                "case {k}: {got:?} vs {expected:?} ({:e} relative)",
                (g - e).abs() / scale
            );
        }
    }
}

#[test]
fn the_exactly_taut_case_carries_its_weight() {
    let (x, z, l0, ea, w) = (
        246.22420940032947,
        263.55766330843164,
        360.63566262396927,
        700e6,
        3.08735,
    );
    let (fx, fz, ok) = solve_catenary(l0, x, z, 1.0 / ea, w, None);
    assert!(ok);
    let (cx, cz, _) = catenary(fx, fz, l0, 1.0 / ea, w);
    assert!((cx - x).abs() < 1e-9 && (cz - z).abs() < 1e-9);
    // The published (fAV, fBV) = (60803.4, −60803.4) sum to 0 instead of the weight
    // w·L0 = 1113 N; the horizontal force agrees with the published one to 3 %.
    assert!((fx - 56804.6).abs() / 56804.6 < 0.03, "{fx}");
}
