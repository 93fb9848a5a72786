//! The Butterworth low-pass of `runtime::ft`: its design against scipy, its frequency response
//! against the analog prototype, its start at the first sample, and its errors.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The reference values are scipy's digits as printed, one of them −1/√2.
#![allow(clippy::approx_constant)]

use std::f64::consts::PI;

use taskc_runtime::ft::{Butterworth, DEFAULT_ORDER, FilterError, LowPass, MAX_ORDER};

struct Case {
    order: usize,
    cutoff_hz: f64,
    sample_rate_hz: f64,
    b: &'static [f64],
    a: &'static [f64],
    freqs_hz: &'static [f64],
    h_re: &'static [f64],
    h_im: &'static [f64],
}

// Computed once with scipy 1.17.1 (numpy 2.4.6), for each case:
//   b, a = scipy.signal.butter(order, cutoff_hz, btype='low', fs=sample_rate_hz, output='ba')
//   sos  = scipy.signal.butter(order, cutoff_hz, btype='low', fs=sample_rate_hz, output='sos')
//   _, h = scipy.signal.sosfreqz(sos, worN=freqs_hz, fs=sample_rate_hz)
// with freqs_hz = [0, fc/2, fc, 2·fc, min(10·fc, 0.45·fs)]; h_re, h_im = h.real, h.imag.
const CASES: &[Case] = &[
    Case {
        order: 1,
        cutoff_hz: 5.0,
        sample_rate_hz: 500.0,
        b: &[0.03046874709125383, 0.03046874709125383],
        a: &[1.0, -0.9390625058174923],
        freqs_hz: &[0.0, 2.5, 5.0, 10.0, 50.0],
        h_re: &[
            0.999999999999999,
            0.8000789678749268,
            0.5000000000000001,
            0.199683996022792,
            0.009268077254810096,
        ],
        h_im: &[
            0.0,
            -0.39994076191246003,
            -0.49999999999999933,
            -0.3997628018652578,
            -0.09582369226245126,
        ],
    },
    Case {
        order: 1,
        cutoff_hz: 50.0,
        sample_rate_hz: 500.0,
        b: &[0.24523727525278557, 0.24523727525278557],
        a: &[1.0, -0.5095254494944288],
        freqs_hz: &[0.0, 25.0, 50.0, 100.0, 225.0],
        h_re: &[
            0.9999999999999999,
            0.8080060427094332,
            0.5,
            0.16666666666666666,
            0.0026413652361300666,
        ],
        h_im: &[
            0.0,
            -0.3938683506636129,
            -0.5,
            -0.3726779962499649,
            -0.05132629370819033,
        ],
    },
    Case {
        order: 2,
        cutoff_hz: 5.0,
        sample_rate_hz: 500.0,
        b: &[
            0.0009446918438401507,
            0.0018893836876803015,
            0.0009446918438401507,
        ],
        a: &[1.0, -1.911197067426073, 0.9149758348014336],
        freqs_hz: &[0.0, 2.5, 5.0, 10.0, 50.0],
        h_re: &[
            0.9999999999999882,
            0.7060394524542056,
            8.163032802597159e-15,
            -0.17627899771229874,
            -0.009266455263162363,
        ],
        h_im: &[
            0.0,
            -0.6653866511350708,
            -0.7071067811865445,
            -0.16592410299327923,
            -0.0012794615120284114,
        ],
    },
    Case {
        order: 2,
        cutoff_hz: 50.0,
        sample_rate_hz: 500.0,
        b: &[0.0674552738890719, 0.1349105477781438, 0.0674552738890719],
        a: &[1.0, -1.1429805025399011, 0.41280159809618877],
        freqs_hz: &[0.0, 25.0, 50.0, 100.0, 225.0],
        h_re: &[
            0.9999999999999998,
            0.7216411614505825,
            -1.3011708596536714e-16,
            -0.1538461538461538,
            -0.0026413281843038258,
        ],
        h_im: &[
            0.0,
            -0.6525264892250316,
            -0.7071067811865476,
            -0.12162606385262995,
            -0.0001927425543683651,
        ],
    },
    Case {
        order: 3,
        cutoff_hz: 200.0,
        sample_rate_hz: 1000.0,
        b: &[
            0.09853116092392705,
            0.29559348277178116,
            0.29559348277178116,
            0.09853116092392705,
        ],
        a: &[
            1.0,
            -0.5772405248063026,
            0.42178704868956163,
            -0.056297236491842595,
        ],
        freqs_hz: &[0.0, 100.0, 200.0, 400.0, 450.0],
        h_re: &[
            1.0,
            0.5952380952380951,
            -0.5000000000000002,
            -0.00603712491172265,
            -0.0003483679759265133,
        ],
        h_im: &[
            0.0,
            -0.7985957062499249,
            -0.5000000000000002,
            0.011687319897079862,
            0.0014834158887393194,
        ],
    },
    Case {
        order: 4,
        cutoff_hz: 5.0,
        sample_rate_hz: 500.0,
        b: &[
            8.984861463970648e-07,
            3.593944585588259e-06,
            5.390916878382389e-06,
            3.593944585588259e-06,
            8.984861463970648e-07,
        ],
        a: &[
            1.0,
            -3.835825540647348,
            5.520819136622229,
            -3.5335352194630145,
            0.848555999266477,
        ],
        freqs_hz: &[0.0, 2.5, 5.0, 10.0, 50.0],
        h_re: &[
            1.0000000000000102,
            0.20849334545471115,
            -0.7071067811865502,
            0.013046644815131386,
            8.472447015522465e-05,
        ],
        h_im: &[
            0.0,
            -0.9760364336278706,
            1.0589591651005083e-14,
            0.0607479813943122,
            2.191100038083217e-05,
        ],
    },
    Case {
        order: 4,
        cutoff_hz: 50.0,
        sample_rate_hz: 500.0,
        b: &[
            0.004824343357716228,
            0.019297373430864913,
            0.02894606014629737,
            0.019297373430864913,
            0.004824343357716228,
        ],
        a: &[
            1.0,
            -2.369513007182038,
            2.313988414415881,
            -1.054665405878568,
            0.18737949236818502,
        ],
        freqs_hz: &[0.0, 25.0, 50.0, 100.0, 225.0],
        h_re: &[
            0.9999999999999998,
            0.24441483531234373,
            -0.7071067811865476,
            0.014263469949096682,
            6.950443274736116e-06,
        ],
        h_im: &[
            0.0,
            -0.9680308428253676,
            6.754416233913747e-16,
            0.03733627611945364,
            9.407005749743762e-07,
        ],
    },
    Case {
        order: 5,
        cutoff_hz: 5.0,
        sample_rate_hz: 500.0,
        b: &[
            2.768871412401303e-08,
            1.3844357062006514e-07,
            2.768871412401303e-07,
            2.768871412401303e-07,
            1.3844357062006514e-07,
            2.768871412401303e-08,
        ],
        a: &[
            1.0,
            -4.796681599817806,
            9.20724237509201,
            -8.84036968250099,
            4.245786473289919,
            -0.8159766800242779,
        ],
        freqs_hz: &[0.0, 2.5, 5.0, 10.0, 50.0],
        h_re: &[
            1.0000000000000075,
            -0.10621285331950092,
            -0.4999999999999924,
            0.030909402647276863,
            2.609192581474011e-06,
        ],
        h_im: &[
            0.0,
            -0.9938539241950038,
            0.5000000000000083,
            0.003261186591093897,
            -8.051960712806771e-06,
        ],
    },
    Case {
        order: 5,
        cutoff_hz: 50.0,
        sample_rate_hz: 500.0,
        b: &[
            0.001282581078960685,
            0.006412905394803425,
            0.01282581078960685,
            0.01282581078960685,
            0.006412905394803425,
            0.001282581078960685,
        ],
        a: &[
            1.0,
            -2.9754221097456828,
            3.8060181193204103,
            -2.5452528683304663,
            0.8811300754378365,
            -0.1254306221553556,
        ],
        freqs_hz: &[0.0, 25.0, 50.0, 100.0, 225.0],
        h_re: &[
            1.0000000000000004,
            -0.06140868081836912,
            -0.4999999999999994,
            0.017825131014074146,
            5.985285730867919e-08,
        ],
        h_im: &[
            0.0,
            -0.9977334706373719,
            0.5,
            -0.0014704887244074445,
            -3.559493908892076e-07,
        ],
    },
    Case {
        order: 5,
        cutoff_hz: 10.0,
        sample_rate_hz: 1000.0,
        b: &[
            2.768871412401303e-08,
            1.3844357062006514e-07,
            2.768871412401303e-07,
            2.768871412401303e-07,
            1.3844357062006514e-07,
            2.768871412401303e-08,
        ],
        a: &[
            1.0,
            -4.796681599817806,
            9.20724237509201,
            -8.84036968250099,
            4.245786473289919,
            -0.8159766800242779,
        ],
        freqs_hz: &[0.0, 5.0, 10.0, 20.0, 100.0],
        h_re: &[
            1.0000000000000075,
            -0.10621285331950092,
            -0.4999999999999924,
            0.030909402647276863,
            2.609192581474011e-06,
        ],
        h_im: &[
            0.0,
            -0.9938539241950038,
            0.5000000000000083,
            0.003261186591093897,
            -8.051960712806771e-06,
        ],
    },
    Case {
        order: 8,
        cutoff_hz: 5.0,
        sample_rate_hz: 500.0,
        b: &[
            8.098259786747707e-13,
            6.478607829398165e-12,
            2.267512740289358e-11,
            4.535025480578716e-11,
            5.6687818507233944e-11,
            4.535025480578716e-11,
            2.267512740289358e-11,
            6.478607829398165e-12,
            8.098259786747707e-13,
        ],
        a: &[
            1.0,
            -7.677940205392836,
            25.797219528171233,
            -49.54122563778755,
            59.47613197003973,
            -45.7087344779167,
            21.960120132116103,
            -6.0301722352443194,
            0.7246009262216517,
        ],
        freqs_hz: &[0.0, 2.5, 5.0, 10.0, 50.0],
        h_re: &[
            0.9999999999999667,
            -0.8797600972329463,
            0.707106781186552,
            -0.0034056266128319455,
            6.734296240369011e-09,
        ],
        h_im: &[
            0.0,
            -0.4754019067025703,
            5.373387783017821e-14,
            0.0018495763956039165,
            3.646812230294237e-09,
        ],
    },
    Case {
        order: 8,
        cutoff_hz: 50.0,
        sample_rate_hz: 500.0,
        b: &[
            2.395964410377617e-05,
            0.00019167715283020936,
            0.0006708700349057328,
            0.0013417400698114655,
            0.001677175087264332,
            0.0013417400698114655,
            0.0006708700349057328,
            0.00019167715283020936,
            2.395964410377617e-05,
        ],
        a: &[
            1.0,
            -4.784514894995809,
            10.445041065534665,
            -13.457719890241556,
            11.12933103916398,
            -6.025260397297651,
            2.0792738030118767,
            -0.4172171569897821,
            0.03720010070484524,
        ],
        freqs_hz: &[0.0, 25.0, 50.0, 100.0, 225.0],
        h_re: &[
            1.000000000000001,
            -0.8442261782645023,
            0.7071067811865472,
            -0.001125399629579699,
            4.749090237090828e-11,
        ],
        h_im: &[
            0.0,
            -0.5359776095442085,
            -2.336368917509247e-15,
            0.0011373078387836117,
            1.2830527475880554e-11,
        ],
    },
];

