//! The discrete steady-state Kalman estimator with MATLAB `kalman` semantics
//! (thesis 6.14–6.21, with the discrete-time form of the thesis's gain (6.19)).
//!
//! Model: `x(t+1) = A x(t) + B u(t) + G w(t)`, `y(t) = C x(t) + H w(t) + v(t)`,
//! `E[wwᵀ] = Q`, `E[vvᵀ] = R`, `E[wvᵀ] = N`.
//!
//! | symbol | meaning |
//! |---|---|
//! | `R̄ = R + HN + NᵀHᵀ + HQHᵀ` | innovation noise covariance (6.20) |
//! | `N̄ = G(QHᵀ + N)` | process/measurement cross covariance (6.21) |
//! | `P` | steady-state one-step predictor covariance, solves the filter DARE |
//! | `L = (APCᵀ + N̄)(CPCᵀ + R̄)⁻¹` | predictor gain: `x̂(t+1|t) = Ax̂ + Bu + L(y − Cx̂)` |
//! | `M = PCᵀ(CPCᵀ + R̄)⁻¹` | innovation gain: `x̂(t|t) = x̂(t|t−1) + M(y − Cx̂(t|t−1))` |
//! | `Z = (I − MC)P(I − MC)ᵀ + MR̄Mᵀ` | filtered covariance |
//!
//! `P` solves `P = APAᵀ − (APCᵀ + N̄)(CPCᵀ + R̄)⁻¹(CPAᵀ + N̄ᵀ) + GQGᵀ`, i.e.
//! [`solve_dare`]`(Aᵀ, Cᵀ, GQGᵀ, R̄, N̄)`.
//!
//! The thesis writes the gain as `L = (PCᵀ + N̄)R̄⁻¹` (6.19), the continuous-time form;
//! [`thesis_literal_gain`] computes it so that its instability on the delay system can be
//! shown (see the tests).
#![allow(non_snake_case)]

use faer::prelude::*;
use faer::{Mat, MatRef, Side};

use crate::EstimationError;
use crate::dare::{check_finite, check_shape, check_symmetric, solve_dare};

/// A validated covariance matrix: square, finite, symmetric and positive semi-definite.
#[derive(Debug, Clone, PartialEq)]
pub struct Covariance {
    m: Mat<f64>,
}

impl Covariance {
    /// Validates `m` (units: the square of its variables' units).
    ///
    /// # Errors
    /// [`EstimationError::DimensionMismatch`] if not square, [`EstimationError::NonFinite`],
    /// [`EstimationError::NotSymmetric`], [`EstimationError::NotPositiveDefinite`] (kind
    /// `"semi-definite"`) if an eigenvalue is below `−1e-12·‖m‖`.
    pub fn new(m: MatRef<'_, f64>) -> Result<Self, EstimationError> {
        check_shape(m, "covariance", m.nrows(), m.nrows())?;
        check_finite(m, "covariance")?;
        check_symmetric(m, "covariance")?;
        if m.nrows() > 0 {
            let eig = m.self_adjoint_eigenvalues(Side::Lower).map_err(|_| {
                EstimationError::NotPositiveDefinite { input: "covariance", kind: "semi-definite" }
            })?;
            let scale = m.norm_l2();
            if eig.iter().any(|&e| e < -1e-12 * scale) {
                return Err(EstimationError::NotPositiveDefinite {
                    input: "covariance",
                    kind: "semi-definite",
                });
            }
        }
        Ok(Self { m: m.to_owned() })
    }

    /// A diagonal covariance from standard deviations (each finite and ≥ 0).
    ///
    /// # Errors
    /// [`EstimationError::NonFinite`] or [`EstimationError::OutOfRange`] for a negative one.
    pub fn from_std_devs(std_devs: &[f64]) -> Result<Self, EstimationError> {
        for &s in std_devs {
            if !s.is_finite() {
                return Err(EstimationError::NonFinite { input: "std_devs" });
            }
            if s < 0.0 {
                return Err(EstimationError::OutOfRange {
                    name: "std_devs",
                    value: s,
                    expected: "≥ 0",
                });
            }
        }
        let n = std_devs.len();
        Ok(Self { m: Mat::from_fn(n, n, |i, j| if i == j { std_devs[i].powi(2) } else { 0.0 }) })
    }

