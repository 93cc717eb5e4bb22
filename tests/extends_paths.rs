//! `extends`: every relative path of a base description (its URDF, a
//! magic_formula tyre's `.tir`, a csv road profile) resolves against the
//! base's own folder, not the extending file's, wherever the two files lie.

mod common;
use common::*;
use std::sync::Arc;

/// The four-hub EV as a base in `<a>/models/` with its URDF in `<a>/urdf/`, its
/// `.tir` in `<a>/models/tyres/` and a csv road beside it; every path
/// relative, as shipped.
fn write_base(a: &std::path::Path) -> std::path::PathBuf {
    let models = a.join("models");
    std::fs::create_dir_all(models.join("tyres")).unwrap();
    std::fs::create_dir_all(a.join("urdf")).unwrap();
    std::fs::copy(
        repo("urdf/four_hub_ev.urdf"),
        a.join("urdf/four_hub_ev.urdf"),
    )
    .unwrap();
    std::fs::copy(
        repo("models/tyres/passenger_205_60R15.tir"),
        models.join("tyres/passenger_205_60R15.tir"),
    )
    .unwrap();
    std::fs::write(
        models.join("road.csv"),
        "distance_m,left_m,right_m\n-10.0,0.0,0.0\n0.0,0.0,0.0\n100.0,0.001,0.002\n",
    )
    .unwrap();
    let text = std::fs::read_to_string(repo("models/four_hub_ev.toml")).unwrap();
    assert!(text.contains("urdf = \"../urdf/four_hub_ev.urdf\""));
    assert!(text.contains("tir = \"tyres/passenger_205_60R15.tir\""));
    let base = models.join("base.toml");
    std::fs::write(&base, text).unwrap();
    base
}

const VARIANT: &str = r#"
[model]
name = "variant"

[drive]
type = "ideal_lag"
umf = false
ideal_lag = { tau_s = 0.001 }

[road]
profile = { type = "csv", path = "road.csv" }
"#;

#[test]
fn base_paths_resolve_in_the_bases_folder() {
    let d = tmpdir("extends_paths");
    let base = write_base(&d.join("a"));
    // The extending file lies in an unrelated folder, two levels away, and
    // names the road csv of the base through the base (below) or itself.
    let b = d.join("b").join("deep");
    std::fs::create_dir_all(&b).unwrap();
    let rel = "../../a/models/base.toml";
    assert!(b.join(rel).exists());
    // 1. Road csv given by the base: resolved in the base's folder.
    let base_text = std::fs::read_to_string(&base).unwrap().replace(
        "profile = { type = \"iso8608\", class = \"B\", seed = 7, left_right = \"independent\", fade_in_m = 3.0 }",
        "profile = { type = \"csv\", path = \"road.csv\" }",
    );
    assert!(base_text.contains("path = \"road.csv\""));
    std::fs::write(&base, base_text).unwrap();
    let top = b.join("variant.toml");
    let variant_no_road = VARIANT.split("[road]").next().unwrap();
    std::fs::write(&top, format!("extends = \"{rel}\"\n{variant_no_road}")).unwrap();
    let m = emvib::model::load(&top, &[]).unwrap_or_else(|e| panic!("{e}"));
    let files: Vec<&str> = m.provenance.files.iter().map(|(f, _)| f.as_str()).collect();
    assert!(
        files
            .iter()
            .any(|f| f.ends_with("passenger_205_60R15.tir") && f.contains("models")),
        "{files:?}"
    );
    // Building the world reads the .tir (tyre elements) and the csv road.
    let w = emvib::world::World::new(Arc::new(m)).unwrap_or_else(|e| panic!("{e}"));
    drop(w);

    // 2. A path the extending file writes itself stays relative to it: the
    // same csv name next to the variant, with a different profile, is the
    // one read (a missing file there is an error naming it).
    std::fs::write(&top, format!("extends = \"{rel}\"\n{VARIANT}")).unwrap();
    let m = emvib::model::load(&top, &[]).unwrap();
    let e = emvib::world::World::new(Arc::new(m))
        .err()
        .expect("no csv beside the variant");
    let msg = e.to_string();
    assert!(msg.contains("road.csv"), "{msg}");
    std::fs::write(
        b.join("road.csv"),
        "distance_m,left_m,right_m\n-10.0,0.0,0.0\n200.0,0.0,0.0\n",
    )
    .unwrap();
    let m = emvib::model::load(&top, &[]).unwrap();
    emvib::world::World::new(Arc::new(m)).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&d);
}