fn design(c: &Case) -> Butterworth {
    Butterworth::new(c.order, c.cutoff_hz, c.sample_rate_hz).unwrap()
}

fn label(c: &Case) -> String {
    format!(
        "order {} fc {} fs {}",
        c.order, c.cutoff_hz, c.sample_rate_hz
    )
}

/// |x − r| ≤ tol · max |r|: the polynomial's coefficients span many magnitudes, so each is
/// compared on the scale of the largest.
fn assert_coefficients(ours: &[f64], reference: &[f64], what: &str) {
    assert_eq!(ours.len(), reference.len(), "{what}: length");
    let scale = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (i, (x, r)) in ours.iter().zip(reference).enumerate() {
        assert!(
            (x - r).abs() <= 1e-9 * scale,
            "{what}[{i}]: {x} vs scipy {r} (scale {scale})"
        );
    }
}

#[test]
fn the_cascade_is_scipys_transfer_function() {
    assert!(CASES.iter().any(|c| c.order == 8));
    for c in CASES {
        let (b, a) = design(c).transfer_function();
        assert_coefficients(&b, c.b, &format!("{} b", label(c)));
        assert_coefficients(&a, c.a, &format!("{} a", label(c)));
    }
}

#[test]
fn the_frequency_response_is_scipys() {
    for c in CASES {
        let d = design(c);
        for (i, &f) in c.freqs_hz.iter().enumerate() {
            let h = d.response(f);
            let (re, im) = (c.h_re[i], c.h_im[i]);
            let err = ((h.re - re).powi(2) + (h.im - im).powi(2)).sqrt();
            let size = (re * re + im * im).sqrt();
            assert!(
                err <= 1e-9 * size + 1e-15,
                "{} at {f} Hz: {h} vs scipy {re}{im:+}i",
                label(c)
            );
        }
    }
}

