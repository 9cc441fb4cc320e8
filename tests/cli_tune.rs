//! End-to-end: `quadlab tune` on a tiny spec (two generations of one-second
//! flights), its determinism over thread counts, resume, bad specs, and
//! the tuned `controller.toml` flown by `quadlab run` and as a sweep variant.

mod common;

use common::{assert_same_folders, input_error, ok, quadlab, read, temp_dir, write_file};

const SPEC: &str = r#"
seed = 3
samples = 2
generations = 2
population = 4

[[scenarios]]
scenario = "gust"
duration = 1.0

[uncertainty]
mass = { dist = "uniform", percent = 10 }
motor_time_constant = { dist = "uniform", percent = 30 }

[controller]
kind = "lqi"
motor_time_constant = 0.03

[parameters.q_z]
paths = ["q_diag[2]"]
min = 0.1
max = 100.0
scale = "log"

[parameters.r_torque]
paths = ["r_diag[1]", "r_diag[2]"]
min = 1e-4
max = 1e-2
scale = "log"

[constraints]
settle_band = 0.5
"#;

#[test]
fn a_tiny_tuning_runs_and_its_controller_flies() {
    let dir = temp_dir("tune");
    let spec = write_file(&dir, "spec.toml", SPEC);
    let one = dir.join("one");
    let two = dir.join("two");
    let out1 = ok(&quadlab(&[
        "tune",
        &spec,
        "--out",
        one.to_str().unwrap(),
        "--threads",
        "1",
    ]));
    assert!(out1.contains("2 generations (0 resumed)"), "{out1}");
    ok(&quadlab(&[
        "tune",
        &spec,
        "--out",
        two.to_str().unwrap(),
        "--threads",
        "2",
    ]));
    // Every file is the same bytes on one thread and on two (no wall time
    // is recorded anywhere): controller.toml, tuning.json, the checkpoint,
    // the reports and their figures.
    for f in [
        "controller.toml",
        "tuning.json",
        "checkpoint.json",
        "report.md",
        "report.html",
        "figures/convergence.svg",
    ] {
        assert!(one.join(f).exists(), "{f} missing");
    }
    assert_same_folders(&one, &two);
    let tuning = read(one.join("tuning.json"));
    let json: serde_json::Value = serde_json::from_slice(&tuning).unwrap();
    assert!(json.get("wall_time_s").is_none());
    assert_eq!(json["evaluations"], 8);
    assert_eq!(json["generations"].as_array().unwrap().len(), 2);
    assert!(json["final_parameters"]["q_z"].as_f64().is_some());

    // Re-running resumes from the checkpoint: nothing left to do, same result.
    let again = ok(&quadlab(&[
        "tune",
        &spec,
        "--out",
        one.to_str().unwrap(),
        "--threads",
        "2",
    ]));
    assert!(again.contains("2 generations (2 resumed)"), "{again}");
    // (two was never resumed: a resume that rewrote other bytes shows here)
    assert_same_folders(&one, &two);

    // controller.toml is exactly one [controller] table ...
    let table = String::from_utf8(read(one.join("controller.toml"))).unwrap();
    let tables: Vec<&str> = table.lines().filter(|l| l.starts_with('[')).collect();
    assert_eq!(tables, ["[controller]"], "{table}");
    // ... that flies unchanged in a scenario file,
    let gust = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/gust.toml"))
        .unwrap();
    let base = gust.split("[controller]").next().unwrap();
    let scenario = write_file(
        &dir,
        "tuned.toml",
        &format!(
            "{}{table}",
            base.replace("duration = 15.0", "duration = 1.0")
        ),
    );
    let run = ok(&quadlab(&[
        "run",
        &scenario,
        "--out",
        dir.join("run").to_str().unwrap(),
    ]));
    assert!(
        run.contains("controller lqi") && run.contains("completed"),
        "{run}"
    );
    // ... and, renamed, as a sweep variant.
    let sweep = write_file(
        &dir,
        "sweep.toml",
        &format!(
            "samples = 2\nseed = 5\ncontrollers = [\"tuned\"]\nkeep_trajectories = 0\n\
             [base]\nscenario = \"gust\"\nduration = 1.0\n{}",
            table.replace("[controller]", "[variants.tuned]")
        ),
    );
    ok(&quadlab(&[
        "sweep",
        &sweep,
        "--out",
        dir.join("sweep").to_str().unwrap(),
    ]));
    let csv = String::from_utf8(read(dir.join("sweep/flights.csv"))).unwrap();
    assert_eq!(
        csv.lines().filter(|l| l.contains(",tuned,")).count(),
        2,
        "{csv}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_specs_are_exit_2_naming_the_field() {
    let dir = temp_dir("tune-bad");
    for (edit, field) in [
        (SPEC.replace("seed = 3", "seed = 3\nsped = 1"), "sped"),
        (
            SPEC.replace("max = 100.0", "max = 0.1"),
            "parameters.q_z.max",
        ),
        (SPEC.replace("q_diag[2]", "q_diag[12]"), "parameters.q_z"),
        (SPEC.replace("min = 0.1", "min = 5.0"), "parameters.q_z"),
        (
            SPEC.replace(
                "kind = \"lqi\"\nmotor_time_constant = 0.03",
                "kind = \"pid\"",
            ),
            "parameters.q_z",
        ),
    ] {
        let spec = write_file(&dir, "bad.toml", &edit);
        let e = input_error(&quadlab(&[
            "tune",
            &spec,
            "--out",
            dir.join("o").to_str().unwrap(),
        ]));
        assert!(e.contains(field), "{field}: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
