use super::*;

const BASE: &str = r#"
seed = 1
samples = 2
generations = 2
[[scenarios]]
scenario = "gust"
duration = 1.0
[uncertainty]
mass = { dist = "uniform", percent = 10 }
[controller]
kind = "pid"
[parameters.xy_kp]
paths = ["x.kp", "-y.kp"]
min = 0.5
max = 10.0
scale = "log"
"#;

fn parse(text: &str) -> Result<TuneSpec, String> {
    TuneSpec::from_toml(text, "spec.toml", Path::new(".")).map_err(|e| e.to_string())
}

#[test]
fn a_tied_parameter_sets_every_path() {
    let s = parse(BASE).unwrap();
    assert_eq!(s.params.len(), 1);
    let c = s.controller_at(&[1.0]).unwrap();
    let v = serde_json::to_value(&c).unwrap();
    assert!((v["x"]["kp"].as_f64().unwrap() - 10.0).abs() < 1e-12);
    assert!((v["y"]["kp"].as_f64().unwrap() + 10.0).abs() < 1e-12);
    // The start is the controller's own value, 2.92 on the log scale.
    assert!((s.params[0].value(s.start[0]) - 2.92).abs() < 1e-12);
}

#[test]
fn bad_specs_name_the_field() {
    for (edit, field) in [
        (BASE.replace("seed = 1", "seed = 1\nspeed = 3"), "speed"),
        (
            BASE.replace("max = 10.0", "max = 0.5"),
            "parameters.xy_kp.max",
        ),
        (BASE.replace("\"x.kp\"", "\"x.kq\""), "parameters.xy_kp"),
        (BASE.replace("min = 0.5", "min = 3.0"), "parameters.xy_kp"),
        (
            BASE.replace("min = 0.5", "min = -1.0"),
            "parameters.xy_kp.min",
        ),
        (BASE.replace("\"-y.kp\"", "\"y.kp\""), "parameters.xy_kp"),
        (
            BASE.replace("duration = 1.0", "duration = -1.0"),
            "scenarios[0].duration",
        ),
        (
            format!("{BASE}[constraints]\nmin_disk_margin = -0.2\n"),
            "constraints.min_disk_margin",
        ),
        (
            format!("{BASE}[constraints]\nmin_phase_margin_deg = 200.0\n"),
            "constraints.min_phase_margin_deg",
        ),
    ] {
        let e = parse(&edit).unwrap_err();
        assert!(e.contains(field), "{field}: {e}");
    }
}

#[test]
fn option_paths_parse_indices_and_negation() {
    let p = OptionPath::parse("-q_int[2]").unwrap();
    assert!(p.negate);
    assert_eq!(p.steps, vec![Step::Key("q_int".into()), Step::Index(2)]);
    assert!(OptionPath::parse("z..kp").is_none());
    assert!(OptionPath::parse("q[x]").is_none());
}
