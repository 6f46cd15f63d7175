//! The random numbers of one camera sample's path: a PCG32 stream seeded from (pixel,
//! sample index, frame seed) only, so images do not depend on thread count or bucket order.

pub struct Rng {
    state: u64,
    inc: u64,
}

fn mix64(mut x: u64) -> u64 {
    x ^= x >> 33;
    x = x.wrapping_mul(0xff51_afd7_ed55_8ccd);
    x ^= x >> 33;
    x = x.wrapping_mul(0xc4ce_b9fe_1a85_ec53);
    x ^ (x >> 33)
}

impl Rng {
    pub fn for_sample(x: i32, y: i32, sample: u32, seed: u32) -> Rng {
        let key = mix64(
            ((x as u32 as u64) << 32 | y as u32 as u64)
                ^ mix64(u64::from(seed) << 32 | u64::from(sample)),
        );
        let mut r = Rng {
            state: 0,
            inc: (mix64(key ^ 0x9e37_79b9_7f4a_7c15) << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(key);
        r.next_u32();
        r
    }

    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    pub fn next2(&mut self) -> [f32; 2] {
        [self.uniform(), self.uniform()]
    }

    pub fn next3(&mut self) -> [f32; 3] {
        [self.uniform(), self.uniform(), self.uniform()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_deterministic_uniform_and_distinct() {
        let mut a = Rng::for_sample(3, 4, 5, 6);
        let mut b = Rng::for_sample(3, 4, 5, 6);
        let mut c = Rng::for_sample(3, 4, 6, 6);
        let (mut sum, n) = (0.0f64, 100_000);
        let mut same = 0;
        for _ in 0..n {
            let x = a.uniform();
            assert_eq!(x, b.uniform());
            assert!((0.0..1.0).contains(&x));
            if x == c.uniform() {
                same += 1;
            }
            sum += f64::from(x);
        }
        assert!((sum / n as f64 - 0.5).abs() < 0.005);
        assert!(same < 10);
    }
}
