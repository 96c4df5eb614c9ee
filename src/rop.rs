//! The 16 boolean write modes ([`Rop`]) and the 256 ternary codes ([`Rop3`]).
//!
//! These are *bitwise* functions of the stored bits. They are not
//! Porter-Duff compositing: tiny-skia's `BlendMode::Xor` is an alpha
//! operator and has nothing to do with [`Rop::XOR`].

/// One of the 16 boolean functions `d' = f(s, d)`, applied bit by bit.
///
/// The code is the column of the write-mode truth table: the results for
/// `(s, d) = (0,0), (0,1), (1,0), (1,1)` are bits 3, 2, 1, 0 of the code. This
/// is the order of X11's `GXclear..GXset` and of OpenGL's
/// `GL_CLEAR..GL_SET`, so those map one to one.
///
/// ```
/// use rasterops::Rop;
/// assert_eq!(Rop::XOR.apply(0b1100, 0b1010), 0b0110);
/// assert_eq!(Rop::from_gl(0x1506), Some(Rop::XOR));
/// assert_eq!(Rop::from_win32_r2(7), Some(Rop::XOR)); // R2_XORPEN
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rop(pub(crate) u8);

impl Rop {
    /// 0: `0` (GXclear).
    pub const CLEAR: Rop = Rop(0);
    /// 1: `s & d` (GXand).
    pub const AND: Rop = Rop(1);
    /// 2: `s & !d` (GXandReverse).
    pub const AND_REVERSE: Rop = Rop(2);
    /// 3: `s`, replace (GXcopy).
    pub const COPY: Rop = Rop(3);
    /// 4: `!s & d` (GXandInverted).
    pub const AND_INVERTED: Rop = Rop(4);
    /// 5: `d`, no-op (GXnoop): never writes.
    pub const NOOP: Rop = Rop(5);
    /// 6: `s ^ d` (GXxor).
    pub const XOR: Rop = Rop(6);
    /// 7: `s | d` (GXor).
    pub const OR: Rop = Rop(7);
    /// 8: `!(s | d)` (GXnor).
    pub const NOR: Rop = Rop(8);
    /// 9: `!(s ^ d)` (GXequiv).
    pub const EQUIV: Rop = Rop(9);
    /// 10: `!d` (GXinvert).
    pub const INVERT: Rop = Rop(10);
    /// 11: `s | !d` (GXorReverse).
    pub const OR_REVERSE: Rop = Rop(11);
    /// 12: `!s` (GXcopyInverted).
    pub const COPY_INVERTED: Rop = Rop(12);
    /// 13: `!s | d` (GXorInverted).
    pub const OR_INVERTED: Rop = Rop(13);
    /// 14: `!(s & d)` (GXnand).
    pub const NAND: Rop = Rop(14);
    /// 15: all ones (GXset).
    pub const SET: Rop = Rop(15);

    /// All 16, in code order.
    pub const ALL: [Rop; 16] = {
        let mut a = [Rop(0); 16];
        let mut i = 0;
        while i < 16 {
            a[i] = Rop(i as u8);
            i += 1;
        }
        a
    };

    /// The mode with this code (0..=15, the truth-table column).
    pub const fn from_code(code: u8) -> Option<Rop> {
        if code < 16 {
            Some(Rop(code))
        } else {
            None
        }
    }

    /// The code (0..=15).
    pub const fn code(self) -> u8 {
        self.0
    }

    /// From an X11 GC function (`GXclear` = 0 .. `GXset` = 15).
    pub const fn from_x11(gx: u32) -> Option<Rop> {
        if gx < 16 {
            Some(Rop(gx as u8))
        } else {
            None
        }
    }

    /// The X11 GC function.
    pub const fn to_x11(self) -> u32 {
        self.0 as u32
    }

    /// From an OpenGL `glLogicOp` enum (`GL_CLEAR` = 0x1500 .. `GL_SET` = 0x150F).
    pub const fn from_gl(e: u32) -> Option<Rop> {
        if e >= 0x1500 && e <= 0x150f {
            Some(Rop((e - 0x1500) as u8))
        } else {
            None
        }
    }

