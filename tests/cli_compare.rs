//! End-to-end: `quadlab compare` on a tiny sweep (one-second flights).

mod common;

use common::{input_error, ok, quadlab, read, temp_dir, write_file};

const SWEEP: &str = r#"
samples = 3
seed = 2
controllers = ["pid"]
[base]
scenario = "gust"
duration = 1.0
[uncertainty]
mass = { dist = "uniform", percent = 10 }
"#;

#[test]
fn two_entrants_fly_the_same_plants_side_by_side() {
    let dir = temp_dir("compare");
    let sweep = write_file(&dir, "sweep.toml", SWEEP);
    let a = write_file(
        &dir,
        "a.toml",
        "[controller]\nkind = \"lqi\"\nmotor_time_constant = 0.03\n",
    );
    let b = write_file(
        &dir,
        "b.toml",
        "[controller]\nkind = \"lqr\"\ndesign = \"discrete\"\n",
    );
    let out = dir.join("out");
    let text = ok(&quadlab(&[
        "compare",
        "--controller",
        &format!("lqi-lag={a}"),
        "--controller",
        &format!("dlqr-file={b}"),
        "--sweep",
        &sweep,
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(
        text.contains("lqi-lag") && text.contains("dlqr-file") && text.contains("verdict"),
        "{text}"
    );
    let json: serde_json::Value =
        serde_json::from_slice(&read(out.join("comparison.json"))).unwrap();
    let groups = json["sweeps"][0]["groups"].as_array().unwrap();
    assert_eq!(groups.len(), 2);
    assert!(groups.iter().all(|g| g["flights"] == 3));
    let md = String::from_utf8(read(out.join("report.md"))).unwrap();
    assert!(md.contains("95 % interval"), "{md}");

    let e = input_error(&quadlab(&[
        "compare",
        "--controller",
        "x",
        "--controller",
        &format!("b={b}"),
        "--sweep",
        &sweep,
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(e.contains("NAME=FILE"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The spec form: single flights (a one-second paper case 1 on the real
/// vehicle) and a sweep, with the loops' margins and a verdict whose
/// figures are the flights' own.
#[test]
fn a_spec_flies_cases_and_sweeps_with_margins_and_a_verdict() {
    let dir = temp_dir("compare-spec");
    write_file(&dir, "sweep.toml", SWEEP);
    write_file(
        &dir,
        "lqi.toml",
        "[controller]\nkind = \"lqi\"\nmotor_time_constant = 0.03\n",
    );
    write_file(&dir, "pid.toml", "[controller]\nkind = \"pid\"\n");
    let spec = write_file(
        &dir,
        "compare.toml",
        r#"
sweeps = ["sweep.toml"]
[[entrants]]
name = "paper-pid"
file = "pid.toml"
[[entrants]]
name = "lqi-lag"
file = "lqi.toml"
[[cases]]
scenario = "paper-case1"
plant = "nonlinear"
dt = 0.0005
control_period = 0.002
duration = 1.0
log_every = 2
motor_time_constant = 0.03
actuator_limits = true
"#,
    );
    let out = dir.join("out");
    let text = ok(&quadlab(&[
        "compare",
        &spec,
        "--out",
        out.to_str().unwrap(),
    ]));
    assert!(text.contains("verdict: "), "{text}");
    let json: serde_json::Value =
        serde_json::from_slice(&read(out.join("comparison.json"))).unwrap();
    let case = &json["cases"][0];
    assert!(
        case["name"].as_str().unwrap().contains("motor lag 30 ms"),
        "{case}"
    );
    assert_eq!(case["groups"].as_array().unwrap().len(), 2);
    assert!(out.join("cases/1-paper-case1/flights.csv").exists());
    assert!(out.join("sweeps/sweep/summary.json").exists());
    // the lag-aware LQI's loop is stable and has margins; the paper PID's,
    // tuned without the lag, is not
    let loops = case["loops"].as_array().unwrap();
    assert!(loops[0]["spectral_radius"].as_f64().unwrap() > 1.0);
    assert!(loops[0]["margins"].is_null());
    assert!(loops[1]["spectral_radius"].as_f64().unwrap() < 1.0);
    let alpha = loops[1]["margins"]["disk_margin"].as_f64().unwrap();
    assert!(alpha > 0.0 && alpha < 2.0, "{alpha}");
    // the pooled figures in the verdict are the sweep's counts
    let sweep = &json["sweeps"][0]["groups"];
    let pooled = &json["pooled"];
    for c in 0..2 {
        assert_eq!(pooled[c]["successes"], sweep[c]["successes"]);
        let k = sweep[c]["successes"].as_u64().unwrap();
        let name = pooled[c]["controller"].as_str().unwrap();
        let verdict = json["verdict"].as_str().unwrap();
        assert!(verdict.contains(&format!("{name} {k}/3")), "{verdict}");
    }
    // the same command gives the same bytes
    let first = read(out.join("comparison.json"));
    let again = dir.join("again");
    ok(&quadlab(&[
        "compare",
        &spec,
        "--out",
        again.to_str().unwrap(),
    ]));
    assert_eq!(first, read(again.join("comparison.json")));

    // bad specs: exit 2 naming the field
    let bad = write_file(
        &dir,
        "bad.toml",
        "sweeps = []\nentrants = []\nsamples = 3\n",
    );
    let e = input_error(&quadlab(&["compare", &bad, "--out", out.to_str().unwrap()]));
    assert!(e.contains("samples"), "{e}");
    let one = write_file(
        &dir,
        "one.toml",
        "sweeps = [\"sweep.toml\"]\n[[entrants]]\nname = \"a\"\nfile = \"pid.toml\"\n",
    );
    let e = input_error(&quadlab(&["compare", &one, "--out", out.to_str().unwrap()]));
    assert!(e.contains("entrants") && e.contains("at least two"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
