//! Sample `k` of a sweep: its base, its values and its noise seed, from `(seed, k)` alone,
//! so a run is the same whether it ran alone, in a shard or in the whole sweep.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::quantity::Quantity;
use super::spec::{Distribution, Sweep};
use rsp_experiment::scenario::schema::ScenarioFile;
use rsp_experiment::scenario::{self, Scenario, ScenarioError};

/// One sample of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Its index.
    pub index: u64,
    /// Which base it perturbs.
    pub base: usize,
    /// The sampled values, in the sweep's parameter order.
    pub values: Vec<(Quantity, f64)>,
    /// The seed of its measurement noise.
    pub noise_seed: u64,
}

impl Sweep {
    /// Sample `index`: the base `index mod bases`; the noise seed, then every uniform
    /// quantity in order, drawn from ChaCha8 seeded with `seed` on stream `index`; the grid
    /// quantities from cell `index mod cells` of their full factorial (the first varying
    /// fastest).
    pub fn sample(&self, index: u64) -> Sample {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed);
        rng.set_stream(index);
        // 63 bits: a TOML integer is an i64, and `sweep case` writes the seed as one.
        let noise_seed = rng.next_u64() >> 1;
        let mut cell = index % self.grid_cells().max(1);
        let values = self
            .parameters
            .iter()
            .map(|&(q, d)| {
                let v = match d {
                    Distribution::Uniform { low, high } => low + (high - low) * rng.random::<f64>(),
                    Distribution::Grid { low, high, points } => {
                        let n = u64::from(points.max(1));
                        let i = cell % n;
                        cell /= n;
                        if n == 1 {
                            low
                        } else {
                            low + (high - low) * i as f64 / (n - 1) as f64
                        }
                    }
                };
                (q, v)
            })
            .collect();
        let bases = self.bases.len().max(1) as u64;
        Sample {
            index,
            base: (index % bases) as usize,
            values,
            noise_seed,
        }
    }

    /// The scenario file of `sample`: its base with the sweep's controllers and run length,
    /// every sampled value applied, its noise seed and a name naming the sample.
    pub fn scenario_file(&self, sample: &Sample) -> Option<ScenarioFile> {
        let base = self.bases.get(sample.base)?;
        let mut file = self.prepare(base);
        for &(q, v) in &sample.values {
            q.apply(v, &mut file);
        }
        file.noise.seed = sample.noise_seed;
        Some(file)
    }

    /// The runnable scenario of `sample`.
    pub fn scenario(&self, sample: &Sample) -> Result<Scenario, ScenarioError> {
        let base = self.bases.get(sample.base);
        match (base, self.scenario_file(sample)) {
            (Some(base), Some(file)) => scenario::validate(file, &base.origin, &base.dir),
            _ => Err(ScenarioError::Invalid {
                origin: self.name.clone(),
                problems: vec![rsp_model::model_file::Problem {
                    field: "base".into(),
                    reason: format!("sample {} has no base {}", sample.index, sample.base),
                }],
            }),
        }
    }
}
