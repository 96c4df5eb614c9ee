//! Mode 5 (no-op), a zero plane mask and a fully clipped blit never write:
//! checked on memory the OS has made read-only, where any store faults.
#![cfg(unix)]

use rasterops::{blit, BlitOptions, Format, MonoOptions, RawBytes, Rect, Rop, Rop3, Surface};

struct ReadOnlyPage {
    ptr: *mut u8,
    len: usize,
}

impl ReadOnlyPage {
    fn new(len: usize) -> ReadOnlyPage {
        // SAFETY: an anonymous private mapping of `len` bytes; checked for
        // failure; filled while still writable, then made read-only.
        unsafe {
            let p = libc::mmap(
                core::ptr::null_mut(),
                len,
                libc::PROT_READ | libc::PROT_WRITE,
                libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
                -1,
                0,
            );
            assert_ne!(p, libc::MAP_FAILED);
            let ptr = p as *mut u8;
            for i in 0..len {
                *ptr.add(i) = i as u8;
            }
            assert_eq!(libc::mprotect(p, len, libc::PROT_READ), 0);
            ReadOnlyPage { ptr, len }
        }
    }
}

impl Drop for ReadOnlyPage {
    fn drop(&mut self) {
        // SAFETY: unmaps the mapping made in `new`.
        unsafe {
            libc::munmap(self.ptr as *mut libc::c_void, self.len);
        }
    }
}

#[test]
fn noop_zero_mask_and_clipped_blits_do_not_store() {
    let page = ReadOnlyPage::new(4096);
    // SAFETY: the mapping lives as long as `page`; only this view uses it.
    let raw = unsafe { RawBytes::new(page.ptr, page.len) };
    let mut dst = Surface::from_bytes(raw, 16, 16, 64, Format::Xrgb8888).unwrap();
    let src = Surface::new(16, 16, Format::Xrgb8888).unwrap();
    let glyph = Surface::new(16, 16, Format::Index1Msb).unwrap();
    for f in [Format::Xrgb8888, Format::Argb8888] {
        let mut dst = dst.clone().with_format(f).unwrap();
        blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new().rop(Rop::NOOP)).unwrap();
        blit::copy(&src, src.bounds(), &mut dst, 0, 0, &BlitOptions::new().plane_mask(0)).unwrap();
        blit::copy(&src, src.bounds(), &mut dst, 16, 0, &BlitOptions::new()).unwrap();
        blit::copy(&src, src.bounds(), &mut dst, -16, -16, &BlitOptions::new()).unwrap();
        dst.fill_rop(dst.bounds(), 0xffff_ffff, Rop::NOOP, !0);
        dst.fill_rop(dst.bounds(), 0xffff_ffff, Rop::SET, 0);
        dst.fill(Rect::new(100, 100, 5, 5), 0);
        dst.copy_within(dst.bounds(), 1, 1, &BlitOptions::new().rop(Rop::NOOP))
            .unwrap();
        let mo = MonoOptions::opaque(1, 2).rop(Rop::NOOP);
        blit::expand_mono(&glyph, glyph.bounds(), &mut dst, 0, 0, &mo).unwrap();
        dst.fill_pattern(dst.bounds(), &rasterops::Brush::Solid(7), Rop3::NOP, !0)
            .unwrap();
    }
    // Still the bytes written before the page was locked.
    let bytes = dst.bytes_mut();
    assert!(bytes.iter().enumerate().all(|(i, &b)| b == i as u8));
}
