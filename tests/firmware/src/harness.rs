//! The measurement harness (feature `harness`): instructions per decision from SysTick, calibrated
//! against a loop of a known instruction count (QEMU `-icount shift=0` makes the clock count
//! instructions), timings over the closed loop and at a grid point with exact hits for every
//! action and one with none, the action sequence, and their report.

use crate::plant::{Ctl, STATES};
use crate::scalar::S;
use crate::{decide, decide_f64, fail};
use core::arch::asm;
use core::ptr::addr_of_mut;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_semihosting::hprintln;

/// The longest episode the harness records (the recorded step limit of the three plants).
pub const MAX_STEPS: usize = 1000;

/// Decisions timed together at one state.
const REPEAT: u32 = 1000;

/// Whether the `f64`-observation path is timed too: on the Cortex-M4F; the M0's 16 KiB of RAM
/// hold the controller and one buffer of timings.
pub const TIME_F64: bool = cfg!(target_abi = "eabihf");

static mut ACTIONS: [u8; MAX_STEPS] = [0; MAX_STEPS];
static mut TICKS: [u16; MAX_STEPS] = [0; MAX_STEPS];
static mut TICKS_F64: [u16; if TIME_F64 { MAX_STEPS } else { 0 }] =
    [0; if TIME_F64 { MAX_STEPS } else { 0 }];

/// SysTick, free-running, and its calibration.
pub struct Timer {
    per_tick_milli: u64,
    actions: &'static mut [u8],
    ticks: &'static mut [u16],
    ticks_f64: &'static mut [u16],
    load: u32,
}

#[inline(always)]
fn now() -> u32 {
    SYST::get_current()
}

#[inline(always)]
fn ticks_since(start: u32) -> u32 {
    // SysTick counts down from 0xFFFFFF.
    start.wrapping_sub(now()) & 0x00FF_FFFF
}

/// Executes exactly `2·n` instructions (`subs` and `bne` per round).
#[inline(never)]
fn spin(n: u32) {
    // SAFETY: a register-only countdown loop.
    unsafe {
        asm!("2:", "subs {0}, {0}, #1", "bne 2b", inout(reg) n => _, options(nomem, nostack));
    }
}

/// Median, least and greatest of `ticks`, sorted in place by insertion (a few hundred bytes
/// instead of the library's quicksort).
fn spread(ticks: &mut [u16]) -> (u32, u32, u32) {
    for i in 1..ticks.len() {
        let mut j = i;
        while j > 0 && ticks[j - 1] > ticks[j] {
            ticks.swap(j - 1, j);
            j -= 1;
        }
    }
    let n = ticks.len();
    if n == 0 {
        return (0, 0, 0);
    }
    (
        u32::from(ticks[n / 2]),
        u32::from(ticks[0]),
        u32::from(ticks[n - 1]),
    )
}

impl Timer {
    /// Starts SysTick and calibrates it.
    pub fn start() -> Self {
        let Some(mut cp) = cortex_m::Peripherals::take() else {
            fail("peripherals")
        };
        cp.SYST.set_clock_source(SystClkSource::Core);
        cp.SYST.set_reload(0x00FF_FFFF);
        cp.SYST.clear_current();
        cp.SYST.enable_counter();
        let rounds = 1_000_000u32;
        let t = now();
        spin(rounds);
        let calib = ticks_since(t).max(1);
        // SAFETY: the only references to the buffers, taken once.
        let (actions, ticks, ticks_f64) = unsafe {
            (
                &mut *addr_of_mut!(ACTIONS),
                &mut *addr_of_mut!(TICKS),
                &mut *addr_of_mut!(TICKS_F64),
            )
        };
        Self {
            per_tick_milli: (2 * u64::from(rounds) * 1000) / u64::from(calib),
            actions,
            ticks,
            ticks_f64,
            load: 0,
        }
    }

    fn instr(&self, ticks: u64) -> u64 {
        ticks * self.per_tick_milli / 1000
    }

    /// Loads the model, timed.
    pub fn load(
        &mut self,
        c: &mut Ctl,
        model: &[u8],
    ) -> Result<friq_core::model::ModelInfo, friq_core::Error> {
        let t = now();
        let r = crate::load(c, model);
        self.load = ticks_since(t);
        r
    }

    /// Decision `step` of the closed loop, timed (and the same decision on the `f64` observation).
    pub fn decide(
        &mut self,
        c: &Ctl,
        step: usize,
        observation: &[S],
        state: &[f64],
    ) -> Result<friq_core::model::Decision<S>, friq_core::Error> {
        let t = now();
        let d = decide(c, observation);
        let dt = ticks_since(t);
        if let Some(slot) = self.ticks.get_mut(step) {
            *slot = dt.min(u32::from(u16::MAX)) as u16;
        }
        if TIME_F64 {
            let t = now();
            let d64 = decide_f64(c, state);
            let dt = ticks_since(t);
            if d64.is_err() {
                fail("a decision failed");
            }
            if let Some(slot) = self.ticks_f64.get_mut(step) {
                *slot = dt.min(u32::from(u16::MAX)) as u16;
            }
        }
        d
    }

