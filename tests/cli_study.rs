//! The real binary: `jetcut plan`, `run` and `query` on small studies in temporary stores.

mod common;

use common::text;

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn jetcut(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jetcut"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn write(dir: &Path, name: &str, v: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, v).unwrap();
    p
}

/// A small study: 2 velocities × 2 EOS on a coarse block for 0.3 µs (≈0.1 s a job).
fn small(name: &str) -> Value {
    common::coarse_study(
        name,
        0.3,
        json!({ "velocity_m_s": [300, 885], "eos": ["linear", "tait"] }),
    )
}

fn query_json(db: &Path, extra: &[&str]) -> Vec<Value> {
    let mut args = vec!["query", "--db", db.to_str().unwrap(), "--format", "json"];
    args.extend_from_slice(extra);
    let o = jetcut(&args);
    assert!(o.status.success(), "{}", text(&o));
    serde_json::from_slice::<Value>(&o.stdout)
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn study_runs_into_the_store_then_skips_then_forces() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "small.json", &small("small").to_string());
    let db = d.path().join("store.sqlite");
    let o = jetcut(&["run", s(&f), "--db", s(&db), "--threads", "2"]);
    assert!(o.status.success(), "{}", text(&o));

    let rows = query_json(
        &db,
        &["--study", "small", "--columns", "key,label,status,velocity_m_s,eos,cut_depth_mm,peak_water_pressure_pa,particles,git_revision,host,started_at,finished_at"],
    );
    assert_eq!(rows.len(), 4, "one row per job: {rows:?}");
    for r in &rows {
        assert_eq!(r["status"], "done");
        assert!(r["peak_water_pressure_pa"].as_f64().unwrap() > 0.0, "{r}");
        assert!(r["cut_depth_mm"].is_number());
        assert!(r["particles"].as_i64().unwrap() > 100, "{r}");
        assert!(!r["host"].as_str().unwrap().is_empty());
        assert!(r["finished_at"].as_str().unwrap() >= r["started_at"].as_str().unwrap());
    }
    let mut combos: Vec<String> = rows
        .iter()
        .map(|r| format!("{}/{}", r["velocity_m_s"], r["eos"].as_str().unwrap()))
        .collect();
    combos.sort();
    assert_eq!(
        combos,
        ["300.0/linear", "300.0/tait", "885.0/linear", "885.0/tait"]
    );
    // Probe histories and history rows were stored with the results.
    let conn = rusqlite::Connection::open(&db).unwrap();
    let hist: i64 = conn
        .query_row("SELECT count(*) FROM history", [], |r| r.get(0))
        .unwrap();
    assert!(hist >= 4 * 10, "history rows: {hist}");

    let again = jetcut(&["run", s(&f), "--db", s(&db)]);
    assert!(again.status.success(), "{}", text(&again));
    let err = String::from_utf8_lossy(&again.stderr);
    assert!(err.contains("4 jobs, 0 to run, 4 skipped"), "{err}");
    let after = query_json(&db, &["--study", "small", "--columns", "key,finished_at"]);
    let before: Vec<(Value, Value)> = rows
        .iter()
        .map(|r| (r["key"].clone(), r["finished_at"].clone()))
        .collect();
    let unchanged: Vec<(Value, Value)> = after
        .iter()
        .map(|r| (r["key"].clone(), r["finished_at"].clone()))
        .collect();
    let mut b = before.clone();
    let mut u = unchanged.clone();
    b.sort_by_key(|x| x.0.to_string());
    u.sort_by_key(|x| x.0.to_string());
    assert_eq!(b, u, "a skipped job must not be touched");

    let forced = jetcut(&["run", s(&f), "--db", s(&db), "--force"]);
    assert!(forced.status.success(), "{}", text(&forced));
    let err = String::from_utf8_lossy(&forced.stderr);
    assert!(err.contains("4 done, 0 failed"), "{err}");
    assert_eq!(query_json(&db, &[]).len(), 4, "no duplicates after --force");
}

