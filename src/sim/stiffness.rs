//! The stability limit of central differences from the springs the bodies actually have.
//!
//! Central differences on M·ẍ = −K·x are stable for dt ≤ 2/ω_max, where ω_max² is the largest
//! eigenvalue of M^(−½)·K·M^(−½). Each spring of stiffness k acting along a unit direction d at a
//! point p between bodies i and j adds k·ĵĵᵀ to that matrix, with ĵ the spring's mass-scaled
//! Jacobian: for body i, (−d_x/√m_i, −d_y/√m_i, −(p − x_i)×d/√I_i), and the same with + signs
//! for body j (a wall has no row). A rotational spring K_θ between i and j has
//! ĵ = (−1/√I_i, 1/√I_j) on the two rotations.
//!
//! Two estimates of ω_max²: power iteration on the matrix ([`SpringSet::largest_frequency`],
//! what the step guard uses: it converges on the true value from below), and Gershgorin's
//! largest absolute row sum ([`SpringSet::gershgorin`]: a safe upper bound, but about 2.4× too
//! high on a confined bonded sample, tests/stability.rs).

use glam::DVec2;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::body::SubParticle;

/// The time step the springs allow and the body of their fastest mode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct StabilityLimit {
    /// dt_crit = 2/ω_max, s (infinite when no body has a spring; null in JSON, which has no
    /// infinity).
    #[serde(with = "infinite_as_null")]
    pub time_step: f64,
    /// The body that sets it: the one moving most in the fastest mode (power iteration) or
    /// with the largest row (Gershgorin); `None` without springs.
    pub body: Option<usize>,
}

/// The stability limit's last estimate: the step it was taken at and the limit found (`None`:
/// none since the bodies or bonds last changed), and the highest mode found, the warm start of
/// the next. A checkpoint keeps it (`export::checkpoint`), so that a resumed run estimates at
/// the same steps from the same start as one that never stopped: the step guard and a
/// summary's `stability_limit` read it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LimitEstimate {
    /// When it was taken, and what it found.
    pub taken: Option<(u64, StabilityLimit)>,
    /// The mode the power iteration ended on.
    #[serde(with = "non_finite_as_null")]
    pub mode: Vec<f64>,
}

/// Serde of a time step that may be infinite: infinity is written as null and null read as
/// infinity (a limit is never NaN: [`limit_of`]).
mod infinite_as_null {
    use super::*;

    pub fn serialize<S: Serializer>(value: &f64, serializer: S) -> Result<S::Ok, S::Error> {
        value.is_finite().then_some(*value).serialize(serializer)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(deserializer)?.unwrap_or(f64::INFINITY))
    }
}

/// Serde of a power-iteration mode whose values may not be finite (springs too stiff for
/// f64): each such value is written as null and read as NaN, which stops the next iteration
/// at once as the value it stands for would ([`SpringSet::largest_frequency`]).
mod non_finite_as_null {
    use super::*;

