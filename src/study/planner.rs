//! The planner: a study's grid expanded into jobs, each resolved, validated, keyed and costed
//! before anything runs.
//!
//! A job's identity is the SHA-256 of its canonical resolved configuration (every field with
//! its default filled in, keys sorted, floats in shortest round-trip form) prefixed by the
//! engine's physics version, so it does not depend on axis order, file name or formatting.

use super::spec::{Point, Resolution, StudySpec};
use crate::engine::estimate::{estimate, Estimate};
use crate::engine::scene::{serde_name, SceneSpec};
use crate::engine::{EngineError, Job, PHYSICS_VERSION};
use crate::input::FileError;
pub use crate::store::Columns;
use serde_json::Value;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;

/// One job of a study.
#[derive(Debug, Clone)]
pub struct PlannedJob {
    /// Hex SHA-256 of the canonical configuration.
    pub key: String,
    /// The axis values that made it, e.g. `velocity_m_s=885 eos=tait`.
    pub label: String,
    pub params: BTreeMap<String, Value>,
    pub job: Job,
    /// Canonical JSON text of the resolved job.
    pub config: String,
    pub columns: Columns,
    pub estimate: Estimate,
}

impl PlannedJob {
    /// The job as the store records it when queued.
    pub fn queued(&self) -> crate::store::QueuedJob<'_> {
        crate::store::QueuedJob {
            key: &self.key,
            label: &self.label,
            params_json: serde_json::to_string(&self.params).expect("parameters serialise"),
            config_json: &self.config,
            columns: &self.columns,
        }
    }
}

/// A planned study.
#[derive(Debug, Clone)]
pub struct Plan {
    pub file: String,
    pub study: StudySpec,
    pub jobs: Vec<PlannedJob>,
    /// Grid points that resolved to a job already in the plan.
    pub duplicates: usize,
}

/// One setting: a value at a path of the resolved job, with the study field it came from.
#[derive(Debug, Clone)]
struct Setting {
    path: String,
    value: Value,
    origin: String,
    name: String,
}

fn fail(file: &str, what: String) -> FileError {
    FileError {
        file: file.to_string(),
        what,
    }
}

/// Expand, resolve, validate and cost every job of a study. Errors name the file and the
/// study field (`axes.velocity_m_s[2]`, `base.scene.jet_on_block.rock_dx_mm`, ...).
pub fn plan(file: &str, study: &StudySpec) -> Result<Plan, FileError> {
    if let Err(e) = crate::names::check_study_name(&study.name) {
        return Err(fail(file, format!("field `name`: {e}")));
    }
    let base: Job = serde_path_to_error::deserialize(study.base.clone())
        .map_err(|e| fail(file, format!("field `base.{}`: {}", e.path(), e.inner())))?;
    base.validate()
        .map_err(|e| fail(file, format!("field `base.{}`: {}", e.field, e.message)))?;
    let resolved = serde_json::to_value(&base).expect("a job serialises");

    // Dimensions of the grid, each a list of alternative setting groups.
    let mut dims: Vec<Vec<Vec<Setting>>> = Vec::new();
    let ax = &study.axes;
    if let Some(vs) = &ax.velocity_m_s {
        let origin = "axes.velocity_m_s";
        nonempty(file, origin, vs.len())?;
        let mut d = Vec::new();
        for (k, v) in vs.iter().enumerate() {
            d.push(velocity(file, &base.scene, *v, &format!("{origin}[{k}]"))?);
        }
        dims.push(d);
    }
    if let Some(rs) = &ax.resolution {
        let origin = "axes.resolution";
        nonempty(file, origin, rs.len())?;
        let mut d = Vec::new();
        for (k, r) in rs.iter().enumerate() {
            d.push(resolution(file, &base.scene, r, &format!("{origin}[{k}]"))?);
        }
        dims.push(d);
    }
    if let Some(es) = &ax.eos {
        let origin = "axes.eos";
        nonempty(file, origin, es.len())?;
        let mut d = Vec::new();
        for (k, e) in es.iter().enumerate() {
            d.push(eos(file, &base.scene, e, &format!("{origin}[{k}]"))?);
        }
        dims.push(d);
    }
    for (path, values) in &ax.parameters {
        let origin = format!("axes.parameters.{path}");
        nonempty(file, &origin, values.len())?;
        check_path(file, &resolved, path, &origin)?;
        dims.push(
            values
                .iter()
                .enumerate()
                .map(|(k, v)| {
                    vec![Setting {
                        path: path.clone(),
                        value: v.clone(),
                        origin: format!("{origin}[{k}]"),
                        name: path.clone(),
                    }]
                })
                .collect(),
        );
    }

    // Cartesian product, then the explicit extra jobs.
    let mut points: Vec<Vec<Setting>> = vec![Vec::new()];
    for d in &dims {
        let mut next = Vec::with_capacity(points.len() * d.len());
        for p in &points {
            for alt in d {
                let mut q = p.clone();
                q.extend(alt.iter().cloned());
                next.push(q);
            }
        }
        points = next;
    }
    for (k, extra) in study.extra_jobs.iter().enumerate() {
        points.push(point(
            file,
            &base.scene,
            &resolved,
            extra,
            &format!("extra_jobs[{k}]"),
        )?);
    }

    let mut jobs: Vec<PlannedJob> = Vec::new();
    let mut duplicates = 0;
    for settings in points {
        // A path set twice, or inside another set path, would be silently overridden.
        for (a, sa) in settings.iter().enumerate() {
            for sb in &settings[..a] {
                let inside = |x: &str, y: &str| x == y || x.starts_with(&format!("{y}."));
                if inside(&sa.path, &sb.path) || inside(&sb.path, &sa.path) {
                    return Err(fail(
                        file,
                        format!(
                            "field `{}`: sets `{}`, which overlaps `{}` already set by `{}`",
                            sa.origin, sa.path, sb.path, sb.origin
                        ),
                    ));
                }
            }
        }
        let pj = resolve(file, &resolved, &settings)?;
        if jobs.iter().any(|j| j.key == pj.key) {
            duplicates += 1;
        } else {
            jobs.push(pj);
        }
    }
    Ok(Plan {
        file: file.to_string(),
        study: study.clone(),
        jobs,
        duplicates,
    })
}

