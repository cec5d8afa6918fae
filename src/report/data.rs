//! Loading a study's runs from the store (read-only) into rows and a polars table.

use crate::engine::metric_registry::{MetricKind, METRICS};
use crate::engine::scene::{serde_name, References, SceneSpec};
use crate::store::Status;
use polars::prelude::*;
use rusqlite::Connection;
use serde_json::Value;
use std::collections::BTreeMap;

/// One run of the study as stored.
#[derive(Debug, Clone)]
pub struct Run {
    pub key: String,
    pub label: String,
    pub status: Status,
    pub params: BTreeMap<String, Value>,
    pub config: Value,
    /// The stored scene, typed (None if its JSON no longer parses as a scene of this build).
    pub scene_spec: Option<SceneSpec>,
    pub scene: String,
    pub velocity_m_s: Option<f64>,
    pub rock_dx_mm: Option<f64>,
    pub water_dx_mm: Option<f64>,
    pub eos: Option<String>,
    pub coupling: String,
    /// The target's failure model (store column `failure`).
    pub failure: Option<String>,
    /// The scene's walls: `absorbing`, `rigid`, `absorbing and rigid` or `none` (None for an
    /// unreadable scene).
    pub walls: Option<String>,
    /// The scene's geometry: `plane` or `axisymmetric` (None for an unreadable scene).
    pub geometry: Option<String>,
    pub end_time_us: f64,
    /// The stored metrics, in the order of [`METRICS`] (see [`Run::metric`]).
    pub metrics: Vec<Option<f64>>,
    pub particles: Option<i64>,
    pub steps: Option<i64>,
    pub wall_time_s: Option<f64>,
    pub energy_growth_rel: Option<f64>,
    pub error: Option<String>,
}

impl Run {
    pub fn done(&self) -> bool {
        self.status == Status::Done
    }

    /// The reference results its scene's template offers (none for an unreadable scene).
    pub fn references(&self) -> References {
        self.scene_spec
            .as_ref()
            .map_or_else(References::default, |s| s.template().references())
    }
    /// The resolved value of a study parameter (an axis name or a dotted job path), whether or
    /// not this run's own grid point set it.
    pub fn value(&self, name: &str) -> Value {
        let num = |x: Option<f64>| x.map_or(Value::Null, Value::from);
        match name {
            "velocity_m_s" => num(self.velocity_m_s),
            "rock_dx_mm" => num(self.rock_dx_mm),
            "water_dx_mm" => num(self.water_dx_mm),
            "eos" => self.eos.clone().map_or(Value::Null, Value::from),
            path => {
                let mut cur = &self.config;
                for seg in path.split('.') {
                    cur = match cur {
                        Value::Object(m) => m.get(seg).unwrap_or(&Value::Null),
                        Value::Array(a) => seg
                            .parse::<usize>()
                            .ok()
                            .and_then(|i| a.get(i))
                            .unwrap_or(&Value::Null),
                        _ => &Value::Null,
                    };
                }
                cur.clone()
            }
        }
    }

    /// Grouping key: the values of the study's parameters `names` except `without`.
    pub fn group(&self, names: &[String], without: &[&str]) -> String {
        names
            .iter()
            .filter(|k| !without.contains(&k.as_str()))
            .map(|k| format!("{k}={}", super::fmt_value(&self.value(k))))
            .collect::<Vec<_>>()
            .join(" ")
    }
    /// A metric by its column name (one of [`METRICS`]; None when not stored).
    pub fn metric(&self, name: &str) -> Option<f64> {
        let k = METRICS.iter().position(|d| d.name == name);
        debug_assert!(k.is_some(), "{name} is not a registered metric");
        k.and_then(|k| self.metrics.get(k).copied().flatten())
    }
}

/// The study row and its runs, ordered by key.
pub struct StudyData {
    pub name: String,
    pub description: String,
    pub file: String,
    pub runs: Vec<Run>,
    /// Rows the store holds but that cannot be read whole (damaged JSON columns).
    pub warnings: Vec<String>,
}

