//! friq on a Cortex-M4F (QEMU mps2-an386) or a Cortex-M0 (QEMU microbit): loads a model exported
//! from a training run (compiled in with `include_bytes!`; the plant and scalar features choose
//! which), builds the plant it records with libm's trigonometry, drives it greedily from the
//! recorded start up to the recorded step limit, the observations handed to the controller in its
//! scalar type, and reports over semihosting: steps, outcome, the checksum of the action
//! sequence, the controller's RAM and the peak stack. With the feature `harness` (`harness.rs`)
//! also the action sequence and the cost of decisions in instructions.

#![no_std]
#![no_main]

mod closed_loop;
#[cfg(feature = "harness")]
mod harness;
// The FPU's square root, for the f32 build on the Cortex-M4F.
#[cfg(all(
    target_abi = "eabihf",
    not(any(feature = "f64", feature = "i16f16", feature = "i32f32"))
))]
mod hw_f32;
mod out;
mod plant;
mod scalar;
mod stack;

use core::mem::size_of;
use core::panic::PanicInfo;
use core::ptr::{addr_of, addr_of_mut};
use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use friq_core::env::Environment;
use friq_core::model::{Decision, ModelInfo};
use plant::Ctl;
use scalar::{MODEL, S};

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
pub fn load(c: &mut Ctl, bytes: &[u8]) -> Result<ModelInfo, friq_core::Error> {
    c.load(bytes)
}

/// One decision on an observation in the controller's scalar type (kept out of `main`, as
/// [`load`]).
#[inline(never)]
pub fn decide(c: &Ctl, observation: &[S]) -> Result<Decision<S>, friq_core::Error> {
    c.decide(observation)
}

/// One decision on an `f64` observation, quantized in `f64` as in training.
#[inline(never)]
pub fn decide_f64(c: &Ctl, observation: &[f64]) -> Result<Decision<S>, friq_core::Error> {
    c.decide_f64(observation)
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

    let Some(recorded) = info.recorded else {
        fail("the model records no plant")
    };
    let Some(mut plant) = plant::build(&recorded.plant) else {
        fail("the model's plant is not this build's, or its constants are refused")
    };
    if plant.reset(recorded.start()).is_err() {
        fail("the model's start state is refused");
    }
    #[cfg(feature = "harness")]
    let episode = closed_loop::run(c, &mut plant, recorded.max_steps, &mut timer);
    #[cfg(not(feature = "harness"))]
    let episode = closed_loop::run(c, &mut plant, recorded.max_steps);
    #[cfg(feature = "harness")]
    timer.report(c, episode.steps as usize);
    let decide_stack = stack::used_below(mark);

    out::line("plant", plant::NAME.as_bytes());
    out::line("scalar", scalar::NAME.as_bytes());
    out::number("model_bytes", MODEL.len() as u64);
    out::number("rules", u64::from(info.rules));
    out::number("controller_bytes", size_of::<Ctl>() as u64);
    out::number("steps", u64::from(episode.steps));
    out::line("outcome", episode.outcome());
    out::hex("checksum", episode.checksum);
    out::number("stack_main_frame", main_frame as u64);
    out::number("stack_load", load_stack as u64);
    out::number("stack_decision", decide_stack as u64);
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}