    /// The action of decision `step`.
    pub fn record(&mut self, step: usize, action: u8) {
        if let Some(slot) = self.actions.get_mut(step) {
            *slot = action;
        }
    }

    /// Times `REPEAT` decisions at `s`; instructions per decision.
    fn repeat(&self, c: &Ctl, s: [S; STATES], on_f64: bool) -> u64 {
        let o = s.map(<S as friq_core::Scalar>::to_f64);
        let t = now();
        let mut acc = 0usize;
        for _ in 0..REPEAT {
            let d = if on_f64 {
                decide_f64(c, core::hint::black_box(&o))
            } else {
                decide(c, core::hint::black_box(&s))
            };
            match d {
                Ok(d) => acc += d.action,
                Err(_) => fail("a timed decision failed"),
            }
        }
        core::hint::black_box(acc);
        self.instr(u64::from(ticks_since(t))) / u64::from(REPEAT)
    }

    /// Times decisions at a grid point where every action is an exact hit and at one where none
    /// is, then reports everything.
    pub fn report(&mut self, c: &Ctl, steps: usize) {
        if steps > MAX_STEPS {
            fail("the episode is longer than the harness records");
        }
        let (exact_state, interp_state) = probe_states(c);
        let exact_f64 = exact_state
            .filter(|_| TIME_F64)
            .map(|s| self.repeat(c, s, true));
        let exact = exact_state.map(|s| self.repeat(c, s, false));
        let interp = interp_state.map(|s| self.repeat(c, s, false));

        let mut seq = [0u8; MAX_STEPS];
        for (d, &a) in seq.iter_mut().zip(&self.actions[..steps]) {
            *d = b'0' + a;
        }
        hprintln!(
            "actions: {}",
            core::str::from_utf8(&seq[..steps]).unwrap_or("?")
        );
        hprintln!("instructions_per_tick_milli: {}", self.per_tick_milli);
        hprintln!("load_instructions: {}", self.instr(u64::from(self.load)));
        let ticks = &mut self.ticks[..steps];
        let mean = ticks.iter().map(|&x| u64::from(x)).sum::<u64>() / steps.max(1) as u64;
        let (median, min, max) = spread(ticks);
        let p = self.per_tick_milli;
        let instr = |t: u32| u64::from(t) * p / 1000;
        hprintln!(
            "decision_instructions: median {} min {} max {}",
            instr(median),
            instr(min),
            instr(max)
        );
        if TIME_F64 {
            let ticks = &mut self.ticks_f64[..steps];
            let (median, min, max) = spread(ticks);
            hprintln!(
                "decision_f64_instructions: median {} min {} max {}",
                instr(median),
                instr(min),
                instr(max)
            );
        }
        hprintln!("decision_mean_instructions: {}", mean * p / 1000);
        // A plant's grid may have no point where every action (or none) is an exact hit.
        if let Some(x) = exact_f64 {
            hprintln!("exact_hit_f64_instructions: {}", x);
        }
        if let Some(x) = exact {
            hprintln!("exact_hit_instructions: {}", x);
        }
        if let Some(x) = interp {
            hprintln!("interpolated_instructions: {}", x);
        }
    }
}

/// How many actions are exact hits at state `s` (a grid point).
fn exact_hits(c: &Ctl, s: &[S; STATES]) -> usize {
    let Ok(mut loc) = c.locate(s) else { return 0 };
    let mut hits = 0;
    for &ai in c.action_indices() {
        if let Some(slot) = loc.index.last_mut() {
            *slot = ai;
        }
        if c.rules().exact(&loc.index).is_some() {
            hits += 1;
        }
    }
    hits
}

/// The first grid point (over the quantization levels, the last dimension fastest) where every
/// action is an exact hit, and the first where none is.
fn probe_states(c: &Ctl) -> (Option<[S; STATES]>, Option<[S; STATES]>) {
    let (mut exact, mut interp) = (None, None);
    let mut at = [0usize; STATES];
    loop {
        let mut s = [<S as friq_core::Scalar>::ZERO; STATES];
        for (k, (slot, &i)) in s.iter_mut().zip(&at).enumerate() {
            match c.levels(k).get(i) {
                Some(&x) => *slot = x,
                None => return (exact, interp),
            }
        }
        let hits = exact_hits(c, &s);
        if hits == c.actions().len() && exact.is_none() {
            exact = Some(s);
        }
        if hits == 0 && interp.is_none() {
            interp = Some(s);
        }
        if exact.is_some() && interp.is_some() {
            return (exact, interp);
        }
        // The next grid point: an odometer over the dimensions' levels.
        let mut k = STATES;
        loop {
            let Some(prev) = k.checked_sub(1) else {
                return (exact, interp);
            };
            k = prev;
            at[k] += 1;
            if at[k] < c.levels(k).len() {
                break;
            }
            at[k] = 0;
        }
    }
}