/// A number column read whatever the row holds: text where a number belongs (a damaged row)
/// is noted in `damaged` and read as missing, so one bad cell costs its run a warning, not
/// the report.
fn real(
    r: &rusqlite::Row,
    k: usize,
    name: &str,
    damaged: &mut Vec<String>,
) -> rusqlite::Result<Option<f64>> {
    use rusqlite::types::Value as Sql;
    Ok(match r.get::<_, Sql>(k)? {
        Sql::Null => None,
        Sql::Real(x) => Some(x),
        Sql::Integer(i) => Some(i as f64),
        _ => {
            damaged.push(format!("{name} is not a number"));
            None
        }
    })
}

/// A count column read as [`real`] reads numbers.
fn int(
    r: &rusqlite::Row,
    k: usize,
    name: &str,
    damaged: &mut Vec<String>,
) -> rusqlite::Result<Option<i64>> {
    use rusqlite::types::Value as Sql;
    Ok(match r.get::<_, Sql>(k)? {
        Sql::Null => None,
        Sql::Integer(i) => Some(i),
        Sql::Real(x) if x.fract() == 0.0 && x.abs() < 9e15 => Some(x as i64),
        _ => {
            damaged.push(format!("{name} is not a whole number"));
            None
        }
    })
}

pub fn load(conn: &Connection, study: &str) -> Result<Option<StudyData>, rusqlite::Error> {
    let head: Option<(String, String)> = conn
        .query_row(
            "SELECT description, file FROM studies WHERE name = ?1",
            [study],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )
        .map(Some)
        .or_else(|e| match e {
            rusqlite::Error::QueryReturnedNoRows => Ok(None),
            e => Err(e),
        })?;
    let Some((description, file)) = head else {
        return Ok(None);
    };
    // A store written by an older jetcut (opened read-only, so not migrated) may lack the
    // newer metric columns: those read as not measured.
    let columns: std::collections::HashSet<String> = conn
        .prepare("SELECT name FROM pragma_table_info('runs')")?
        .query_map([], |r| r.get::<_, String>(0))?
        .collect::<Result<_, _>>()?;
    let metrics: Vec<String> = METRICS
        .iter()
        .map(|d| {
            if columns.contains(d.name) {
                format!("r.{}", d.name)
            } else {
                "NULL".to_string()
            }
        })
        .collect();
    let mut st = conn.prepare(&format!(
        "SELECT r.key, s.label, r.status, s.params_json, r.config_json, r.scene, r.velocity_m_s,
                r.rock_dx_mm, r.water_dx_mm, r.eos, r.coupling, r.end_time_us,
                r.particles, r.steps, r.wall_time_s, r.energy_growth_rel, r.error, {},
                r.physics_version, r.failure
         FROM study_runs s JOIN runs r ON r.key = s.key WHERE s.study = ?1 ORDER BY r.key",
        metrics.join(", ")
    ))?;
    let runs = st
        .query_map([study], |r| {
            let params: String = r.get(3)?;
            let config: String = r.get(4)?;
            let key: String = r.get(0)?;
            let mut damaged = Vec::new();
            let params = serde_json::from_str(&params).unwrap_or_else(|e| {
                damaged.push(format!("params_json cannot be read ({e})"));
                BTreeMap::new()
            });
            let config = serde_json::from_str(&config).unwrap_or_else(|e| {
                damaged.push(format!("config_json cannot be read ({e})"));
                Value::Null
            });
            // A scene this build cannot read (a damaged row, or one stored by a build whose
            // scene fields differ) is named, since the paper and exact-1D comparisons then
            // leave its run out.
            let scene_spec = config.get("scene").and_then(|s| {
                serde_json::from_value(s.clone())
                    .map_err(|e| {
                        damaged.push(format!(
                            "config_json's scene cannot be read by this build ({e}; the paper \
                             and exact-1D comparisons leave the run out)"
                        ))
                    })
                    .ok()
            });
            let walls = scene_spec.as_ref().and_then(walls_of);
            let geometry = scene_spec
                .as_ref()
                .and_then(|s| s.to_bodies().ok())
                .map(|b| serde_name(&b.geometry));
            let mut run = Run {
                key,
                scene_spec,
                label: r.get(1)?,
                status: r.get(2)?,
                params,
                config,
                scene: r.get(5)?,
                velocity_m_s: real(r, 6, "velocity_m_s", &mut damaged)?,
                rock_dx_mm: real(r, 7, "rock_dx_mm", &mut damaged)?,
                water_dx_mm: real(r, 8, "water_dx_mm", &mut damaged)?,
                eos: r.get(9)?,
                coupling: r.get(10)?,
                failure: None,
                walls,
                geometry,
                end_time_us: real(r, 11, "end_time_us", &mut damaged)?.unwrap_or(f64::NAN),
                particles: int(r, 12, "particles", &mut damaged)?,
                steps: int(r, 13, "steps", &mut damaged)?,
                wall_time_s: real(r, 14, "wall_time_s", &mut damaged)?,
                energy_growth_rel: real(r, 15, "energy_growth_rel", &mut damaged)?,
                error: r.get(16)?,
                metrics: METRICS
                    .iter()
                    .enumerate()
                    .map(|(k, d)| match d.kind {
                        MetricKind::Real => real(r, 17 + k, d.name, &mut damaged),
                        MetricKind::Count => {
                            Ok(int(r, 17 + k, d.name, &mut damaged)?.map(|n| n as f64))
                        }
                    })
                    .collect::<Result<_, _>>()?,
            };
            let version: i64 = r.get(17 + METRICS.len())?;
            run.failure = r.get(18 + METRICS.len())?;
            Ok((damaged, run, version))
        })?
        .collect::<Result<Vec<_>, _>>()?;
    // Runs an older build computed (another physics version, so another key) stay linked to
    // the study in the store; the report is of this build's physics only.
    let current = i64::from(crate::engine::PHYSICS_VERSION);
    let older: BTreeMap<i64, usize> =
        runs.iter()
            .filter(|(_, _, v)| *v != current)
            .fold(BTreeMap::new(), |mut m, (_, _, v)| {
                *m.entry(*v).or_default() += 1;
                m
            });
    let runs: Vec<_> = runs
        .into_iter()
        .filter(|(_, _, v)| *v == current)
        .map(|(d, r, _)| (d, r))
        .collect();
    // A key jetcut did not write (a hand edit) names files of the report: such runs are left
    // out, with a warning.
    let is_key = crate::names::is_job_key;
    let mut warnings: Vec<String> = runs
        .iter()
        .filter(|(_, r)| !is_key(&r.key))
        .map(|(_, r)| {
            format!(
                "a run whose key \"{}\" is not a job key (64 hex digits) is left out of this report",
                r.key.escape_debug()
            )
        })
        .collect();
    for (v, n) in &older {
        warnings.push(format!(
            "{n} run{} stored for this study by another build (physics version {v}; this \
             build has {current}) {} left out: the report shows this build's physics only",
            if *n == 1 { "" } else { "s" },
            if *n == 1 { "is" } else { "are" }
        ));
    }
    let runs: Vec<_> = runs.into_iter().filter(|(_, r)| is_key(&r.key)).collect();
    warnings.extend(runs.iter().filter(|(d, _)| !d.is_empty()).map(|(d, r)| {
        format!(
            "run {} ({}): in the store, {}, so those values are missing from this report; \
                 `jetcut run --force` on its study rewrites the row",
            &r.key[..r.key.len().min(12)],
            r.label,
            d.join(" and ")
        )
    }));
    let runs = runs.into_iter().map(|(_, r)| r).collect();
    Ok(Some(StudyData {
        name: study.to_string(),
        description,
        file,
        runs,
        warnings,
    }))
}