/// The bilinear transform maps the digital frequency f to the analog Ω = 2·fs·tan(π f/fs), so
/// the digital gain is exactly the prototype's, |H|² = 1/(1 + (Ω/Ωc)^(2N)), Ωc prewarped.
fn prototype_gain_squared(order: usize, cutoff_hz: f64, fs: f64, f: f64) -> f64 {
    let omega = 2.0 * fs * (PI * f / fs).tan();
    let omega_c = 2.0 * fs * (PI * cutoff_hz / fs).tan();
    1.0 / (1.0 + (omega / omega_c).powi(2 * order as i32))
}

#[test]
fn unity_dc_gain_and_minus_3_db_at_the_cutoff() {
    for order in 1..=MAX_ORDER {
        for (fc, fs) in [(2.0, 500.0), (10.0, 500.0), (40.0, 100.0), (200.0, 1000.0)] {
            let d = Butterworth::new(order, fc, fs).unwrap();
            assert_eq!(d.sections().len(), order.div_ceil(2));
            // 1 + a₁ + a₂ = 4K²/a₀ cancels in each section: a relative error of about ε/K²
            // (ε ≈ 2.2e-16, K² ≈ 1.6e-4 at fc/fs = 1/250), a few sections' worth.
            assert!(
                (d.gain(0.0) - 1.0).abs() < 1e-10,
                "order {order} fc {fc}: DC"
            );
            let db = 20.0 * d.gain(fc).log10();
            assert!(
                (d.gain(fc).powi(2) - 0.5).abs() < 1e-12,
                "order {order} fc {fc}: {db} dB at the cutoff"
            );
        }
    }
}