    /// The matrix.
    pub fn matrix(&self) -> MatRef<'_, f64> {
        self.m.as_ref()
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.m.nrows()
    }
}

/// The noise model of (6.14–6.15): `G`, `H`, `Q`, `R`, `N`.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseModel {
    g: Mat<f64>,
    h: Mat<f64>,
    q: Covariance,
    r: Covariance,
    n: Mat<f64>,
}

impl NoiseModel {
    /// `g`: n×w process-noise input, `h`: l×w feed-through of process noise into the
    /// output, `q`: w×w, `r`: l×l (positive definite), `n`: w×l cross covariance.
    ///
    /// # Errors
    /// Shape and finiteness errors; [`EstimationError::NotPositiveDefinite`] if `r` is singular.
    pub fn new(
        g: MatRef<'_, f64>,
        h: MatRef<'_, f64>,
        q: Covariance,
        r: Covariance,
        n: MatRef<'_, f64>,
    ) -> Result<Self, EstimationError> {
        let w = q.dim();
        let l = r.dim();
        check_shape(g, "g", g.nrows(), w)?;
        check_shape(h, "h", l, w)?;
        check_shape(n, "n", w, l)?;
        check_finite(g, "g")?;
        check_finite(h, "h")?;
        check_finite(n, "n")?;
        if l > 0 {
            r.matrix().llt(Side::Lower).map_err(|_| EstimationError::NotPositiveDefinite {
                input: "r",
                kind: "definite",
            })?;
        }
        Ok(Self { g: g.to_owned(), h: h.to_owned(), q, r, n: n.to_owned() })
    }

    /// The common case `H = 0`, `N = 0`: process noise `w` enters through `g`.
    ///
    /// # Errors
    /// As [`NoiseModel::new`].
    pub fn uncorrelated(
        g: MatRef<'_, f64>,
        q: Covariance,
        r: Covariance,
    ) -> Result<Self, EstimationError> {
        let (w, l) = (q.dim(), r.dim());
        Self::new(g, Mat::zeros(l, w).as_ref(), q, r, Mat::zeros(w, l).as_ref())
    }

    /// `R̄ = R + HN + NᵀHᵀ + HQHᵀ` (6.20).
    pub fn r_bar(&self) -> Mat<f64> {
        let (H, N, Q) = (self.h.as_ref(), self.n.as_ref(), self.q.matrix());
        let HN = H * N;
        self.r.matrix() + &HN + HN.transpose() + H * Q * H.transpose()
    }

    /// `N̄ = G(QHᵀ + N)` (6.21).
    pub fn n_bar(&self) -> Mat<f64> {
        let (G, H, Q) = (self.g.as_ref(), self.h.as_ref(), self.q.matrix());
        G * (Q * H.transpose() + self.n.as_ref())
    }

    /// `GQGᵀ`.
    pub fn process_covariance(&self) -> Mat<f64> {
        let G = self.g.as_ref();
        G * self.q.matrix() * G.transpose()
    }
}

/// The steady-state Kalman estimator: gains `L`, `M` and covariances `P`, `Z`.
#[derive(Debug, Clone)]
pub struct KalmanGains {
    /// Predictor gain `L = (APCᵀ + N̄)(CPCᵀ + R̄)⁻¹` (n×l).
    pub l: Mat<f64>,
    /// Innovation gain `M = PCᵀ(CPCᵀ + R̄)⁻¹` (n×l).
    pub m: Mat<f64>,
    /// Predictor error covariance `P` (n×n).
    pub p: Mat<f64>,
    /// Filtered error covariance `Z = (I − MC)P(I − MC)ᵀ + MR̄Mᵀ` (n×n).
    pub z: Mat<f64>,
    /// Doubling iterations the DARE took.
    pub iterations: usize,
    /// Relative residual of the DARE.
    pub relative_residual: f64,
}

