//! The Shepard loops: one conclusion over all rules, and the values of several actions at a
//! state in one pass.

use super::kernel::{
    block_sum_of_squares, block_weights, chunk_sum_of_squares, first_non_finite,
    rule_sum_of_squares, with_weight, BLOCK, CHUNK, WIDE,
};
use super::lanes::LaneSum;
use super::outcome::Conclusion;
use crate::rulebase::RuleBase;
use crate::scalar::Scalar;
use crate::space::Space;

/// The one choice of loop shape: chunks of [`CHUNK`] rules (fused) rather than two phases per
/// block of [`BLOCK`]. Fused loops pay where the compiler has vector registers and the core runs
/// out of order; an in-order core without SIMD (a Cortex-M4F) runs the blocks in fewer
/// instructions. Both give the same bits (a unit test compares them).
pub(super) const FUSED_CHUNKS: bool = !cfg!(target_arch = "arm");

/// Pending actions per pass over the rules of the direct greedy step.
pub(super) const PENDING_GROUP: usize = 4;

/// Shepard interpolation over all rules: `Σ w_r q_r / Σ w_r` with `w_r = 1 / d_r^λ`.
///
/// Callers have ruled out an exact hit via the cell index; a weight can still be infinite (or
/// NaN) when a distance is zero or so small that `1/d^λ` overflows — two universe points sharing
/// a VE value in a low-precision type, or VE gaps whose squares underflow — and that rule is then
/// treated as a hit (the first such rule), as the reference's scan would. A zero distance with a
/// finite weight (λ = 0, where every weight is 1) is an ordinary weight: λ = 0 gives the mean.
/// The cached paths decline every computation with a non-finite weight sum, so they agree with
/// this one bit for bit (found by the `five_eval` fuzz target).
pub(super) fn shepard<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    if S::RELATIVE_WEIGHTS {
        return super::relative::shepard(space, rules, query_ve);
    }
    if rules.has_dont_care() {
        return super::masked::shepard(space, rules, query_ve);
    }
    if FUSED_CHUNKS && S::SUM_LANES > 1 {
        shepard_fused::<S, D, N, P, WIDE, false>(space, rules, query_ve)
    } else if FUSED_CHUNKS {
        shepard_fused::<S, D, N, P, CHUNK, true>(space, rules, query_ve)
    } else {
        shepard_blocked(space, rules, query_ve)
    }
}

/// [`shepard`] in chunks of `K` rules, each chunk's weights then its terms; with `DEFER`, a
/// chunk's terms are added after the next chunk's weights are computed.
///
/// `DEFER` is for one chain of sums in rule order (f64): the divider then has the next chunk's
/// square roots and divisions queued while the chunk's additions wait on each other. Split sums
/// (f32, in chunks of [`WIDE`]) were slower with it, so they add each chunk's terms at once.
/// The order of every sum is the same either way, and so are the bits.
#[inline(always)]
pub(super) fn shepard_fused<
    S: Scalar,
    const D: usize,
    const N: usize,
    const P: usize,
    const K: usize,
    const DEFER: bool,
>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    let columns = rules.ve_columns();
    let q = rules.q();
    let n = rules.len();
    let mut num = LaneSum::default();
    let mut den = LaneSum::default();
    let mut zero = false;
    with_weight!(space.shepard(), |weight| {
        let mut start = 0;
        // With `DEFER`, the chunk before: its weights, consequents and first rule.
        let mut deferred: Option<([S; K], &[S], usize)> = None;
        while let (Some(ss), Some(qs)) = (
            chunk_sum_of_squares::<S, D, K>(&columns, query_ve, D, start),
            q.get(start..start + K),
        ) {
            let w = ss.map(|x| weight(x.sqrt()));
            zero |= w.iter().any(|x| !x.is_finite());
            if DEFER {
                if let Some((w, qs, first)) = deferred.replace((w, qs, start)) {
                    LaneSum::add_weighted(&mut num, &mut den, first, &w, qs);
                }
            } else {
                LaneSum::add_weighted(&mut num, &mut den, start, &w, qs);
            }
            start += K;
        }
        if let Some((w, qs, first)) = deferred {
            LaneSum::add_weighted(&mut num, &mut den, first, &w, qs);
        }
        for (r, &qr) in q.iter().enumerate().take(n).skip(start) {
            let w = weight(rule_sum_of_squares(&columns, query_ve, D, r).sqrt());
            zero |= !w.is_finite();
            num.add(r, w * qr);
            den.add(r, w);
        }
    });
    if zero {
        if let Some(r) = first_non_finite(space, &columns, query_ve, n) {
            return Conclusion {
                value: q.get(r).copied().unwrap_or(S::ZERO),
                hit: Some(r),
            };
        }
    }
    Conclusion {
        value: num.total() / den.total(),
        hit: None,
    }
}

