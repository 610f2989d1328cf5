//! The plant's sensors: encoders (quantisation and seeded Gaussian noise), load cells, and the
//! measurement delay (a preallocated ring of readings). Conventions, "Plant and closed loop":
//! encoder reading = round((α + n)/Δ)·Δ, Δ = 2π/counts_per_turn, n ~ N(0, σ²); tension reading =
//! T + N(0, σ_T²); a delay of k control periods returns the reading taken k periods earlier.

use crate::error::{CdprError, Result};
use crate::signals::Measurement;

/// Rotary encoders on the winches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoders {
    /// Counts per winch turn (> 0): the quantum is Δ = 2π/counts_per_turn.
    pub counts_per_turn: f64,
    /// Standard deviation σ of the angle noise added before quantisation (rad, ≥ 0).
    pub noise: f64,
}

/// Load cells on the cables.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TensionSensors {
    /// Standard deviation σ_T of the tension noise (N, ≥ 0).
    pub noise: f64,
}

impl Encoders {
    pub(crate) fn check(&self) -> Result<()> {
        if !(self.counts_per_turn.is_finite() && self.counts_per_turn > 0.0) {
            return Err(CdprError::invalid(
                "encoders.counts_per_turn",
                format!("must be finite and > 0, got {}", self.counts_per_turn),
            ));
        }
        check_noise("encoders.noise", self.noise)
    }

    /// The quantum Δ = 2π/counts_per_turn (rad).
    pub fn quantum(&self) -> f64 {
        std::f64::consts::TAU / self.counts_per_turn
    }
}

impl TensionSensors {
    pub(crate) fn check(&self) -> Result<()> {
        check_noise("tension_sensors.noise", self.noise)
    }
}

fn check_noise(argument: &'static str, noise: f64) -> Result<()> {
    if noise.is_finite() && noise >= 0.0 {
        Ok(())
    } else {
        Err(CdprError::invalid(argument, format!("must be finite and >= 0, got {noise}")))
    }
}

/// SplitMix64 (Steele, Lea and Flood 2014) with Box–Muller normal deviates: a small seeded
/// generator whose sequence depends on the seed only.
#[derive(Clone, Debug)]
pub struct Noise {
    state: u64,
    spare: Option<f64>,
}

impl Noise {
    pub fn new(seed: u64) -> Noise {
        Noise { state: seed, spare: None }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform on (0, 1]: 53 random bits, never 0 (Box–Muller takes its logarithm).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal deviate (Box–Muller; the second deviate of each pair is kept).
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let radius = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(radius * s);
        radius * c
    }

    /// σ·N(0, 1), drawing nothing when σ = 0 (exact sensors stay exact and do not shift the
    /// sequence of the noisy ones).
    pub fn scaled(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            0.0
        } else {
            sigma * self.normal()
        }
    }
}

/// The encoder reading of angle `alpha`: round((α + n)/Δ)·Δ.
pub fn encoder_reading(encoders: &Encoders, alpha: f64, noise: f64) -> f64 {
    let quantum = encoders.quantum();
    ((alpha + noise) / quantum).round() * quantum
}

/// The last k + 1 readings, preallocated: [`DelayLine::push`] stores the reading taken now and
/// hands back the one taken k pushes earlier.
#[derive(Clone, Debug)]
pub struct DelayLine {
    slots: Vec<Measurement>,
    head: usize,
}

impl DelayLine {
    pub fn new(n: usize, delay: usize) -> DelayLine {
        DelayLine {
            slots: vec![Measurement::new(n); delay + 1],
            head: 0,
        }
    }

    /// Fills every slot with `reading` (what the sensors read at reset).
    pub fn fill(&mut self, reading: &Measurement) {
        for slot in &mut self.slots {
            copy_measurement(reading, slot);
        }
        self.head = 0;
    }

    /// The slot to write the reading of now into; then [`DelayLine::oldest`] is the reading k
    /// pushes earlier.
    pub fn advance(&mut self) -> &mut Measurement {
        self.head = (self.head + 1) % self.slots.len();
        &mut self.slots[self.head]
    }

    /// The reading taken k pushes before the one at the head (the head itself when k = 0).
    pub fn oldest(&self) -> &Measurement {
        &self.slots[(self.head + 1) % self.slots.len()]
    }
}

/// Copies one reading into another of the same size, without allocating.
pub fn copy_measurement(from: &Measurement, to: &mut Measurement) {
    to.time = from.time;
    to.angles.copy_from_slice(&from.angles);
    to.rates.copy_from_slice(&from.rates);
    to.tensions.copy_from_slice(&from.tensions);
    to.has_rates = from.has_rates;
    to.has_tensions = from.has_tensions;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_deviates_have_unit_variance_and_are_seeded() {
        let mut a = Noise::new(7);
        let samples: Vec<f64> = (0..200_000).map(|_| a.normal()).collect();
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let var = samples.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / samples.len() as f64;
        // Standard errors: 1/√N ≈ 0.0022 for the mean, √(2/N) ≈ 0.0032 for the variance.
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
        let mut b = Noise::new(7);
        assert_eq!(b.normal(), samples[0]);
        assert_ne!(Noise::new(8).normal(), samples[0]);
    }

    #[test]
    fn quantisation_rounds_to_the_nearest_count() {
        let e = Encoders {
            counts_per_turn: 4.0,
            noise: 0.0,
        };
        let q = std::f64::consts::FRAC_PI_2;
        assert_eq!(encoder_reading(&e, 0.3 * q, 0.0), 0.0);
        assert_eq!(encoder_reading(&e, 0.7 * q, 0.0), q);
        assert_eq!(encoder_reading(&e, -1.6 * q, 0.0), -2.0 * q);
    }

    #[test]
    fn the_delay_line_returns_the_reading_k_pushes_earlier() {
        let mut line = DelayLine::new(1, 2);
        let mut m = Measurement::new(1);
        line.fill(&m);
        let mut seen = Vec::new();
        for k in 1..=5 {
            m.time = k as f64;
            copy_measurement(&m, line.advance());
            seen.push(line.oldest().time);
        }
        assert_eq!(seen, vec![0.0, 0.0, 1.0, 2.0, 3.0]);
        let mut now = DelayLine::new(1, 0);
        now.fill(&m);
        m.time = 9.0;
        copy_measurement(&m, now.advance());
        assert_eq!(now.oldest().time, 9.0);
    }
}