/// The runs as a polars table (one row per run), sorted by velocity, spacing, EOS, label.
pub fn frame(runs: &[Run]) -> PolarsResult<DataFrame> {
    let s = |f: fn(&Run) -> Option<String>| runs.iter().map(f).collect::<Vec<_>>();
    let x = |f: fn(&Run) -> Option<f64>| runs.iter().map(f).collect::<Vec<_>>();
    let i = |f: fn(&Run) -> Option<i64>| runs.iter().map(f).collect::<Vec<_>>();
    let mut columns = vec![
        Column::new("key".into(), s(|r| Some(r.key.clone()))),
        Column::new("label".into(), s(|r| Some(r.label.clone()))),
        Column::new("status".into(), s(|r| Some(r.status.to_string()))),
        Column::new("scene".into(), s(|r| Some(r.scene.clone()))),
        Column::new("velocity_m_s".into(), x(|r| r.velocity_m_s)),
        Column::new("rock_dx_mm".into(), x(|r| r.rock_dx_mm)),
        Column::new("water_dx_mm".into(), x(|r| r.water_dx_mm)),
        Column::new("eos".into(), s(|r| r.eos.clone())),
        Column::new("coupling".into(), s(|r| Some(r.coupling.clone()))),
        Column::new("failure".into(), s(|r| r.failure.clone())),
        Column::new("walls".into(), s(|r| r.walls.clone())),
        Column::new("geometry".into(), s(|r| r.geometry.clone())),
        Column::new("end_time_us".into(), x(|r| Some(r.end_time_us))),
    ];
    for (k, d) in METRICS.iter().enumerate() {
        let v = runs.iter().map(|r| r.metrics.get(k).copied().flatten());
        columns.push(match d.kind {
            MetricKind::Real => Column::new(d.name.into(), v.collect::<Vec<_>>()),
            MetricKind::Count => Column::new(
                d.name.into(),
                v.map(|x| x.map(|n| n as i64)).collect::<Vec<_>>(),
            ),
        });
    }
    columns.extend([
        Column::new("particles".into(), i(|r| r.particles)),
        Column::new("steps".into(), i(|r| r.steps)),
        Column::new("wall_time_s".into(), x(|r| r.wall_time_s)),
        Column::new("energy_growth_rel".into(), x(|r| r.energy_growth_rel)),
        Column::new("error".into(), s(|r| r.error.clone())),
    ]);
    let df = DataFrame::new_infer_height(columns)?;
    df.lazy()
        .sort(
            ["velocity_m_s", "rock_dx_mm", "eos", "label"],
            SortMultipleOptions::default().with_nulls_last(true),
        )
        .collect()
}

