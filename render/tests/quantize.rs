//! Quantisation tables for every scalar format, and dithering.

use half::f16;
use nodal_render::camera::PixelRect;
use nodal_render::film::{
    Dither, PixelData, ScalarFormat, dither_noise, quantize, quantize_float, quantize_half,
    quantize_integer,
};

const INPUTS: [f32; 10] = [
    0.0,
    0.5,
    1.0,
    1.5,
    -0.5,
    -1.0,
    -3.0,
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
];

#[test]
fn integer_tables() {
    let table: [(ScalarFormat, [i64; 10]); 6] = [
        (ScalarFormat::Uint8, [0, 128, 255, 255, 0, 0, 0, 0, 255, 0]),
        (
            ScalarFormat::Int8,
            [0, 64, 127, 127, -64, -127, -127, 0, 127, -127],
        ),
        (
            ScalarFormat::Uint16,
            [0, 32768, 65535, 65535, 0, 0, 0, 0, 65535, 0],
        ),
        (
            ScalarFormat::Int16,
            [
                0, 16384, 32767, 32767, -16384, -32767, -32767, 0, 32767, -32767,
            ],
        ),
        (
            ScalarFormat::Uint32,
            [
                0,
                2_147_483_648,
                4_294_967_295,
                4_294_967_295,
                0,
                0,
                0,
                0,
                4_294_967_295,
                0,
            ],
        ),
        (
            ScalarFormat::Int32,
            [
                0,
                1_073_741_824,
                2_147_483_647,
                2_147_483_647,
                -1_073_741_824,
                -2_147_483_647,
                -2_147_483_647,
                0,
                2_147_483_647,
                -2_147_483_647,
            ],
        ),
    ];
    for (format, want) in table {
        for (v, w) in INPUTS.iter().zip(want) {
            assert_eq!(
                quantize_integer(format, *v, 0.0),
                w,
                "{} {v}",
                format.name()
            );
        }
        // Rounding is to nearest: just below a half step stays down.
        let max = format.max_code().unwrap() as f64;
        let below = ((0.5 - 0.01) / max) as f32;
        assert_eq!(quantize_integer(format, below, 0.0), 0, "{}", format.name());
    }
}

#[test]
fn whole_buffers_in_each_format() {
    let rect = PixelRect::new(0, 0, 5, 2);
    let values: Vec<f32> = INPUTS.to_vec();
    let q = |f| quantize(f, rect, 1, &values, Dither::Off);
    assert_eq!(
        q(ScalarFormat::Uint8),
        PixelData::Uint8(vec![0, 128, 255, 255, 0, 0, 0, 0, 255, 0])
    );
    assert_eq!(
        q(ScalarFormat::Int8),
        PixelData::Int8(vec![0, 64, 127, 127, -64, -127, -127, 0, 127, -127])
    );
    let h = |x: f32| f16::from_f32(x);
    assert_eq!(
        q(ScalarFormat::Half),
        PixelData::Half(vec![
            h(0.0),
            h(0.5),
            h(1.0),
            h(1.5),
            h(-0.5),
            h(-1.0),
            h(-3.0),
            h(0.0),
            h(65504.0),
            h(-65504.0)
        ])
    );
    assert_eq!(
        q(ScalarFormat::Float),
        PixelData::Float(vec![
            0.0,
            0.5,
            1.0,
            1.5,
            -0.5,
            -1.0,
            -3.0,
            0.0,
            f32::MAX,
            f32::MIN
        ])
    );
    for f in ScalarFormat::ALL {
        let d = q(f);
        assert_eq!((d.format(), d.len()), (f, 10));
        assert_eq!(ScalarFormat::parse(f.name()), Some(f));
        // Normalised read-back of 1.0 is 1.0 for every format.
        assert_eq!(d.normalized(2), Some(1.0), "{}", f.name());
        assert_eq!(d.normalized(7), Some(0.0), "{} NaN", f.name());
    }
    // Missing values read as zero, extra ones are ignored.
    assert_eq!(
        quantize(ScalarFormat::Uint8, rect, 2, &[1.0], Dither::Off).len(),
        20
    );
    assert_eq!(
        quantize(
            ScalarFormat::Uint8,
            PixelRect::new(0, 0, 1, 1),
            1,
            &[1.0, 1.0],
            Dither::Off
        ),
        PixelData::Uint8(vec![255])
    );
}

