//! A generic unscented (sigma-point) Kalman filter (DESIGN §3.2, article eq. 21–31), in the
//! Wan–van der Merwe scaled formulation so that it agrees with other standard
//! implementations to round-off.
//!
//! The state size `N` and measurement size `M` are const generics so that a step allocates
//! nothing; the models are closures supplied per call.

use nalgebra::{DMatrix, SMatrix, SVector, SymmetricEigen};

use crate::math::{Real, wrap_angle};

/// α, β, κ of the scaled unscented transform.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SigmaParams {
    /// Spread of the points around the mean (small positive, e.g. 1e-3 … 1).
    pub alpha: Real,
    /// Prior knowledge of the distribution (2 is optimal for Gaussians).
    pub beta: Real,
    /// Secondary scaling (0 or 3 − n are common).
    pub kappa: Real,
}

impl Default for SigmaParams {
    fn default() -> Self {
        SigmaParams {
            alpha: 1.0,
            beta: 2.0,
            kappa: 0.0,
        }
    }
}

/// How a matrix square root had to be repaired (DESIGN §3.2: never panic, never NaN).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SqrtRepair {
    /// Plain Cholesky worked.
    None,
    /// Cholesky worked after adding this jitter to the diagonal.
    Jitter(Real),
    /// Eigen-decomposition with negative eigenvalues clamped to zero.
    EigenClamp,
}

/// Why a UKF step could not be carried out; the filter is left as it was.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum UkfError {
    /// The covariance (or a model output) is not finite.
    #[error("covariance or model output is not finite")]
    NonFinite,
    /// The innovation covariance cannot be inverted.
    #[error("innovation covariance is singular")]
    SingularInnovation,
    /// `update` was called without a preceding `predict`.
    #[error("update called before predict")]
    NoPrediction,
}

/// The square root S of a symmetric matrix A (S Sᵀ = A), repairing it when A is not
/// positive definite: symmetrise, Cholesky, then Cholesky with growing jitter, then an
/// eigen-decomposition with clamped eigenvalues.
pub fn robust_sqrt<const N: usize>(
    a: &SMatrix<Real, N, N>,
) -> Result<(SMatrix<Real, N, N>, SqrtRepair), UkfError> {
    if a.iter().any(|v| !v.is_finite()) {
        return Err(UkfError::NonFinite);
    }
    let sym = a * 0.5 + a.transpose() * 0.5;
    if let Some(ch) = sym.cholesky() {
        return Ok((ch.l(), SqrtRepair::None));
    }
    let scale = sym
        .diagonal()
        .iter()
        .fold(0.0_f64, |m, v| m.max(v.abs()))
        .max(1e-300);
    let mut jitter = scale * 1e-12;
    for _ in 0..6 {
        let mut j = sym;
        for i in 0..N {
            j[(i, i)] += jitter;
        }
        if let Some(ch) = j.cholesky() {
            return Ok((ch.l(), SqrtRepair::Jitter(jitter)));
        }
        jitter *= 100.0;
    }
    let dynamic = DMatrix::from_iterator(N, N, sym.iter().copied());
    let eig = SymmetricEigen::try_new(dynamic, 1e-14, 10_000).ok_or(UkfError::NonFinite)?;
    let mut s = SMatrix::<Real, N, N>::zeros();
    for c in 0..N {
        let root = eig.eigenvalues[c].max(0.0).sqrt();
        for r in 0..N {
            s[(r, c)] = eig.eigenvectors[(r, c)] * root;
        }
    }
    if s.iter().any(|v| !v.is_finite()) {
        return Err(UkfError::NonFinite);
    }
    Ok((s, SqrtRepair::EigenClamp))
}

/// The outcome of a measurement update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UkfInnovation<const M: usize> {
    /// y − ŷ (eq. 30's bracket).
    pub residual: SVector<Real, M>,
    /// P_y (eq. 27).
    pub covariance: SMatrix<Real, M, M>,
    /// residualᵀ P_y⁻¹ residual.
    pub nis: Real,
}

/// An unscented Kalman filter over an `N`-dimensional state with `M`-dimensional measurements.
#[derive(Debug, Clone)]
pub struct Ukf<const N: usize, const M: usize> {
    /// State estimate.
    pub x: SVector<Real, N>,
    /// State covariance.
    pub p: SMatrix<Real, N, N>,
    params: SigmaParams,
    lambda: Real,
    wm: Vec<Real>,
    wc: Vec<Real>,
    /// Which state components are angles (wrapped means and residuals).
    state_angles: [bool; N],
    /// Which measurement components are angles.
    measurement_angles: [bool; M],
    /// Sigma points: f(χ) after a predict, then the points the update redraws from
    /// (x̄⁻, P⁻); one buffer so that a step allocates nothing.
    points: Vec<SVector<Real, N>>,
    /// g(χ) of the redrawn points, kept as a buffer for the same reason.
    measured: Vec<SVector<Real, M>>,
    has_prediction: bool,
    /// Square-root repairs made so far (reported as warnings).
    pub repairs: u32,
}