    pub fn serialize<S: Serializer>(values: &[f64], serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_seq(values.iter().map(|v| v.is_finite().then_some(*v)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(deserializer: D) -> Result<Vec<f64>, D::Error> {
        let values = Vec::<Option<f64>>::deserialize(deserializer)?;
        Ok(values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    }
}

/// One spring: stiffness k and its mass-scaled Jacobian on the (x, y, θ) of body i and,
/// unless it is a wall, of body j.
#[derive(Clone, Copy, Debug)]
struct Spring {
    i: usize,
    j: Option<usize>,
    on_i: [f64; 3],
    on_j: [f64; 3],
    k: f64,
}

/// The springs of a world at one pose, as terms k·ĵĵᵀ of M^(−½)·K·M^(−½).
pub struct SpringSet<'a> {
    bodies: &'a [SubParticle],
    springs: Vec<Spring>,
}

/// One body's part of a spring's mass-scaled Jacobian.
fn scaled_jacobian(body: &SubParticle, point: DVec2, direction: DVec2) -> [f64; 3] {
    let translation = 1.0 / body.mass.sqrt();
    [
        direction.x * translation,
        direction.y * translation,
        (point - body.position).perp_dot(direction) / body.inertia.sqrt(),
    ]
}

fn one_norm(row: &[f64; 3]) -> f64 {
    row.iter().map(|v| v.abs()).sum()
}

fn dot(a: &[f64; 3], b: &[f64]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Power iterations after the warm start: enough for the Rayleigh quotient to settle within a
/// few per cent on a confined sample of a few hundred bodies (tests/stability.rs).
pub const POWER_ITERATIONS: usize = 30;

impl<'a> SpringSet<'a> {
    /// No springs yet, for these bodies.
    pub fn new(bodies: &'a [SubParticle]) -> Self {
        Self {
            bodies,
            springs: Vec::new(),
        }
    }

    /// A spring of stiffness `k` (N/m) along unit `direction` at `point`, between body `i` and
    /// body `j` (`None`: a wall, which does not move with the spring).
    pub fn add_spring(
        &mut self,
        i: usize,
        j: Option<usize>,
        point: DVec2,
        direction: DVec2,
        k: f64,
    ) {
        if k <= 0.0 {
            return;
        }
        let on_i = scaled_jacobian(&self.bodies[i], point, -direction);
        let on_j = j.map_or([0.0; 3], |j| {
            scaled_jacobian(&self.bodies[j], point, direction)
        });
        self.springs.push(Spring {
            i,
            j,
            on_i,
            on_j,
            k,
        });
    }

    /// A rotational spring `k` (N·m/rad) between the rotations of bodies `i` and `j`.
    pub fn add_rotational(&mut self, i: usize, j: usize, k: f64) {
        if k <= 0.0 {
            return;
        }
        self.springs.push(Spring {
            i,
            j: Some(j),
            on_i: [0.0, 0.0, -1.0 / self.bodies[i].inertia.sqrt()],
            on_j: [0.0, 0.0, 1.0 / self.bodies[j].inertia.sqrt()],
            k,
        });
    }

    /// Gershgorin's bound: ω_max² ≤ the largest absolute row sum, where a spring adds
    /// k·|ĵ_q|·‖ĵ‖₁ to the row of each of its degrees of freedom q. Safe but loose: on a
    /// confined sample it is several times the true ω_max² (tests/stability.rs).
    pub fn gershgorin(&self) -> StabilityLimit {
        let mut rows = vec![[0.0_f64; 3]; self.bodies.len()];
        for s in &self.springs {
            let norm = one_norm(&s.on_i) + one_norm(&s.on_j);
            for (row, v) in rows[s.i].iter_mut().zip(&s.on_i) {
                *row += s.k * v.abs() * norm;
            }
            if let Some(j) = s.j {
                for (row, v) in rows[j].iter_mut().zip(&s.on_j) {
                    *row += s.k * v.abs() * norm;
                }
            }
        }
        let mut best = (0.0, None);
        for (b, row) in rows.iter().enumerate() {
            let largest = row.iter().copied().fold(0.0, f64::max);
            if largest > best.0 {
                best = (largest, Some(b));
            }
        }
        limit_of(best.0, best.1)
    }

    /// y = M^(−½)·K·M^(−½)·x over the 3 degrees of freedom of every body.
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        y.fill(0.0);
        for s in &self.springs {
            let (i, j) = (3 * s.i, s.j.map(|j| 3 * j));
            let mut stretch = dot(&s.on_i, &x[i..i + 3]);
            if let Some(j) = j {
                stretch += dot(&s.on_j, &x[j..j + 3]);
            }
            let f = s.k * stretch;
            for (y, v) in y[i..i + 3].iter_mut().zip(&s.on_i) {
                *y += f * v;
            }
            if let Some(j) = j {
                for (y, v) in y[j..j + 3].iter_mut().zip(&s.on_j) {
                    *y += f * v;
                }
            }
        }
    }

    /// The highest natural frequency, estimated by power iteration on M^(−½)·K·M^(−½) from
    /// `mode` (the last estimate's mode, or anything not orthogonal to the top modes; it is
    /// updated), as the Rayleigh quotient: a lower bound of ω_max² that converges on it. The
    /// body named is the one that moves most in the mode.
    pub fn largest_frequency(&self, mode: &mut Vec<f64>, iterations: usize) -> StabilityLimit {
        let n = 3 * self.bodies.len();
        if mode.len() != n || mode.iter().all(|v| *v == 0.0) {
            // A fixed start with every degree of freedom present (no random state: the
            // estimate is part of a deterministic run).
            *mode = (0..n)
                .map(|k| 1.0 + 0.5 * ((k * 7919) % 13) as f64 / 13.0)
                .collect();
        }
        let mut next = vec![0.0; n];
        let mut rayleigh = 0.0;
        for _ in 0..iterations {
            let norm = mode.iter().map(|v| v * v).sum::<f64>().sqrt();
            if !(norm > 0.0 && norm.is_finite()) {
                break;
            }
            mode.iter_mut().for_each(|v| *v /= norm);
            self.apply(mode, &mut next);
            rayleigh = mode.iter().zip(&next).map(|(a, b)| a * b).sum::<f64>();
            std::mem::swap(mode, &mut next);
        }
        let body = (0..self.bodies.len())
            .map(|b| (b, mode[3 * b..3 * b + 3].iter().map(|v| v * v).sum::<f64>()))
            .filter(|(_, amplitude)| *amplitude > 0.0)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(b, _)| b);
        limit_of(rayleigh, body)
    }
}

/// dt_crit = 2/ω for ω² = `omega_squared` (infinite without springs).
fn limit_of(omega_squared: f64, body: Option<usize>) -> StabilityLimit {
    if omega_squared > 0.0 {
        StabilityLimit {
            time_step: 2.0 / omega_squared.sqrt(),
            body,
        }
    } else {
        StabilityLimit {
            time_step: f64::INFINITY,
            body: None,
        }
    }
}
