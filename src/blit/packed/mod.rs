//! Same-format copies of packed pixels (1, 2, 4 bpp) from any bit offset
//! to any bit offset: rows of at most 16 bytes as one 128-bit number each
//! (`narrow.rs`), longer ones with AVX2 or AVX-512 as 32- or 64-byte
//! chunks whose edges are lane masks (`masked.rs`, x86-64 only), the rest
//! through the byte-stream shifter (`shifter.rs`). Bit addressing (edge
//! masks, source offsets) is `crate::packed`.

/// `$rows.$method::<{ $conv(code) }, MSB>()` for the mode's code and
/// bit order `$msb`: one monomorphised loop per mode, the mode a constant
/// (`$conv` maps the code to what the loop takes, as a const fn); `$other`
/// for codes past 15, which no `Rop` has.
#[cfg(rasterops_x86)]
macro_rules! by_mode {
    ($rop:expr, $msb:expr, $rows:ident . $method:ident, $conv:path, $other:expr) => {
        by_mode!(@ $rop, $msb, $rows.$method, $conv, $other; 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15)
    };
    (@ $rop:expr, $msb:expr, $rows:ident . $method:ident, $conv:path, $other:expr; $($code:literal)*) => {
        match ($rop.code(), $msb) {
            $(
                ($code, true) => $rows.$method::<{ $conv($code) }, true>(),
                ($code, false) => $rows.$method::<{ $conv($code) }, false>(),
            )*
            _ => $other,
        }
    };
}

#[cfg(rasterops_x86)]
mod masked;
mod narrow;
mod shifter;

use crate::plane::{Plane, PlaneMut};
use crate::{Rect, Rop};

/// Same-format copy of packed pixels (1, 2, 4 bpp) from any bit offset to
/// any bit offset under a two-operand mode, by the first of the three
/// families that takes the rows.
pub(super) fn packed_rows(dst: &PlaneMut, rect: Rect, src: &Plane, sx: u32, sy: u32, rop: Rop) {
    let crate::plane::RowSpan { bytes: nb, .. } = dst.span(rect.x as u32, rect.y as u32, rect.w);
    let crate::plane::RowSpan { bytes: snb, .. } = src.span(sx, sy, rect.w);
    if nb.max(snb) <= narrow::MAX_BYTES {
        crate::route::taken("packed:narrow");
        return narrow::packed_rows(dst, rect, src, sx, sy, rop);
    }
    #[cfg(rasterops_x86)]
    if masked::packed_rows(dst, rect, src, sx, sy, rop) {
        crate::route::taken("packed:masked");
        return;
    }
    crate::route::taken("packed:shifter");
    shifter::packed_rows(dst, rect, src, sx, sy, rop)
}