/// The discrete steady-state Kalman estimator (MATLAB `kalman` for discrete time).
///
/// # Errors
/// Shape errors, and the DARE's errors (not detectable → [`EstimationError::NotStabilizable`]).
pub fn steady_state_kalman(
    a: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    noise: &NoiseModel,
) -> Result<KalmanGains, EstimationError> {
    let n = a.nrows();
    check_shape(a, "a", n, n)?;
    check_shape(c, "c", noise.r.dim(), n)?;
    check_shape(noise.g.as_ref(), "g", n, noise.q.dim())?;
    check_finite(a, "a")?;
    check_finite(c, "c")?;
    let (A, C) = (a, c);
    let Rb = noise.r_bar();
    let Nb = noise.n_bar();
    let GQG = noise.process_covariance();
    // P = APAᵀ − (APCᵀ + N̄)(CPCᵀ + R̄)⁻¹(CPAᵀ + N̄ᵀ) + GQGᵀ
    let sol =
        solve_dare(A.transpose(), C.transpose(), GQG.as_ref(), Rb.as_ref(), Some(Nb.as_ref()))?;
    let iterations = sol.iterations();
    let relative_residual = sol.relative_residual();
    let P = sol.into_x();
    let PCt = &P * C.transpose();
    // V = CPCᵀ + R̄, factorised (never inverted).
    let V = C * &PCt + &Rb;
    let llt = V.llt(Side::Lower).map_err(|_| EstimationError::NotPositiveDefinite {
        input: "CPCᵀ + R̄",
        kind: "definite",
    })?;
    // M = PCᵀ V⁻¹  ⇔  V Mᵀ = C P
    let M = llt.solve(PCt.transpose().to_owned()).transpose().to_owned();
    // L = (APCᵀ + N̄) V⁻¹
    let L = llt.solve((A * &PCt + &Nb).transpose().to_owned()).transpose().to_owned();
    // Z = (I − MC) P (I − MC)ᵀ + M R̄ Mᵀ
    let ImMC = Mat::<f64>::identity(n, n) - &M * C;
    let mut Z = &ImMC * &P * ImMC.transpose() + &M * &Rb * M.transpose();
    let Zs = (&Z + Z.transpose()) * 0.5;
    Z = Zs;
    Ok(KalmanGains { l: L, m: M, p: P, z: Z, iterations, relative_residual })
}

/// The thesis's gain as printed, `L = (PCᵀ + N̄)R̄⁻¹` (6.19): the continuous-time formula.
/// Provided to demonstrate that it is wrong for the discrete model; do not use it.
///
/// # Errors
/// Shape errors, or `R̄` not positive definite.
pub fn thesis_literal_gain(
    p: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    noise: &NoiseModel,
) -> Result<Mat<f64>, EstimationError> {
    let n = p.nrows();
    check_shape(p, "p", n, n)?;
    check_shape(c, "c", noise.r.dim(), n)?;
    let Rb = noise.r_bar();
    let rhs = (p * c.transpose() + noise.n_bar()).transpose().to_owned();
    let llt = Rb
        .llt(Side::Lower)
        .map_err(|_| EstimationError::NotPositiveDefinite { input: "R̄", kind: "definite" })?;
    Ok(llt.solve(rhs).transpose().to_owned())
}

