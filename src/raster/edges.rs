//! Coverage: the integer edge functions of a snapped triangle with the
//! top-left rule, its box of pixel centres, and the incremental walk of
//! a row's covered run.

use core::num::NonZeroU64;

use crate::Rect;

/// A triangle's coverage: its edge functions on the snapped grid and
/// the box of pixel centres it can cover.
#[derive(Clone, Debug)]
pub(crate) struct Edges {
    /// Edge functions `E_i = a·px + b·py + c` (edge opposite vertex i).
    pub(super) a: [i64; 3],
    pub(super) b: [i64; 3],
    pub(super) c: [i64; 3],
    /// −1 for edges that are not top or left: `E + bias ≥ 0` is inside.
    pub(super) bias: [i64; 3],
    /// 2^(S+1): units per pixel.
    pub(super) unit: i64,
    pub(super) half: i64,
    /// Pixel bounding box (inclusive ranges), before clipping to a target.
    pub(super) px0: i64,
    pub(super) px1: i64,
    pub(super) py0: i64,
    pub(super) py1: i64,
}

impl Edges {
    /// The edge functions of the (counter-clockwise in these units)
    /// snapped vertices `x`, `y` with `s` sub-pixel bits, with the
    /// top-left rule's biases, and their box of pixel centres.
    pub(super) fn new(x: &[i64; 3], y: &[i64; 3], s: u32) -> Self {
        let unit = 1i64 << (s + 1);
        let (mut a, mut b, mut c, mut bias) = ([0i64; 3], [0i64; 3], [0i64; 3], [0i64; 3]);
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let (dx, dy) = (x[k] - x[j], y[k] - y[j]);
            a[i] = -dy;
            b[i] = dx;
            c[i] = dy * x[j] - dx * y[j];
            // Inside is E > 0. A left edge has dy < 0; a top edge is
            // horizontal with dx > 0. Their centres are in.
            bias[i] = if dy < 0 || (dy == 0 && dx > 0) { 0 } else { -1 };
        }
        let half = unit / 2;
        // `unit` is 2^(s+1): an arithmetic shift is the floored division.
        let to_px_hi = |v: i64| (v - half) >> (s + 1);
        let to_px_lo = |v: i64| -((half - v) >> (s + 1));
        let (xmin, xmax) = (x[0].min(x[1]).min(x[2]), x[0].max(x[1]).max(x[2]));
        let (ymin, ymax) = (y[0].min(y[1]).min(y[2]), y[0].max(y[1]).max(y[2]));
        Edges {
            a,
            b,
            c,
            bias,
            unit,
            half,
            px0: to_px_lo(xmin),
            px1: to_px_hi(xmax),
            py0: to_px_lo(ymin),
            py1: to_px_hi(ymax),
        }
    }

    /// The pixel box `(bx0, bx1, by0, by1)` inside `bounds`, if any.
    #[inline]
    pub(super) fn box_within(&self, bounds: Rect) -> Option<(i64, i64, i64, i64)> {
        let bx0 = self.px0.max(bounds.x as i64);
        let bx1 = self.px1.min(bounds.right() - 1);
        let by0 = self.py0.max(bounds.y as i64);
        let by1 = self.py1.min(bounds.bottom() - 1);
        (bx0 <= bx1 && by0 <= by1).then_some((bx0, bx1, by0, by1))
    }
}

/// [`Setup::row_extent`] for consecutive rows, with what does not change
/// from row to row worked out once per triangle. Edge `i` holds pixel
/// `px` of row `py` inside when `d·px + k(py) ≥ 0`, `d = a·unit`, `k`
/// stepping by `b·unit` a row. An edge with `d > 0` bounds the run from
/// the left, `px ≥ ⌈−k/d⌉ = −⌊k/d⌋`; one with `d < 0` from the right,
/// `px ≤ ⌊k/−d⌋`; a horizontal one (`d = 0`) bounds the rows instead,
/// and is applied to the row range once. The edges' slopes sum to zero,
/// so one or two edges bound each side: a row costs a division per
/// slanted edge. `k` is taken at the box's first column `x0` rather than
/// at column 0: near a small triangle it then fits 32 bits and the
/// quotient is a few pixels, which divides faster.
#[derive(Clone, Debug)]
pub(super) struct EdgeWalk {
    /// `(k, step, |d|)` of the first left and right edges, and of the
    /// second where there is one.
    pub(super) left: (i64, i64, NonZeroU64),
    pub(super) right: (i64, i64, NonZeroU64),
    pub(super) left2: Option<(i64, i64, NonZeroU64)>,
    pub(super) right2: Option<(i64, i64, NonZeroU64)>,
    /// The column the `k` are taken at.
    pub(super) x0: i64,
}

