//! Fabric and force anisotropy (`docs/ARCHITECTURE.md`, "Measurements"; the paper's §5.2,
//! eqs. 3–7; Rothenburg & Bathurst): the distribution of interparticle contact normals E(θ),
//! the direction-averaged normal and tangential forces f̄_n(θ), f̄_t(θ), their second-harmonic
//! coefficients a, a_n, a_t, the stress–force–fabric relation, and roses (angular histograms)
//! with the fitted curves.
//!
//! Angles are radians in [0, π): a contact normal and its opposite are the same direction, and
//! every quantity here is π-periodic (f_n, f_t do not change when i and j swap, see
//! [`ContactRecord`]). Only interparticle contacts count; wall contacts are left out.

use std::f64::consts::PI;

use glam::DVec2;

use super::stress::{ContactRecord, Tensor2, axis_angle};

/// The direction of a contact normal as an axis angle θ = atan2(n_y, n_x) folded onto [0, π).
pub fn normal_angle(normal: DVec2) -> f64 {
    axis_angle(normal.y.atan2(normal.x))
}

/// The fabric tensor φ_ij = ⟨n_i n_j⟩ over unit normals (zero for none).
pub fn fabric_tensor(normals: impl IntoIterator<Item = DVec2>) -> Tensor2 {
    let (sum, count) = normals
        .into_iter()
        .fold((Tensor2::default(), 0usize), |(sum, count), n| {
            (sum + Tensor2::symmetric_outer(n, n), count + 1)
        });
    if count == 0 { sum } else { sum / count as f64 }
}

/// The fabric anisotropy of a fabric tensor φ: a = 2√((φ₁₁ − φ₂₂)² + 4φ₁₂²) and θ_a its major
/// direction, so that the normals follow E(θ) = (1/2π)[1 + a cos 2(θ − θ_a)] (eq. 3).
/// (For that E(θ), φ₁₁ − φ₂₂ = (a/2) cos 2θ_a and φ₁₂ = (a/4) sin 2θ_a.)
pub fn fabric_anisotropy(phi: &Tensor2) -> (f64, f64) {
    let a = 2.0 * (phi.xx - phi.yy).hypot(2.0 * phi.xy);
    (a, phi.major_direction())
}

/// The density of contact normals, eq. 3: E(θ) = (1/2π)[1 + a cos 2(θ − θ_a)], per radian
/// over [0, 2π).
pub fn contact_density(a: f64, theta_a: f64, theta: f64) -> f64 {
    (1.0 + a * (2.0 * (theta - theta_a)).cos()) / (2.0 * PI)
}

/// The mean normal force of the contacts with direction θ, eq. 4:
/// f̄_n(θ) = f₀[1 + a_n cos 2(θ − θ_n)], N.
pub fn mean_normal_force(f0: f64, a_n: f64, theta_n: f64, theta: f64) -> f64 {
    f0 * (1.0 + a_n * (2.0 * (theta - theta_n)).cos())
}

/// The mean tangential force of the contacts with direction θ, eq. 5:
/// f̄_t(θ) = −f₀ a_t sin 2(θ − θ_t), N (along t = (−n_y, n_x), on particle j).
pub fn mean_tangential_force(f0: f64, a_t: f64, theta_t: f64, theta: f64) -> f64 {
    -f0 * a_t * (2.0 * (theta - theta_t)).sin()
}

/// The coaxial stress–force–fabric relation (Rothenburg & Bathurst 1989), exact for the
/// distributions of eqs. 3–5 with one branch length l₀ and θ_a = θ_n = θ_t:
/// sin φ = (a + a_n + a_t)/(2 + a·a_n). (The paper's eq. 7 as printed has 2 + a_n + a_t in the
/// denominator; tests/analysis.rs shows that synthetic contacts follow this form and not that
/// one, nor the first-order ½(a + a_n + a_t).)
pub fn sin_phi_sff(a: f64, a_n: f64, a_t: f64) -> f64 {
    (a + a_n + a_t) / (2.0 + a * a_n)
}

/// The least-squares fit v(θ) ≈ c₀ + c_cos·cos 2θ + c_sin·sin 2θ.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SecondHarmonic {
    /// The direction average c₀ = (1/2π)∫ v(θ) dθ of the fitted curve.
    pub mean: f64,
    /// The coefficient of cos 2θ.
    pub cos: f64,
    /// The coefficient of sin 2θ.
    pub sin: f64,
}

impl SecondHarmonic {
    /// The fitted curve at θ: c₀ + c_cos·cos 2θ + c_sin·sin 2θ.
    pub fn at(&self, theta: f64) -> f64 {
        self.mean + self.cos * (2.0 * theta).cos() + self.sin * (2.0 * theta).sin()
    }