    /// The OpenGL logic-op enum.
    pub const fn to_gl(self) -> u32 {
        0x1500 + self.0 as u32
    }

    /// From a Windows `SetROP2` code (`R2_BLACK` = 1 .. `R2_WHITE` = 16).
    /// Win32 numbers the truth table with the pen `P` in the high bit, the
    /// reverse of ours, and adds one.
    pub const fn from_win32_r2(r2: u32) -> Option<Rop> {
        if r2 >= 1 && r2 <= 16 {
            Some(Rop(reverse4((r2 - 1) as u8)))
        } else {
            None
        }
    }

    /// The Windows `R2_*` code.
    pub const fn to_win32_r2(self) -> u32 {
        reverse4(self.0) as u32 + 1
    }

    /// From a Cirrus Logic GD54xx BitBLT ROP code (register GR32), as
    /// emulators program it; `None` for the 240 bytes that are not one.
    ///
    /// The chip's 16 codes are not a truth table. Sources disagree on two
    /// of them: QEMU names 0x90 NOTSRC_OR_NOTDST and 0xDA
    /// NOTSRC_AND_NOTDST, Bochs and the X.org Cirrus driver the opposite.
    /// The codes' structure decides: swapping a code's two nibbles inverts
    /// the source in every pair whose meaning nobody disputes (0x0D/0xD0
    /// S/¬S, 0x05/0x50 S∧D/¬S∧D, 0x6D/0xD6 S∨D/¬S∨D, 0x59/0x95 S⊕D/¬(S⊕D)),
    /// so 0x90, the swap of 0x09 (S∧¬D), is ¬S∧¬D ([`Rop::NOR`]), and 0xDA,
    /// the swap of 0xAD (S∨¬D), is ¬S∨¬D ([`Rop::NAND`]): Bochs' and X.org's
    /// reading.
    ///
    /// ```
    /// use rasterops::Rop;
    /// assert_eq!(Rop::from_cirrus(0x0d), Some(Rop::COPY));
    /// assert_eq!(Rop::from_cirrus(0x90), Some(Rop::NOR));
    /// assert_eq!(Rop::XOR.to_cirrus(), 0x59);
    /// assert_eq!(Rop::from_cirrus(0x42), None);
    /// ```
    pub const fn from_cirrus(code: u8) -> Option<Rop> {
        let mut i = 0;
        while i < 16 {
            if CIRRUS[i] == code {
                return Some(Rop(i as u8));
            }
            i += 1;
        }
        None
    }

    /// The Cirrus GD54xx ROP code of this mode (see [`Rop::from_cirrus`]).
    pub const fn to_cirrus(self) -> u8 {
        CIRRUS[self.0 as usize & 15]
    }

    /// The Rop3 that applies this mode to source and destination and
    /// ignores the pattern.
    pub const fn to_rop3(self) -> Rop3 {
        Rop3(SD_AS_ROP3[self.0 as usize & 15])
    }

    const fn to_rop3_slow(self) -> Rop3 {
        // Rop3 bit index = 4p + 2s + d; our bit index for (s, d) = 3 - (2s + d).
        let mut code = 0u8;
        let mut i = 0;
        while i < 8 {
            let s = (i >> 1) & 1;
            let d = i & 1;
            let bit = (self.0 >> (3 - (2 * s + d))) & 1;
            code |= bit << i;
            i += 1;
        }
        Rop3(code)
    }

    /// The same boolean function with the pattern in the place of the
    /// source, as a Rop3 (what a brush fill with this mode does).
    pub const fn to_rop3_pattern(self) -> Rop3 {
        let mut code = 0u8;
        let mut i = 0;
        while i < 8 {
            let p = (i >> 2) & 1;
            let d = i & 1;
            let bit = (self.0 >> (3 - (2 * p + d))) & 1;
            code |= bit << i;
            i += 1;
        }
        Rop3(code)
    }