/// ⌊t⌋ for |t| < 2^51 (a window position in sub-pixel units is under
/// 2^29). Adding 1.5·2^52 rounds t to an integer n (to nearest) that
/// lands in the low bits of the sum, exactly; one comparison turns the
/// rounding into a floor. A checked float-to-integer conversion costs
/// twice the instructions, for a NaN or an overflow that cannot occur
/// here, and sits on the set-up's critical path (a small triangle's
/// set-up took 8 % less time without it).
#[inline(always)]
pub(super) fn floor_small(t: f64) -> i64 {
    const MAGIC: f64 = 6_755_399_441_055_744.0;
    let m = t + MAGIC;
    let n = m.to_bits() as i64 - MAGIC.to_bits() as i64;
    n - i64::from(m - MAGIC > t)
}

/// ⌊k/d⌋, exactly: for k < 0 it is −⌈|k|/d⌉ = −⌊(|k| − 1)/d⌋ − 1, and
/// `!k` is |k| − 1 there. An unsigned divisor known not to be zero needs
/// no checks, and small operands take the processor's 32-bit divide.
#[inline(always)]
pub(super) fn floor_div(k: i64, d: NonZeroU64) -> i64 {
    let neg = k >> 63;
    (((k ^ neg) as u64 / d) as i64) ^ neg
}

impl EdgeWalk {
    /// The walk over rows `rows` (inclusive), and the rows the
    /// horizontal edges leave of them (`None`: none).
    #[inline(always)]
    pub(super) fn new(s: &Edges, rows: (i64, i64), x0: i64) -> Option<(Self, (i64, i64))> {
        let (mut y0, mut y1) = rows;
        let mut left = [None; 2];
        let mut right = [None; 2];
        for i in 0..3 {
            let (a, step) = (s.a[i], s.b[i] * s.unit);
            // k(py) = step·py + k0.
            let k0 = s.b[i] * s.half + s.c[i] + s.bias[i] + a * s.half;
            let d = a * s.unit;
            let side = if d > 0 { &mut left } else { &mut right };
            if let Some(ad) = NonZeroU64::new(d.unsigned_abs()) {
                let slot = if side[0].is_none() { 0 } else { 1 };
                side[slot] = Some((k0, step, ad));
                continue;
            }
            // Horizontal: the rows with step·py + k0 ≥ 0 (step ≠ 0: the
            // edge has length).
            let ad = NonZeroU64::new(step.unsigned_abs())?;
            if step > 0 {
                y0 = y0.max(-floor_div(k0, ad));
            } else {
                y1 = y1.min(floor_div(k0, ad));
            }
        }
        if y0 > y1 {
            return None;
        }
        // k at column x0: d·x0 added.
        let at = |e: (i64, i64, NonZeroU64), sign: i64| (e.0 + e.1 * y0 + sign * e.2.get() as i64 * x0, e.1, e.2);
        Some((
            EdgeWalk {
                left: at(left[0]?, 1),
                right: at(right[0]?, -1),
                left2: left[1].map(|e| at(e, 1)),
                right2: right[1].map(|e| at(e, -1)),
                x0,
            },
            (y0, y1),
        ))
    }

    /// The covered pixels `lo..=hi` of this row within `[bx0, bx1]`
    /// (as [`Setup::row_extent`]); then steps to the next row.
    #[inline(always)]
    pub(super) fn next_row(&mut self, bx0: i64, bx1: i64) -> Option<(i64, i64)> {
        let step = |e: &mut (i64, i64, NonZeroU64)| {
            let q = floor_div(e.0, e.2);
            e.0 += e.1;
            q
        };
        let x0 = self.x0;
        let mut lo = bx0.max(x0 - step(&mut self.left));
        let mut hi = bx1.min(x0 + step(&mut self.right));
        if let Some(e) = &mut self.left2 {
            lo = lo.max(x0 - step(e));
        }
        if let Some(e) = &mut self.right2 {
            hi = hi.min(x0 + step(e));
        }
        (lo <= hi).then_some((lo, hi))
    }
}
