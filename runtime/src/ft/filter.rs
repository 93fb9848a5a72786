//! The Butterworth low-pass (thesis Sec. 2.6, Eq. 2.61), designed at run time as a cascade of
//! second-order sections, and its multi-channel state.
//!
//! **Design.** The order-N analog prototype has its poles on the unit circle's left half,
//! pₖ = exp(iπ(2k + N + 1)/(2N)), k = 0 … N−1: conjugate pairs with −Re pₖ = sin φₖ,
//! φₖ = π(2k + 1)/(2N), k < ⌊N/2⌋, and for odd N the real pole −1. The cutoff is prewarped,
//! Ωc = 2·fs·tan(π·fc/fs), so that the bilinear transform s = 2·fs·(1 − z⁻¹)/(1 + z⁻¹) puts
//! the −3 dB point exactly at fc. With K = tan(π·fc/fs), a pair's factor s² + 2 sin φ·Ωc·s + Ωc²
//! becomes the section
//!
//! ```text
//!        K²·(1 + 2z⁻¹ + z⁻²)
//! H(z) = ───────────────────────────────────────────────   divided through by a₀ = 1 + 2K sin φ + K²,
//!        a₀ + 2(K² − 1)·z⁻¹ + (1 − 2K sin φ + K²)·z⁻²
//! ```
//!
//! and the real pole the first-order section K·(1 + z⁻¹) / ((1 + K) + (K − 1)·z⁻¹). Every
//! section has unity DC gain, so the cascade has too, and every zero is at z = −1 (Nyquist).
//! The first-order section comes first, then the pairs from the lowest Q (largest sin φ) to
//! the highest, so that the resonant sections see an already smoothed signal.
//!
//! **Numerics.** Each section runs in transposed direct form II (two states per section and
//! channel). Cascaded sections keep the poles where the design put them; the expanded
//! polynomial of Eq. 2.61 ([`Butterworth::transfer_function`], for comparison only) loses
//! digits fast with the order at low fc/fs.
//!
//! **Start.** The first sample x₀ (or [`LowPass::reset_to`]) puts every section in its
//! steady state for the constant input x₀, so a constant input gives that constant out from the
//! first tick, with no start transient. The filter keeps that steady state exact: it runs the
//! sections on the deviation x − x₀ from a zero state and adds x₀ back. By linearity and unity
//! DC gain this is the same filter as one whose section states start at their steady state for
//! x₀ (for transposed direct form II, s₁ = (1 − b₀)·x₀, s₂ = (b₂ − a₂)·x₀), but a constant x₀
//! comes out bit for bit, where those states would drift by the sections' rounded DC gain
//! (1 + a₁ + a₂ = 4K²/a₀ cancels: a relative error of about ε/K², 10⁻¹² at fc/fs = 1/250).
//!
//! Written here rather than taken from a crate: the Butterworth crates found (`iir_filters`
//! 0.1.3, last released in 2023; `butterworth` 0.1, transfer-function form and zero-phase
//! filtering of a recorded signal; `numeris`' control module, a general numerics library) filter
//! one scalar channel at a time, and their documentation shows no start in the first sample's
//! steady state, which is the part that matters here; the design itself is thirty lines.

use std::f64::consts::PI;

use nalgebra::Complex;
use thiserror::Error;

/// The order the thesis uses on the F/T wrench and the joint state (Sec. 3.2.1).
pub const DEFAULT_ORDER: usize = 5;

/// The largest order [`Butterworth::new`] accepts.
pub const MAX_ORDER: usize = 16;

/// Why a filter could not be designed or could not take a sample.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum FilterError {
    /// The order is zero or above [`MAX_ORDER`].
    #[error("a Butterworth filter of order {order} cannot be designed: give an order from 1 to {max} (the thesis uses 5)", max = MAX_ORDER)]
    Order {
        /// The order asked for.
        order: usize,
    },
    /// The sample rate is not a positive finite number.
    #[error(
        "sample rate {0} Hz is not a positive finite number: give the rate the filter is called at, in Hz"
    )]
    SampleRate(f64),
    /// The cutoff is not strictly between 0 and the Nyquist frequency.
    #[error(
        "cutoff {cutoff_hz} Hz is not between 0 and the Nyquist frequency {nyquist_hz} Hz (half the sample rate): lower the cutoff or raise the sample rate"
    )]
    Cutoff {
        /// The cutoff asked for, Hz.
        cutoff_hz: f64,
        /// Half the sample rate, Hz.
        nyquist_hz: f64,
    },
    /// A filter of this many channels cannot be built.
    #[error("a low-pass needs at least one channel")]
    NoChannels,
    /// A sample has the wrong number of channels.
    #[error("sample has {got} channels, the filter has {expected}")]
    Channels {
        /// Channels of the filter.
        expected: usize,
        /// Length of the sample.
        got: usize,
    },
    /// A sample holds NaN or an infinity (the filter's state is left as it was).
    #[error(
        "channel {channel} of the sample is {value}, not a finite number; the filter's state was left unchanged"
    )]
    NotFinite {
        /// The channel.
        channel: usize,
        /// Its value.
        value: f64,
    },
}