#[test]
fn job_key_ignores_axis_order_and_formatting() {
    let d = tempfile::tempdir().unwrap();
    let a = write(d.path(), "a.json", &small("a").to_string());
    // Same study: axes and keys in another order, 885 written as 885.0, other whitespace.
    let b = write(
        d.path(),
        "b.json",
        r#"{ "axes": { "eos": ["tait", "linear"], "velocity_m_s": [885.0, 3e2] },
             "description": "integration test study", "name": "b",
             "base": { "end_time_us": 0.30, "scene": { "jet_on_block": {
               "jet_length_mm": 6, "block_depth_mm": 3.0, "block_width_mm": 12,
               "water_dx_mm": 1, "rock_dx_mm": 0.5, "standoff_mm": 0.2 } } } }"#,
    );
    let keys = |f: &Path| {
        let o = jetcut(&["plan", s(f), "--format", "json"]);
        assert!(o.status.success(), "{}", text(&o));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        let mut k: Vec<String> = v
            .as_array()
            .unwrap()
            .iter()
            .map(|j| j["key"].as_str().unwrap().to_string())
            .collect();
        k.sort();
        k
    };
    let (ka, kb) = (keys(&a), keys(&b));
    assert_eq!(ka.len(), 4);
    assert_eq!(ka, kb);
    // A default written out explicitly is the same job.
    let mut e = small("e");
    e["base"]["scene"]["jet_on_block"]["wall_layers"] = json!(4);
    let e = write(d.path(), "e.json", &e.to_string());
    assert_eq!(keys(&e), ka);
    // A real change changes the key.
    let mut c = small("c");
    c["base"]["end_time_us"] = json!(0.31);
    let c = write(d.path(), "c.json", &c.to_string());
    assert!(keys(&c).iter().all(|k| !ka.contains(k)));
}