impl<const N: usize, const M: usize> Ukf<N, M> {
    /// A filter at `x`, `p` with the given sigma-point parameters.
    #[must_use]
    pub fn new(x: SVector<Real, N>, p: SMatrix<Real, N, N>, params: SigmaParams) -> Self {
        let n = N as Real;
        let lambda = params.alpha * params.alpha * (n + params.kappa) - n;
        let w = 1.0 / (2.0 * (n + lambda));
        let mut wm = vec![w; 2 * N + 1];
        let mut wc = vec![w; 2 * N + 1];
        wm[0] = lambda / (n + lambda);
        wc[0] = lambda / (n + lambda) + (1.0 - params.alpha * params.alpha + params.beta);
        Ukf {
            x,
            p,
            params,
            lambda,
            wm,
            wc,
            state_angles: [false; N],
            measurement_angles: [false; M],
            points: vec![SVector::zeros(); 2 * N + 1],
            measured: vec![SVector::zeros(); 2 * N + 1],
            has_prediction: false,
            repairs: 0,
        }
    }

    /// Marks state and measurement components that are angles.
    #[must_use]
    pub fn with_angles(mut self, state: [bool; N], measurement: [bool; M]) -> Self {
        self.state_angles = state;
        self.measurement_angles = measurement;
        self
    }

    /// The sigma-point parameters.
    #[must_use]
    pub fn params(&self) -> SigmaParams {
        self.params
    }

    /// The mean weights W⁽ᵐ⁾ (2N+1 of them).
    #[must_use]
    pub fn mean_weights(&self) -> &[Real] {
        &self.wm
    }

    /// Writes the 2N+1 sigma points of (x, P) into `out` (eq. 21, minus on the second branch).
    fn sigma_points(
        &self,
        x: &SVector<Real, N>,
        p: &SMatrix<Real, N, N>,
        out: &mut [SVector<Real, N>],
    ) -> Result<SqrtRepair, UkfError> {
        let scaled = p * (N as Real + self.lambda);
        let (s, repair) = robust_sqrt(&scaled)?;
        out[0] = *x;
        for i in 0..N {
            let col = s.column(i);
            out[1 + i] = x + col;
            out[1 + N + i] = x - col;
        }
        Ok(repair)
    }

    fn state_mean(&self, points: &[SVector<Real, N>]) -> SVector<Real, N> {
        weighted_mean(points, &self.wm, &self.state_angles)
    }

    /// The predicted mean and covariance after the process model `f` with noise `q`
    /// (eq. 22–24), without changing the filter.
    pub fn predicted(
        &self,
        f: impl Fn(&SVector<Real, N>) -> SVector<Real, N>,
        q: &SMatrix<Real, N, N>,
    ) -> Result<(SVector<Real, N>, SMatrix<Real, N, N>), UkfError> {
        let mut pts = vec![SVector::zeros(); 2 * N + 1];
        self.sigma_points(&self.x, &self.p, &mut pts)?;
        for p in pts.iter_mut() {
            *p = f(p);
        }
        let (x, p) = self.moments(&pts, q)?;
        Ok((x, p))
    }

    fn moments(
        &self,
        pts: &[SVector<Real, N>],
        q: &SMatrix<Real, N, N>,
    ) -> Result<(SVector<Real, N>, SMatrix<Real, N, N>), UkfError> {
        let x = self.state_mean(pts);
        let mut p = *q;
        for (pt, w) in pts.iter().zip(&self.wc) {
            let d = residual(pt, &x, &self.state_angles);
            p += d * d.transpose() * *w;
        }
        // Halve before adding: (p + pᵀ)/2 overflows for entries near f64::MAX (found by
        // the `ukf` fuzz target); check what is kept, not what came before.
        let p = p * 0.5 + p.transpose() * 0.5;
        if x.iter().chain(p.iter()).any(|v| !v.is_finite()) {
            return Err(UkfError::NonFinite);
        }
        Ok((x, p))
    }

    /// Time update with process model `f` and noise `q` (eq. 22–24). Returns how the square
    /// root had to be repaired.
    pub fn predict(
        &mut self,
        f: impl Fn(&SVector<Real, N>) -> SVector<Real, N>,
        q: &SMatrix<Real, N, N>,
    ) -> Result<SqrtRepair, UkfError> {
        let mut pts = std::mem::take(&mut self.points);
        let repair = match self.sigma_points(&self.x, &self.p, &mut pts) {
            Ok(r) => r,
            Err(e) => {
                self.points = pts;
                return Err(e);
            }
        };
        for p in pts.iter_mut() {
            *p = f(p);
        }
        let result = self.moments(&pts, q);
        self.points = pts;
        let (x, p) = result?;
        self.x = x;
        self.p = p;
        self.has_prediction = true;
        if repair != SqrtRepair::None {
            self.repairs += 1;
        }
        Ok(repair)
    }

