//! Import of a bed from CSV `id,type,diameter_m,mass_kg,x_m,y_m` (optionally gzip-compressed),
//! the format of a bed settled by another code (e.g. LAMMPS).

use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use dem_core::nalgebra::Vector2;
use dem_core::particles::{ParticleSpec, Particles};

use crate::error::ScenarioError;
use dem_core::error::readable;

/// Longest line a bed CSV may have, bytes.
pub const MAX_LINE_BYTES: u64 = 4096;

/// The only header a bed CSV may have (columns are read by position, so another order is
/// refused rather than misread).
pub const HEADER: &str = "id,type,diameter_m,mass_kg,x_m,y_m";

/// Accepted grain diameters, m: from 1 µm (below, the bed's derived grids and profiles, sized
/// by the smallest grain, grow without bound) to 10 m.
pub const DIAMETER_RANGE_M: std::ops::RangeInclusive<f64> = 1e-6..=10.0;

/// Largest accepted grain mass, kg.
pub const MAX_MASS_KG: f64 = 1e6;

/// Largest accepted |x| or |y| of a grain centre, m.
pub const MAX_COORDINATE_M: f64 = 1e4;

/// Reads a bed CSV. Lines starting with `#` and a header line starting with `id` are skipped.
/// Particles are at rest; `type` becomes the species tag (type − 1, so LAMMPS type 1 → 0).
/// A `.gz` file is decompressed on the fly, every member of it (`cat a.gz b.gz` is one bed).
pub fn read_bed_csv(path: &Path) -> Result<Particles, ScenarioError> {
    let file = std::fs::File::open(path).map_err(|e| ScenarioError::io(path, e))?;
    let reader: Box<dyn Read> = if path.extension().is_some_and(|e| e == "gz") {
        Box::new(flate2::read::MultiGzDecoder::new(file))
    } else {
        Box::new(file)
    };
    parse_bed_csv(BufReader::new(reader), &path.display().to_string())
}

/// Parses a bed CSV held in memory, gzip-compressed (every member) or not, told apart by the
/// gzip magic bytes; `name` is used in error messages.
pub fn parse_bed_bytes(bytes: &[u8], name: &str) -> Result<Particles, ScenarioError> {
    if bytes.starts_with(&[0x1f, 0x8b]) {
        parse_bed_csv(
            BufReader::new(flate2::read::MultiGzDecoder::new(bytes)),
            name,
        )
    } else {
        parse_bed_csv(bytes, name)
    }
}

/// A parse failure: the line it is on (1-based; 0 for the file as a whole) and why.
type LineError = (usize, String);

/// Reads the next line of `reader` into `buf`, at most [`MAX_LINE_BYTES`] (a small .gz that
/// inflates to one huge line is refused, not buffered), and counts it in `line_no`. `None` at
/// the end; a byte-order mark is not part of the first line's text.
fn next_line<'b>(
    reader: &mut impl BufRead,
    buf: &'b mut Vec<u8>,
    line_no: &mut usize,
) -> Result<Option<&'b str>, LineError> {
    buf.clear();
    let n = reader
        .take(MAX_LINE_BYTES + 1)
        .read_until(b'\n', buf)
        .map_err(|e| (*line_no + 1, format!("cannot read: {e}")))?;
    if n == 0 {
        return Ok(None);
    }
    *line_no += 1;
    if n as u64 > MAX_LINE_BYTES {
        return Err((
            *line_no,
            format!("line longer than {MAX_LINE_BYTES} bytes: not a bed CSV"),
        ));
    }
    let line = std::str::from_utf8(buf).map_err(|_| (*line_no, "not UTF-8 text".into()))?;
    Ok(Some(if *line_no == 1 {
        line.strip_prefix('\u{feff}').unwrap_or(line)
    } else {
        line
    }))
}

/// Checks a header line `t` (spaces ignored) against [`HEADER`].
fn check_header(t: &str) -> Result<(), String> {
    let header: String = t.chars().filter(|c| !c.is_whitespace()).collect();
    if header != HEADER {
        return Err(format!(
            "header '{t}' is not '{HEADER}' (the columns are read in that order)"
        ));
    }
    Ok(())
}