#[test]
fn a_failing_job_does_not_stop_the_others() {
    let d = tempfile::tempdir().unwrap();
    let mut st = small("with_failure");
    st["axes"] = json!({ "velocity_m_s": [300, 885] });
    // This job cannot reach the block within its allowed flight: the engine refuses it.
    st["extra_jobs"] = json!([{ "velocity_m_s": 500, "parameters": {
        "scene.jet_on_block.standoff_mm": 5, "numerics.max_flight_us": 1 } }]);
    let f = write(d.path(), "f.json", &st.to_string());
    let db = d.path().join("store.sqlite");
    let o = jetcut(&["run", s(&f), "--db", s(&db), "--threads", "1"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let rows = query_json(&db, &["--columns", "velocity_m_s,status,error"]);
    assert_eq!(rows.len(), 3);
    for r in &rows {
        if r["velocity_m_s"] == json!(500.0) {
            assert_eq!(r["status"], "failed", "{r}");
            assert!(r["error"].as_str().unwrap().contains("no contact"), "{r}");
        } else {
            assert_eq!(r["status"], "done", "{r}");
        }
    }
    // Failed jobs are not retried unless asked.
    let again = jetcut(&["run", s(&f), "--db", s(&db)]);
    assert_eq!(again.status.code(), Some(0), "{}", text(&again));
    assert!(String::from_utf8_lossy(&again.stderr).contains("failed before"));
}

#[test]
fn an_unstable_job_is_recorded_without_metrics() {
    let d = tempfile::tempdir().unwrap();
    let mut st = small("with_unstable");
    st["axes"] = json!({ "velocity_m_s": [885] });
    st["base"]["end_time_us"] = json!(1.0);
    // Far above the stable Courant number: energy grows ~90 % in 3 steps. Rigid walls: the
    // absorbing walls' dashpots would cap the step (k Δt ≤ 1) and keep it stable.
    st["extra_jobs"] = json!([{ "velocity_m_s": 885, "parameters": {
        "numerics.cfl": 3.0,
        "scene.jet_on_block.floor": "rigid",
        "scene.jet_on_block.sides": "rigid"
    } }]);
    let f = write(d.path(), "u.json", &st.to_string());
    let db = d.path().join("store.sqlite");
    let o = jetcut(&["run", s(&f), "--db", s(&db), "--threads", "1"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let rows = query_json(
        &db,
        &[
            "--columns",
            "status,error,peak_water_pressure_pa,cut_depth_mm",
        ],
    );
    assert_eq!(rows.len(), 2);
    let unstable: Vec<_> = rows.iter().filter(|r| r["status"] == "unstable").collect();
    assert_eq!(unstable.len(), 1, "{rows:?}");
    let u = unstable[0];
    assert!(
        u["error"].as_str().unwrap().contains("energy_growth"),
        "{u}"
    );
    assert!(u["peak_water_pressure_pa"].is_null(), "{u}");
    assert!(u["cut_depth_mm"].is_null(), "{u}");
    assert!(rows.iter().any(|r| r["status"] == "done"), "{rows:?}");
}

#[test]
fn stale_running_rows_are_rerun() {
    let d = tempfile::tempdir().unwrap();
    let mut st = small("stale");
    st["axes"] = json!({ "velocity_m_s": [300, 885] });
    let f = write(d.path(), "f.json", &st.to_string());
    let db = d.path().join("store.sqlite");
    assert!(jetcut(&["run", s(&f), "--db", s(&db)]).status.success());
    // As if the process running the 300 m/s job had been killed: `running`, dead pid, this host.
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .unwrap()
        .trim()
        .to_string();
    let conn = rusqlite::Connection::open(&db).unwrap();
    let n = conn
        .execute(
            "UPDATE runs SET status = 'running', pid = 4000000, host = ?1 WHERE velocity_m_s = 300",
            [&host],
        )
        .unwrap();
    assert_eq!(n, 1);
    drop(conn);
    let o = jetcut(&["run", s(&f), "--db", s(&db)]);
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1 to run (1 left `running` by a process that is gone)"),
        "{err}"
    );
    let rows = query_json(&db, &["--columns", "status"]);
    assert_eq!(rows.len(), 2);
    assert!(rows.iter().all(|r| r["status"] == "done"), "{rows:?}");
}

/// Bad study files: exit code 2, a message naming the file and the field, the store untouched.
#[test]
fn bad_study_files_are_refused_before_anything_runs() {
    let d = tempfile::tempdir().unwrap();
    let db = d.path().join("store.sqlite");
    let mut good = small("good");
    good["axes"] = json!({ "velocity_m_s": [885] });
    let g = write(d.path(), "good.json", &good.to_string());
    assert!(jetcut(&["run", s(&g), "--db", s(&db)]).status.success());
    let snapshot = || query_json(&db, &["--columns", "all"]);
    let before = snapshot();

    let with = |edit: &dyn Fn(&mut Value)| {
        let mut v = small("bad");
        edit(&mut v);
        v.to_string()
    };
    let bodies = json!({ "bodies": {
        "materials": { "water": { "preset": "water" }, "rock": { "preset": "granite" } },
        "bodies": [
            { "name": "jet", "material": "water", "spacing_mm": 0.5,
              "shape": { "rectangle": { "x_mm": [-1, 1], "y_mm": [0.5, 4] } }, "velocity_m_s": [0, -100] },
            { "name": "block", "material": "rock", "spacing_mm": 0.5,
              "shape": { "rectangle": { "x_mm": [-4, 4], "y_mm": [-3, 0] } } }
        ] } });
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "syntax error",
            "{ \"name\": \"x\",, }".into(),
            "line 1 column",
        ),
        (
            "unknown top-level field",
            with(&|v| v["nmae"] = json!("x")),
            "unknown field `nmae`",
        ),
        (
            "missing name",
            with(&|v| {
                v.as_object_mut().unwrap().remove("name");
            }),
            "missing field `name`",
        ),
        (
            "name with a slash",
            with(&|v| v["name"] = json!("a/b")),
            "field `name`",
        ),
        (
            "unknown axis",
            with(&|v| v["axes"]["speed"] = json!([1])),
            "unknown field `speed`",
        ),
        (
            "empty axis",
            with(&|v| v["axes"]["velocity_m_s"] = json!([])),
            "axes.velocity_m_s",
        ),
        (
            "negative velocity",
            with(&|v| v["axes"]["velocity_m_s"] = json!([300, -5])),
            "axes.velocity_m_s[1]",
        ),
        (
            "NaN velocity",
            with(&|v| v["axes"]["velocity_m_s"] = json!(["NaN"])),
            "axes.velocity_m_s[0]",
        ),
        (
            "zero spacing",
            with(&|v| v["axes"]["resolution"] = json!([{ "rock_dx_mm": 0, "water_dx_mm": 1 }])),
            "axes.resolution[0].rock_dx_mm",
        ),
        (
            "spacing larger than the body",
            with(&|v| v["axes"]["resolution"] = json!([{ "rock_dx_mm": 10, "water_dx_mm": 1 }])),
            "axes.resolution[0].rock_dx_mm",
        ),
        (
            "Poisson ratio 0.5",
            with(&|v| {
                v["axes"]["parameters"] =
                    json!({ "scene.jet_on_block.rock.poisson_ratio": [0.25, 0.5] })
            }),
            "axes.parameters.scene.jet_on_block.rock.poisson_ratio[1]",
        ),
        (
            "CFL above 5",
            with(&|v| v["axes"]["parameters"] = json!({ "numerics.cfl": [7.5] })),
            "axes.parameters.numerics.cfl[0]",
        ),
        (
            "CFL 0 in the base",
            with(&|v| v["base"]["numerics"] = json!({ "cfl": 0 })),
            "base.numerics.cfl",
        ),
        (
            "negative end time",
            with(&|v| v["base"]["end_time_us"] = json!(-1)),
            "base.end_time_us",
        ),
        (
            "unknown parameter path",
            with(&|v| v["axes"]["parameters"] = json!({ "numerics.cfll": [0.1] })),
            "axes.parameters.numerics.cfll",
        ),
        (
            "wrong type of parameter",
            with(&|v| v["axes"]["parameters"] = json!({ "numerics.cfl": ["fast"] })),
            "axes.parameters.numerics.cfl[0]",
        ),
        (
            "unknown EOS",
            with(&|v| v["axes"]["eos"] = json!(["linear", "ideal_gas"])),
            "axes.eos[1]",
        ),
        (
            "unknown scene field",
            with(&|v| v["base"]["scene"]["jet_on_block"]["jet_speed"] = json!(3)),
            "base.scene.jet_on_block",
        ),
        (
            "velocity axis on explicit bodies",
            with(&|v| v["base"]["scene"] = bodies.clone()),
            "axes.velocity_m_s",
        ),
        (
            "extra job with unknown field",
            with(&|v| v["extra_jobs"] = json!([{ "velocity": 3 }])),
            "extra_jobs[0]",
        ),
        (
            "job too large for this machine's memory",
            with(&|v| {
                v["axes"]["resolution"] = json!([{ "rock_dx_mm": 0.0002, "water_dx_mm": 1 }])
            }),
            "GiB available",
        ),
        (
            "parameter path inside another set path",
            with(&|v| {
                v["axes"]["parameters"] = json!({ "scene.jet_on_block.water": [{ "eos": "tait" }] })
            }),
            "overlaps",
        ),
        (
            "same field set twice",
            with(&|v| {
                v["axes"]["parameters"] = json!({ "scene.jet_on_block.jet_velocity_m_s": [100] })
            }),
            "already set by",
        ),
    ];
    assert!(cases.len() >= 15);
    for (what, body, needle) in &cases {
        let f = write(d.path(), "bad.json", body);
        for cmd in ["run", "plan"] {
            let o = if cmd == "run" {
                jetcut(&["run", s(&f), "--db", s(&db)])
            } else {
                jetcut(&["plan", s(&f)])
            };
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{what} ({cmd}): {}", text(&o));
            assert!(
                err.contains(needle),
                "{what} ({cmd}): expected `{needle}` in: {err}"
            );
            assert!(
                err.contains("bad.json"),
                "{what} ({cmd}): file not named: {err}"
            );
            assert!(!err.contains("panicked"), "{what}: {err}");
        }
    }
    assert_eq!(before, snapshot(), "the store changed");
    let studies: i64 = rusqlite::Connection::open(&db)
        .unwrap()
        .query_row("SELECT count(*) FROM studies", [], |r| r.get(0))
        .unwrap();
    assert_eq!(studies, 1, "a refused study was registered");
}

#[test]
fn query_refuses_unknown_columns_and_missing_stores() {
    let d = tempfile::tempdir().unwrap();
    let o = jetcut(&["query", "--db", s(&d.path().join("none.sqlite"))]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no store"));
    assert!(
        !d.path().join("none.sqlite").exists(),
        "query must not create a store"
    );
    let mut st = small("q");
    st["axes"] = json!({ "velocity_m_s": [885] });
    let f = write(d.path(), "q.json", &st.to_string());
    let db = d.path().join("store.sqlite");
    assert!(jetcut(&["run", s(&f), "--db", s(&db)]).status.success());
    for bad in [
        vec!["--columns", "key,bogus"],
        vec!["--filter", "velocity_m_s ~ 3"],
        vec!["--filter", "1=1; DROP TABLE runs --=3"],
        vec!["--range", "velocity_m_s=a..b"],
        vec!["--status", "finished"],
    ] {
        let mut args = vec!["query", "--db", s(&db)];
        args.extend(bad.iter().copied());
        let o = jetcut(&args);
        assert_eq!(o.status.code(), Some(2), "{bad:?}: {}", text(&o));
    }
    assert_eq!(query_json(&db, &[]).len(), 1);
    // Filters select.
    assert_eq!(query_json(&db, &["--filter", "velocity_m_s>900"]).len(), 0);
    assert_eq!(
        query_json(
            &db,
            &["--range", "velocity_m_s=800..900", "--status", "done"]
        )
        .len(),
        1
    );
    let csv = jetcut(&[
        "query",
        "--db",
        s(&db),
        "--format",
        "csv",
        "--columns",
        "velocity_m_s,eos",
    ]);
    assert_eq!(
        String::from_utf8_lossy(&csv.stdout),
        "velocity_m_s,eos\n885,linear\n"
    );
}

/// A study with a sweep, two EOS and three spacings, small enough for a test (≈1 s).
fn report_study() -> Value {
    let mut st = common::coarse_study(
        "rsmall",
        // Long enough after contact for the coarse block's depth to differ between
        // velocities (nothing at 10 and 200 m/s, then growing to 885 m/s).
        0.4,
        json!({ "velocity_m_s": [10, 200, 400, 600, 885], "eos": ["linear", "tait"] }),
    );
    st["extra_jobs"] = json!([
        { "velocity_m_s": 885, "resolution": { "rock_dx_mm": 0.35, "water_dx_mm": 0.7 } },
        { "velocity_m_s": 885, "resolution": { "rock_dx_mm": 0.25, "water_dx_mm": 0.5 } }
    ]);
    st
}

fn csv_rows(p: &Path) -> Vec<BTreeMap<String, String>> {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect()
        })
        .collect()
}

