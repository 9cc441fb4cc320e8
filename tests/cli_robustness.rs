//! End-to-end: `quadlab robustness` flies the four example scenarios and
//! their sweeps and writes the report; a second run writes the same bytes.

mod common;

use common::{assert_same_folders, ok, quadlab, temp_dir};

#[test]
fn robustness_twice_gives_identical_bytes() {
    let (a, b) = (temp_dir("robustness-a"), temp_dir("robustness-b"));
    ok(&quadlab(&["robustness", "--out", a.to_str().unwrap()]));
    ok(&quadlab(&["robustness", "--out", b.to_str().unwrap()]));
    assert_same_folders(&a, &b);
    let _ = std::fs::remove_dir_all(&a);
    let _ = std::fs::remove_dir_all(&b);
}

#[test]
fn robustness_writes_the_report_and_the_sweeps() {
    let out = temp_dir("robustness");
    ok(&quadlab(&["robustness", "--out", out.to_str().unwrap()]));

    let names = ["gust", "mass-plus-30", "noisy-sensors", "saturating-step"];
    for n in names {
        for c in ["pid", "lqr", "dlqr"] {
            let csv = std::fs::read_to_string(out.join(format!("{n}/{c}.csv"))).unwrap();
            assert!(
                csv.starts_with("t [s],x [m]") && !csv.contains("NaN"),
                "{n}/{c}"
            );
        }
        assert!(out.join(format!("figures/{n}.svg")).exists());
        assert!(out.join(format!("figures/{n}.png")).exists());
        let flights = std::fs::read_to_string(out.join(format!("sweeps/{n}/flights.csv"))).unwrap();
        assert_eq!(
            flights.lines().count(),
            1 + 300,
            "{n}: 100 samples x 3 controllers"
        );
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let runs = m["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 12);
    let find = |s: &str, c: &str| {
        runs.iter()
            .find(|r| r["scenario"] == s && r["controller"] == c)
            .unwrap()
    };
    // The sampled-data check is made on the loop flown, with the 30 ms
    // motor lag: no design here expects it, and all three loops are
    // unstable — the paper's continuous LQR gains far more than the DLQR
    // designed at 2 ms, which still rides out the gusts in 15 s.
    let rho = |c: &str| {
        let check = &find("gust", c)["sampled_data"];
        assert_eq!(check["stable"], false, "{c}");
        check["spectral_radius"].as_f64().unwrap()
    };
    assert!(rho("lqr") > rho("dlqr") && rho("pid") > 1.0);
    assert_eq!(find("gust", "dlqr")["status"]["status"], "completed");
    // Every sweep flight called a success ends inside its band: z held at
    // 1 m within 0.05 m in the gust sweep.
    let gust = std::fs::read_to_string(out.join("sweeps/gust/flights.csv")).unwrap();
    let mut lines = gust.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).unwrap();
    let (success, sse) = (col("success"), col("z_steady_state_error"));
    for l in lines {
        if l.contains('"') {
            continue;
        }
        let cells: Vec<&str> = l.split(',').collect();
        if cells[success] == "1" {
            let e: f64 = cells[sse].parse().unwrap();
            assert!(e.abs() <= 0.05, "{l}");
        }
    }
    // One factor at a time: every scenario has its baseline for every
    // controller, and the report names what breaks each.
    let factors = m["factors"].as_array().unwrap();
    for n in names {
        for c in ["pid", "lqr", "dlqr"] {
            assert!(
                factors.iter().any(|f| f["scenario"] == n
                    && f["controller"] == c
                    && f["factor"] == "baseline"),
                "{n} {c}"
            );
        }
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    // The four scenario figures and every figure the sweeps drew (those
    // with data), embedded.
    let sweep_figures: usize = std::fs::read_dir(out.join("sweeps"))
        .unwrap()
        .filter_map(|e| std::fs::read_dir(e.unwrap().path().join("figures")).ok())
        .map(|d| {
            d.filter(|f| {
                f.as_ref()
                    .unwrap()
                    .path()
                    .extension()
                    .is_some_and(|x| x == "svg")
            })
            .count()
        })
        .sum();
    assert!(sweep_figures > 0);
    assert_eq!(html.matches("<svg").count(), 4 + sweep_figures);
    assert!(html.contains("Monte Carlo"));
    assert!(html.contains("Wilson") && html.contains("one factor at a time"));
    let _ = std::fs::remove_dir_all(&out);
}