#[test]
fn half_and_float_edges() {
    assert_eq!(quantize_half(1.0 / 3.0), f16::from_f32(1.0 / 3.0));
    assert_eq!(quantize_half(70000.0).to_f32(), 65504.0);
    assert_eq!(quantize_half(f32::NAN).to_bits(), 0);
    assert_eq!(quantize_half(1e-9).to_f32(), 0.0);
    assert_eq!(quantize_float(f32::NAN).to_bits(), 0);
    assert_eq!(quantize_float(-0.25), -0.25);
}

#[test]
fn dithering_moves_codes_by_at_most_one_step_and_averages_to_the_value() {
    let rect = PixelRect::new(-40, 7, 216, 263);
    let n = rect.area() as usize;
    for format in ScalarFormat::ALL.into_iter().filter(|f| f.is_integer()) {
        let max = format.max_code().unwrap() as f64;
        let mut cases = vec![0.0f32, 1.0, 0.3, 0.5, 0.999, 0.001];
        if format.is_signed() {
            cases.extend([-0.3, -1.0]);
        }
        for v in cases {
            let values = vec![v; n];
            let plain = quantize(format, rect, 1, &values, Dither::Off);
            let dithered = quantize(format, rect, 1, &values, Dither::Hash { seed: 3 });
            let exact = v as f64 * max;
            let mut sum = 0.0;
            let mut changed = 0;
            for i in 0..n {
                let p = plain.normalized(i).unwrap() * max;
                let d = dithered.normalized(i).unwrap() * max;
                assert!(
                    (d - p).abs() <= 1.0 + 1e-6,
                    "{} {v}: {d} vs {p}",
                    format.name()
                );
                assert!((d - exact).abs() < 1.0 + 1e-6, "{} {v}", format.name());
                changed += (d != p) as usize;
                sum += d;
            }
            let mean = sum / n as f64;
            // 65536 values of noise uniform in one step: the mean's error is ~0.001 step.
            assert!(
                (mean - exact).abs() < 0.01,
                "{} {v}: mean {mean} vs {exact}",
                format.name()
            );
            let interior = exact.fract() != 0.0;
            assert_eq!(
                changed > 0,
                interior,
                "{} {v}: {changed} changed",
                format.name()
            );
        }
    }
}

#[test]
fn dithering_is_deterministic_and_keyed_by_image_pixel() {
    let full = PixelRect::new(0, 0, 16, 8);
    let values: Vec<f32> = (0..16 * 8 * 3).map(|i| i as f32 / 400.0).collect();
    let whole = quantize(
        ScalarFormat::Uint8,
        full,
        3,
        &values,
        Dither::Hash { seed: 1 },
    );
    assert_eq!(
        whole,
        quantize(
            ScalarFormat::Uint8,
            full,
            3,
            &values,
            Dither::Hash { seed: 1 }
        )
    );
    // The same pixels quantised as two tiles give the same codes.
    let PixelData::Uint8(whole) = whole else {
        unreachable!()
    };
    for (x0, x1) in [(0, 5), (5, 16)] {
        let tile = PixelRect::new(x0, 0, x1, 8);
        let mut part = Vec::new();
        for y in 0..8 {
            for x in x0..x1 {
                let i = (y * 16 + x) as usize * 3;
                part.extend_from_slice(&values[i..i + 3]);
            }
        }
        let PixelData::Uint8(q) = quantize(
            ScalarFormat::Uint8,
            tile,
            3,
            &part,
            Dither::Hash { seed: 1 },
        ) else {
            unreachable!()
        };
        for (k, (x, y)) in tile.pixels().enumerate() {
            let i = (y * 16 + x) as usize * 3;
            assert_eq!(&q[k * 3..k * 3 + 3], &whole[i..i + 3]);
        }
    }
    // Floating-point formats are never dithered.
    assert_eq!(
        quantize(
            ScalarFormat::Half,
            full,
            3,
            &values,
            Dither::Hash { seed: 1 }
        ),
        quantize(ScalarFormat::Half, full, 3, &values, Dither::Off)
    );
    // The noise is in [-1/2, 1/2) and varies.
    let noise: Vec<f64> = (0..1000).map(|i| dither_noise(i, -i, 2, 9)).collect();
    assert!(noise.iter().all(|n| (-0.5..0.5).contains(n)));
    assert!(noise.iter().any(|&n| n < -0.4) && noise.iter().any(|&n| n > 0.4));
}