/// Spectral radius `max |λᵢ(M)|` of a square matrix (e.g. `A − LC`).
///
/// # Errors
/// Not square, non-finite, or the eigenvalue iteration failed.
pub fn spectral_radius(m: MatRef<'_, f64>) -> Result<f64, EstimationError> {
    check_shape(m, "m", m.nrows(), m.nrows())?;
    check_finite(m, "m")?;
    let eig = m
        .eigenvalues()
        .map_err(|_| EstimationError::DidNotConverge { iterations: 0, residual: f64::NAN })?;
    Ok(eig.iter().map(|z| z.re.hypot(z.im)).fold(0.0, f64::max))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{DelaySystem, PoseNoise};
    use faer::mat;
    use proptest::prelude::*;

    fn assert_symmetric_psd(m: &Mat<f64>) -> Result<(), TestCaseError> {
        let asym = (m - m.transpose()).norm_l2();
        prop_assert!(asym <= 1e-14 * m.norm_l2(), "asymmetry {asym}");
        let eig = m.self_adjoint_eigenvalues(Side::Lower).unwrap();
        let max = eig.iter().cloned().fold(0.0, f64::max);
        prop_assert!(eig.iter().all(|&e| e >= -1e-12 * max), "eigenvalues {eig:?}");
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn covariances_are_symmetric_psd_and_a_long_joseph_recursion_stays_so(
            d in 0usize..10,
            sv in proptest::array::uniform3(0.01f64..3.0),
            sm in proptest::array::uniform3(0.0005f64..0.05),
        ) {
            let sys = DelaySystem::new(d, 1.0 / 60.0).unwrap();
            let model = sys.noise_model(&PoseNoise { velocity_std: sv, measurement_std: sm }).unwrap();
            let (a, c) = (sys.a(), sys.c());
            let k = steady_state_kalman(a.as_ref(), c.as_ref(), &model).unwrap();
            assert_symmetric_psd(&k.p)?;
            assert_symmetric_psd(&k.z)?;
            // 500 frames of the time-varying filter with the steady gain M in Joseph form:
            // Z = (I − MC)P(I − MC)ᵀ + MRMᵀ, P = AZAᵀ + GQGᵀ, from a perturbed initial P.
            let n = sys.state_dim();
            let gq = model.process_covariance();
            let rb = model.r_bar();
            let imc = Mat::<f64>::identity(n, n) - &k.m * &c;
            let mut p = &k.p * 3.0 + Mat::<f64>::identity(n, n) * 1e-4;
            let initial = (&p - &k.p).norm_l2();
            for _ in 0..500 {
                let z = &imc * &p * imc.transpose() + &k.m * &rb * k.m.transpose();
                p = &a * &z * a.transpose() + &gq;
            }
            assert_symmetric_psd(&p)?;
            // …and contracts towards the DARE solution.
            let err = (&p - &k.p).norm_l2();
            prop_assert!(err < initial, "{err} vs {initial}");
        }
    }

    #[test]
    fn covariance_validation() {
        assert!(Covariance::new(mat![[1.0, 0.5], [0.5, 1.0]].as_ref()).is_ok());
        assert!(matches!(
            Covariance::new(mat![[1.0, 2.0], [2.0, 1.0]].as_ref()),
            Err(EstimationError::NotPositiveDefinite { .. })
        ));
        assert!(matches!(
            Covariance::new(mat![[1.0, 0.5], [0.0, 1.0]].as_ref()),
            Err(EstimationError::NotSymmetric { .. })
        ));
        assert!(Covariance::from_std_devs(&[1.0, -1.0]).is_err());
        assert!(Covariance::from_std_devs(&[1.0, f64::NAN]).is_err());
    }

    #[test]
    fn scalar_random_walk_matches_closed_form() {
        // x⁺ = x + w, y = x + v: P = (q + √(q² + 4qr))/2, M = P/(P + r), L = M.
        let (q, r): (f64, f64) = (0.3, 2.0);
        let noise = NoiseModel::uncorrelated(
            mat![[1.0]].as_ref(),
            Covariance::from_std_devs(&[q.sqrt()]).unwrap(),
            Covariance::from_std_devs(&[r.sqrt()]).unwrap(),
        )
        .unwrap();
        let k = steady_state_kalman(mat![[1.0]].as_ref(), mat![[1.0]].as_ref(), &noise).unwrap();
        let p = (q + (q * q + 4.0 * q * r).sqrt()) / 2.0;
        assert!((k.p[(0, 0)] - p).abs() < 1e-14);
        assert!((k.m[(0, 0)] - p / (p + r)).abs() < 1e-14);
        assert!((k.l[(0, 0)] - p / (p + r)).abs() < 1e-14);
        assert!((k.z[(0, 0)] - p * r / (p + r)).abs() < 1e-14);
    }

    #[test]
    fn correlated_noise_uses_r_bar_and_n_bar() {
        // x⁺ = 0.9x + w, y = x + h w + v, E[wv] = n: compare with a long Riccati recursion.
        let (a, g, h, q, r, n): (f64, f64, f64, f64, f64, f64) = (0.9, 1.0, 0.5, 0.4, 0.3, 0.1);
        let noise = NoiseModel::new(
            mat![[g]].as_ref(),
            mat![[h]].as_ref(),
            Covariance::from_std_devs(&[q.sqrt()]).unwrap(),
            Covariance::from_std_devs(&[r.sqrt()]).unwrap(),
            mat![[n]].as_ref(),
        )
        .unwrap();
        let k = steady_state_kalman(mat![[a]].as_ref(), mat![[1.0]].as_ref(), &noise).unwrap();
        let rb = r + 2.0 * h * n + h * h * q;
        let nb = g * (q * h + n);
        let mut p = 1.0;
        for _ in 0..500 {
            p = a * a * p - (a * p + nb).powi(2) / (p + rb) + g * g * q;
        }
        assert!((k.p[(0, 0)] - p).abs() < 1e-13);
        assert!((k.l[(0, 0)] - (a * p + nb) / (p + rb)).abs() < 1e-13);
    }

    /// Issue #12, numerical faults: NaN, indefinite and wrongly sized inputs of the
    /// steady-state Kalman constructor give typed errors, never a panic or NaN gains.
    #[test]
    fn numerical_faults_are_typed_errors() {
        let cov = |v: f64| Covariance::from_std_devs(&[v]).unwrap();
        let good = NoiseModel::uncorrelated(mat![[1.0]].as_ref(), cov(0.5), cov(1.0)).unwrap();
        let one = mat![[1.0]];
        assert!(steady_state_kalman(one.as_ref(), one.as_ref(), &good).is_ok());
        // Covariances: NaN, not square, indefinite, asymmetric.
        assert_eq!(
            Covariance::new(mat![[f64::NAN]].as_ref()).unwrap_err(),
            EstimationError::NonFinite { input: "covariance" }
        );
        assert!(matches!(
            Covariance::new(Mat::<f64>::zeros(2, 3).as_ref()),
            Err(EstimationError::DimensionMismatch { input: "covariance", .. })
        ));
        assert_eq!(
            Covariance::new(mat![[-1e-3]].as_ref()).unwrap_err(),
            EstimationError::NotPositiveDefinite { input: "covariance", kind: "semi-definite" }
        );
        // Noise model: singular measurement covariance, wrong shapes, NaN.
        assert_eq!(
            NoiseModel::uncorrelated(one.as_ref(), cov(0.5), cov(0.0)).unwrap_err(),
            EstimationError::NotPositiveDefinite { input: "r", kind: "definite" }
        );
        let two = Mat::<f64>::identity(2, 2);
        assert!(matches!(
            NoiseModel::uncorrelated(two.as_ref(), cov(0.5), cov(1.0)),
            Err(EstimationError::DimensionMismatch { input: "g", .. })
        ));
        assert_eq!(
            NoiseModel::uncorrelated(mat![[f64::INFINITY]].as_ref(), cov(0.5), cov(1.0))
                .unwrap_err(),
            EstimationError::NonFinite { input: "g" }
        );
        // Constructor: wrongly sized or non-finite A and C.
        assert!(matches!(
            steady_state_kalman(two.as_ref(), one.as_ref(), &good),
            Err(EstimationError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            steady_state_kalman(one.as_ref(), two.as_ref(), &good),
            Err(EstimationError::DimensionMismatch { input: "c", .. })
        ));
        assert_eq!(
            steady_state_kalman(mat![[f64::NAN]].as_ref(), one.as_ref(), &good).unwrap_err(),
            EstimationError::NonFinite { input: "a" }
        );
        assert_eq!(
            steady_state_kalman(one.as_ref(), mat![[f64::NAN]].as_ref(), &good).unwrap_err(),
            EstimationError::NonFinite { input: "c" }
        );
        // A cross covariance too large for the joint covariance: R̄ = R + 2HN + H²Q =
        // 0.3 − 2 + 0.01 < 0 is indefinite.
        let bad = NoiseModel::new(
            one.as_ref(),
            one.as_ref(),
            cov(0.1),
            cov(0.3f64.sqrt()),
            mat![[-1.0]].as_ref(),
        )
        .unwrap();
        assert!(bad.r_bar()[(0, 0)] < 0.0);
        assert_eq!(
            steady_state_kalman(one.as_ref(), one.as_ref(), &bad).unwrap_err(),
            EstimationError::NotPositiveDefinite { input: "r", kind: "definite" }
        );
        // Undetectable unstable mode (C = 0, |a| > 1): no stabilising solution.
        assert!(matches!(
            steady_state_kalman(mat![[1.5]].as_ref(), mat![[0.0]].as_ref(), &good),
            Err(EstimationError::NotStabilizable { .. })
        ));
    }
}