    /// Amplitude √(c_cos² + c_sin²) and phase θ₀ with c_cos·cos 2θ + c_sin·sin 2θ =
    /// amplitude·cos 2(θ − θ₀), θ₀ in [0, π).
    pub fn amplitude_and_direction(&self) -> (f64, f64) {
        (
            self.cos.hypot(self.sin),
            axis_angle(0.5 * self.sin.atan2(self.cos)),
        )
    }
}

/// Fits v(θ) ≈ c₀ + c_cos cos 2θ + c_sin sin 2θ to samples (θ_k, v_k) by least squares:
/// the normal equations Σ_k b_k b_kᵀ c = Σ_k b_k v_k with b = (1, cos 2θ, sin 2θ).
///
/// This models the conditional mean E[v | θ] directly, so the uneven density of the sampled
/// directions drops out: it only decides how much weight each direction gets. `None` when
/// the directions do not determine the three coefficients (fewer than three distinct axes).
pub fn second_harmonic_fit(
    samples: impl IntoIterator<Item = (f64, f64)>,
) -> Option<SecondHarmonic> {
    let mut m = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for (theta, value) in samples {
        let b = [1.0, (2.0 * theta).cos(), (2.0 * theta).sin()];
        for r in 0..3 {
            rhs[r] += b[r] * value;
            for c in 0..3 {
                m[r][c] += b[r] * b[c];
            }
        }
    }
    let [mean, cos, sin] = solve3(m, rhs)?;
    Some(SecondHarmonic { mean, cos, sin })
}

/// Solves the symmetric 3×3 system m·x = rhs by Cramer's rule; `None` when m is (nearly)
/// singular relative to its size.
fn solve3(m: [[f64; 3]; 3], rhs: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: &[[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(&m);
    let scale = m[0][0].powi(3);
    if d.is_nan() || d.abs() <= 1e-9 * scale {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut mk = m;
        for r in 0..3 {
            mk[r][k] = rhs[r];
        }
        *xk = det(&mk) / d;
    }
    Some(x)
}

/// The fabric and force anisotropies of a set of interparticle contacts (Rothenburg &
/// Bathurst): E(θ) = (1/2π)[1 + a cos 2(θ − θ_a)], f̄_n(θ) = f₀[1 + a_n cos 2(θ − θ_n)],
/// f̄_t(θ) = −f₀ a_t sin 2(θ − θ_t).
///
/// a and θ_a come from the fabric tensor ([`fabric_anisotropy`]). The force coefficients come
/// from least-squares fits of f_n and f_t over the contacts ([`second_harmonic_fit`]), not from
/// plain averages of f_n n⊗n: those weigh each direction by its number of contacts, so they
/// return (a + a_n)/(1 + a·a_n/2) instead of a_n. The fit models the mean force *per
/// direction* and so divides the contact density out; it is equivalent to weighting each
/// contact by 1/(1 + a cos 2(θ − θ_a)) (the fabric-corrected force tensors) but has a smaller
/// variance (the weights' spread adds noise) and needs no a (the weights break down at a ≥ 1).
/// f₀ is the fit's direction average (1/2π)∫ f̄_n dθ, not the mean over contacts, which is
/// f₀(1 + a·a_n/2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Fabric {
    /// Number of interparticle contacts used.
    pub contacts: usize,
    /// Fabric (contact normal) anisotropy a.
    pub a: f64,
    /// Its major direction θ_a, rad in [0, π).
    pub theta_a: f64,
    /// Normal force anisotropy a_n.
    pub a_n: f64,
    /// Its major direction θ_n, rad in [0, π).
    pub theta_n: f64,
    /// Tangential force anisotropy a_t.
    pub a_t: f64,
    /// Its direction θ_t, rad in [0, π).
    pub theta_t: f64,
    /// Direction-averaged normal force f₀, N.
    pub f0: f64,
}

impl Fabric {
    /// The anisotropies of the interparticle contacts among `records` (wall contacts are
    /// left out). With too few contacts to fit (fewer than three distinct directions) the
    /// force anisotropies are 0 and f₀ is the mean normal force.
    pub fn of(records: &[ContactRecord]) -> Self {
        let contacts: Vec<(f64, &ContactRecord)> = records
            .iter()
            .filter(|r| !r.is_wall())
            .map(|r| (normal_angle(r.normal), r))
            .collect();
        let count = contacts.len();
        if count == 0 {
            return Self::default();
        }
        let (a, theta_a) =
            fabric_anisotropy(&fabric_tensor(contacts.iter().map(|(_, r)| r.normal)));
        let normal = second_harmonic_fit(contacts.iter().map(|&(t, r)| (t, r.f_n)));
        let tangential = second_harmonic_fit(contacts.iter().map(|&(t, r)| (t, r.f_t)));
        let mut fabric = Self {
            contacts: count,
            a,
            theta_a,
            f0: contacts.iter().map(|(_, r)| r.f_n).sum::<f64>() / count as f64,
            ..Self::default()
        };
        if let (Some(normal), Some(tangential)) = (normal, tangential) {
            fabric.f0 = normal.mean;
            if normal.mean > 0.0 {
                let (amplitude, direction) = normal.amplitude_and_direction();
                fabric.a_n = amplitude / normal.mean;
                fabric.theta_n = direction;
                // −f₀a_t sin 2(θ − θ_t) = f₀a_t cos 2(θ − (θ_t − π/4)).
                let (amplitude, direction) = tangential.amplitude_and_direction();
                fabric.a_t = amplitude / normal.mean;
                fabric.theta_t = axis_angle(direction + 0.25 * PI);
            }
        }
        fabric
    }

    /// The fitted density of contact normals E(θ) (eq. 3), per radian over [0, 2π).
    pub fn contact_density(&self, theta: f64) -> f64 {
        contact_density(self.a, self.theta_a, theta)
    }

    /// The fitted mean normal force f̄_n(θ) (eq. 4), N.
    pub fn mean_normal_force(&self, theta: f64) -> f64 {
        mean_normal_force(self.f0, self.a_n, self.theta_n, theta)
    }

    /// The fitted mean tangential force f̄_t(θ) (eq. 5), N.
    pub fn mean_tangential_force(&self, theta: f64) -> f64 {
        mean_tangential_force(self.f0, self.a_t, self.theta_t, theta)
    }

    /// [`sin_phi_sff`] of these anisotropies (coaxial form).
    pub fn sin_phi_sff(&self) -> f64 {
        sin_phi_sff(self.a, self.a_n, self.a_t)
    }
}

/// Roses of the interparticle contacts: angular histograms over [0, π) of the normals and of
/// the mean forces by direction, with the fitted second-harmonic curves of [`Fabric`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rose {
    /// Bin centres, rad: (k + ½)·π/bins.
    pub bin_centres: Vec<f64>,
    /// Contacts in each bin.
    pub counts: Vec<usize>,
    /// Fraction of the contact normals in each bin (sums to 1; all 0 without contacts).
    pub normal_fraction: Vec<f64>,
    /// Mean normal force of the contacts in each bin, N (0 for an empty bin).
    pub mean_fn: Vec<f64>,
    /// Mean tangential force of the contacts in each bin, N (0 for an empty bin).
    pub mean_ft: Vec<f64>,
    /// The fitted anisotropies.
    pub fabric: Fabric,
}