/// One second-order section y/x = (b₀ + b₁z⁻¹ + b₂z⁻²) / (1 + a₁z⁻¹ + a₂z⁻²); a first-order
/// section has b₂ = a₂ = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Numerator b₀, b₁, b₂.
    pub b: [f64; 3],
    /// Denominator a₁, a₂ (a₀ = 1).
    pub a: [f64; 2],
}

impl Section {
    /// The section's response at z⁻¹ = `zinv`.
    fn at(&self, zinv: Complex<f64>) -> Complex<f64> {
        let num = self.b[0] + zinv * (self.b[1] + zinv * self.b[2]);
        let den = 1.0 + zinv * (self.a[0] + zinv * self.a[1]);
        num / den
    }
}

/// A digital Butterworth low-pass of order N, as ⌈N/2⌉ sections (see the module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    order: usize,
    cutoff_hz: f64,
    sample_rate_hz: f64,
    sections: Vec<Section>,
}

impl Butterworth {
    /// Designs the order-`order` low-pass with its −3 dB point at `cutoff_hz` for samples at
    /// `sample_rate_hz` (bilinear transform with the cutoff prewarped).
    pub fn new(order: usize, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self, FilterError> {
        if order == 0 || order > MAX_ORDER {
            return Err(FilterError::Order { order });
        }
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(FilterError::SampleRate(sample_rate_hz));
        }
        let nyquist_hz = sample_rate_hz / 2.0;
        if !(cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < nyquist_hz) {
            return Err(FilterError::Cutoff {
                cutoff_hz,
                nyquist_hz,
            });
        }
        let k = (PI * cutoff_hz / sample_rate_hz).tan();
        let k2 = k * k;
        let mut sections = Vec::with_capacity(order.div_ceil(2));
        if order % 2 == 1 {
            let a0 = 1.0 + k;
            sections.push(Section {
                b: [k / a0, k / a0, 0.0],
                a: [(k - 1.0) / a0, 0.0],
            });
        }
        // Pairs from the lowest Q (φ nearest π/2) to the highest.
        for i in (0..order / 2).rev() {
            let damping = 2.0 * k * (PI * (2 * i + 1) as f64 / (2 * order) as f64).sin();
            let a0 = 1.0 + damping + k2;
            let b0 = k2 / a0;
            sections.push(Section {
                b: [b0, 2.0 * b0, b0],
                a: [2.0 * (k2 - 1.0) / a0, (1.0 - damping + k2) / a0],
            });
        }
        Ok(Butterworth {
            order,
            cutoff_hz,
            sample_rate_hz,
            sections,
        })
    }

    /// The thesis's filter: order [`DEFAULT_ORDER`].
    pub fn default_order(cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self, FilterError> {
        Butterworth::new(DEFAULT_ORDER, cutoff_hz, sample_rate_hz)
    }

    /// The order N.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The −3 dB frequency, Hz.
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// The sample rate the design is for, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The sections, in the order a sample passes them.
    pub fn sections(&self) -> &[Section] {
        &self.sections
    }

    /// The complex frequency response H(e^{iω}), ω = 2π·`f_hz`/fs.
    pub fn response(&self, f_hz: f64) -> Complex<f64> {
        let w = 2.0 * PI * f_hz / self.sample_rate_hz;
        let zinv = Complex::new(w.cos(), -w.sin());
        self.sections
            .iter()
            .fold(Complex::new(1.0, 0.0), |h, s| h * s.at(zinv))
    }

    /// |H| at `f_hz`.
    pub fn gain(&self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }

    /// The cascade as one transfer function (b, a) of Eq. 2.61, each of N + 1 coefficients in
    /// powers of z⁻¹, a₀ = 1. For comparison and display: filtering runs the sections.
    pub fn transfer_function(&self) -> (Vec<f64>, Vec<f64>) {
        let mut b = vec![1.0];
        let mut a = vec![1.0];
        for s in &self.sections {
            b = poly_mul(&b, &s.b);
            a = poly_mul(&a, &[1.0, s.a[0], s.a[1]]);
        }
        // An odd order's first-order section adds a zero coefficient at the end.
        b.truncate(self.order + 1);
        a.truncate(self.order + 1);
        (b, a)
    }
}

fn poly_mul(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, pi) in p.iter().enumerate() {
        for (j, qj) in q.iter().enumerate() {
            out[i + j] += pi * qj;
        }
    }
    out
}