#[test]
fn attenuation_above_the_cutoff_is_the_prewarped_prototypes() {
    for order in [1, 2, 3, 4, 5, 8] {
        for (fc, fs) in [(5.0, 500.0), (20.0, 500.0)] {
            let d = Butterworth::new(order, fc, fs).unwrap();
            for f in [2.0 * fc, 10.0 * fc] {
                let want = prototype_gain_squared(order, fc, fs, f);
                let got = d.gain(f).powi(2);
                assert!(
                    (got - want).abs() <= 1e-9 * want,
                    "order {order} fc {fc} at {f} Hz: |H|² {got} vs {want}"
                );
            }
        }
    }
    // And not the unwarped one: at fc = 20 % of fs the difference shows.
    let d = Butterworth::new(5, 100.0, 500.0).unwrap();
    let unwarped = 1.0 / (1.0 + 2.0f64.powi(10));
    assert!((d.gain(200.0).powi(2) - unwarped).abs() > 0.1 * unwarped);
}

const SAMPLE: [f64; 6] = [11.8, -3.25, 0.0, 1e3, -0.07, 4.0e-6];

#[test]
fn a_constant_first_sample_comes_out_unchanged_from_the_first_tick() {
    for order in 1..=MAX_ORDER {
        for (fc, fs) in [(2.0, 500.0), (10.0, 500.0), (200.0, 500.0)] {
            let mut lp = LowPass::new(Butterworth::new(order, fc, fs).unwrap(), 6).unwrap();
            assert!(!lp.started());
            let mut out = [0.0; 6];
            for tick in 0..2000 {
                lp.filter(&SAMPLE, &mut out).unwrap();
                for (k, (y, x)) in out.iter().zip(SAMPLE).enumerate() {
                    assert_eq!(
                        *y, x,
                        "order {order} fc {fc} tick {tick} channel {k}: {y} vs {x}"
                    );
                }
            }
            // `reset_to` starts at another constant the same way.
            let other = SAMPLE.map(|v| -2.0 * v);
            lp.reset_to(&other).unwrap();
            lp.filter(&other, &mut out).unwrap();
            for (y, x) in out.iter().zip(other) {
                assert_eq!(*y, x, "after reset_to");
            }
        }
    }
}

