//! Spikes in an accelerometer channel: found by a robust z-score of each
//! sample against its neighbourhood, and replaced by linear interpolation.
//!
//! The detector is the Hampel identifier (Pearson 2002, "Outliers in process
//! modeling and identification", IEEE Trans. Control Syst. Technol. 10(1),
//! 55–63): the residual of each sample from the median of a window of
//! 2·[`HALF_WINDOW`] + 1 samples centred on it, r_k = x_k − med_k, scaled by
//! the window's robust standard deviation σ̂_k = 1.4826·med|x_j − med_k| (the
//! MAD estimate, consistent for a normal distribution). So that a smooth
//! stretch, whose local MAD tends to 0, does not flag its own rounding,
//! σ̂_k is bounded below by the record's robust σ of the first differences,
//! 1.4826·median|x_{k+1} − x_k|. A sample with |r_k| > [`Z_THRESHOLD`]·σ̂_k
//! belongs to a spike when its run of such samples is at most
//! [`MAX_SPIKE_SAMPLES`] long (an electrical transient, a bit error); a longer
//! run is a real event of the signal (or saturation, a separate check) and is
//! left alone. Each spike is replaced by the straight line between the two
//! good samples around it, so it costs the identification those few samples
//! instead of dominating the least-squares fit of the whole record.
//!
//! The threshold is high (12 σ̂) because vehicle accelerations are impulsive
//! (rail joints, wheel flats): it flags what no dynamic signal of the record
//! does, not the tail of its own distribution.

/// Half width h of the median window, samples.
pub const HALF_WINDOW: usize = 3;
/// Robust z-score above which a sample is an outlier.
pub const Z_THRESHOLD: f64 = 12.0;
/// Longest run of outliers taken as a spike, samples.
pub const MAX_SPIKE_SAMPLES: usize = 3;

/// A spike: first sample and length, and its largest robust z-score.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spike {
    /// First sample index.
    pub start: usize,
    /// Samples.
    pub len: usize,
    /// Largest |r|/σ̂ in it.
    pub z: f64,
}

/// The spikes of `x` (module docs).
pub fn find_spikes(x: &[f64]) -> Vec<Spike> {
    let n = x.len();
    if n < 2 * HALF_WINDOW + 2 {
        return Vec::new();
    }
    // global scale: the robust σ of the first differences
    let diffs: Vec<f64> = x.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
    let global = 1.4826 * super::timestamps::median(&diffs);
    // |r_k| / σ̂_k per sample, σ̂_k = max(local MAD, global)
    let mut abs = vec![0.0; n];
    let mut win = [0.0; 2 * HALF_WINDOW + 1];
    let mut dev = [0.0; 2 * HALF_WINDOW + 1];
    for k in 0..n {
        let lo = k.saturating_sub(HALF_WINDOW);
        let hi = (k + HALF_WINDOW + 1).min(n);
        let w = &mut win[..hi - lo];
        w.copy_from_slice(&x[lo..hi]);
        let med = median_small(w);
        let d = &mut dev[..hi - lo];
        for (dj, xj) in d.iter_mut().zip(&x[lo..hi]) {
            *dj = (xj - med).abs();
        }
        let scale = (1.4826 * median_small(d)).max(global);
        abs[k] = if scale > 0.0 {
            (x[k] - med).abs() / scale
        } else {
            0.0
        };
    }
    let mut out = Vec::new();
    let mut k = 0;
    while k < n {
        if abs[k] <= Z_THRESHOLD {
            k += 1;
            continue;
        }
        let start = k;
        let mut z: f64 = 0.0;
        while k < n && abs[k] > Z_THRESHOLD {
            z = z.max(abs[k]);
            k += 1;
        }
        if k - start <= MAX_SPIKE_SAMPLES {
            out.push(Spike {
                start,
                len: k - start,
                z,
            });
        }
    }
    out
}

/// The median of a short slice (sorted in place).
fn median_small(w: &mut [f64]) -> f64 {
    w.sort_unstable_by(f64::total_cmp);
    let m = w.len();
    if m % 2 == 1 {
        w[m / 2]
    } else {
        0.5 * (w[m / 2 - 1] + w[m / 2])
    }
}

/// Replaces each spike by the line between the samples around it (the
/// nearest good sample at a record end).
pub fn interpolate_spikes(x: &mut [f64], spikes: &[Spike]) {
    let n = x.len();
    for s in spikes {
        let end = s.start + s.len;
        let (a, b) = (s.start.checked_sub(1), (end < n).then_some(end));
        for k in s.start..end {
            x[k] = match (a, b) {
                (Some(a), Some(b)) => {
                    let w = (k - a) as f64 / (b - a) as f64;
                    x[a] + w * (x[b] - x[a])
                }
                (Some(a), None) => x[a],
                (None, Some(b)) => x[b],
                (None, None) => x[k],
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    fn noisy(n: usize) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha20Rng::seed_from_u64(7);
        (0..n)
            .map(|k| {
                let t = k as f64 / 2000.0;
                3.0 * (2.0 * std::f64::consts::PI * 12.0 * t).sin()
                    + 20.0 * (2.0 * std::f64::consts::PI * 150.0 * t).sin()
                    + rng.random_range(-1.0..1.0)
            })
            .collect()
    }

    #[test]
    fn a_single_spike_is_found_and_removed_and_a_clean_record_has_none() {
        let clean = noisy(6000);
        assert!(find_spikes(&clean).is_empty());
        let mut x = clean.clone();
        x[3001] += 5000.0;
        let s = find_spikes(&x);
        assert_eq!(s.len(), 1, "{s:?}");
        assert_eq!((s[0].start, s[0].len), (3001, 1));
        interpolate_spikes(&mut x, &s);
        let want = 0.5 * (clean[3000] + clean[3002]);
        assert!((x[3001] - want).abs() < 1e-12);
    }

    #[test]
    fn a_long_excursion_is_not_a_spike() {
        let mut x = noisy(6000);
        for v in &mut x[2000..2010] {
            *v += 800.0;
        }
        assert!(find_spikes(&x).is_empty());
    }
}
