//! The starts Gymnasium's `reset(seed=s)` draws: numpy's `SeedSequence(s)` seeding a `PCG64`
//! (what `gymnasium.utils.seeding.np_random` builds), and `Generator.uniform`'s
//! `low + (high − low) · next_double` for each dimension of the start box in turn.

/// numpy's `SeedSequence(seed).generate_state(4, uint64)`: the pool of four 32-bit words mixed
/// from the seed's 32-bit words, then hashed out into eight words.
fn seed_sequence(seed: u64) -> [u64; 4] {
    const INIT_A: u32 = 0x43b0_d7e5;
    const MULT_A: u32 = 0x931e_8875;
    const INIT_B: u32 = 0x8b51_f9dd;
    const MULT_B: u32 = 0x58f3_8ded;
    let mut hash = INIT_A;
    let mut hashmix = |v: u32| {
        let mut v = v ^ hash;
        hash = hash.wrapping_mul(MULT_A);
        v = v.wrapping_mul(hash);
        v ^ (v >> 16)
    };
    let mix = |x: u32, y: u32| {
        let r = 0xca01_f9dd_u32
            .wrapping_mul(x)
            .wrapping_sub(0x4973_f715_u32.wrapping_mul(y));
        r ^ (r >> 16)
    };
    // numpy's entropy words: the seed's 32-bit words, least significant first.
    let words: &[u32] = &[seed as u32, (seed >> 32) as u32];
    let words = if seed >> 32 == 0 { &words[..1] } else { words };
    let mut pool = [0u32; 4];
    for (i, slot) in pool.iter_mut().enumerate() {
        *slot = hashmix(words.get(i).copied().unwrap_or(0));
    }
    for src in 0..4 {
        for dst in 0..4 {
            if src != dst {
                let h = hashmix(pool[src]);
                pool[dst] = mix(pool[dst], h);
            }
        }
    }
    let mut hash = INIT_B;
    let mut out = [0u32; 8];
    for (i, slot) in out.iter_mut().enumerate() {
        let mut v = pool[i % 4] ^ hash;
        hash = hash.wrapping_mul(MULT_B);
        v = v.wrapping_mul(hash);
        *slot = v ^ (v >> 16);
    }
    [0, 1, 2, 3].map(|k| u64::from(out[2 * k]) | (u64::from(out[2 * k + 1]) << 32))
}

/// numpy's `PCG64`: a 128-bit LCG with the XSL-RR output.
struct Pcg64 {
    state: u128,
    inc: u128,
}

const MULTIPLIER: u128 = (2_549_297_995_355_413_924 << 64) | 4_865_540_595_714_422_341;

impl Pcg64 {
    /// `PCG64(SeedSequence(seed))`.
    fn new(seed: u64) -> Self {
        let [a, b, c, d] = seed_sequence(seed);
        let initial = (u128::from(a) << 64) | u128::from(b);
        let sequence = (u128::from(c) << 64) | u128::from(d);
        let mut rng = Self {
            state: 0,
            inc: (sequence << 1) | 1,
        };
        rng.step();
        rng.state = rng.state.wrapping_add(initial);
        rng.step();
        rng
    }

    fn step(&mut self) {
        self.state = self.state.wrapping_mul(MULTIPLIER).wrapping_add(self.inc);
    }

    fn next_u64(&mut self) -> u64 {
        self.step();
        let x = ((self.state >> 64) as u64) ^ (self.state as u64);
        x.rotate_right((self.state >> 122) as u32)
    }

    /// numpy's `next_double`: 53 random bits in [0, 1).
    fn next_double(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
    }
}

/// The start `reset(seed=seed)` draws over `bounds`: `uniform(low, high)` for each dimension with
/// `low < high`, in order; `low` itself for a fixed one (MountainCar-v0's velocity 0).
pub fn start(seed: u64, bounds: &[(f64, f64)]) -> Vec<f64> {
    let mut rng = Pcg64::new(seed);
    bounds
        .iter()
        .map(|&(lo, hi)| {
            if hi > lo {
                lo + (hi - lo) * rng.next_double()
            } else {
                lo
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `gym.make("MountainCar-v0").reset(seed=s)`'s positions, as Gymnasium 1.4.0 with numpy
    /// 2.4.6 printed them (`fixtures/gym/mountain_car_v0_trajectory.csv` has more).
    #[test]
    fn the_starts_are_gymnasiums() {
        let bounds = [(-0.6, -0.4), (0.0, 0.0)];
        for (seed, position) in [
            (0, -0.4726076625357092),
            (1, -0.49763567505994866),
            (42, -0.44520879028880733),
            (2024, -0.46483373240374365),
            (123_456_789_012, -0.4867870649810677),
        ] {
            assert_eq!(start(seed, &bounds), [position, 0.0], "seed {seed}");
        }
    }
}
