//! [`Clusters`]: which sub-particles are still joined by intact bonds. A cluster is one
//! particle of the assembly: an intact base particle, or a fragment of a broken one.

use super::body::SubParticle;
use super::bond::Bond;

/// The partition of the bodies into clusters, by union–find over the intact bonds.
#[derive(Clone, Debug, PartialEq)]
pub struct Clusters {
    /// Cluster label of each body, 0‥count, numbered in order of each cluster's lowest body.
    labels: Vec<u32>,
    count: usize,
}

impl Clusters {
    /// The clusters of `body_count` bodies joined by the intact `bonds`.
    pub fn new(body_count: usize, bonds: &[Bond]) -> Self {
        let mut parent: Vec<usize> = (0..body_count).collect();
        fn root(parent: &mut [usize], mut k: usize) -> usize {
            while parent[k] != k {
                parent[k] = parent[parent[k]];
                k = parent[k];
            }
            k
        }
        for bond in bonds.iter().filter(|b| b.is_intact()) {
            let (a, b) = (
                root(&mut parent, bond.i as usize),
                root(&mut parent, bond.j as usize),
            );
            if a != b {
                // The lower index becomes the root, so labels do not depend on bond order.
                let (low, high) = (a.min(b), a.max(b));
                parent[high] = low;
            }
        }
        let mut labels = vec![u32::MAX; body_count];
        let mut count = 0;
        for k in 0..body_count {
            let r = root(&mut parent, k);
            if labels[r] == u32::MAX {
                labels[r] = count;
                count += 1;
            }
            labels[k] = labels[r];
        }
        Self {
            labels,
            count: count as usize,
        }
    }

    /// Number of clusters (particles).
    pub fn count(&self) -> usize {
        self.count
    }

    /// Cluster label of body `k`.
    pub fn label(&self, k: usize) -> u32 {
        self.labels[k]
    }

    /// The cluster labels of all bodies.
    pub fn labels(&self) -> &[u32] {
        &self.labels
    }

    /// Area of each cluster, m² (sum of its bodies' areas).
    pub fn areas(&self, bodies: &[SubParticle]) -> Vec<f64> {
        let mut areas = vec![0.0; self.count];
        for (body, &label) in bodies.iter().zip(&self.labels) {
            areas[label as usize] += body.area;
        }
        areas
    }
}