/// [`shepard`] in two phases per block of [`BLOCK`] rules: all the block's weights, then all its
/// terms.
#[inline(always)]
pub(super) fn shepard_blocked<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    query_ve: &[S; D],
) -> Conclusion<S> {
    let columns = rules.ve_columns();
    let q = rules.q();
    let n = rules.len();
    let mut num = LaneSum::default();
    let mut den = LaneSum::default();
    let mut block = [S::ZERO; BLOCK];
    let mut start = 0;
    while start < n {
        let len = (n - start).min(BLOCK);
        let (w, qs) = match (block.get_mut(..len), q.get(start..start + len)) {
            (Some(w), Some(qs)) => (w, qs),
            _ => break,
        };
        if let Some(r) = block_weights(space, &columns, query_ve, start, w) {
            return Conclusion {
                value: q.get(r).copied().unwrap_or(S::ZERO),
                hit: Some(r),
            };
        }
        LaneSum::add_weighted(&mut num, &mut den, start, w, qs);
        start += len;
    }
    Conclusion {
        value: num.total() / den.total(),
        hit: None,
    }
}

/// The direct one-pass computation of the values of the actions `pending` at the state whose VE
/// values are `state_ve` (the action slot is ignored), into `out[a]`.
#[inline(never)]
pub(super) fn uncached_pending<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state_ve: &[S; D],
    pending: &[u16],
    out: &mut [S],
) {
    if rules.has_dont_care() {
        super::masked::pending(space, rules, state_ve, pending, out);
        return;
    }
    let zero = if FUSED_CHUNKS {
        pending_fused(space, rules, state_ve, pending, out)
    } else {
        pending_blocked(space, rules, state_ve, pending, out)
    };
    let action_slot = D - 1;
    let action_ve = space.action_ves();
    if zero {
        // A non-finite weight (see `shepard`): one conclusion per pending action handles it.
        for &a in pending {
            let mut full = *state_ve;
            if let Some(v) = full.get_mut(action_slot) {
                *v = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
            }
            if let Some(slot) = out.get_mut(usize::from(a)) {
                *slot = shepard(space, rules, &full).value;
            }
        }
    }
}

/// [`uncached_pending`]'s sums in chunks of [`CHUNK`] rules; `true` if a weight was not finite
/// (the values written are then meaningless).
#[inline(always)]
pub(super) fn pending_fused<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state_ve: &[S; D],
    pending: &[u16],
    out: &mut [S],
) -> bool {
    let action_slot = D - 1;
    let columns = rules.ve_columns();
    let action_column = columns.get(action_slot).copied().unwrap_or(&[]);
    let action_ve = space.action_ves();
    let q = rules.q();
    let n = rules.len();
    let mut zero = false;
    // Groups of a few actions, each one pass over the rules, keep the sums on the stack small
    // whatever the size of the action set.
    for group in pending.chunks(PENDING_GROUP) {
        let mut num = [LaneSum::default(); PENDING_GROUP];
        let mut den = [LaneSum::default(); PENDING_GROUP];
        let mut va = [S::ZERO; PENDING_GROUP];
        for (v, &a) in va.iter_mut().zip(group) {
            *v = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
        }
        let k = group.len();
        with_weight!(space.shepard(), |weight| {
            let mut start = 0;
            while let (Some(ss), Some(qs), Some(ra)) = (
                chunk_sum_of_squares::<S, D, CHUNK>(&columns, state_ve, action_slot, start),
                q.get(start..start + CHUNK),
                action_column.get(start..start + CHUNK),
            ) {
                for ((acc_n, acc_d), &va) in num.iter_mut().zip(den.iter_mut()).zip(&va).take(k) {
                    let mut w = [S::ZERO; CHUNK];
                    for ((x, &s), &r) in w.iter_mut().zip(ss.iter()).zip(ra) {
                        let da = va - r;
                        *x = weight((s + da * da).sqrt());
                    }
                    zero |= w.iter().any(|x| !x.is_finite());
                    LaneSum::add_weighted(acc_n, acc_d, start, &w, qs);
                }
                start += CHUNK;
            }
            for r in start..n {
                let s = rule_sum_of_squares(&columns, state_ve, action_slot, r);
                let rule_action = action_column.get(r).copied().unwrap_or(S::ZERO);
                let qr = q.get(r).copied().unwrap_or(S::ZERO);
                for ((acc_n, acc_d), &va) in num.iter_mut().zip(den.iter_mut()).zip(&va).take(k) {
                    let da = va - rule_action;
                    let w = weight((s + da * da).sqrt());
                    zero |= !w.is_finite();
                    acc_n.add(r, w * qr);
                    acc_d.add(r, w);
                }
            }
        });
        if zero {
            break;
        }
        write_quotients(&num, &den, group, out);
    }
    zero
}