use std::collections::BTreeMap;

#[test]
fn report_is_rebuilt_from_the_store_alone() {
    let d = tempfile::tempdir().unwrap();
    let f = write(d.path(), "r.json", &report_study().to_string());
    let db = d.path().join("store.sqlite");
    let out = d.path().join("reports");
    let o = jetcut(&["run", s(&f), "--db", s(&db), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let dir = out.join("rsmall");
    for name in [
        "index.md",
        "index.html",
        "runs.csv",
        "rock_strength.csv",
        "rock_strength_rae2020.csv",
        "rock_strength_dif.png",
        "rock_strength_dif.svg",
        "sweep1.csv",
        "sweep1_fit.csv",
        "sweep1_depth_width.png",
        "sweep1_depth_width.svg",
        "convergence1.csv",
        "convergence1_values.csv",
        "eos1.csv",
        "eos1_water.png",
        "eos1_water.svg",
    ] {
        let p = dir.join(name);
        assert!(
            p.metadata().map(|m| m.len() > 100).unwrap_or(false),
            "{} missing or empty",
            p.display()
        );
    }
    // Every figure the page shows exists as PNG (a real image) and SVG.
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let pngs: Vec<&str> = html
        .split("<img src=\"")
        .skip(1)
        .map(|s| &s[..s.find('"').unwrap()])
        .collect();
    assert!(pngs.len() >= 8, "{pngs:?}");
    for png in &pngs {
        let bytes = std::fs::read(dir.join(png)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png} is not a PNG");
        assert!(dir.join(png.replace(".png", ".svg")).exists());
    }
    // The rock-strength section: the model's quasi-static DIF is 1, and it never falls.
    let curve = csv_rows(&dir.join("rock_strength.csv"));
    let dif = |k: usize, c: &str| curve[k][c].parse::<f64>().unwrap();
    assert!((dif(0, "dif_compression") - 1.0).abs() < 1e-9);
    for k in 1..curve.len() {
        assert!(dif(k, "dif_tension") >= dif(k - 1, "dif_tension") - 1e-3);
    }
    assert_eq!(csv_rows(&dir.join("rock_strength_rae2020.csv")).len(), 16);
    // Each run says which failure model and which walls its result used.
    for row in csv_rows(&dir.join("runs.csv")) {
        assert_eq!(row["failure"], "grady_kipp_collins", "{row:?}");
        assert_eq!(row["walls"], "absorbing", "{row:?}");
    }
    // The fit in the CSV equals an independent least-squares fit of the stored depths.
    let rows = query_json(
        &db,
        &[
            "--study",
            "rsmall",
            "--filter",
            "eos=linear",
            "--filter",
            "rock_dx_mm=0.5",
            "--columns",
            "velocity_m_s,cut_depth_mm",
        ],
    );
    let pts: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| {
            (
                r["velocity_m_s"].as_f64().unwrap(),
                r["cut_depth_mm"].as_f64().unwrap(),
            )
        })
        .filter(|p| p.1 > 0.0)
        .collect();
    assert!(pts.len() >= 2, "{rows:?}");
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let threshold = mx - my / slope;
    let fits = csv_rows(&dir.join("sweep1_fit.csv"));
    let fit = &fits[0];
    let got = |k: &str| fit[k].parse::<f64>().unwrap();
    assert_eq!(got("damaged_runs"), n);
    assert!(
        (got("slope_mm_per_m_s") - slope).abs() <= 1e-9 * slope.abs(),
        "{fit:?} vs {slope}"
    );
    assert!(
        (got("threshold_m_s") - threshold).abs() <= 1e-6 * threshold.abs().max(1.0),
        "{fit:?} vs {threshold}"
    );
    // The bracket: the largest stored velocity without a cut.
    let undamaged = rows
        .iter()
        .filter(|r| r["cut_depth_mm"].as_f64() == Some(0.0))
        .map(|r| r["velocity_m_s"].as_f64().unwrap())
        .fold(f64::NAN, f64::max);
    assert!(undamaged >= 10.0, "{rows:?}");
    assert_eq!(got("largest_undamaged_m_s"), undamaged);
    // Three spacings at 885 m/s.
    let conv = csv_rows(&dir.join("convergence1_values.csv"));
    assert_eq!(conv.len(), 3);

    // Twice gives the same numbers; a deleted folder is rebuilt without simulating.
    let snapshot = |dir: &Path| -> BTreeMap<String, Vec<u8>> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "csv" || x == "md"))
            .map(|p| {
                (
                    p.file_name().unwrap().to_string_lossy().to_string(),
                    std::fs::read(&p).unwrap(),
                )
            })
            .collect()
    };
    let first = snapshot(&dir);
    let runs_before = query_json(&db, &["--columns", "key,finished_at"]);
    for _ in 0..2 {
        std::fs::remove_dir_all(&dir).unwrap();
        let o = jetcut(&["report", "rsmall", "--db", s(&db), "--out", s(&out)]);
        assert!(o.status.success(), "{}", text(&o));
        assert_eq!(snapshot(&dir), first, "report changed between builds");
    }
    // By file name as well, and nothing was simulated.
    let o = jetcut(&["report", s(&f), "--db", s(&db), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    assert_eq!(
        query_json(&db, &["--columns", "key,finished_at"]),
        runs_before
    );
    // Unknown study: exit 2.
    let o = jetcut(&["report", "nope", "--db", s(&db), "--out", s(&out)]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// The Table 1 section shows, beside our window means, the paper's own kind of value: one
/// axis particle's peak pressure, which is the largest stored sample of the `water_axis` and
/// `rock_axis` probes (independently read from the store here).
#[test]
fn table1_shows_the_single_axis_particle_beside_the_window_means() {
    let d = tempfile::tempdir().unwrap();
    let st = common::coarse_study("t1", 0.34, json!({ "velocity_m_s": [885] }));
    let f = write(d.path(), "t1.json", &st.to_string());
    let db = d.path().join("store.sqlite");
    let out = d.path().join("reports");
    let o = jetcut(&["run", s(&f), "--db", s(&db), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let rows = csv_rows(&out.join("t1").join("paper_table1_1.csv"));
    let c = rusqlite::Connection::open(&db).unwrap();
    let peak = |probe: &str| -> f64 {
        c.query_row(
            "SELECT MAX(pressure_pa) FROM probe_samples WHERE probe = ?1",
            [probe],
            |r| r.get(0),
        )
        .unwrap()
    };
    for (row, probe) in [(0, "water_axis"), (1, "rock_axis")] {
        let got: f64 = rows[row]["single_axis_particle"].parse().unwrap();
        let want = peak(probe);
        assert!(
            (got - want).abs() <= 1e-9 * want.abs(),
            "{probe}: {got} vs {want}"
        );
        let window: f64 = rows[row]["ours"].parse().unwrap();
        assert!(window > 0.0 && got > 0.0, "{:?}", rows[row]);
    }
    assert_eq!(
        rows[2]["single_axis_particle"], "",
        "no single particle for the strain rate"
    );
}

/// At the paper's resolution and time the report sets our cut beside the paper's Table 5 and,
/// where the two differ by more than 30 %, says what the study shows about why: the model
/// (plane strain, failure model, walls).
#[test]
fn table5_differences_are_explained() {
    let d = tempfile::tempdir().unwrap();
    let study = json!({
        "name": "t5",
        "description": "Table 5 at the paper's resolution, three velocities",
        "base": {
            "scene": { "jet_on_block": { "standoff_mm": 0.2, "block_depth_mm": 10 } },
            "end_time_us": 4.2
        },
        "axes": { "velocity_m_s": [55, 150, 885] }
    });
    let f = write(d.path(), "t5.json", &study.to_string());
    let db = d.path().join("t5.sqlite");
    let out = d.path().join("reports");
    let o = jetcut(&["run", s(&f), "--db", s(&db), "--out", s(&out)]);
    assert!(o.status.success(), "{}", text(&o));
    let md = std::fs::read_to_string(out.join("t5/index.md")).unwrap();
    assert!(md.contains("Against the paper's Table 5"), "{md}");
    let rows = csv_rows(&out.join("t5/sweep1_paper_table5.csv"));
    let far = rows.iter().any(|r| {
        ["depth_diff_pct", "width_diff_pct"]
            .iter()
            .any(|c| r[*c].parse::<f64>().is_ok_and(|x| x.abs() > 30.0))
    });
    assert_eq!(
        far,
        md.contains("Differences above 30 %"),
        "the explanation appears exactly when a difference exceeds 30 %: {rows:?}"
    );
    if far {
        assert!(
            md.contains("plane strain") && md.contains("`grady_kipp_collins`, walls absorbing"),
            "{md}"
        );
    }
}
