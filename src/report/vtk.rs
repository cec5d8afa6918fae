//! ParaView-readable particle files: VTK XML PolyData (`.vtp`, one vertex per particle) and a
//! `.pvd` collection for a time series. Written by hand: the format is a few XML elements, and
//! the VTK crates on crates.io are either unmaintained or pre-release.
//!
//! Coordinates are in mm (z = 0); point data: velocity [m/s] (3 components), pressure [Pa],
//! density [kg/m³], σyy [Pa], damage, body index, spacing [mm].

use crate::engine::job::FinalState;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

fn array(out: &mut String, name: &str, comps: usize, values: impl Iterator<Item = f64>) {
    let _ = write!(
        out,
        "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">"
    );
    for (k, v) in values.enumerate() {
        if k > 0 {
            out.push(' ');
        }
        // VTK readers do not accept NaN/inf tokens everywhere; write 0 for them.
        let _ = write!(out, "{}", if v.is_finite() { v } else { 0.0 });
    }
    out.push_str("</DataArray>\n");
}

/// The VTP text of one particle state.
pub fn vtp(s: &FinalState) -> String {
    let n = s.x_mm.len();
    let mut o = String::new();
    o.push_str("<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <PolyData>\n");
    let _ = writeln!(
        o,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    o.push_str("      <PointData Scalars=\"pressure_pa\" Vectors=\"velocity_m_s\">\n");
    array(
        &mut o,
        "velocity_m_s",
        3,
        (0..n).flat_map(|i| [s.vx_m_s[i], s.vy_m_s[i], 0.0]),
    );
    array(&mut o, "pressure_pa", 1, s.pressure_pa.iter().copied());
    array(&mut o, "density_kg_m3", 1, s.density_kg_m3.iter().copied());
    array(&mut o, "syy_pa", 1, s.syy_pa.iter().copied());
    array(&mut o, "damage", 1, s.damage.iter().copied());
    array(&mut o, "body", 1, s.body.iter().map(|b| *b as f64));
    if s.spacing_mm.len() == n {
        array(&mut o, "spacing_mm", 1, s.spacing_mm.iter().copied());
    }
    o.push_str("      </PointData>\n      <Points>\n");
    array(
        &mut o,
        "position_mm",
        3,
        (0..n).flat_map(|i| [s.x_mm[i], s.y_mm[i], 0.0]),
    );
    o.push_str("      </Points>\n      <Verts>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">");
    let ids: Vec<String> = (0..n).map(|i| i.to_string()).collect();
    o.push_str(&ids.join(" "));
    o.push_str(
        "</DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">",
    );
    let offs: Vec<String> = (1..=n).map(|i| i.to_string()).collect();
    o.push_str(&offs.join(" "));
    o.push_str("</DataArray>\n      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    o
}

/// Write `stem_NNNN.vtp` for every state and `stem.pvd` listing them with their times, with
/// `note` as an XML comment in each (what the coordinates mean, e.g. for an r–z run).
/// Returns the files written.
pub fn write_series(
    dir: &Path,
    stem: &str,
    states: &[&FinalState],
    note: Option<&str>,
) -> Result<Vec<PathBuf>, String> {
    let comment = note.map_or(String::new(), |n| {
        format!("<!-- {} -->\n", n.replace("--", "- -"))
    });
    let with_note = |xml: String| match xml.split_once('\n') {
        Some((decl, rest)) if !comment.is_empty() => format!("{decl}\n{comment}{rest}"),
        _ => xml,
    };
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut files = Vec::new();
    let mut pvd = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (k, s) in states.iter().enumerate() {
        let name = format!("{stem}_{k:04}.vtp");
        let p = dir.join(&name);
        std::fs::write(&p, with_note(vtp(s))).map_err(|e| format!("{}: {e}", p.display()))?;
        let _ = writeln!(
            pvd,
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{name}\"/>",
            s.t_us
        );
        files.push(p);
    }
    pvd.push_str("  </Collection>\n</VTKFile>\n");
    let p = dir.join(format!("{stem}.pvd"));
    std::fs::write(&p, with_note(pvd)).map_err(|e| format!("{}: {e}", p.display()))?;
    files.push(p);
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vtp_has_one_value_per_particle_and_component() {
        let s = FinalState {
            t_us: 1.5,
            bodies: vec!["a".into()],
            body: vec![0, 0],
            spacing_mm: vec![0.5, 0.5],
            x_mm: vec![0.0, 0.5],
            y_mm: vec![1.0, 1.0],
            x0_mm: vec![0.0, 0.5],
            y0_mm: vec![1.0, 1.0],
            vx_m_s: vec![1.0, 2.0],
            vy_m_s: vec![-3.0, f64::NAN],
            pressure_pa: vec![1e6, 2e6],
            density_kg_m3: vec![1000.0, 1001.0],
            syy_pa: vec![-1e6, -2e6],
            damage: vec![0.0, 1.0],
        };
        let t = vtp(&s);
        assert!(t.contains("NumberOfPoints=\"2\""));
        let arrays: Vec<&str> = t.split("<DataArray").skip(1).collect();
        assert_eq!(arrays.len(), 10);
        for a in arrays {
            let body = &a[a.find('>').unwrap() + 1..a.find("</DataArray>").unwrap()];
            let comps = if a.contains("NumberOfComponents=\"3\"") {
                3
            } else {
                1
            };
            let n = body.split_whitespace().count();
            assert_eq!(n, 2 * comps, "{a}");
            assert!(
                body.split_whitespace().all(|v| v.parse::<f64>().is_ok()),
                "{body}"
            );
        }
        assert_eq!(
            t.matches("<DataArray").count(),
            t.matches("</DataArray>").count()
        );
    }
}
