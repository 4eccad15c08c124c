//! Every preset parses strictly; a corpus of malformed presets gives located errors that name
//! the field; ranges come from the one schema table.

mod common;

use pavilion::check::check_presets;
use pavilion::scene::preset::{schema, Preset};

#[test]
fn every_shipped_preset_parses_and_its_assets_load() {
    let report = check_presets(&common::repo().join("scenes"));
    assert!(report.files >= 5, "expected the shipped presets, found {}", report.files);
    let errors: Vec<String> = report.errors.iter().map(|e| e.to_string()).collect();
    assert!(errors.is_empty(), "preset errors:\n{}", errors.join("\n"));
}

#[test]
fn lakeside_is_the_default_scene() {
    let lp = Preset::load(common::repo().join("scenes/lakeside.ron")).expect("lakeside parses");
    assert!(lp.preset.assets.iter().any(|a| a.path.ends_with("pavilion.glb")));
}

/// Each corpus file starts with `// expect: LINE:COL FIELD | MESSAGE`.
#[test]
fn malformed_presets_give_located_errors_naming_the_field() {
    let dir = common::repo().join("tests/data/presets");
    let mut files: Vec<_> = std::fs::read_dir(&dir).expect("corpus").flatten().map(|e| e.path()).collect();
    files.sort();
    assert!(files.len() >= 8);
    let mut failures = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read");
        let expect = text.lines().next().and_then(|l| l.strip_prefix("// expect: ")).expect("expect line");
        let (loc_field, message) = expect.split_once(" | ").expect("expect format");
        let (loc, field) = loc_field.split_once(' ').expect("expect format");
        let (line, col) = loc.split_once(':').expect("line:col");
        let (line, col): (usize, usize) = (line.parse().expect("line"), col.parse().expect("col"));
        let errors = match Preset::load(f) {
            Ok(_) => {
                failures.push(format!("{}: parsed, but should fail", f.display()));
                continue;
            }
            Err(e) => e,
        };
        let e = &errors[0];
        let ok = e.line == line && e.col == col && e.field.as_deref() == Some(field) && e.message.contains(message) && e.path.ends_with(f.file_name().and_then(|n| n.to_str()).unwrap_or(""));
        if !ok {
            failures.push(format!("{}: expected {line}:{col} `{field}` '{message}', got {e}", f.display()));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_documented_range_contains_its_default() {
    // The defaults themselves must validate: a preset with nothing in it is valid.
    let p = Preset::parse("()", "empty.ron").expect("an empty preset is valid");
    assert!(p.range_errors().is_empty());
    for (prefix, fields) in schema() {
        for f in fields {
            assert!(!f.doc.trim().is_empty(), "{prefix}.{} has no doc comment", f.name);
            if let Some((lo, hi)) = f.range {
                assert!(lo < hi, "{prefix}.{}: empty range", f.name);
            }
        }
    }
}

#[test]
fn presets_round_trip_through_ron() {
    let lp = Preset::load(common::repo().join("scenes/lakeside.ron")).expect("lakeside parses");
    let text = lp.preset.to_ron().expect("serialise");
    let back = Preset::parse(&text, "roundtrip.ron").expect("reparse");
    assert_eq!(back, lp.preset);
}

#[test]
fn time_of_day_parses_hh_mm() {
    use pavilion::scene::preset::parse_hhmm;
    assert_eq!(parse_hhmm("16:30"), Some(16.5));
    assert_eq!(parse_hhmm("00:00"), Some(0.0));
    assert_eq!(parse_hhmm("24:00"), Some(24.0));
    assert_eq!(parse_hhmm("24:01"), None);
    assert_eq!(parse_hhmm("7:75"), None);
    assert_eq!(parse_hhmm("noon"), None);
}

#[test]
fn saving_keeps_comments_and_layout_and_loses_nothing() {
    use pavilion::scene::preset::{save, MaterialOverride};
    let dir = tempfile::tempdir().expect("tmp");
    for name in ["lakeside.ron", "tests/pavilion_afternoon.ron", "tests/sky_only.ron"] {
        let src = common::repo().join("scenes").join(name);
        let original = std::fs::read_to_string(&src).expect("read");
        let mut p = Preset::parse(&original, name).expect("parse");
        p.time.hour = 9.25;
        p.passes.sky.enabled = false;
        p.passes.shadows.pcf_radius_texels = 2.5;
        p.materials.insert("gold".into(), MaterialOverride { roughness_factor: Some(0.1), ..Default::default() });
        let out = dir.path().join(name.replace('/', "_"));
        save(&out, &original, &p).expect("save");
        let text = std::fs::read_to_string(&out).expect("read back");
        assert_eq!(Preset::parse(&text, name).expect("reparse"), p, "{name}:\n{text}");
        let comments = |t: &str| t.lines().filter(|l| l.trim_start().starts_with("//")).map(str::to_owned).collect::<Vec<_>>();
        assert_eq!(comments(&text), comments(&original), "{name}: comments survive:\n{text}");
        assert!(!out.with_extension("ron.bak").exists(), "{name}: patched in place, no full rewrite");
    }
}

/// Every documented setting has a control the workbench can show and change: its value reads,
/// a changed value of the right kind is taken, and the preset really changes.
#[test]
fn every_setting_has_a_working_control() {
    use pavilion::settings::{ControlKind, Value};
    let mut count = 0;
    for (key, fields) in schema() {
        if key == "materials.*" {
            continue;
        }
        for f in fields {
            let mut p = Preset::default();
            // The HDRI's section is there once an HDRI is set.
            if key == pavilion::settings::preset::HDRI_KEY {
                p.passes.sky.hdri = Some(Default::default());
            }
            let before = p.clone();
            let section = p.section_mut(key).unwrap_or_else(|| panic!("no section {key}"));
            let value = section.value(f.name).unwrap_or_else(|| panic!("{key}.{} has no value", f.name));
            let changed = match (&f.kind, &value) {
                (ControlKind::Checkbox, Value::Bool(b)) => Value::Bool(!b),
                (ControlKind::Combo(variants), Value::Choice(i)) => {
                    assert!(variants.len() >= 2, "{key}.{}: {variants:?}", f.name);
                    Value::Choice((i + 1) % variants.len())
                }
                (ControlKind::Slider { components, .. }, Value::Numbers(xs)) => {
                    let (lo, hi) = f.range.unwrap_or_else(|| panic!("{key}.{}: a number without a documented range", f.name));
                    assert_eq!(xs.len(), *components, "{key}.{}", f.name);
                    Value::Numbers(xs.iter().map(|&x| if x == hi { lo } else { hi }).collect())
                }
                (ControlKind::Points, Value::Points(ps)) => Value::Points(ps.iter().map(|q| [q[0] + 1.0, q[1], q[2]]).chain([[0.0; 3]]).collect()),
                (ControlKind::Text, Value::Text(t)) => Value::Text(format!("{t}x")),
                (k, v) => panic!("{key}.{}: control {k:?} with value {v:?}", f.name),
            };
            assert!(section.set_value(f.name, &changed), "{key}.{} refused {changed:?}", f.name);
            let got = section.value(f.name);
            let same = match (&got, &changed) {
                // Numbers are stored as f32.
                (Some(Value::Numbers(a)), Value::Numbers(b)) => a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-6 * y.abs().max(1.0)),
                (g, c) => g.as_ref() == Some(c),
            };
            assert!(same, "{key}.{}: set {changed:?}, read {got:?}", f.name);
            assert!(!f.doc.trim().is_empty(), "{key}.{} has no doc for its tooltip", f.name);
            assert_ne!(p, before, "{key}.{}: the preset did not change", f.name);
            count += 1;
        }
    }
    assert!(count > 150, "only {count} settings");
}

/// The enum settings the workbench once had no control for are combos with every variant.
#[test]
fn enum_settings_are_combos_of_their_variants() {
    use pavilion::settings::ControlKind;
    let find = |key: &str, name: &str| schema().into_iter().find(|(k, _)| *k == key).and_then(|(_, f)| f.into_iter().find(|f| f.name == name)).map(|f| f.kind);
    assert_eq!(find("passes.bloom", "method"), Some(ControlKind::Combo(vec!["MipChain", "Gaussian"])));
    assert_eq!(find("passes.ocean", "spectrum"), Some(ControlKind::Combo(vec!["Phillips", "Jonswap", "Unified"])));
    assert_eq!(find("passes.fxaa", "quality"), Some(ControlKind::Combo(vec!["Low", "Medium", "High", "Reference"])));
    assert_eq!(find("passes.water", "ssr"), Some(ControlKind::Checkbox));
}

#[test]
fn a_preset_from_a_windows_editor_loads_and_saves_as_it_was() {
    let dir = tempfile::tempdir().expect("tmp");
    let path = dir.path().join("bom.ron");
    let text = std::fs::read_to_string(common::repo().join("scenes/tests/sky_only.ron")).expect("preset");
    // A byte-order mark and CRLF line ends, as Notepad writes UTF-8.
    let windows = format!("\u{feff}{}", text.replace('\n', "\r\n"));
    std::fs::write(&path, &windows).expect("write");
    let lp = pavilion::scene::Preset::load(&path).unwrap_or_else(|e| panic!("{e:?}"));
    let mut next = lp.preset.clone();
    next.time.hour = 9.5;
    pavilion::scene::preset::save(&path, &lp.source, &next).expect("save");
    let saved = std::fs::read_to_string(&path).expect("read");
    assert!(saved.starts_with('\u{feff}') && saved.contains("\r\n") && !saved.replace("\r\n", "").contains('\n'), "{saved:?}");
    assert_eq!(pavilion::scene::Preset::load(&path).expect("reload").preset, next);
}
