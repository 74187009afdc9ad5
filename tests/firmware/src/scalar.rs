//! The controller's scalar type, chosen by the features `f64`, `i16f16`, `i32f32` (the first on
//! wins; none: f32), and the model of the build (`build.rs` names it from the same features).

#[cfg(feature = "f64")]
mod chosen {
    pub type S = f64;
    pub const NAME: &str = "f64";
}
#[cfg(all(feature = "i16f16", not(feature = "f64")))]
mod chosen {
    pub type S = friq_core::fixed_point::Fx16;
    pub const NAME: &str = "i16f16";
}
#[cfg(all(feature = "i32f32", not(any(feature = "f64", feature = "i16f16"))))]
mod chosen {
    pub type S = friq_core::fixed_point::Fx32;
    pub const NAME: &str = "i32f32";
}
#[cfg(not(any(feature = "f64", feature = "i16f16", feature = "i32f32")))]
mod chosen {
    /// IEEE f32: on the M4F with the FPU's square root (the same bits, see `hw_f32`), on the M0
    /// in software.
    #[cfg(target_abi = "eabihf")]
    pub type S = crate::hw_f32::HwF32;
    #[cfg(not(target_abi = "eabihf"))]
    pub type S = f32;
    pub const NAME: &str = "f32";
}

pub use chosen::{NAME, S};

/// The model exported from the training run of the build's plant in the build's scalar type
/// (`fixtures/models/<plant>-<scalar>.friq`).
pub static MODEL: &[u8] = include_bytes!(env!("FRIQ_FIRMWARE_MODEL"));