    /// True when the result depends on the destination. The four modes that
    /// do not (0, 3, 12, 15) never read it.
    pub const fn reads_destination(self) -> bool {
        // Independent of d: column bits for d=0 equal those for d=1.
        ((self.0 >> 3) & 1) != ((self.0 >> 2) & 1) || ((self.0 >> 1) & 1) != (self.0 & 1)
    }

    /// True when the result depends on the source.
    pub const fn reads_source(self) -> bool {
        ((self.0 >> 3) & 1) != ((self.0 >> 1) & 1) || ((self.0 >> 2) & 1) != (self.0 & 1)
    }

    /// False only for [`Rop::NOOP`], which never writes.
    pub const fn writes_destination(self) -> bool {
        self.0 != 5
    }

    /// Applies the mode to two words, bit by bit.
    #[inline(always)]
    pub const fn apply(self, s: u32, d: u32) -> u32 {
        let c = self.0 as u32;
        (ones(c, 3) & !s & !d) | (ones(c, 2) & !s & d) | (ones(c, 1) & s & !d) | (ones(c, 0) & s & d)
    }
}

impl From<Rop> for Rop3 {
    /// [`Rop::to_rop3`]: the mode on source and destination, the pattern
    /// ignored.
    fn from(rop: Rop) -> Rop3 {
        rop.to_rop3()
    }
}

impl TryFrom<u8> for Rop {
    type Error = crate::Error;
    /// [`Rop::from_code`], with [`Error::UnknownRop`](crate::Error::UnknownRop)
    /// for codes past 15.
    fn try_from(code: u8) -> Result<Rop, crate::Error> {
        Rop::from_code(code).ok_or(crate::Error::UnknownRop { code: code as u32 })
    }
}

/// The Cirrus GD54xx code of each mode, indexed by our code.
const CIRRUS: [u8; 16] = [
    0x00, 0x05, 0x09, 0x0d, 0x50, 0x06, 0x59, 0x6d, 0x90, 0x95, 0x0b, 0xad, 0xd0, 0xd6, 0xda, 0x0e,
];

/// `Rop::to_rop3` of every mode, computed at compile time.
const SD_AS_ROP3: [u8; 16] = {
    let mut t = [0u8; 16];
    let mut i = 0;
    while i < 16 {
        t[i] = Rop(i as u8).to_rop3_slow().0;
        i += 1;
    }
    t
};

/// All ones when bit `bit` of `c` is set, else zero.
#[inline(always)]
const fn ones(c: u32, bit: u32) -> u32 {
    0u32.wrapping_sub((c >> bit) & 1)
}

const fn reverse4(v: u8) -> u8 {
    ((v & 1) << 3) | ((v & 2) << 1) | ((v & 4) >> 1) | ((v & 8) >> 3)
}

/// One of the 256 ternary raster operations over pattern `P`, source `S`
/// and destination `D`, numbered as Windows numbers them: the code is the
/// result column for `P = 0xF0, S = 0xCC, D = 0xAA`, so bit `4p + 2s + d` is
/// the result for those operand bits.
///
/// ```
/// use rasterops::Rop3;
/// assert_eq!(Rop3::SRCCOPY.apply(0, 0x1234, 0), 0x1234);
/// assert_eq!(Rop3::PATINVERT.apply(0xff, 0, 0x0f), 0xf0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rop3(pub u8);