fn nonempty(file: &str, origin: &str, n: usize) -> Result<(), FileError> {
    if n == 0 {
        Err(fail(
            file,
            format!("field `{origin}`: an axis needs at least one value"),
        ))
    } else {
        Ok(())
    }
}

/// The field `what` of the scene's template that an axis sets (`scene.<name>.<field>`), or a
/// clear refusal naming the axis when the template has no single such value.
fn axis_path(
    file: &str,
    scene: &SceneSpec,
    field: Option<&'static str>,
    origin: &str,
    what: &str,
) -> Result<String, FileError> {
    match field {
        Some(f) => Ok(format!("{}.{f}", scene.path())),
        None => Err(fail(
            file,
            format!(
                "field `{origin}`: the `{}` scene has no single {what}; set the body's field through `axes.parameters` (e.g. `scene.bodies.bodies.0.velocity_m_s`)",
                scene.name()
            ),
        )),
    }
}

fn velocity(
    file: &str,
    scene: &SceneSpec,
    v: f64,
    origin: &str,
) -> Result<Vec<Setting>, FileError> {
    let f = scene.template().axis_fields().velocity;
    let path = axis_path(file, scene, f, origin, "jet velocity")?;
    if !(v.is_finite() && v > 0.0) {
        return Err(fail(
            file,
            format!("field `{origin}`: must be a velocity > 0 m/s (the jet has to reach the target), got {v}"),
        ));
    }
    Ok(vec![Setting {
        path,
        value: Value::from(v),
        origin: origin.to_string(),
        name: "velocity_m_s".into(),
    }])
}

fn resolution(
    file: &str,
    scene: &SceneSpec,
    r: &Resolution,
    origin: &str,
) -> Result<Vec<Setting>, FileError> {
    let fields = scene.template().axis_fields().resolution;
    axis_path(file, scene, fields.map(|f| f[0]), origin, "resolution")?;
    let mut out = Vec::new();
    for (k, (name, v)) in [("rock_dx_mm", r.rock_dx_mm), ("water_dx_mm", r.water_dx_mm)]
        .into_iter()
        .enumerate()
    {
        if !(v.is_finite() && v > 0.0) {
            return Err(fail(
                file,
                format!("field `{origin}.{name}`: must be a spacing > 0 mm, got {v}"),
            ));
        }
        out.push(Setting {
            path: axis_path(file, scene, fields.map(|f| f[k]), origin, "resolution")?,
            value: Value::from(v),
            origin: format!("{origin}.{name}"),
            name: name.into(),
        });
    }
    Ok(out)
}

fn eos(file: &str, scene: &SceneSpec, e: &Value, origin: &str) -> Result<Vec<Setting>, FileError> {
    let f = scene.template().axis_fields().water_eos;
    Ok(vec![Setting {
        path: axis_path(file, scene, f, origin, "water EOS")?,
        value: e.clone(),
        origin: origin.to_string(),
        name: "eos".into(),
    }])
}

