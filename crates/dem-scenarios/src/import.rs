//! Import of a bed from CSV `id,type,diameter_m,mass_kg,x_m,y_m` (optionally gzip-compressed),
//! the format of a bed settled by another code (e.g. LAMMPS).

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use dem_core::nalgebra::Vector2;
use dem_core::particles::{ParticleSpec, Particles};

use crate::error::ScenarioError;

/// Longest line a bed CSV may have, bytes.
pub const MAX_LINE_BYTES: u64 = 4096;

/// Reads a bed CSV. Lines starting with `#` and a header line starting with `id` are skipped.
/// Particles are at rest; `type` becomes the species tag (type − 1, so LAMMPS type 1 → 0).
/// A `.gz` file is decompressed on the fly.
pub fn read_bed_csv(path: &Path) -> Result<Particles, ScenarioError> {
    let file = std::fs::File::open(path).map_err(|e| ScenarioError::io(path, e))?;
    let reader: Box<dyn Read> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(flate2::read::GzDecoder::new(file))
    } else {
        Box::new(file)
    };
    parse_bed_csv(BufReader::new(reader), &path.display().to_string())
}

/// Parses bed CSV text from any reader; `name` is used in error messages.
pub fn parse_bed_csv(reader: impl BufRead, name: &str) -> Result<Particles, ScenarioError> {
    let mut particles = Particles::new();
    let err = |line: usize, reason: String| ScenarioError::Parse {
        path: name.to_string(),
        line,
        reason,
    };
    let mut seen: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
    let mut reader = reader;
    let mut buf = Vec::new();
    let mut line_no = 0;
    loop {
        // bounded lines: a small .gz that inflates to one huge line is refused, not buffered
        buf.clear();
        let n = (&mut reader)
            .take(MAX_LINE_BYTES + 1)
            .read_until(b'\n', &mut buf)
            .map_err(|e| err(line_no + 1, format!("cannot read: {e}")))?;
        if n == 0 {
            break;
        }
        line_no += 1;
        if n as u64 > MAX_LINE_BYTES {
            return Err(err(
                line_no,
                format!("line longer than {MAX_LINE_BYTES} bytes: not a bed CSV"),
            ));
        }
        let line = std::str::from_utf8(&buf).map_err(|_| err(line_no, "not UTF-8 text".into()))?;
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') || t.starts_with("id") {
            continue;
        }
        let cols: Vec<&str> = t.split(',').map(str::trim).collect();
        if cols.len() != 6 {
            return Err(err(
                line_no,
                format!(
                    "expected 6 columns id,type,diameter_m,mass_kg,x_m,y_m, found {}",
                    cols.len()
                ),
            ));
        }
        let num = |c: usize, what: &str| -> Result<f64, ScenarioError> {
            let v: f64 = cols[c]
                .parse()
                .map_err(|_| err(line_no, format!("{what} '{}' is not a number", cols[c])))?;
            if !v.is_finite() {
                return Err(err(line_no, format!("{what} = {v} is not finite")));
            }
            Ok(v)
        };
        let id: u32 = cols[0].parse().map_err(|_| {
            err(
                line_no,
                format!("id '{}' is not a non-negative integer", cols[0]),
            )
        })?;
        let kind: u16 = cols[1].parse().map_err(|_| {
            err(
                line_no,
                format!("type '{}' is not an integer in 1..65535", cols[1]),
            )
        })?;
        let diameter = num(2, "diameter_m")?;
        let mass = num(3, "mass_kg")?;
        if diameter <= 0.0 || mass <= 0.0 {
            return Err(err(
                line_no,
                format!("diameter_m = {diameter} and mass_kg = {mass} must be > 0"),
            ));
        }
        let spec = ParticleSpec::at_rest(
            Vector2::new(num(4, "x_m")?, num(5, "y_m")?),
            0.5 * diameter,
            mass,
            kind.saturating_sub(1),
        );
        if let Some(first) = seen.insert(id, line_no) {
            return Err(err(
                line_no,
                format!("id {id} appears twice (first on line {first}): ids must be unique"),
            ));
        }
        let limit =
            crate::limits::particle_count("CSV bed particles", (particles.len() + 1) as f64);
        limit.map_err(|e| err(line_no, e.to_string()))?;
        let i = particles.push(spec)?;
        particles.id[i] = id;
    }
    if particles.is_empty() {
        return Err(err(0, "no particles found".into()));
    }
    Ok(particles)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_and_rejects() {
        let ok = "# c\nid,type,diameter_m,mass_kg,x_m,y_m\n1,1,0.00456,4.9e-05,0.1,0.2\n2,2,0.00635,9.7e-5,0.3,0.4\n";
        let p = parse_bed_csv(ok.as_bytes(), "t").unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p.species, vec![0, 1]);
        assert!((p.radius[1] - 0.003175).abs() < 1e-15);
        for bad in [
            "1,1,0.004\n",
            "1,1,-0.004,1e-5,0,0\n",
            "1,1,0.004,1e-5,nan,0\n",
            "x,1,0.004,1e-5,0,0\n",
            "",
        ] {
            let e = parse_bed_csv(bad.as_bytes(), "t").unwrap_err().to_string();
            assert!(e.starts_with("t:"), "{e}");
        }
    }
}
