//! Fixed-capacity vectors built empty without touching their capacity.

use heapless::Vec;

/// An empty `heapless::Vec` built so that the compiler stores only its length: a plain
/// `Vec::new()` among other fields of a struct literal is folded into one constant that codegen
/// writes with a `memset` over every buffer (for a host-sized rule base, a page fault per page).
/// Building it through `array::from_fn` keeps the stores apart.
#[inline(always)]
pub(crate) fn empty<T, const N: usize>() -> Vec<T, N> {
    let [v] = core::array::from_fn(|_| Vec::new());
    v
}
