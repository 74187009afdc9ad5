//! friq on a Cortex-M4F (QEMU mps2-an386) or a Cortex-M0 (QEMU microbit): loads the model
//! exported from the reference run (compiled in with `include_bytes!`), drives the mountain car
//! greedily from (−0.5, 0) with libm's `cos`, the observations handed to the controller in its
//! scalar type, and reports over semihosting: steps, outcome, the checksum of the action sequence,
//! the controller's RAM and the peak stack. With the feature `harness` (`harness.rs`) also the
//! action sequence and the cost of decisions in instructions.

#![no_std]
#![no_main]

#[cfg(feature = "harness")]
mod harness;
// The FPU's square root, for the f32 build on the Cortex-M4F.
#[cfg(all(
    target_abi = "eabihf",
    not(any(feature = "f64", feature = "i16f16", feature = "i32f32"))
))]
mod hw_f32;
mod out;
mod stack;

use core::mem::size_of;
use core::panic::PanicInfo;
use core::ptr::{addr_of, addr_of_mut};
use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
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
#[cfg(not(any(feature = "f64", feature = "i16f16", feature = "i32f32")))]
mod scalar {
    /// IEEE f32: on the M4F with the FPU's square root (the same bits, see `hw_f32`), on the M0
    /// in software.
    #[cfg(target_abi = "eabihf")]
    pub type S = super::hw_f32::HwF32;
    #[cfg(not(target_abi = "eabihf"))]
    pub type S = f32;
    pub const NAME: &str = "f32";
    pub static MODEL: &[u8] = include_bytes!("../../../fixtures/models/reference-f32.friq");
}

use scalar::{MODEL, NAME, S};

/// Two states and the action; 128 rules (a power of two above the reference's 110); 48 points
/// per universe, grid and action set (the reference needs 41).
pub type Ctl = Controller<S, 3, 128, 48>;

/// Steps of the closed loop at most.
pub const MAX_STEPS: usize = 1000;

static mut CONTROLLER: Ctl = Ctl::new();

extern "C" {
    static _stack_start: u32;
}

/// Waits for ever (after the exit request, which QEMU honours at once).
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

/// Reports `what` and exits with failure.
pub fn fail(what: &str) -> ! {
    out::line("error", what.as_bytes());
    debug::exit(debug::EXIT_FAILURE);
    halt()
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    fail("panic")
}

/// Loads the model (kept out of `main` so that its stack frame is measured, not merged).
#[inline(never)]
pub fn load(c: &mut Ctl, bytes: &[u8]) -> Result<friq_core::model::ModelInfo, friq_core::Error> {
    c.load(bytes)
}

/// One decision on an observation in the controller's scalar type (kept out of `main`, as
/// [`load`]).
#[inline(never)]
pub fn decide(c: &Ctl, observation: &[S; 2]) -> Result<Decision<S>, friq_core::Error> {
    c.decide(observation)
}

/// One decision on an `f64` observation, quantized in `f64` as in training.
#[inline(never)]
pub fn decide_f64(c: &Ctl, observation: &[f64]) -> Result<Decision<S>, friq_core::Error> {
    c.decide_f64(observation)
}

/// FNV-1a over the action sequence, one action at a time (no buffer for the sequence).
struct Fnv1a(u32);

impl Fnv1a {
    const NEW: Self = Self(0x811c_9dc5);

    fn push(&mut self, byte: u8) {
        self.0 ^= u32::from(byte);
        self.0 = self.0.wrapping_mul(0x0100_0193);
    }
}

#[entry]
fn main() -> ! {
    let main_mark = stack::paint();
    let main_frame = addr_of!(_stack_start) as usize - main_mark;
    #[cfg(feature = "harness")]
    let mut timer = harness::Timer::start();

    // SAFETY: the only reference to the controller, taken once.
    let c = unsafe { &mut *addr_of_mut!(CONTROLLER) };
    #[cfg(feature = "harness")]
    let loaded = timer.load(c, MODEL);
    #[cfg(not(feature = "harness"))]
    let loaded = load(c, MODEL);
    let Ok(info) = loaded else {
        fail("the model does not load")
    };
    let load_stack = stack::used_below(main_mark);
    let mark = stack::paint();

    let mut car = MountainCar::<LibmTrig>::new(MountainCarParams::default());
    if friq_core::env::Environment::reset(&mut car, &[-0.5, 0.0]).is_err() {
        fail("reset");
    }
    let to_s = <S as friq_core::Scalar>::from_f64;
    let mut steps = 0usize;
    let mut success = false;
    let mut checksum = Fnv1a::NEW;
    while steps < MAX_STEPS {
        let state = friq_core::env::Environment::state(&car);
        let observation = [to_s(state[0]), to_s(state[1])];
        #[cfg(feature = "harness")]
        let d = timer.decide(c, steps, &observation, state);
        #[cfg(not(feature = "harness"))]
        let d = decide(c, &observation);
        let Ok(d) = d else { fail("a decision failed") };
        checksum.push(d.action as u8);
        #[cfg(feature = "harness")]
        timer.record(steps, d.action as u8);
        steps += 1;
        let tr = friq_core::env::Environment::step(&mut car, friq_core::Scalar::to_f64(d.value));
        if tr.done {
            success = tr.success;
            break;
        }
    }
    #[cfg(feature = "harness")]
    timer.report(c, steps);
    let decide_stack = stack::used_below(mark);

    out::line("scalar", NAME.as_bytes());
    out::number("model_bytes", MODEL.len() as u64);
    out::number("rules", info.rules as u64);
    out::number("controller_bytes", size_of::<Ctl>() as u64);
    out::number("steps", steps as u64);
    out::line("outcome", if success { b"goal" } else { b"timeout" });
    out::hex("checksum", checksum.0);
    out::number("stack_main_frame", main_frame as u64);
    out::number("stack_load", load_stack as u64);
    out::number("stack_decision", decide_stack as u64);
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}
