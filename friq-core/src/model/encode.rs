//! The encoder: a [`ModelSpec`] and `f64` rules into a model file of any scalar kind.

use super::error::ModelError;
use super::record::{PlantSpec, QuantizerSpec, Recorded};
use super::wire::{
    crc32, kind_bytes, ModelScalar, WireProvenance, DONT_CARE_VERSION, MAGIC, TRAILER, VERSION,
};
use crate::rule::{DontCare, Rule};
use crate::space::{PowerMode, Shepard};
use crate::universe::ScalingPoint;
use serde::Serialize;

/// One antecedent dimension of a model to be written.
#[derive(Clone, Copy, Debug)]
pub struct DimSpec<'a> {
    /// Name (may be empty).
    pub name: &'a str,
    /// Universe points (the universe is `−(n−1)·step/2 … (n−1)·step/2`).
    pub universe_points: u16,
    /// Step between universe points.
    pub universe_step: f64,
    /// Scaling points of the vague environment.
    pub scaling: &'a [ScalingPoint<f64>],
    /// Observation grid of a state dimension (ignored for the action, which is quantized by
    /// the action set).
    pub grid: &'a [f64],
    /// Step of the observation grid.
    pub grid_step: f64,
    /// Linguistic term per grid point (per action for the action dimension), or empty.
    pub terms: &'a [&'a str],
}

/// A model to be written: its dimensions (states, then the action), action values, Shepard
/// weighting, quantizer, and the plant, start and step limit of its episodes. The scalar kind is
/// the type parameter of [`encode`].
#[derive(Clone, Copy, Debug)]
pub struct ModelSpec<'a> {
    /// Shepard weighting.
    pub shepard: Shepard,
    /// How observations are quantized.
    pub quantizer: QuantizerSpec,
    /// The plant, start state (one value per state dimension) and step limit.
    pub recorded: Recorded,
    /// Antecedent dimensions, the action last.
    pub dims: &'a [DimSpec<'a>],
    /// Action values in action-index order.
    pub actions: &'a [f64],
}

struct Writer<'b> {
    buf: &'b mut [u8],
    len: usize,
}

impl Writer<'_> {
    fn too_small(&self) -> ModelError {
        ModelError::BufferTooSmall {
            capacity: self.buf.len() as u32,
        }
    }
    fn bytes(&mut self, b: &[u8]) -> Result<(), ModelError> {
        let err = self.too_small();
        let end = self.len + b.len();
        self.buf
            .get_mut(self.len..end)
            .ok_or(err)?
            .copy_from_slice(b);
        self.len = end;
        Ok(())
    }
    fn put<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), ModelError> {
        let err = self.too_small();
        let rest = self.buf.get_mut(self.len..).ok_or(err)?;
        let used = postcard::to_slice(v, rest).map_err(|_| err)?.len();
        self.len += used;
        Ok(())
    }
    fn scalar<S: ModelScalar>(
        &mut self,
        x: f64,
        what: &'static str,
        index: usize,
    ) -> Result<(), ModelError> {
        let s = S::checked_from_f64(x).ok_or(ModelError::ValueOutOfRange {
            what,
            index: index as u32,
            value: x,
        })?;
        self.put(&s.to_raw())
    }
}

fn count_u16(n: usize, what: &'static str, dim: usize) -> Result<u16, ModelError> {
    u16::try_from(n).map_err(|_| ModelError::InvalidSpec {
        what,
        dim: dim as u8,
    })
}

