//! numpy arrays in: anything numpy's `asarray` takes, checked, with the one-line errors of
//! bad input. A value that is no array of numbers is a `TypeError`; numbers of the wrong
//! kind, or an array of the wrong shape, a `ValueError`; each names the argument and its
//! value.

use numpy::{
    Element, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// The longest stretch of a value's `repr` an error quotes. \[default\]
const REPR_CHARS: usize = 60;

/// The kinds of numbers an argument takes.
#[derive(Clone, Copy, Debug)]
pub enum Numbers {
    /// Floating-point or integer numbers, as floats.
    Real,
    /// Integers.
    Whole,
    /// Booleans.
    Truth,
}

impl Numbers {
    fn name(self) -> &'static str {
        match self {
            Numbers::Real => "real numbers",
            Numbers::Whole => "integers",
            Numbers::Truth => "booleans",
        }
    }

    /// Whether numbers of numpy's kind code `kind` (b bool, i and u integers, f floats) are
    /// these.
    fn takes(self, kind: u8) -> bool {
        match self {
            Numbers::Real => b"iuf".contains(&kind),
            Numbers::Whole => b"iu".contains(&kind),
            Numbers::Truth => kind == b'b',
        }
    }
}

/// `value`'s `repr`, cut short.
pub fn short_repr(value: &Bound<'_, PyAny>) -> String {
    let text = value
        .repr()
        .map(|r| r.to_string())
        .unwrap_or_else(|_| "?".to_owned());
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    match text.char_indices().nth(REPR_CHARS) {
        Some((cut, _)) => format!("{}...", &text[..cut]),
        None => text,
    }
}

/// A shape as Python writes a tuple: `(3,)`, `(4, 2)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The error of an array `name` whose shape is not `want` (said in words).
pub fn wrong_shape(name: &str, shape: &[usize], want: &str) -> PyErr {
    PyValueError::new_err(format!(
        "{name} of shape {}: must be {want}",
        shape_text(shape)
    ))
}

/// `value` as a C-contiguous array of `T` with `ndim` dimensions, its numbers `numbers` that
/// numpy casts to `T` safely (`numpy.can_cast`).
pub fn array<'py, T: Element>(
    name: &str,
    value: &Bound<'py, PyAny>,
    numbers: Numbers,
    ndim: usize,
) -> PyResult<PyReadonlyArrayDyn<'py, T>> {
    // An array of `T` as it stands, the common case, needs no numpy call.
    if let Ok(array) = value.cast::<PyArrayDyn<T>>()
        && array.ndim() == ndim
        && array.is_c_contiguous()
    {
        return Ok(array.readonly());
    }
    let py = value.py();
    let np = py.import("numpy")?;
    let not_numbers = || {
        PyTypeError::new_err(format!(
            "{name} {}: must be an array of {}",
            short_repr(value),
            numbers.name()
        ))
    };
    let any = np
        .call_method1("asarray", (value,))
        .map_err(|_| not_numbers())?;
    let array = any.cast::<PyUntypedArray>()?;
    let dtype = array.dtype();
    let kind = dtype.kind();
    if !b"biuf".contains(&kind) {
        return Err(not_numbers());
    }
    let target = numpy::dtype::<T>(py);
    let safe: bool = np.call_method1("can_cast", (&dtype, &target))?.extract()?;
    if !numbers.takes(kind) || !safe {
        return Err(PyValueError::new_err(format!(
            "{name} of dtype {dtype}: must be {} ({target} or narrower)",
            numbers.name()
        )));
    }
    if array.ndim() != ndim {
        return Err(PyValueError::new_err(format!(
            "{name} of shape {}: must have {ndim} dimension{}",
            shape_text(array.shape()),
            if ndim == 1 { "" } else { "s" }
        )));
    }
    let contiguous = np.call_method1("ascontiguousarray", (array, target))?;
    Ok(contiguous.cast_into::<PyArrayDyn<T>>()?.readonly())
}