fn point(
    file: &str,
    scene: &SceneSpec,
    resolved: &Value,
    p: &Point,
    origin: &str,
) -> Result<Vec<Setting>, FileError> {
    let mut out = Vec::new();
    if let Some(v) = p.velocity_m_s {
        out.extend(velocity(file, scene, v, &format!("{origin}.velocity_m_s"))?);
    }
    if let Some(r) = &p.resolution {
        out.extend(resolution(file, scene, r, &format!("{origin}.resolution"))?);
    }
    if let Some(e) = &p.eos {
        out.extend(eos(file, scene, e, &format!("{origin}.eos"))?);
    }
    for (path, v) in &p.parameters {
        let o = format!("{origin}.parameters.{path}");
        check_path(file, resolved, path, &o)?;
        out.push(Setting {
            path: path.clone(),
            value: v.clone(),
            origin: o,
            name: path.clone(),
        });
    }
    Ok(out)
}

/// Walk a dotted path (`a.b.0.c`) through the resolved job.
fn walk<'a>(root: &'a Value, path: &str) -> Result<&'a Value, String> {
    let mut cur = root;
    let mut at = String::new();
    for seg in path.split('.') {
        cur = match cur {
            Value::Object(m) => m.get(seg).ok_or_else(|| {
                let known: Vec<&str> = m.keys().map(|k| k.as_str()).collect();
                format!(
                    "no field `{seg}` at `{}` (known: {})",
                    if at.is_empty() { "." } else { &at },
                    known.join(", ")
                )
            })?,
            Value::Array(a) => {
                let i: usize = seg
                    .parse()
                    .map_err(|_| format!("`{at}` is a list: `{seg}` must be an index"))?;
                a.get(i)
                    .ok_or_else(|| format!("`{at}` has {} entries, no index {i}", a.len()))?
            }
            _ => return Err(format!("`{at}` is a value, it has no field `{seg}`")),
        };
        if !at.is_empty() {
            at.push('.');
        }
        at.push_str(seg);
    }
    Ok(cur)
}

fn check_path(file: &str, resolved: &Value, path: &str, origin: &str) -> Result<(), FileError> {
    walk(resolved, path).map(|_| ()).map_err(|e| {
        fail(
            file,
            format!("field `{origin}`: not a parameter of the job: {e}"),
        )
    })
}

/// Set the value at a dotted path of the resolved job; a path that is not there (a
/// template naming an axis field its job lacks) is an error, never a panic.
fn set(root: &mut Value, path: &str, v: Value) -> Result<(), String> {
    let mut cur = root;
    for seg in path.split('.') {
        cur = match cur {
            Value::Object(m) => m.get_mut(seg),
            Value::Array(a) => seg.parse::<usize>().ok().and_then(|i| a.get_mut(i)),
            _ => None,
        }
        .ok_or_else(|| format!("the job has no field `{path}`"))?;
    }
    *cur = v;
    Ok(())
}

/// The study field an engine error on `field` comes from (list indices `a[0].b` compared as
/// the dotted `a.0.b` of parameter paths).
fn origin_of(settings: &[Setting], field: &str) -> String {
    let dotted = field.replace('[', ".").replace(']', "");
    let field = dotted.as_str();
    settings
        .iter()
        .filter(|s| {
            field == s.path
                || field.starts_with(&format!("{}.", s.path))
                || field.starts_with(&format!("{}[", s.path))
        })
        .map(|s| s.origin.clone())
        .next()
        .unwrap_or_else(|| format!("base.{field}"))
}

