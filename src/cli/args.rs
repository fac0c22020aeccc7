//! Parsers for flag values shared by the subcommands.

use nalgebra::DVector;

/// Parses "v1,v2,..." (spaces allowed) into a vector of finite numbers; the error names the flag.
pub fn vector(flag: &str, text: &str) -> anyhow::Result<DVector<f64>> {
    let mut values = Vec::new();
    for (i, part) in text.split(',').enumerate() {
        let part = part.trim();
        let v: f64 = part.parse().map_err(|_| {
            anyhow::anyhow!(
                "{flag}: value {} ({part:?}) is not a number in {text:?}",
                i + 1
            )
        })?;
        if !v.is_finite() {
            anyhow::bail!("{flag}: value {} is {v}; every value must be finite", i + 1);
        }
        values.push(v);
    }
    Ok(DVector::from_vec(values))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_and_bad_values_are_named() {
        assert_eq!(
            vector("--x", "1, -2.5,3e-1").unwrap().as_slice(),
            &[1.0, -2.5, 0.3]
        );
        let err = vector("--start-conf", "1,,2").unwrap_err().to_string();
        assert!(err.contains("--start-conf: value 2"), "{err}");
        let err = vector("--goal-conf", "1,nan").unwrap_err().to_string();
        assert!(err.contains("--goal-conf: value 2 is NaN"), "{err}");
        assert!(vector("--goal-conf", "inf").is_err());
    }
}