    /// Another measurement of the moment the filter is at (a second quantity of the same
    /// report, such as its velocity), updating from the state the last update left: the
    /// sigma points are redrawn from it as [`Ukf::update`] does.
    ///
    /// # Errors
    /// As [`Ukf::update`].
    pub fn update_at_same_time(
        &mut self,
        y: &SVector<Real, M>,
        g: impl Fn(&SVector<Real, N>) -> SVector<Real, M>,
        r: &SMatrix<Real, M, M>,
    ) -> Result<UkfInnovation<M>, UkfError> {
        self.has_prediction = true;
        self.update(y, g, r)
    }

    /// Measurement update with model `g` and noise `r` (eq. 25–31) after a `predict`.
    ///
    /// The sigma points are redrawn from the predicted mean and covariance (x̄⁻, P⁻) first
    /// (DESIGN §3.2; eq. 25's χ_{k−1} is a typo for them): the propagated points f(χ) carry
    /// P⁻ without the process noise Q, so an update from them would leave H Q Hᵀ out of the
    /// innovation covariance. This is the additive-noise form of Wan and van der Merwe, and
    /// FilterPy 2's.
    pub fn update(
        &mut self,
        y: &SVector<Real, M>,
        g: impl Fn(&SVector<Real, N>) -> SVector<Real, M>,
        r: &SMatrix<Real, M, M>,
    ) -> Result<UkfInnovation<M>, UkfError> {
        if !self.has_prediction {
            return Err(UkfError::NoPrediction);
        }
        let mut pts = std::mem::take(&mut self.points);
        let redrawn = self.sigma_points(&self.x, &self.p, &mut pts);
        self.points = pts;
        if redrawn? != SqrtRepair::None {
            self.repairs += 1;
        }
        for (yp, xp) in self.measured.iter_mut().zip(&self.points) {
            *yp = g(xp);
        }
        let y_points = &self.measured;
        let y_mean = weighted_mean(y_points, &self.wm, &self.measurement_angles);
        let mut py = *r;
        let mut pxy = SMatrix::<Real, N, M>::zeros();
        for ((yp, xp), w) in y_points.iter().zip(&self.points).zip(&self.wc) {
            let dy = residual(yp, &y_mean, &self.measurement_angles);
            let dx = residual(xp, &self.x, &self.state_angles);
            py += dy * dy.transpose() * *w;
            pxy += dx * dy.transpose() * *w;
        }
        let py = py * 0.5 + py.transpose() * 0.5;
        let py_inv = py.try_inverse().ok_or(UkfError::SingularInnovation)?;
        let k = pxy * py_inv;
        let innov = residual(y, &y_mean, &self.measurement_angles);
        let mut x = self.x + k * innov;
        for (i, is_angle) in self.state_angles.iter().enumerate() {
            if *is_angle {
                x[i] = wrap_angle(x[i]);
            }
        }
        let p = self.p - k * py * k.transpose();
        let p = p * 0.5 + p.transpose() * 0.5;
        if x.iter().chain(p.iter()).any(|v| !v.is_finite()) {
            return Err(UkfError::NonFinite);
        }
        self.x = x;
        self.p = p;
        self.has_prediction = false;
        let nis = (innov.transpose() * py_inv * innov)[(0, 0)];
        Ok(UkfInnovation {
            residual: innov,
            covariance: py,
            nis,
        })
    }
}

/// Σ wᵢ pᵢ, with circular means (atan2 of weighted sines and cosines) for angle components.
fn weighted_mean<const D: usize>(
    points: &[SVector<Real, D>],
    w: &[Real],
    angles: &[bool; D],
) -> SVector<Real, D> {
    let mut m = SVector::<Real, D>::zeros();
    for (p, wi) in points.iter().zip(w) {
        m += p * *wi;
    }
    for (i, is_angle) in angles.iter().enumerate() {
        if *is_angle {
            let (s, c) = points.iter().zip(w).fold((0.0, 0.0), |(s, c), (p, wi)| {
                (s + wi * p[i].sin(), c + wi * p[i].cos())
            });
            m[i] = s.atan2(c);
        }
    }
    m
}

/// a − b with angle components wrapped to (−π, π].
fn residual<const D: usize>(
    a: &SVector<Real, D>,
    b: &SVector<Real, D>,
    angles: &[bool; D],
) -> SVector<Real, D> {
    let mut d = a - b;
    for (i, is_angle) in angles.iter().enumerate() {
        if *is_angle {
            d[i] = wrap_angle(d[i]);
        }
    }
    d
}