impl Rose {
    /// The width of a bin, π/bins, rad.
    pub fn bin_width(&self) -> f64 {
        PI / self.bin_centres.len().max(1) as f64
    }

    /// The fitted density of normal directions folded onto [0, π), 2E(θ) =
    /// (1/π)[1 + a cos 2(θ − θ_a)], per radian (integrates to 1 over [0, π)).
    pub fn fitted_normal_density(&self, theta: f64) -> f64 {
        2.0 * self.fabric.contact_density(theta)
    }

    /// The fitted fraction of normals in a bin of this rose centred at θ: 2E(θ)·π/bins,
    /// comparable with [`Rose::normal_fraction`].
    pub fn fitted_normal_fraction(&self, theta: f64) -> f64 {
        self.fitted_normal_density(theta) * self.bin_width()
    }

    /// The fitted mean normal force f̄_n(θ), N, comparable with [`Rose::mean_fn`].
    pub fn fitted_mean_fn(&self, theta: f64) -> f64 {
        self.fabric.mean_normal_force(theta)
    }

    /// The fitted mean tangential force f̄_t(θ), N, comparable with [`Rose::mean_ft`].
    pub fn fitted_mean_ft(&self, theta: f64) -> f64 {
        self.fabric.mean_tangential_force(theta)
    }
}

/// The roses of the interparticle contacts among `records` in `bins` equal bins over [0, π)
/// (wall contacts left out).
pub fn rose(records: &[ContactRecord], bins: usize) -> Rose {
    let bins = bins.max(1);
    let width = PI / bins as f64;
    let mut counts = vec![0usize; bins];
    let mut sum_fn = vec![0.0; bins];
    let mut sum_ft = vec![0.0; bins];
    for r in records.iter().filter(|r| !r.is_wall()) {
        let k = ((normal_angle(r.normal) / width) as usize).min(bins - 1);
        counts[k] += 1;
        sum_fn[k] += r.f_n;
        sum_ft[k] += r.f_t;
    }
    let total = counts.iter().sum::<usize>().max(1) as f64;
    let per_bin = |sums: &[f64]| -> Vec<f64> {
        sums.iter()
            .zip(&counts)
            .map(|(&s, &n)| if n > 0 { s / n as f64 } else { 0.0 })
            .collect()
    };
    Rose {
        bin_centres: (0..bins).map(|k| (k as f64 + 0.5) * width).collect(),
        normal_fraction: counts.iter().map(|&n| n as f64 / total).collect(),
        mean_fn: per_bin(&sum_fn),
        mean_ft: per_bin(&sum_ft),
        counts,
        fabric: Fabric::of(records),
    }
}
