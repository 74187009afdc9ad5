//! friq on a Cortex-M4F: loads the model exported from the reference run (compiled in with
//! `include_bytes!`), drives the mountain car greedily from (−0.5, 0) with libm's `cos`, the
//! observations handed to the controller in its scalar type, and reports over semihosting: steps,
//! outcome, the action sequence and its checksum, and the cost of decisions in instructions (QEMU `-icount shift=0`, SysTick calibrated against a loop of a
//! known instruction count), the peak stack and the controller's RAM.

#![no_std]
#![no_main]

use core::arch::asm;
use core::mem::size_of;
use core::panic::PanicInfo;
use core::ptr::{addr_of, addr_of_mut};
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m::peripheral::SYST;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use friq_core::env::mountain_car::{MountainCar, MountainCarParams};
use friq_core::env::LibmTrig;
use friq_core::model::{Controller, Decision};

#[cfg(feature = "f64")]
mod scalar {
    pub type S = f64;
    pub const NAME: &str = "f64";
    pub static MODEL: &[u8] = include_bytes!("../../../fixtures/models/reference-f64.friq");
}
#[cfg(all(feature = "i16f16", not(feature = "f64")))]
mod scalar {
    pub type S = friq_core::fixed_point::Fx16;
    pub const NAME: &str = "i16f16";
    pub static MODEL: &[u8] = include_bytes!("../../../fixtures/models/reference-i16f16.friq");
}
#[cfg(all(feature = "i32f32", not(any(feature = "f64", feature = "i16f16"))))]
mod scalar {
    pub type S = friq_core::fixed_point::Fx32;
    pub const NAME: &str = "i32f32";
    pub static MODEL: &[u8] = include_bytes!("../../../fixtures/models/reference-i32f32.friq");
}
// Only the f32 build uses it; the other scalars would warn about an unused type.
#[cfg(not(any(feature = "f64", feature = "i16f16", feature = "i32f32")))]
mod hw_f32;

#[cfg(not(any(feature = "f64", feature = "i16f16", feature = "i32f32")))]
mod scalar {
    /// IEEE f32 with the FPU's square root (same bits as `f32`, see `hw_f32`).
    pub type S = super::hw_f32::HwF32;
    pub const NAME: &str = "f32";
    pub static MODEL: &[u8] = include_bytes!("../../../fixtures/models/reference-f32.friq");
}

use scalar::{MODEL, NAME, S};

/// Two states and the action; 128 rules (a power of two above the reference's 110); 10
/// quantization levels per dimension and actions (the reference's position grid has 10 points).
type Ctl = Controller<S, 3, 128, 10>;

const MAX_STEPS: usize = 1000;
const REPEAT: u32 = 1000;
const PAINT: u32 = 0x5AA5_C33C;

static mut CONTROLLER: Ctl = Ctl::new();
static mut ACTIONS: [u8; MAX_STEPS] = [0; MAX_STEPS];
static mut TICKS: [u32; MAX_STEPS] = [0; MAX_STEPS];
static mut TICKS_F64: [u32; MAX_STEPS] = [0; MAX_STEPS];

extern "C" {
    static mut __sheap: u32;
    static _stack_start: u32;
}

fn fail(what: &str) -> ! {
    hprintln!("error: {}", what);
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    fail("panic")
}