fn label_of(settings: &[Setting]) -> String {
    settings
        .iter()
        .map(|s| {
            let v = match &s.value {
                Value::String(t) => t.clone(),
                Value::Number(n) => match n.as_f64() {
                    Some(x) if x.fract() == 0.0 && x.abs() < 1e15 => format!("{}", x as i64),
                    _ => n.to_string(),
                },
                v => v.to_string(),
            };
            format!("{}={v}", s.name)
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// Default cap on one job's estimated cost [core-hours] (`--max-core-hours`).
pub const DEFAULT_MAX_CORE_HOURS: f64 = 24.0;

/// A number of hours as a person reads it (24, 0.5, 1e-300).
fn hours_text(x: f64) -> String {
    if x == 0.0 || (1e-3..1e6).contains(&x.abs()) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The cost cap as a user gives it: a positive number of core-hours (`inf` for none).
pub fn check_cap(max_core_hours: f64) -> Result<(), String> {
    if max_core_hours > 0.0 && !max_core_hours.is_nan() {
        Ok(())
    } else {
        Err(format!(
            "--max-core-hours: must be > 0 (or inf for no cap), got {}",
            hours_text(max_core_hours)
        ))
    }
}

/// Refuse an estimate beyond `max_core_hours` for one job, naming the estimate: a job
/// with a mistyped end time (1e30 µs) is stopped before it runs for ever.
pub fn within_cap(label: &str, est: &Estimate, max_core_hours: f64) -> Result<(), String> {
    let hours = est.seconds_one_core / 3600.0;
    if hours.is_nan() || hours > max_core_hours {
        return Err(format!(
            "job {label}: estimated {hours:.3e} core-hours ({} particles × {} steps, {:.3e} pair \
             evaluations) is over the cap of {} core-hours per job; check \
             `end_time_us` and the spacings, or raise --max-core-hours",
            est.particles,
            est.steps,
            est.pair_evaluations,
            hours_text(max_core_hours)
        ));
    }
    Ok(())
}

impl Plan {
    /// [`within_cap`] for every job: the first over the cap, as an error.
    pub fn within_cap(&self, max_core_hours: f64) -> Result<(), String> {
        check_cap(max_core_hours)?;
        for j in &self.jobs {
            let label = if j.label.is_empty() {
                "(base)"
            } else {
                &j.label
            };
            within_cap(
                &format!("{} {label}", &j.key[..12]),
                &j.estimate,
                max_core_hours,
            )
            .map_err(|e| format!("{}: {e}", self.file))?;
        }
        Ok(())
    }
}

/// Memory this machine has for a job [bytes]: `MemAvailable` of /proc/meminfo (Linux).
/// Where that cannot be read (other systems) the check is off: unbounded, with a warning on
/// stderr the first time, so nobody takes the silence for a passed check.
pub fn available_memory() -> f64 {
    let kb = std::fs::read_to_string("/proc/meminfo").ok().and_then(|t| {
        t.lines()
            .find(|l| l.starts_with("MemAvailable:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<f64>().ok())
    });
    match kb {
        Some(kb) => kb * 1024.0,
        None => {
            static WARNED: std::sync::Once = std::sync::Once::new();
            WARNED.call_once(|| {
                eprintln!(
                    "warning: available memory unknown (no MemAvailable in /proc/meminfo): \
                     jobs too large for this machine's memory are not refused before they start"
                )
            });
            f64::INFINITY
        }
    }
}

/// The job key: SHA-256 over the physics version and the canonical configuration.
pub fn job_key(canonical: &str) -> String {
    let mut h = Sha256::new();
    h.update(format!("jetcut physics {PHYSICS_VERSION}\n").as_bytes());
    h.update(canonical.as_bytes());
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

fn resolve(file: &str, resolved: &Value, settings: &[Setting]) -> Result<PlannedJob, FileError> {
    let label = label_of(settings);
    let mut v = resolved.clone();
    for s in settings {
        set(&mut v, &s.path, s.value.clone())
            .map_err(|e| fail(file, format!("field `{}`: {e}", s.origin)))?;
    }
    let job: Job = serde_path_to_error::deserialize::<_, Job>(v).map_err(|e| {
        let field = e.path().to_string();
        fail(
            file,
            format!("field `{}`: {}", origin_of(settings, &field), e.inner()),
        )
    })?;
    let job = job.canonical();
    let est = estimate(&job, available_memory()).map_err(|e| match e {
        EngineError::Input(ie) => fail(
            file,
            format!(
                "field `{}`: {} (job {})",
                origin_of(settings, &ie.field),
                ie.message,
                if label.is_empty() { "base" } else { &label }
            ),
        ),
        other => fail(
            file,
            format!(
                "job {}: {other}{}",
                if label.is_empty() { "base" } else { &label },
                {
                    let o: Vec<&str> = settings
                        .iter()
                        .map(|s| s.origin.as_str())
                        .filter(|o| o.contains("dx") || o.contains("spacing") || o.contains("_mm"))
                        .collect();
                    if o.is_empty() {
                        " (see the base scene's spacings and sizes)".to_string()
                    } else {
                        format!(" (set by {})", o.join(", "))
                    }
                }
            ),
        ),
    })?;
    // Canonical text: serde_json maps are sorted by key; floats print in shortest round-trip form.
    let canonical = serde_json::to_string(&serde_json::to_value(&job).expect("a job serialises"))
        .expect("a job serialises");
    let key = job_key(&canonical);
    let params = settings
        .iter()
        .map(|s| (s.name.clone(), s.value.clone()))
        .collect();
    let columns = columns(&job);
    Ok(PlannedJob {
        key,
        label,
        params,
        job,
        config: canonical,
        columns,
        estimate: est,
    })
}

fn columns(job: &Job) -> Columns {
    let n = &job.numerics;
    let c = job.scene.template().columns();
    Columns {
        scene: job.scene.name(),
        velocity_m_s: c.velocity_m_s,
        rock_dx_mm: c.rock_dx_mm,
        water_dx_mm: c.water_dx_mm,
        eos: c.eos,
        coupling: serde_name(&n.coupling),
        failure: c.failure,
        kernel: serde_name(&n.kernel),
        cfl: n.cfl,
        end_time_us: job.end_time_us,
    }
}