#[test]
fn a_step_is_smoothed_and_settles() {
    let fs = 500.0;
    let mut lp = LowPass::new(Butterworth::default_order(5.0, fs).unwrap(), 1).unwrap();
    assert_eq!(lp.design().order(), DEFAULT_ORDER);
    let mut y = [0.0];
    lp.filter(&[0.0], &mut y).unwrap();
    lp.filter(&[1.0], &mut y).unwrap();
    assert!(y[0].abs() < 1e-3, "a 5 Hz low-pass does not jump: {}", y[0]);
    for _ in 0..(2.0 * fs) as usize {
        lp.filter(&[1.0], &mut y).unwrap();
    }
    assert!((y[0] - 1.0).abs() < 1e-6, "settled after 2 s: {}", y[0]);
    // `reset` forgets: the next sample starts the state again.
    lp.reset();
    lp.filter(&[-4.0], &mut y).unwrap();
    assert_eq!(y[0], -4.0);
}

#[test]
fn the_running_filter_has_the_designs_gain() {
    let (fs, fc) = (1000.0, 20.0);
    for order in [1, 2, 5, 8] {
        let d = Butterworth::new(order, fc, fs).unwrap();
        let mut lp = LowPass::new(d.clone(), 2).unwrap();
        let mut in_place = LowPass::new(d.clone(), 2).unwrap();
        for f in [5.0, 20.0, 40.0] {
            lp.reset_to(&[0.0, 0.0]).unwrap();
            in_place.reset_to(&[0.0, 0.0]).unwrap();
            let mut peak = 0.0f64;
            let mut out = [0.0; 2];
            for i in 0..(4.0 * fs) as usize {
                let t = i as f64 / fs;
                let x = [(2.0 * PI * f * t).sin(), 3.0 * (2.0 * PI * f * t).sin()];
                lp.filter(&x, &mut out).unwrap();
                let mut y = x;
                in_place.filter_in_place(&mut y).unwrap();
                assert_eq!(y, out, "filter and filter_in_place agree");
                if t > 2.0 {
                    peak = peak.max(out[0].abs());
                    assert!((out[1] - 3.0 * out[0]).abs() < 1e-9, "channels independent");
                }
            }
            let gain = d.gain(f);
            assert!(
                (peak - gain).abs() < 2e-3,
                "order {order} at {f} Hz: amplitude {peak} vs |H| {gain}"
            );
        }
    }
}