/// One grain of a data row `t`: its id and the particle at rest, each column checked
/// (numbers finite, diameter in [`DIAMETER_RANGE_M`], mass up to [`MAX_MASS_KG`], centre
/// within ±[`MAX_COORDINATE_M`]).
fn parse_row(t: &str) -> Result<(u32, ParticleSpec), String> {
    let cols: Vec<&str> = t.split(',').map(str::trim).collect();
    if cols.len() != 6 {
        return Err(format!(
            "expected 6 columns id,type,diameter_m,mass_kg,x_m,y_m, found {}",
            cols.len()
        ));
    }
    let num = |c: usize, what: &str| -> Result<f64, String> {
        let v: f64 = cols[c]
            .parse()
            .map_err(|_| format!("{what} '{}' is not a number", cols[c]))?;
        if !v.is_finite() {
            return Err(format!("{what} = {} is not finite", readable(v)));
        }
        Ok(v)
    };
    let id: u32 = cols[0]
        .parse()
        .map_err(|_| format!("id '{}' is not a non-negative integer", cols[0]))?;
    let kind: u16 = cols[1]
        .parse()
        .ok()
        .filter(|&k| k >= 1)
        .ok_or_else(|| format!("type '{}' is not an integer in 1..65535", cols[1]))?;
    // the bed's species are its two grain sizes (species 2 is the projectile's)
    if kind > 2 {
        return Err(format!(
            "type {kind} is not a bed grain type (1: small grains, 2: large grains)"
        ));
    }
    let diameter = num(2, "diameter_m")?;
    let mass = num(3, "mass_kg")?;
    if !DIAMETER_RANGE_M.contains(&diameter) {
        return Err(format!(
            "diameter_m = {} is outside {:e}..={:e} m",
            readable(diameter),
            DIAMETER_RANGE_M.start(),
            DIAMETER_RANGE_M.end()
        ));
    }
    if !(mass > 0.0 && mass <= MAX_MASS_KG) {
        return Err(format!(
            "mass_kg = {} is outside (0, {MAX_MASS_KG:e}] kg",
            readable(mass)
        ));
    }
    let (x, y) = (num(4, "x_m")?, num(5, "y_m")?);
    for (what, v) in [("x_m", x), ("y_m", y)] {
        if v.abs() > MAX_COORDINATE_M {
            return Err(format!(
                "{what} = {} is beyond ±{MAX_COORDINATE_M:e} m",
                readable(v)
            ));
        }
    }
    let spec = ParticleSpec::at_rest(
        Vector2::new(x, y),
        0.5 * diameter,
        mass,
        kind.saturating_sub(1),
    );
    Ok((id, spec))
}

/// Parses bed CSV text from any reader; `name` is used in error messages.
pub fn parse_bed_csv(reader: impl BufRead, name: &str) -> Result<Particles, ScenarioError> {
    parse_bed_csv_lines(reader, name).map(|(p, _)| p)
}

/// As [`parse_bed_bytes`], with the line of each particle (in the particles' order), for
/// messages about a grain.
pub(crate) fn parse_bed_bytes_lines(
    bytes: &[u8],
    name: &str,
) -> Result<(Particles, Vec<usize>), ScenarioError> {
    if bytes.starts_with(&[0x1f, 0x8b]) {
        parse_bed_csv_lines(
            BufReader::new(flate2::read::MultiGzDecoder::new(bytes)),
            name,
        )
    } else {
        parse_bed_csv_lines(bytes, name)
    }
}