/// [`uncached_pending`]'s sums in two phases per block of [`BLOCK`] rules; `true` if a weight was
/// not finite (the values written are then meaningless).
#[inline(always)]
pub(super) fn pending_blocked<S: Scalar, const D: usize, const N: usize, const P: usize>(
    space: &Space<S, D, P>,
    rules: &RuleBase<S, D, N>,
    state_ve: &[S; D],
    pending: &[u16],
    out: &mut [S],
) -> bool {
    let action_slot = D - 1;
    let columns = rules.ve_columns();
    let action_column = columns.get(action_slot).copied().unwrap_or(&[]);
    let action_ve = space.action_ves();
    let q = rules.q();
    let n = rules.len();
    let mut ss = [S::ZERO; BLOCK];
    let mut w = [S::ZERO; BLOCK];
    let mut zero = false;
    // Groups of a few actions, each one pass over the rules, keep the sums on the stack small
    // whatever the size of the action set.
    'groups: for group in pending.chunks(PENDING_GROUP) {
        let mut num = [LaneSum::default(); PENDING_GROUP];
        let mut den = [LaneSum::default(); PENDING_GROUP];
        let mut start = 0;
        while start < n {
            let len = (n - start).min(BLOCK);
            let (ss, w, qs, ra) = match (
                ss.get_mut(..len),
                w.get_mut(..len),
                q.get(start..start + len),
                action_column.get(start..start + len),
            ) {
                (Some(ss), Some(w), Some(qs), Some(ra)) => (ss, w, qs, ra),
                _ => break,
            };
            block_sum_of_squares(&columns, state_ve, action_slot, start, ss);
            for ((acc_n, acc_d), &a) in num.iter_mut().zip(den.iter_mut()).zip(group) {
                let va = action_ve.get(usize::from(a)).copied().unwrap_or(S::ZERO);
                with_weight!(space.shepard(), |weight| {
                    for ((x, &s), &r) in w.iter_mut().zip(ss.iter()).zip(ra.iter()) {
                        let da = va - r;
                        let d = (s + da * da).sqrt();
                        *x = weight(d);
                        zero |= !x.is_finite();
                    }
                });
                if zero {
                    break 'groups;
                }
                LaneSum::add_weighted(acc_n, acc_d, start, w, qs);
            }
            start += len;
        }
        write_quotients(&num, &den, group, out);
    }
    zero
}

/// `out[a] = num[i] / den[i]` for the `i`-th action `a` of `group`.
#[inline(always)]
pub(super) fn write_quotients<S: Scalar>(
    num: &[LaneSum<S>],
    den: &[LaneSum<S>],
    group: &[u16],
    out: &mut [S],
) {
    for ((acc_n, acc_d), &a) in num.iter().zip(den.iter()).zip(group) {
        if let Some(o) = out.get_mut(usize::from(a)) {
            *o = acc_n.total() / acc_d.total();
        }
    }
}