#[test]
fn invalid_designs_are_errors_that_name_the_fix() {
    let fs = 500.0;
    for order in [0, MAX_ORDER + 1, usize::MAX] {
        let e = Butterworth::new(order, 5.0, fs).unwrap_err();
        assert_eq!(e, FilterError::Order { order });
        assert!(e.to_string().contains("give an order from 1 to"), "{e}");
    }
    for fc in [
        0.0,
        -1.0,
        250.0,
        300.0,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ] {
        let e = Butterworth::new(5, fc, fs).unwrap_err();
        assert!(matches!(e, FilterError::Cutoff { .. }), "fc {fc}: {e:?}");
        assert!(e.to_string().contains("lower the cutoff"), "{e}");
    }
    for fs in [0.0, -500.0, f64::NAN, f64::INFINITY] {
        let e = Butterworth::new(5, 5.0, fs).unwrap_err();
        assert!(matches!(e, FilterError::SampleRate(_)), "fs {fs}: {e:?}");
        assert!(e.to_string().contains("give the rate"), "{e}");
    }
    // Just below Nyquist is a valid (if odd) design.
    assert!(Butterworth::new(8, 249.9, fs).is_ok());
}

#[test]
fn bad_samples_are_errors_and_change_nothing() {
    let d = Butterworth::new(5, 5.0, 500.0).unwrap();
    assert_eq!(
        LowPass::new(d.clone(), 0).unwrap_err(),
        FilterError::NoChannels
    );
    let mut lp = LowPass::new(d, 3).unwrap();
    let mut out = [0.0; 3];
    let e = lp.filter(&[1.0, 2.0], &mut out).unwrap_err();
    assert_eq!(
        e,
        FilterError::Channels {
            expected: 3,
            got: 2
        }
    );
    assert_eq!(
        lp.filter(&[1.0, 2.0, 3.0], &mut [0.0; 4]).unwrap_err(),
        FilterError::Channels {
            expected: 3,
            got: 4
        }
    );
    assert!(lp.reset_to(&[1.0; 4]).is_err());
    assert!(lp.filter_in_place(&mut [1.0; 2]).is_err());
    assert!(
        !lp.started(),
        "a refused first sample does not start the filter"
    );
    lp.filter(&[1.0, 2.0, 3.0], &mut out).unwrap();
    lp.filter(&[1.5, 2.0, 3.0], &mut out).unwrap();
    let before = lp.clone();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let e = lp.filter(&[1.0, bad, 3.0], &mut out).unwrap_err();
        assert!(
            matches!(e, FilterError::NotFinite { channel: 1, .. }),
            "{e:?}"
        );
        assert!(lp.filter_in_place(&mut [bad, 0.0, 0.0]).is_err());
        assert!(lp.reset_to(&[0.0, 0.0, bad]).is_err());
        assert_eq!(lp, before, "state unchanged by {bad}");
    }
}

/// The module doc's claim: running the deviation from x₀ is the filter whose sections start in
/// their steady state for x₀ (transposed direct form II, s₁ = (1 − b₀)x₀, s₂ = (b₂ − a₂)x₀).
#[test]
fn the_deviation_form_is_the_steady_state_start() {
    let d = Butterworth::new(5, 8.0, 500.0).unwrap();
    let x0 = 12.5;
    let mut states: Vec<[f64; 2]> = d
        .sections()
        .iter()
        .map(|s| [(1.0 - s.b[0]) * x0, (s.b[2] - s.a[1]) * x0])
        .collect();
    let mut lp = LowPass::new(d.clone(), 1).unwrap();
    for i in 0..3000 {
        let t = i as f64 / 500.0;
        let x = if i == 0 {
            x0
        } else {
            x0 + 3.0 * (2.0 * PI * 3.0 * t).sin() + (2.0 * PI * 60.0 * t).cos() - 0.5 * t
        };
        let mut v = x;
        for (s, st) in d.sections().iter().zip(&mut states) {
            let w = s.b[0] * v + st[0];
            st[0] = s.b[1] * v - s.a[0] * w + st[1];
            st[1] = s.b[2] * v - s.a[1] * w;
            v = w;
        }
        let mut y = [x];
        lp.filter_in_place(&mut y).unwrap();
        assert!((y[0] - v).abs() < 1e-9, "tick {i}: {} vs {v}", y[0]);
    }
}
