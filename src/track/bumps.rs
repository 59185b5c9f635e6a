//! A deterministic road-surface bump field.
//!
//! Each bumpy segment carries its own sum of `WAVES` plane waves in the (s, d) plane of the road:
//! wavelengths within half an octave of the segment's `wavelength_m`, directions within ±30° of the
//! driving direction (so the bumps run mostly across the road, like the undulations of a fast
//! sequence of bends), random phases. The amplitudes are chosen so the field's RMS height equals
//! `rms_height_m`. All random numbers come from ChaCha8 seeded by the track's `bump_seed` and the
//! segment index, so a track file always produces the same surface.

use chacha20::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// Number of plane waves per segment.
pub const WAVES: usize = 6;

/// One plane wave: height `amp_m · sin(k_s·u + k_d·d + phase)`.
#[derive(Debug, Clone, Copy)]
pub struct Wave {
    pub k_s_radpm: f64,
    pub k_d_radpm: f64,
    pub phase_rad: f64,
    pub amp_m: f64,
}

/// The waves of one segment (empty when the segment is smooth).
#[derive(Debug, Clone, Default)]
pub struct SegmentBumps {
    pub waves: Vec<Wave>,
}

impl SegmentBumps {
    /// Builds the waves of segment `index` for a field of RMS height `rms_m` and wavelength `lambda_m`.
    pub fn new(seed: u64, index: usize, rms_m: f64, lambda_m: f64) -> Self {
        if rms_m <= 0.0 {
            return Self::default();
        }
        let mut rng =
            ChaCha8Rng::seed_from_u64(seed ^ (index as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        // A sum of N unit sines with amplitude a has RMS a·sqrt(N/2).
        let amp = rms_m * (2.0 / WAVES as f64).sqrt();
        let waves = (0..WAVES)
            .map(|_| {
                let lambda = lambda_m * 2f64.powf(rng.random_range(-0.5..0.5));
                let dir = rng.random_range(-30f64..30.0).to_radians();
                let k = std::f64::consts::TAU / lambda;
                Wave {
                    k_s_radpm: k * dir.cos(),
                    k_d_radpm: k * dir.sin(),
                    phase_rad: rng.random_range(0.0..std::f64::consts::TAU),
                    amp_m: amp,
                }
            })
            .collect();
        Self { waves }
    }

    /// Height of this segment's field at `u` metres past the segment start and lateral offset `d_m`.
    #[inline]
    pub fn height(&self, u_m: f64, d_m: f64) -> f64 {
        self.waves
            .iter()
            .map(|w| w.amp_m * (w.k_s_radpm * u_m + w.k_d_radpm * d_m + w.phase_rad).sin())
            .sum()
    }
}