/// A [`Butterworth`] design running on a fixed number of channels (e.g. 6 for a wrench, n for
/// joint positions), each filtered independently. Sized once; filtering does not allocate.
#[derive(Debug, Clone, PartialEq)]
pub struct LowPass {
    design: Butterworth,
    channels: usize,
    /// Per channel, per section: the two states of transposed direct form II, of the deviation
    /// from `origin`.
    state: Vec<[f64; 2]>,
    /// Per channel: the sample the state started at (x₀ of the module doc).
    origin: Vec<f64>,
    started: bool,
}

impl LowPass {
    /// A filter of `channels` channels; the first sample it filters sets its state.
    pub fn new(design: Butterworth, channels: usize) -> Result<Self, FilterError> {
        if channels == 0 {
            return Err(FilterError::NoChannels);
        }
        let state = vec![[0.0; 2]; channels * design.sections.len()];
        Ok(LowPass {
            design,
            channels,
            state,
            origin: vec![0.0; channels],
            started: false,
        })
    }

    /// The design.
    pub fn design(&self) -> &Butterworth {
        &self.design
    }

    /// The number of channels.
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Whether a sample has set the state yet.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Forgets the state: the next sample sets it again.
    pub fn reset(&mut self) {
        self.started = false;
    }

    /// Sets every section to its steady state for the constant input `sample`, so that
    /// filtering `sample` again returns it.
    pub fn reset_to(&mut self, sample: &[f64]) -> Result<(), FilterError> {
        self.check(sample)?;
        self.origin.copy_from_slice(sample);
        self.state.fill([0.0; 2]);
        self.started = true;
        Ok(())
    }

    /// Filters one sample of every channel into `out`. The first sample after
    /// [`LowPass::new`] or [`LowPass::reset`] first sets the state ([`LowPass::reset_to`]).
    /// A sample of the wrong length or with a non-finite value is refused and changes no state.
    pub fn filter(&mut self, sample: &[f64], out: &mut [f64]) -> Result<(), FilterError> {
        self.check(sample)?;
        if out.len() != self.channels {
            return Err(FilterError::Channels {
                expected: self.channels,
                got: out.len(),
            });
        }
        out.copy_from_slice(sample);
        self.filter_in_place(out)
    }

    /// Filters `samples` in place (see [`LowPass::filter`]).
    pub fn filter_in_place(&mut self, samples: &mut [f64]) -> Result<(), FilterError> {
        self.check(samples)?;
        if !self.started {
            self.reset_to(samples)?;
        }
        let n = self.design.sections.len();
        for (c, (x, &x0)) in samples.iter_mut().zip(&self.origin).enumerate() {
            let mut v = *x - x0;
            for (s, st) in self
                .design
                .sections
                .iter()
                .zip(&mut self.state[c * n..(c + 1) * n])
            {
                let w = s.b[0] * v + st[0];
                st[0] = s.b[1] * v - s.a[0] * w + st[1];
                st[1] = s.b[2] * v - s.a[1] * w;
                v = w;
            }
            *x = x0 + v;
        }
        Ok(())
    }

    fn check(&self, sample: &[f64]) -> Result<(), FilterError> {
        if sample.len() != self.channels {
            return Err(FilterError::Channels {
                expected: self.channels,
                got: sample.len(),
            });
        }
        match sample.iter().position(|v| !v.is_finite()) {
            Some(channel) => Err(FilterError::NotFinite {
                channel,
                value: sample[channel],
            }),
            None => Ok(()),
        }
    }
}
