//! Reading NPY arrays of floats, shared by the demonstration and field loaders. Only what clamp
//! reads is accepted: format versions 1–3, dtype f8 or f4 of either byte order, C or Fortran
//! order, and a shape whose value count fits in memory and in the data that follows the header.
//! The shape is checked before anything is sized by it, so a header cannot ask for terabytes.

/// A parsed header and the data it describes.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct NpyArray<'a> {
    pub shape: Vec<usize>,
    pub fortran_order: bool,
    /// 8 (f64) or 4 (f32).
    value_size: usize,
    big_endian: bool,
    /// Exactly the bytes of the `shape.iter().product()` values.
    data: &'a [u8],
}

impl NpyArray<'_> {
    /// The number of values.
    pub fn len(&self) -> usize {
        self.data.len() / self.value_size
    }

    /// Value `flat` in storage order (`flat < len()`).
    pub fn value(&self, flat: usize) -> f64 {
        let b = &self.data[flat * self.value_size..(flat + 1) * self.value_size];
        match (self.value_size, self.big_endian) {
            (8, false) => f64::from_le_bytes(b.try_into().unwrap_or([0; 8])),
            (8, true) => f64::from_be_bytes(b.try_into().unwrap_or([0; 8])),
            (_, false) => f64::from(f32::from_le_bytes(b.try_into().unwrap_or([0; 4]))),
            (_, true) => f64::from(f32::from_be_bytes(b.try_into().unwrap_or([0; 4]))),
        }
    }

    /// Every value in storage order.
    pub fn values(&self) -> Vec<f64> {
        (0..self.len()).map(|i| self.value(i)).collect()
    }
}

/// Parses an NPY file held in memory. The error is the reason alone; callers add the file.
pub(crate) fn parse(bytes: &[u8]) -> Result<NpyArray<'_>, String> {
    let fail = |reason: &str| format!("not a readable NPY file: {reason}");
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(fail("missing the \\x93NUMPY magic"));
    }
    let (len, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10usize),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(fail(&format!("format version {v}"))),
    };
    let header = start
        .checked_add(len)
        .and_then(|end| bytes.get(start..end))
        .and_then(|h| std::str::from_utf8(h).ok())
        .ok_or_else(|| fail("truncated header"))?;
    let field = |key: &str| -> Option<&str> {
        let at = header.find(&format!("'{key}'"))? + key.len() + 2;
        let rest = header[at..].trim_start().strip_prefix(':')?.trim_start();
        Some(rest)
    };
    let descr = field("descr").ok_or_else(|| fail("no 'descr'"))?;
    let dtype: String = descr
        .strip_prefix('\'')
        .and_then(|d| d.split('\'').next())
        .unwrap_or(descr)
        .chars()
        .take(16)
        .collect();
    let (value_size, big_endian) = match dtype.as_str() {
        "<f8" | "|f8" | "=f8" => (8, false),
        ">f8" => (8, true),
        "<f4" | "|f4" | "=f4" => (4, false),
        ">f4" => (4, true),
        _ => {
            return Err(format!(
                "dtype {dtype:?} is not supported; save float64 or float32"
            ))
        }
    };
    let fortran_order = match field("fortran_order") {
        Some(v) if v.starts_with("True") => true,
        Some(v) if v.starts_with("False") => false,
        _ => return Err(fail("no 'fortran_order' of True or False")),
    };
    let shape_text = field("shape").ok_or_else(|| fail("no 'shape'"))?;
    let inner = shape_text
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| fail("bad 'shape'"))?;
    let shape = inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>())
        .collect::<Result<Vec<_>, _>>()
        .map_err(|_| fail(&format!("bad 'shape' ({inner})")))?;
    let data = &bytes[start + len..];
    let needed = shape
        .iter()
        .try_fold(1usize, |a, &n| a.checked_mul(n))
        .and_then(|c| c.checked_mul(value_size));
    match needed {
        Some(n) if n <= data.len() => Ok(NpyArray {
            shape,
            fortran_order,
            value_size,
            big_endian,
            data: &data[..n],
        }),
        Some(n) => Err(format!(
            "shape {shape:?} needs {n} data bytes, the file has {}",
            data.len()
        )),
        None => Err(format!("shape {shape:?} is too large")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A version-1 NPY file of `descr` values in shape `shape` (a Python tuple's inside), followed
    /// by `data`.
    fn file(descr: &str, fortran_order: bool, shape: &str, data: &[u8]) -> Vec<u8> {
        let order = if fortran_order { "True" } else { "False" };
        let header =
            format!("{{'descr': '{descr}', 'fortran_order': {order}, 'shape': ({shape}), }}");
        let mut h = header.into_bytes();
        h.push(b'\n');
        let mut out = b"\x93NUMPY\x01\x00".to_vec();
        out.extend((h.len() as u16).to_le_bytes());
        out.extend(h);
        out.extend(data);
        out
    }

    #[test]
    fn headers_that_promise_more_than_the_data_are_refused_before_allocating() {
        let huge = file("<f8", false, "4294967296, 4294967296, 0", &[]);
        // The product overflows before the empty axis is reached: too large, whatever follows.
        assert!(parse(&huge).unwrap_err().contains("too large"));
        // An empty array is well formed here; the loaders refuse empty axes themselves.
        let empty = file("<f8", false, "5, 0", &[]);
        assert_eq!(parse(&empty).unwrap().len(), 0);
        let over = file("<f8", false, "4294967296, 4294967296, 2", &[]);
        assert!(parse(&over).unwrap_err().contains("too large"));
        let short = file("<f4", true, "3,", &[0; 8]);
        assert!(parse(&short).unwrap_err().contains("needs 12 data bytes"));
        let big_endian = file(">f8", false, "1,", &2.5f64.to_be_bytes());
        assert_eq!(parse(&big_endian).unwrap().value(0), 2.5);
    }
}