/// The record of version 2: plant, quantizer, start state, step limit.
fn record<const D: usize>(w: &mut Writer<'_>, spec: &ModelSpec<'_>) -> Result<(), ModelError> {
    let states = D - 1;
    let invalid = |what| ModelError::InvalidSpec {
        what,
        dim: states as u8,
    };
    let r = &spec.recorded;
    if r.plant.states().is_some_and(|n| n != states) {
        return Err(invalid("the plant has another number of state dimensions"));
    }
    if r.start().len() != states {
        return Err(invalid("the start state has another number of values"));
    }
    if r.max_steps == 0 {
        return Err(invalid("the step limit is zero"));
    }
    w.put(&r.plant.code())?;
    match r.plant {
        PlantSpec::External => {}
        PlantSpec::MountainCar(p) => {
            for x in [
                p.force,
                p.gravity,
                p.hill_frequency,
                p.friction,
                p.max_speed,
                p.min_position,
                p.goal_position,
                p.goal_reward,
                p.step_reward,
            ] {
                w.put(&x)?;
            }
        }
        PlantSpec::GymMountainCar(p) => {
            for x in [
                p.force,
                p.gravity,
                p.max_speed,
                p.min_position,
                p.max_position,
                p.goal_position,
                p.goal_velocity,
            ] {
                w.put(&x)?;
            }
        }
        PlantSpec::CartPole(p) => {
            for x in [
                p.gravity,
                p.cart_mass,
                p.pole_mass,
                p.half_length,
                p.force_mag,
                p.tau,
                p.x_limit,
                p.theta_limit,
                p.failure_reward,
                p.failure_x_weight,
                p.failure_theta_weight,
                p.base_reward,
                p.theta_weight,
                p.x_weight,
                p.theta_dot_weight,
            ] {
                w.put(&x)?;
            }
        }
        PlantSpec::Acrobot(p) => {
            let before = [
                p.mass1, p.mass2, p.length1, p.length2, p.com1, p.com2, p.inertia1, p.inertia2,
                p.gravity, p.dt,
            ];
            for x in before {
                w.put(&x)?;
            }
            w.put(&p.substeps)?;
            let after = [
                p.max_speed1,
                p.max_speed2,
                p.angle_limit,
                p.goal_height,
                p.goal_reward,
                p.step_reward,
            ];
            for x in after {
                w.put(&x)?;
            }
        }
    }
    w.put(&spec.quantizer.code())?;
    if let QuantizerSpec::CartPole(q) = spec.quantizer {
        if states != 4 {
            return Err(invalid("the cart-pole quantizer needs 4 state dimensions"));
        }
        for x in [q.velocity_limit, q.angle_step, q.angle_limit] {
            w.put(&x)?;
        }
    }
    for x in r.start() {
        w.put(x)?;
    }
    w.put(&r.max_steps)
}

/// Writes the model of `spec` and `rules`, computing in `S`, into `out`; returns its length.
///
/// Values are converted to `S` by [`ModelScalar::checked_from_f64`]; nothing is clamped.
///
/// # Errors
/// [`ModelError::InvalidSpec`] for a spec whose dimension count is not `D` or whose term lists do
/// not match their grids, [`ModelError::ValueOutOfRange`] for a value `S` cannot hold (a
/// universe's width included),
/// [`ModelError::BufferTooSmall`].
pub fn encode<S: ModelScalar, const D: usize>(
    spec: &ModelSpec<'_>,
    rules: &[Rule<f64, D>],
    out: &mut [u8],
) -> Result<usize, ModelError> {
    encode_dont_care::<S, D>(spec, rules, &[], out)
}

