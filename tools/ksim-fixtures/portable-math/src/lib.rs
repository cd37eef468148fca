//! C's `sin`, `cos` and `sincos` from the `libm` crate, the functions islands computes with,
//! for linking into KSim's own code ahead of the C library.

/// C's `double sin(double)`.
#[unsafe(no_mangle)]
pub extern "C" fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// C's `double cos(double)`.
#[unsafe(no_mangle)]
pub extern "C" fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// GNU's `void sincos(double, double *, double *)`, which GCC may call in place of a `sin`
/// and a `cos` of the same angle; `regenerate.sh` turns that off, and this is a safeguard.
///
/// # Safety
/// `s` and `c` must be valid for writes, as C's callers guarantee.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn sincos(x: f64, s: *mut f64, c: *mut f64) {
    let (sine, cosine) = libm::sincos(x);
    // SAFETY: the caller passes two valid pointers, as for the C library's sincos.
    unsafe {
        *s = sine;
        *c = cosine;
    }
}