/// As [`parse_bed_csv`], with the line of each particle.
fn parse_bed_csv_lines(
    reader: impl BufRead,
    name: &str,
) -> Result<(Particles, Vec<usize>), ScenarioError> {
    let mut particles = Particles::new();
    let mut lines = Vec::new();
    let err = |(line, reason): LineError| ScenarioError::Parse {
        path: name.to_string(),
        line,
        reason,
    };
    let mut seen: std::collections::HashMap<u32, usize> = std::collections::HashMap::new();
    let mut reader = reader;
    let mut buf = Vec::new();
    let mut line_no = 0;
    while let Some(line) = next_line(&mut reader, &mut buf, &mut line_no).map_err(err)? {
        let t = line.trim();
        if t.is_empty() || t.starts_with('#') {
            continue;
        }
        if t.starts_with("id") {
            check_header(t).map_err(|r| err((line_no, r)))?;
            continue;
        }
        let (id, spec) = parse_row(t).map_err(|r| err((line_no, r)))?;
        if let Some(first) = seen.insert(id, line_no) {
            return Err(err((
                line_no,
                format!("id {id} appears twice (first on line {first}): ids must be unique"),
            )));
        }
        let limit =
            crate::limits::particle_count("CSV bed particles", (particles.len() + 1) as f64);
        limit.map_err(|e| err((line_no, e.to_string())))?;
        let i = particles.push(spec)?;
        particles.id[i] = id;
        lines.push(line_no);
    }
    if particles.is_empty() {
        return Err(err((0, "no particles found".into())));
    }
    Ok((particles, lines))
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

    const ROWS: [&str; 2] = [
        "1,1,0.00456,4.9e-05,0.1,0.2\n",
        "2,2,0.00635,9.7e-5,0.3,0.4\n",
    ];

    /// `cat a.gz b.gz > bed.csv.gz` is one gzip stream of two members: both are read, not
    /// the first member alone.
    #[test]
    fn every_gzip_member_is_read() {
        use std::io::Write;
        let mut bytes = Vec::new();
        for text in [format!("{HEADER}\n{}", ROWS[0]), ROWS[1].to_string()] {
            let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
            gz.write_all(text.as_bytes()).unwrap();
            bytes.extend(gz.finish().unwrap());
        }
        let path =
            std::env::temp_dir().join(format!("dem-two-members-{}.csv.gz", std::process::id()));
        std::fs::write(&path, bytes).unwrap();
        let p = read_bed_csv(&path);
        let _ = std::fs::remove_file(&path);
        let p = p.unwrap();
        assert_eq!(p.len(), 2);
        assert_eq!(p.id, vec![1, 2]);
    }

    /// A byte-order mark before the header is not text; a header in another column order is
    /// refused (the columns are read by position); type 0 is no LAMMPS type.
    #[test]
    fn headers_are_checked_by_name() {
        let bom = format!("\u{feff}{HEADER}\n{}{}", ROWS[0], ROWS[1]);
        assert_eq!(parse_bed_csv(bom.as_bytes(), "t").unwrap().len(), 2);
        let spaced = format!("id, type, diameter_m, mass_kg, x_m, y_m\n{}", ROWS[0]);
        assert_eq!(parse_bed_csv(spaced.as_bytes(), "t").unwrap().len(), 1);
        let swapped = format!("id,type,mass_kg,diameter_m,x_m,y_m\n{}", ROWS[0]);
        let e = parse_bed_csv(swapped.as_bytes(), "t")
            .unwrap_err()
            .to_string();
        assert!(e.contains("t:1:") && e.contains(HEADER), "{e}");
        let e = parse_bed_csv("1,0,0.00456,4.9e-5,0.1,0.2\n".as_bytes(), "t")
            .unwrap_err()
            .to_string();
        assert!(e.contains("type '0'"), "{e}");
        // a type beyond the bed's two was read as the projectile's species
        let e = parse_bed_csv(
            format!("{}1,3,0.00456,4.9e-5,0.1,0.2\n", ROWS[0]).as_bytes(),
            "t",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("t:2:") && e.contains("type 3"), "{e}");
    }

    /// Sizes, masses and positions are bounded at the edge, and the message prints a number
    /// a person can read.
    #[test]
    fn ranges_are_checked_with_readable_numbers() {
        for (row, what) in [
            ("1,1,1e-12,4.9e-5,0.1,0.2\n", "diameter_m"),
            ("1,1,20,4.9e-5,0.1,0.2\n", "diameter_m"),
            ("1,1,0.00456,1e300,0.1,0.2\n", "mass_kg"),
            ("1,1,0.00456,4.9e-5,1e300,0.2\n", "x_m"),
            ("1,1,0.00456,4.9e-5,0.1,-2e4\n", "y_m"),
        ] {
            let e = parse_bed_csv(row.as_bytes(), "t").unwrap_err().to_string();
            assert!(e.contains(what), "{e}");
            let digits = e
                .split(|c: char| !c.is_ascii_digit())
                .map(str::len)
                .max()
                .unwrap();
            assert!(digits <= 24, "{e}");
        }
    }
}
