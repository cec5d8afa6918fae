//! The real binary: `jetcut bench`.

mod common;

use std::process::Command;

fn jetcut() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jetcut"))
}

#[test]
fn bench_runs_the_chosen_cases_and_reports_the_fastest_run() {
    let out = jetcut()
        .args([
            "bench",
            "--cases",
            "blocks",
            "--sizes",
            "1000,2000",
            "--large-particles",
            "0",
            "--threads",
            "1,2",
            "--repeat",
            "2",
            "--format",
            "json",
        ])
        .output()
        .unwrap();
    let v = common::success_json(&out);
    assert_eq!(v["repeat"], 2);
    let cases = v["cases"].as_array().unwrap();
    // Two sizes × two thread counts, blocks only.
    assert_eq!(cases.len(), 4, "{cases:?}");
    for pair in cases.chunks(2) {
        let (one, two) = (&pair[0], &pair[1]);
        assert!(one["case"].as_str().unwrap().starts_with("granite blocks"));
        assert_eq!(one["case"], two["case"]);
        assert_eq!(
            (one["threads"].as_u64(), two["threads"].as_u64()),
            (Some(1), Some(2))
        );
        // The same work with either thread count.
        assert_eq!(one["pair_evaluations"], two["pair_evaluations"]);
        assert!(one["pair_evaluations"].as_u64().unwrap() > 0);
        assert_eq!(one["speedup"], 1.0);
        for c in pair {
            let (wall, setup) = (
                c["wall_time_s"].as_f64().unwrap(),
                c["setup_time_s"].as_f64().unwrap(),
            );
            assert!(setup >= 0.0 && setup < wall, "setup {setup} s of {wall} s");
            let rate = c["pair_evaluations_per_s"].as_f64().unwrap();
            let stepping = c["pair_evaluations"].as_f64().unwrap() / (wall - setup);
            assert!(
                (rate / stepping - 1.0).abs() < 1e-9,
                "rate over the stepping"
            );
            assert!(c["peak_rss_bytes_per_particle"].as_f64().unwrap() > 0.0);
        }
    }
}

#[test]
fn bench_refuses_zero_repeats_and_threads() {
    for (flag, value) in [("--repeat", "0"), ("--threads", "0")] {
        let out = jetcut()
            .args(["bench", "--cases", "blocks", "--sizes", "1000"])
            .args(["--large-particles", "0", flag, value])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(flag), "{flag}: {err}");
    }
}
