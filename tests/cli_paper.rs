//! End-to-end: `quadlab paper` writes every file, the key numbers are
//! what the physics says they must be, and a second run writes the same
//! bytes.

mod common;

use common::{assert_same_folders, ok, quadlab, read, temp_dir};

#[test]
fn paper_twice_gives_identical_bytes() {
    let (a, b) = (temp_dir("paper-a"), temp_dir("paper-b"));
    ok(&quadlab(&["paper", "--out", a.to_str().unwrap()]));
    ok(&quadlab(&["paper", "--out", b.to_str().unwrap()]));
    assert_same_folders(&a, &b);
    let md = String::from_utf8(read(a.join("report.md"))).unwrap();
    assert!(!md.contains(" ns"), "no timing in the report");
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn paper_writes_everything_with_the_key_numbers() {
    let out = temp_dir("paper");
    ok(&quadlab(&["paper", "--out", out.to_str().unwrap()]));

    for case in 1..=3 {
        for plant in ["linear", "nonlinear"] {
            for ctrl in ["pid", "lqr", "lqr-injection"] {
                let p = out.join(format!("case{case}/{plant}-{ctrl}.csv"));
                let text = std::fs::read_to_string(&p).unwrap();
                assert!(text.starts_with("t [s],x [m]"), "{}", p.display());
                assert!(!text.contains("NaN"), "{}", p.display());
            }
        }
    }
    // Case 1's rotational states stay zero and case 3's translational
    // response is case 1's: both are left out, and the report says why.
    // In case 2 the nonlinear flights tumble, so each plant has its own
    // figures.
    let stems = [
        "case1-translational",
        "case1-inputs",
        "case2-translational-linear",
        "case2-translational-nonlinear",
        "case2-rotational-linear",
        "case2-rotational-nonlinear",
        "case2-inputs-linear",
        "case2-inputs-nonlinear",
        "case3-yaw",
        "case3-inputs",
    ];
    for stem in ["case1-rotational", "case3-translational"] {
        assert!(!out.join(format!("figures/{stem}.svg")).exists(), "{stem}");
    }
    for stem in stems {
        let svg = std::fs::read_to_string(out.join(format!("figures/{stem}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.contains("time [s]"), "{stem}");
        let png = std::fs::read(out.join(format!("figures/{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(!html.contains("src=\"http") && !html.contains("href=\"http"));
    assert_eq!(
        html.matches("<svg").count(),
        stems.len() + 3,
        "the flight figures and three margin figures inline"
    );
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    for stem in stems {
        assert!(md.contains(&format!("figures/{stem}.svg")), "{stem}");
    }
    assert!(md.contains("Case 1 has no rotational response figure"));
    assert!(md.contains("Case 3's translational response is the same as case 1's"));
    // Every claim of metrics.json is a row of the report's claims table
    // with the same verdict.
    let claims: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let header = md
        .lines()
        .find(|l| l.starts_with("| section | claim |"))
        .expect("the claims table");
    let verdict_column = header
        .split(" | ")
        .position(|h| h == "verdict")
        .expect("a verdict column");
    for c in claims["claims"].as_array().unwrap() {
        let label = match c["verdict"].as_str().unwrap() {
            "holds" => "holds",
            "holds_only_on_linear" => "holds only on the linear plant",
            "holds_only_on_nonlinear" => "holds only on the nonlinear plant",
            "does_not_hold" => "does not hold",
            other => panic!("unknown verdict {other}"),
        };
        let start = format!(
            "| {} | {} |",
            c["section"].as_str().unwrap(),
            c["claim"].as_str().unwrap()
        );
        let row = md
            .lines()
            .find(|l| l.starts_with(&start))
            .unwrap_or_else(|| panic!("no report row for {start}"));
        let cells: Vec<&str> = row.split(" | ").collect();
        assert_eq!(
            cells.get(verdict_column),
            Some(&&*format!("**{label}**")),
            "{row}"
        );
    }

    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let runs = m["runs"].as_array().unwrap();
    // 18 of the matrix and case 2 on the Euler-angle equations.
    assert_eq!(runs.len(), 21);
    // Margins of the three designs; the PID cascade's attitude loops are
    // its weakest (sampled at the plant input: F, τφ, τθ, τψ).
    let designs = m["margins"]["controllers"].as_array().unwrap();
    assert_eq!(designs.len(), 3);
    let pid_in = &designs[0]["loops"][0];
    assert_eq!(
        (pid_in["form"].as_str(), pid_in["at"].as_str()),
        (Some("sampled"), Some("plant_input"))
    );
    let pm = |i: usize| pid_in["channels"][i]["phase_margin_deg"].as_f64().unwrap();
    assert!(pm(1) < pm(0) && pm(1) > 0.0, "{pid_in}");
    assert!(md.contains("Robustness margins") && md.contains("figures/margins-nyquist.svg"));
    let z_final = |case: u64, plant: &str, ctrl: &str| {
        let r = runs
            .iter()
            .find(|r| r["case"] == case && r["plant"] == plant && r["controller"] == ctrl)
            .unwrap();
        let z = r["metrics"]["channels"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["name"] == "z")
            .unwrap();
        z["stepinfo_about_own_final_value"]["steady_state"]
            .as_f64()
            .unwrap()
    };
    // Paper-faithful injection: z settles at 0.45 / K(u1, z), with the K the
    // same run reports.
    let k_z = m["gains"]["computed_q_paper_a"][0][2].as_f64().unwrap();
    let expect = 0.45 / k_z;
    assert!((z_final(1, "linear", "lqr-injection") - expect).abs() < 1e-3);
    // The tracking law reaches the reference; so does the PID (integral action).
    assert!((z_final(1, "linear", "lqr") - 0.45).abs() < 1e-4);
    assert!((z_final(1, "linear", "pid") - 0.45).abs() < 1e-3);
    // Only the Euler-angle equations stop at the pitch singularity; case 2's
    // LQR reaches it there.
    let run = |case: u64, plant: &str, ctrl: &str| {
        runs.iter()
            .find(|r| r["case"] == case && r["plant"] == plant && r["controller"] == ctrl)
            .unwrap()
    };
    for r in runs {
        if r["status"]["reason"]["kind"] == "pitch_singularity" {
            assert_eq!(r["plant"], "nonlinear-euler", "{}", r["status"]);
        }
    }
    let euler_lqr = run(2, "nonlinear-euler", "lqr");
    assert_eq!(euler_lqr["status"]["reason"]["kind"], "pitch_singularity");
    assert!(
        euler_lqr["metrics"]["channels"]
            .as_array()
            .unwrap()
            .is_empty()
    );
    // The case-1 PID's first command asks more of the rotors than they give,
    // recorded without limits; the re-flight with limits is recorded too.
    let pid1 = run(1, "linear", "pid");
    let d = &pid1["metrics"]["demand"];
    assert!(d["peak_rotor_speed"].as_f64().unwrap() > d["omega_max"].as_f64().unwrap());
    assert!(d["beyond_updates"].as_u64().unwrap() > 0);
    assert_eq!(pid1["with_rotor_limits"]["status"]["status"], "completed");
    // Each flight has its twin: the chaotic case-2 nonlinear PID flight is
    // flagged, a damped LQR flight keeps the 1e-12 m offset near its size,
    // and the report says which flights are sensitive.
    let sens = |case: u64, plant: &str, ctrl: &str| {
        runs.iter()
            .find(|r| r["case"] == case && r["plant"] == plant && r["controller"] == ctrl)
            .unwrap()["sensitivity"]
            .clone()
    };
    let chaotic = sens(2, "nonlinear", "pid");
    assert_eq!(chaotic["sensitive"], true, "{chaotic}");
    assert!(chaotic["max_deviation"].as_f64().unwrap() > 1e-3);
    let damped = sens(1, "linear", "lqr");
    assert_eq!(damped["sensitive"], false, "{damped}");
    assert!(
        damped["max_deviation"].as_f64().unwrap() < 1e-10,
        "{damped}"
    );
    // Only the flights that tumble (case 2 on the nonlinear plants) are
    // sensitive.
    for r in runs
        .iter()
        .filter(|r| r["sensitivity"]["sensitive"] == true)
    {
        assert_eq!(r["case"], 2, "{}", r["sensitivity"]);
        assert!(r["plant"].as_str().unwrap().starts_with("nonlinear"));
    }
    assert!(md.contains("Sensitive here: case 2, nonlinear plant, PID"));
    // Every claim has a verdict, and the table carries the paper's K.
    assert!(m["claims"].as_array().unwrap().len() >= 15);
    let k = &m["gains"]["computed_q_paper_a"];
    assert!((k[0][2].as_f64().unwrap() - 1.71f64.sqrt()).abs() < 1e-9);
    assert!((k[3][5].as_f64().unwrap() - 100.0).abs() < 1e-9);
    let _ = std::fs::remove_dir_all(&out);
}