/// Fills the free stack (from the end of the static data to just below the current stack
/// pointer) with a pattern; returns the address painting stopped at.
#[inline(never)]
fn paint_stack() -> usize {
    let sp = cortex_m::register::msp::read() as usize - 128;
    let mut p = addr_of_mut!(__sheap) as usize;
    while p < sp {
        // SAFETY: the range lies between the end of the statics and the live stack.
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    sp
}

/// Bytes of stack used below `mark` (a [`paint_stack`] result) since it was painted.
fn stack_used_below(mark: usize) -> usize {
    let mut p = addr_of_mut!(__sheap) as usize;
    // SAFETY: reads within RAM, below the live stack.
    while p < mark && unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    mark - p
}

/// Loads the model (kept out of `main` so that its stack frame is measured, not merged).
#[inline(never)]
fn load(c: &mut Ctl, bytes: &[u8]) -> Result<friq_core::model::ModelInfo, friq_core::Error> {
    c.load(bytes)
}

/// One decision on an observation in the controller's scalar type (kept out of `main`, as
/// [`load`]).
#[inline(never)]
fn decide(c: &Ctl, observation: &[S; 2]) -> Result<Decision<S>, friq_core::Error> {
    c.decide(observation)
}

/// One decision on an `f64` observation, quantized in `f64` as in training.
#[inline(never)]
fn decide_f64(c: &Ctl, observation: &[f64]) -> Result<Decision<S>, friq_core::Error> {
    c.decide_f64(observation)
}

fn to_s(x: f64) -> S {
    <S as friq_core::Scalar>::from_f64(x)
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

fn fnv1a(bytes: &[u8]) -> u32 {
    let mut h: u32 = 0x811c_9dc5;
    for &b in bytes {
        h ^= u32::from(b);
        h = h.wrapping_mul(0x0100_0193);
    }
    h
}

/// Median, least and greatest of `ticks`, sorted in place by insertion (a few hundred bytes
/// instead of the library's quicksort).
fn spread(ticks: &mut [u32]) -> (u32, u32, u32) {
    for i in 1..ticks.len() {
        let mut j = i;
        while j > 0 && ticks[j - 1] > ticks[j] {
            ticks.swap(j - 1, j);
            j -= 1;
        }
    }
    let n = ticks.len();
    (ticks[n / 2], ticks[0], ticks[n - 1])
}

#[entry]
fn main() -> ! {
    let main_mark = paint_stack();
    let main_frame = addr_of!(_stack_start) as usize - main_mark;
    let Some(mut cp) = cortex_m::Peripherals::take() else {
        fail("peripherals")
    };
    cp.SYST.set_clock_source(SystClkSource::Core);
    cp.SYST.set_reload(0x00FF_FFFF);
    cp.SYST.clear_current();
    cp.SYST.enable_counter();

    // Calibration: instructions per SysTick tick, ×1000.
    let rounds = 1_000_000u32;
    let t = now();
    spin(rounds);
    let calib_ticks = ticks_since(t).max(1);
    let per_tick_milli = (2 * u64::from(rounds) * 1000) / u64::from(calib_ticks);
    let instr = |ticks: u64| ticks * per_tick_milli / 1000;

    // SAFETY: the only reference to the statics, taken once.
    let (c, actions, ticks, ticks_f64) = unsafe {
        (
            &mut *addr_of_mut!(CONTROLLER),
            &mut *addr_of_mut!(ACTIONS),
            &mut *addr_of_mut!(TICKS),
            &mut *addr_of_mut!(TICKS_F64),
        )
    };

    let t = now();
    let Ok(info) = load(c, MODEL) else {
        fail("the model does not load")
    };
    let load_ticks = ticks_since(t);
    let load_stack = stack_used_below(main_mark);
    let mark = paint_stack();

    // The closed loop, timing every decision (quantization and FIVE), and the same decision on
    // the `f64` observation.
    let mut car = MountainCar::<LibmTrig>::new(MountainCarParams::default());
    if friq_core::env::Environment::reset(&mut car, &[-0.5, 0.0]).is_err() {
        fail("reset");
    }
    let mut steps = 0usize;
    let mut success = false;
    while steps < MAX_STEPS {
        let state = friq_core::env::Environment::state(&car);
        let observation = [to_s(state[0]), to_s(state[1])];
        let t = now();
        let d = decide(c, &observation);
        let dt = ticks_since(t);
        let t = now();
        let d64 = decide_f64(c, state);
        let dt64 = ticks_since(t);
        let (Ok(d), Ok(_)) = (d, d64) else {
            fail("a decision failed")
        };
        actions[steps] = d.action as u8;
        ticks[steps] = dt;
        ticks_f64[steps] = dt64;
        steps += 1;
        let tr = friq_core::env::Environment::step(&mut car, friq_core::Scalar::to_f64(d.value));
        if tr.done {
            success = tr.success;
            break;
        }
    }
    let mean = |t: &[u32]| instr(t.iter().map(|&x| u64::from(x)).sum()) / t.len() as u64;
    let (mean, mean_f64) = (mean(&ticks[..steps]), mean(&ticks_f64[..steps]));
    let (median, min, max) = spread(&mut ticks[..steps]);
    let (median_f64, min_f64, max_f64) = spread(&mut ticks_f64[..steps]);

    // One state whose every action is an exact hit, and one with none: the quantization levels.
    let mut exact_state: Option<[S; 2]> = None;
    let mut interp_state: Option<[S; 2]> = None;
    for &x in c.levels(0) {
        for &v in c.levels(1) {
            let s = [x, v];
            let Ok(mut loc) = c.locate(&s) else {
                continue;
            };
            let mut hits = 0;
            for &ai in c.action_indices() {
                loc.index[2] = ai;
                if c.rules().exact(&loc.index).is_some() {
                    hits += 1;
                }
            }
            if hits == c.actions().len() && exact_state.is_none() {
                exact_state = Some(s);
            }
            if hits == 0 && interp_state.is_none() {
                interp_state = Some(s);
            }
        }
    }
    let time_state = |s: Option<[S; 2]>| -> u64 {
        let Some(s) = s else { return 0 };
        let t = now();
        let mut acc = 0usize;
        for _ in 0..REPEAT {
            match decide(c, core::hint::black_box(&s)) {
                Ok(g) => acc += g.action,
                Err(_) => fail("a timed decision failed"),
            }
        }
        core::hint::black_box(acc);
        instr(u64::from(ticks_since(t))) / u64::from(REPEAT)
    };
    let time_f64 = |s: Option<[S; 2]>| -> u64 {
        let Some(s) = s else { return 0 };
        let o = [friq_core::Scalar::to_f64(s[0]), friq_core::Scalar::to_f64(s[1])];
        let t = now();
        let mut acc = 0usize;
        for _ in 0..REPEAT {
            match decide_f64(c, core::hint::black_box(&o)) {
                Ok(d) => acc += d.action,
                Err(_) => fail("a timed decision failed"),
            }
        }
        core::hint::black_box(acc);
        instr(u64::from(ticks_since(t))) / u64::from(REPEAT)
    };
    let exact_f64 = time_f64(exact_state);
    let exact = time_state(exact_state);
    let interp = time_state(interp_state);
    let decide_stack = stack_used_below(mark);

    hprintln!("scalar: {}", NAME);
    hprintln!("model_bytes: {}", MODEL.len());
    hprintln!("rules: {}", info.rules);
    hprintln!("controller_bytes: {}", size_of::<Ctl>());
    hprintln!("steps: {}", steps);
    hprintln!("outcome: {}", if success { "goal" } else { "timeout" });
    let mut seq = [0u8; MAX_STEPS];
    for (d, &a) in seq.iter_mut().zip(actions[..steps].iter()) {
        *d = b'0' + a;
    }
    hprintln!(
        "actions: {}",
        core::str::from_utf8(&seq[..steps]).unwrap_or("?")
    );
    hprintln!("checksum: {:08x}", fnv1a(&actions[..steps]));
    hprintln!("instructions_per_tick_milli: {}", per_tick_milli);
    hprintln!("load_instructions: {}", instr(u64::from(load_ticks)));
    hprintln!(
        "decision_instructions: median {} min {} max {}",
        instr(u64::from(median)),
        instr(u64::from(min)),
        instr(u64::from(max))
    );
    hprintln!(
        "decision_f64_instructions: median {} min {} max {}",
        instr(u64::from(median_f64)),
        instr(u64::from(min_f64)),
        instr(u64::from(max_f64))
    );
    hprintln!("decision_mean_instructions: {} (f64 observations {})", mean, mean_f64);
    hprintln!("exact_hit_f64_instructions: {}", exact_f64);
    hprintln!("exact_hit_instructions: {}", exact);
    hprintln!("interpolated_instructions: {}", interp);
    hprintln!(
        "stack_bytes: main frame {} load {} decision {}",
        main_frame,
        load_stack,
        decide_stack
    );
    debug::exit(debug::EXIT_SUCCESS);
    loop {}
}
