//! The row kernels: where a destination byte is finally written.
//!
//! Every Rop is bitwise, so once the source and pattern rows are in the
//! destination's format and bit alignment, one byte loop serves every pixel
//! format. Each of the 16 modes is its own monomorphised loop, picked once
//! per call ([`rop_kernel`]), never by a `match` per pixel.

use crate::{Rop, Rop3};

/// `d = f(s, d)` over a row.
pub(crate) type Kernel = fn(d: &mut [u8], s: &[u8]);
/// `d = (f(s, d) & m) | (d & !m)` over a row.
pub(crate) type MaskedKernel = fn(d: &mut [u8], s: &[u8], m: &[u8]);

#[inline(always)]
fn op<const R: u8>(s: u8, d: u8) -> u8 {
    // R is a constant: the masks of `apply` fold away, leaving the one
    // boolean function.
    Rop(R).apply(s as u32, d as u32) as u8
}

fn k<const R: u8>(d: &mut [u8], s: &[u8]) {
    let n = d.len().min(s.len());
    let (d, s) = (&mut d[..n], &s[..n]);
    if !Rop(R).reads_destination() {
        // Modes 0, 3, 12, 15 never read the destination.
        if R == 3 {
            d.copy_from_slice(s);
        } else {
            for (d, &s) in d.iter_mut().zip(s) {
                *d = op::<R>(s, 0);
            }
        }
        return;
    }
    for (d, &s) in d.iter_mut().zip(s) {
        *d = op::<R>(s, *d);
    }
}

fn km<const R: u8>(d: &mut [u8], s: &[u8], m: &[u8]) {
    let n = d.len().min(s.len()).min(m.len());
    for ((d, &s), &m) in d[..n].iter_mut().zip(&s[..n]).zip(&m[..n]) {
        *d = (op::<R>(s, *d) & m) | (*d & !m);
    }
}

macro_rules! table {
    ($f:ident) => {
        [
            $f::<0>, $f::<1>, $f::<2>, $f::<3>, $f::<4>, $f::<5>, $f::<6>, $f::<7>, $f::<8>, $f::<9>, $f::<10>,
            $f::<11>, $f::<12>, $f::<13>, $f::<14>, $f::<15>,
        ]
    };
}

static KERNELS: [Kernel; 16] = table!(k);
static MASKED: [MaskedKernel; 16] = table!(km);

/// The unmasked loop of one mode.
pub(crate) fn rop_kernel(rop: Rop) -> Kernel {
    KERNELS[rop.code() as usize]
}

/// The masked loop of one mode.
pub(crate) fn rop_kernel_masked(rop: Rop) -> MaskedKernel {
    MASKED[rop.code() as usize]
}

/// A general ternary code over pattern, source and destination rows, with
/// an optional mask. Only ternary codes that need all three operands come
/// here; the rest reduce to a two-operand kernel.
pub(crate) fn rop3_row(rop: Rop3, d: &mut [u8], p: &[u8], s: &[u8], m: Option<&[u8]>) {
    let (f1, f0) = rop.split_on_pattern();
    let n = d.len().min(p.len()).min(s.len());
    let mm = |bit: u8, c: u8| 0u8.wrapping_sub((c >> bit) & 1);
    let (c1, c0) = (f1.code(), f0.code());
    let (a3, a2, a1, a0) = (mm(3, c1), mm(2, c1), mm(1, c1), mm(0, c1));
    let (b3, b2, b1, b0) = (mm(3, c0), mm(2, c0), mm(1, c0), mm(0, c0));
    let f = |p: u8, s: u8, d: u8| {
        let t1 = (a3 & !s & !d) | (a2 & !s & d) | (a1 & s & !d) | (a0 & s & d);
        let t0 = (b3 & !s & !d) | (b2 & !s & d) | (b1 & s & !d) | (b0 & s & d);
        (p & t1) | (!p & t0)
    };
    match m {
        None => {
            for ((d, &p), &s) in d[..n].iter_mut().zip(&p[..n]).zip(&s[..n]) {
                *d = f(p, s, *d);
            }
        }
        Some(m) => {
            for (((d, &p), &s), &m) in d[..n].iter_mut().zip(&p[..n]).zip(&s[..n]).zip(m) {
                *d = (f(p, s, *d) & m) | (*d & !m);
            }
        }
    }
}
