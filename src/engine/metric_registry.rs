//! The stored metrics of a job, in one list that every layer reads: the store's result
//! columns (written on finish, cleared on failure), the columns merge compares, the report's
//! run table, convergence plots and warnings. A new metric is one entry in [`METRICS`], its
//! field in [`Metrics`] with its computation (`diagnostics.rs`), and a migration adding its
//! column to `runs` (a test holds the list, the struct and the schema equal).
//!
//! Merge compares every metric exactly (`IS`): a job's results are bit-identical on any
//! machine and thread count, so two stored results of one key that differ are a conflict.

use super::job::Metrics;

/// How a metric is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MetricKind {
    /// A real number (SQL `REAL`).
    Real,
    /// A count (SQL `INTEGER`).
    Count,
}

impl MetricKind {
    /// The column's SQL type.
    pub fn sql_type(self) -> &'static str {
        match self {
            MetricKind::Real => "REAL",
            MetricKind::Count => "INTEGER",
        }
    }
}

/// One stored metric.
#[derive(Debug, Clone, Copy)]
pub struct MetricDef {
    /// Column in `runs` and field of [`Metrics`]; the suffix is the unit (`_mm`, `_pa`, `_1_s`).
    pub name: &'static str,
    /// For tables and plot axes, with the unit.
    pub label: &'static str,
    pub kind: MetricKind,
    /// Plotted against spacing in the report's convergence section.
    pub convergence: bool,
    /// Its value in a job's result (counts as exact integers).
    pub value: fn(&Metrics) -> Option<f64>,
}

/// The stored metrics, in the order of the report's run table.
pub const METRICS: [MetricDef; 10] = [
    MetricDef {
        name: "cut_depth_mm",
        label: "cut depth [mm]",
        kind: MetricKind::Real,
        convergence: true,
        value: |m| m.cut_depth_mm,
    },
    MetricDef {
        name: "cut_width_mm",
        label: "cut width [mm]",
        kind: MetricKind::Real,
        convergence: true,
        value: |m| m.cut_width_mm,
    },
    MetricDef {
        name: "damage_depth_mm",
        label: "damage zone depth (D ≥ 0.5) [mm]",
        kind: MetricKind::Real,
        convergence: true,
        value: |m| m.damage_depth_mm,
    },
    MetricDef {
        name: "damaged_area_mm2",
        label: "damaged area [mm²]",
        kind: MetricKind::Real,
        convergence: false,
        value: |m| m.damaged_area_mm2,
    },
    MetricDef {
        name: "failed_particles",
        label: "failed particles",
        kind: MetricKind::Count,
        convergence: false,
        value: |m| m.failed_particles.map(|n| n as f64),
    },
    MetricDef {
        name: "peak_water_pressure_pa",
        label: "peak water pressure [Pa]",
        kind: MetricKind::Real,
        convergence: true,
        value: |m| m.peak_water_pressure_pa,
    },
    MetricDef {
        name: "peak_rock_pressure_pa",
        label: "peak rock pressure [Pa]",
        kind: MetricKind::Real,
        convergence: true,
        value: |m| m.peak_rock_pressure_pa,
    },
    MetricDef {
        name: "peak_rock_compressive_syy_pa",
        label: "peak rock −σyy [Pa]",
        kind: MetricKind::Real,
        convergence: true,
        value: |m| m.peak_rock_compressive_syy_pa,
    },
    MetricDef {
        name: "peak_strain_rate_1_s",
        label: "peak strain rate [1/s]",
        kind: MetricKind::Real,
        convergence: true,
        value: |m| m.peak_strain_rate_1_s,
    },
    MetricDef {
        name: "boundary_damage",
        label: "damage on the floor and sides",
        kind: MetricKind::Real,
        convergence: false,
        value: |m| m.boundary_damage,
    },
];

/// The metric of a column name.
pub fn metric(name: &str) -> Option<&'static MetricDef> {
    METRICS.iter().find(|m| m.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every registered metric is a field of `Metrics` and reads that field, and the schema's
    /// `runs` table has a column of its name and type.
    #[test]
    fn the_registry_matches_the_struct_and_the_schema() {
        let m = Metrics {
            cut_depth_mm: Some(1.0),
            cut_width_mm: Some(2.0),
            damaged_area_mm2: Some(3.0),
            failed_particles: Some(4),
            peak_rock_pressure_pa: Some(5.0),
            peak_rock_compressive_syy_pa: Some(6.0),
            peak_water_pressure_pa: Some(7.0),
            peak_strain_rate_1_s: Some(8.0),
            boundary_damage: Some(0.5),
            damage_depth_mm: Some(9.0),
            ..Default::default()
        };
        let json = serde_json::to_value(&m).unwrap();
        let schema = [
            include_str!("../../migrations/0001_init.sql"),
            include_str!("../../migrations/0003_boundary_damage.sql"),
            include_str!("../../migrations/0004_damage_depth.sql"),
        ]
        .concat();
        for d in &METRICS {
            assert_eq!(
                json[d.name].as_f64(),
                (d.value)(&m),
                "{} reads its own field",
                d.name
            );
            let declares = |l: &str| {
                let l = l.trim().trim_start_matches("ALTER TABLE runs ADD COLUMN ");
                let mut w = l.split_whitespace().map(|t| t.trim_end_matches([',', ';']));
                (w.next(), w.next()) == (Some(d.name), Some(d.kind.sql_type()))
            };
            assert!(
                schema.lines().any(declares),
                "the schema declares `{} {}`",
                d.name,
                d.kind.sql_type()
            );
        }
        // Every Option metric field of the struct (not the *_time_us companions) is registered.
        for (k, v) in json.as_object().unwrap() {
            if v.is_number() && !k.ends_with("_time_us") {
                assert!(metric(k).is_some(), "{k} is not in METRICS");
            }
        }
    }
}