impl Rop3 {
    /// `0`.
    pub const BLACKNESS: Rop3 = Rop3(0x00);
    /// `!(S | D)`.
    pub const NOTSRCERASE: Rop3 = Rop3(0x11);
    /// `!S`.
    pub const NOTSRCCOPY: Rop3 = Rop3(0x33);
    /// `S & !D`.
    pub const SRCERASE: Rop3 = Rop3(0x44);
    /// `!D`.
    pub const DSTINVERT: Rop3 = Rop3(0x55);
    /// `P ^ D`.
    pub const PATINVERT: Rop3 = Rop3(0x5A);
    /// `S ^ D`.
    pub const SRCINVERT: Rop3 = Rop3(0x66);
    /// `S & D`.
    pub const SRCAND: Rop3 = Rop3(0x88);
    /// `!S | D`.
    pub const MERGEPAINT: Rop3 = Rop3(0xBB);
    /// `P & S`.
    pub const MERGECOPY: Rop3 = Rop3(0xC0);
    /// `S`.
    pub const SRCCOPY: Rop3 = Rop3(0xCC);
    /// `S | D`.
    pub const SRCPAINT: Rop3 = Rop3(0xEE);
    /// `P`.
    pub const PATCOPY: Rop3 = Rop3(0xF0);
    /// `P | !S | D`.
    pub const PATPAINT: Rop3 = Rop3(0xFB);
    /// `1`.
    pub const WHITENESS: Rop3 = Rop3(0xFF);
    /// `D` (never writes).
    pub const NOP: Rop3 = Rop3(0xAA);

    /// From the high word of a Win32 `BitBlt` DWORD code such as
    /// `SRCCOPY = 0x00CC0020` (bits 16..24 are the Rop3 index).
    pub const fn from_win32(dword: u32) -> Rop3 {
        Rop3((dword >> 16) as u8)
    }

    /// From an Amiga blitter minterm byte (`LF7..LF0` of BLTCON0), taking
    /// channel A as the pattern, B as the source and C as the destination:
    /// the minterm bit for `A·B·C` inputs `abc` is bit `4a + 2b + c`, the
    /// same layout as a Rop3 code. The classic "cookie cut" `0xCA` (`AB +
    /// !AC`) is then "source where the mask is set, else destination".
    pub const fn from_amiga_minterm(lf: u8) -> Rop3 {
        Rop3(lf)
    }

    /// True when the result depends on the pattern.
    pub const fn uses_pattern(self) -> bool {
        (self.0 >> 4) != (self.0 & 0x0f)
    }

    /// True when the result depends on the source.
    pub const fn uses_source(self) -> bool {
        ((self.0 >> 2) & 0x33) != (self.0 & 0x33)
    }

    /// True when the result depends on the destination.
    pub const fn uses_destination(self) -> bool {
        ((self.0 >> 1) & 0x55) != (self.0 & 0x55)
    }

    /// The two-operand mode over `(S, D)`, when the pattern does not matter.
    pub const fn as_rop_sd(self) -> Option<Rop> {
        if self.uses_pattern() {
            return None;
        }
        Some(Self::half_to_rop(self.0 & 0x0f))
    }

    /// The two-operand mode over `(P, D)`, when the source does not matter.
    pub const fn as_rop_pd(self) -> Option<Rop> {
        if self.uses_source() {
            return None;
        }
        // Keep the entries with s = 0: bits 0, 1 (p = 0) and 4, 5 (p = 1).
        let low = (self.0 & 0x03) | ((self.0 >> 2) & 0x0c);
        Some(Self::half_to_rop(low))
    }

    /// A 4-bit table indexed by `2x + d` (x = s or p) as our Rop code.
    const fn half_to_rop(t: u8) -> Rop {
        Rop(reverse4(t))
    }

    /// The function when the pattern bit is 1 and when it is 0, as modes
    /// over `(S, D)`: Shannon's expansion `f = P·f1 + !P·f0`.
    pub const fn split_on_pattern(self) -> (Rop, Rop) {
        (Self::half_to_rop(self.0 >> 4), Self::half_to_rop(self.0 & 0x0f))
    }

    /// Applies the code to three words, bit by bit.
    #[inline(always)]
    pub const fn apply(self, p: u32, s: u32, d: u32) -> u32 {
        let (f1, f0) = self.split_on_pattern();
        (p & f1.apply(s, d)) | (!p & f0.apply(s, d))
    }
}
