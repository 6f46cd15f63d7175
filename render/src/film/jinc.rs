//! The Bessel filter's kernel: jinc(x) = 2·J1(πx)/(πx), the 2-D analogue of sinc.

/// J1 by the rational and asymptotic approximations of Numerical Recipes (`bessj1`),
/// accurate to about 1e-8: far below what a pixel filter can show.
fn bessel_j1(x: f64) -> f64 {
    let ax = x.abs();
    if ax < 8.0 {
        let y = x * x;
        let n = x
            * (72_362_614_232.0
                + y * (-7_895_059_235.0
                    + y * (242_396_853.1
                        + y * (-2_972_611.439 + y * (15_704.482_60 + y * -30.160_366_06)))));
        let d = 144_725_228_442.0
            + y * (2_300_535_178.0
                + y * (18_583_304.74 + y * (99_447.433_94 + y * (376.999_139_7 + y))));
        n / d
    } else {
        let z = 8.0 / ax;
        let y = z * z;
        let xx = ax - 2.356_194_491;
        let p = 1.0
            + y * (0.183_105e-2
                + y * (-0.351_639_649_6e-4 + y * (0.245_752_017_4e-5 + y * -0.240_337_019e-6)));
        let q = 0.046_874_999_95
            + y * (-0.200_269_087_3e-3
                + y * (0.844_919_909_6e-5 + y * (-0.882_289_87e-6 + y * 0.105_787_412e-6)));
        let r = (std::f64::consts::FRAC_2_PI / ax).sqrt() * (xx.cos() * p - z * xx.sin() * q);
        if x < 0.0 { -r } else { r }
    }
}

pub(super) fn jinc(x: f64) -> f64 {
    let px = std::f64::consts::PI * x;
    if px.abs() < 1e-6 {
        1.0
    } else {
        2.0 * bessel_j1(px) / px
    }
}

/// First zero of jinc, so that `jinc(ρ·JINC_ZERO/r)` is a window ending at radius r.
pub(super) const JINC_ZERO: f64 = 1.219_669_891_266_504_5;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values() {
        assert!((bessel_j1(1.0) - 0.440_050_585_744_933_5).abs() < 1e-7);
        assert!((bessel_j1(10.0) - 0.043_472_746_168_861_44).abs() < 1e-7);
        assert!((bessel_j1(-3.0) + 0.339_058_958_525_936_4).abs() < 1e-7);
        assert!(jinc(JINC_ZERO).abs() < 1e-7);
        assert_eq!(jinc(0.0), 1.0);
    }
}