/// Probe samples of a run: (probe, t_us, pressure, density, σyy).
pub type ProbeRows = Vec<(String, f64, Option<f64>, Option<f64>, Option<f64>)>;

pub fn probes(conn: &Connection, key: &str) -> Result<ProbeRows, rusqlite::Error> {
    let mut st = conn.prepare(
        "SELECT probe, t_us, pressure_pa, density_kg_m3, syy_pa FROM probe_samples
         WHERE key = ?1 ORDER BY probe, t_us",
    )?;
    let rows = st
        .query_map([key], |r| {
            Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?, r.get(4)?))
        })?
        .collect();
    rows
}

/// The stored final particle state of a run, if any.
pub fn final_state(
    conn: &Connection,
    key: &str,
) -> Result<Option<crate::engine::job::FinalState>, rusqlite::Error> {
    let json: Option<String> = conn
        .query_row("SELECT json FROM final_states WHERE key = ?1", [key], |r| {
            r.get(0)
        })
        .map(Some)
        .or_else(|e| match e {
            rusqlite::Error::QueryReturnedNoRows => Ok(None),
            e => Err(e),
        })?;
    Ok(json.and_then(|j| serde_json::from_str(&j).ok()))
}

/// What the scene's walls do to waves: `absorbing`, `rigid`, `absorbing and rigid` or `none`.
fn walls_of(scene: &SceneSpec) -> Option<String> {
    let b = scene.to_bodies().ok()?;
    let absorbing = b.walls.iter().any(|w| !w.kind.is_rigid());
    let rigid = b.walls.iter().any(|w| w.kind.is_rigid());
    Some(
        match (absorbing, rigid) {
            (true, true) => "absorbing and rigid",
            (true, false) => "absorbing",
            (false, true) => "rigid",
            (false, false) => "none",
        }
        .to_string(),
    )
}
