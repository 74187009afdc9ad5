//! Peak stack by painting: the free stack is filled with a pattern, and the depth reached is where
//! the pattern ends.

use core::ptr::addr_of_mut;

const PAINT: u32 = 0x5AA5_C33C;

extern "C" {
    static mut __sheap: u32;
}

/// Fills the free stack (from the end of the static data to just below the current stack
/// pointer) with the pattern; returns the address painting stopped at.
#[inline(never)]
pub fn paint() -> usize {
    let sp = cortex_m::register::msp::read() as usize - 128;
    let mut p = addr_of_mut!(__sheap) as usize;
    while p < sp {
        // SAFETY: the range lies between the end of the statics and the live stack.
        unsafe { core::ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    sp
}

/// Bytes of stack used below `mark` (a [`paint`] result) since it was painted.
pub fn used_below(mark: usize) -> usize {
    let mut p = addr_of_mut!(__sheap) as usize;
    // SAFETY: reads within RAM, below the live stack.
    while p < mark && unsafe { core::ptr::read_volatile(p as *const u32) } == PAINT {
        p += 4;
    }
    mark - p
}