/// [`encode`] of rules with "don't care" antecedents: `dont_care[i]` is rule `i`'s set (an
/// empty slice: none). A model with a don't care is written in version
/// [`DONT_CARE_VERSION`], its don't-care antecedents as 0; one without is [`encode`]'s, byte for
/// byte.
///
/// # Errors
/// As [`encode`]; [`ModelError::InvalidSpec`] for a `dont_care` of another length than `rules`
/// (and not empty), or a set naming the action or an antecedent past the last.
pub fn encode_dont_care<S: ModelScalar, const D: usize>(
    spec: &ModelSpec<'_>,
    rules: &[Rule<f64, D>],
    dont_care: &[DontCare],
    out: &mut [u8],
) -> Result<usize, ModelError> {
    if !dont_care.is_empty() && dont_care.len() != rules.len() {
        return Err(ModelError::InvalidSpec {
            what: "one don't-care set per rule",
            dim: 0,
        });
    }
    let state_bits = ((1u16 << (D - 1).min(8)) - 1) as u8;
    if let Some(bad) = dont_care.iter().find(|d| d.bits() & !state_bits != 0) {
        return Err(ModelError::InvalidSpec {
            what: "a don't care in the action or past the last antecedent",
            dim: (bad.bits() & !state_bits).trailing_zeros() as u8,
        });
    }
    let partial = dont_care.iter().any(|d| !d.is_empty());
    if spec.dims.len() != D || D < 2 || D > 8 {
        return Err(ModelError::InvalidSpec {
            what: "a model needs 1 to 7 state dimensions and the action, as many as the rules have",
            dim: spec.dims.len().min(255) as u8,
        });
    }
    let mut w = Writer { buf: out, len: 0 };
    w.bytes(&MAGIC)?;
    let version = if partial { DONT_CARE_VERSION } else { VERSION };
    w.bytes(&version.to_le_bytes())?;
    w.bytes(&kind_bytes(S::KIND))?;
    // Total length, patched at the end.
    w.bytes(&[0; 4])?;
    w.put(&((D - 1) as u8))?;
    w.put(&count_u16(spec.actions.len(), "too many actions", D - 1)?)?;
    w.put(&spec.shepard.power)?;
    w.put(&match spec.shepard.mode {
        PowerMode::Multiplied => 0u8,
        PowerMode::Exact => 1u8,
    })?;
    record::<D>(&mut w, spec)?;
    for (k, dim) in spec.dims.iter().enumerate() {
        let is_state = k + 1 < D;
        w.put(dim.name)?;
        w.put(&dim.universe_points)?;
        w.scalar::<S>(dim.universe_step, "universe step", k)?;
        super::checks::width_fits::<S>(k as u8, dim.universe_points, dim.universe_step)?;
        w.put(&count_u16(dim.scaling.len(), "too many scaling points", k)?)?;
        for (i, sp) in dim.scaling.iter().enumerate() {
            w.scalar::<S>(sp.point, "scaling point", i)?;
            w.scalar::<S>(sp.left, "scaling slope", i)?;
            w.scalar::<S>(sp.right, "scaling slope", i)?;
        }
        if is_state {
            w.put(&count_u16(dim.grid.len(), "too many grid points", k)?)?;
            for &g in dim.grid {
                w.put(&g)?;
            }
            w.put(&dim.grid_step)?;
        }
        let expected = if is_state {
            dim.grid.len()
        } else {
            spec.actions.len()
        };
        if !dim.terms.is_empty() && dim.terms.len() != expected {
            return Err(ModelError::InvalidSpec {
                what: "the number of terms differs from the number of grid points (or actions)",
                dim: k as u8,
            });
        }
        w.put(&count_u16(dim.terms.len(), "too many terms", k)?)?;
        for &t in dim.terms {
            w.put(t)?;
        }
    }
    for (i, &a) in spec.actions.iter().enumerate() {
        w.scalar::<S>(a, "action value", i)?;
    }
    let count = u32::try_from(rules.len()).map_err(|_| ModelError::InvalidSpec {
        what: "too many rules",
        dim: 0,
    })?;
    w.put(&count)?;
    for (i, r) in rules.iter().enumerate() {
        let dc = dont_care.get(i).copied().unwrap_or(DontCare::NONE);
        for (k, &x) in r.antecedents.iter().enumerate() {
            let x = if dc.contains(k) { 0.0 } else { x };
            w.scalar::<S>(x, "rule antecedent of rule", i)?;
        }
        w.scalar::<S>(r.q, "consequent of rule", i)?;
        w.put(&WireProvenance::from(r.provenance))?;
        if partial {
            w.put(&dc.bits())?;
        }
    }
    let total = w.len + TRAILER;
    let total32 = u32::try_from(total).map_err(|_| w.too_small())?;
    let err = w.too_small();
    w.buf
        .get_mut(9..13)
        .ok_or(err)?
        .copy_from_slice(&total32.to_le_bytes());
    let crc = crc32(w.buf.get(..w.len).ok_or(err)?);
    w.bytes(&crc.to_le_bytes())?;
    Ok(w.len)
}
