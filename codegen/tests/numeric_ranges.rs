//! Numbers that break the arithmetic: out-of-range values are refused when the model is
//! loaded, an ill-conditioned inertia matrix by the numeric check, and `codegen eval`
//! never prints a non-finite value.

use fxt_codegen::{builder, derive, emit, model, numeric};
use std::path::{Path, PathBuf};
use std::process::Command;

struct Dir(PathBuf);

impl Dir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("fxt-num-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Dir(dir)
    }
    /// Writes `robot.urdf` and `robot.toml` (with `manifest` as its text); the manifest.
    fn model(&self, urdf: &str, manifest: &str) -> PathBuf {
        std::fs::write(self.0.join("robot.urdf"), urdf).unwrap();
        let m = self.0.join("robot.toml");
        std::fs::write(&m, manifest).unwrap();
        m
    }
}

impl Drop for Dir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const FIXED: &str = "urdf = \"robot.urdf\"\nbase = \"fixed\"\n";

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(path)
}

fn assert_mentions(msg: &str, needles: &[&str]) {
    for n in needles {
        assert!(msg.contains(n), "{msg:?} does not mention {n:?}");
    }
}

/// The issue's example: a centre of mass 1e200 m away.
#[test]
fn huge_centre_of_mass_is_refused_naming_file_link_and_value() {
    let text = std::fs::read_to_string(repo("tests/models/spart/kuka_iiwa.urdf")).unwrap();
    let big = text.replace("xyz=\"0.0001 0.021 0.076\"", "xyz=\"0.0001 0.021 1e200\"");
    assert_ne!(big, text);
    let d = Dir::new("big");
    let msg = model::load(d.model(&big, FIXED)).unwrap_err().to_string();
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "link \"lbr_iiwa_link_5\"",
            "<origin xyz>",
            "1e200",
        ],
    );
}

#[test]
fn every_range_is_checked() {
    let text = std::fs::read_to_string(repo("tests/models/spart/kuka_iiwa.urdf")).unwrap();
    let d = Dir::new("ranges");
    let cases = [
        // (from, to, words of the message)
        ("<mass value=\"4\"/>", "<mass value=\"1e8\"/>", "mass"),
        ("ixx=\"0.1\"", "ixx=\"1e16\"", "<inertia>"),
        (
            "<origin rpy=\"0 0 0\" xyz=\"0 0 0.1575\"/>",
            "<origin rpy=\"0 0 0\" xyz=\"0 0 2e4\"/>",
            "<origin xyz>",
        ),
        (
            "<origin rpy=\"0 0 0\" xyz=\"0 0 0.1575\"/>",
            "<origin rpy=\"5e3 0 0\" xyz=\"0 0 0.1575\"/>",
            "<origin rpy>",
        ),
    ];
    for (from, to, what) in cases {
        assert!(text.contains(from), "{from}");
        let msg = model::load(d.model(&text.replacen(from, to, 1), FIXED))
            .unwrap_err()
            .to_string();
        assert_mentions(&msg, &["robot.urdf", what, "outside", "range"]);
    }
    let msg = model::load(d.model(
        &text,
        "urdf = \"robot.urdf\"\nbase = \"fixed\"\ngravity = [0.0, 0.0, -1e300]\n",
    ))
    .unwrap_err()
    .to_string();
    assert_mentions(&msg, &["robot.toml", "gravity", "-1e300"]);
}

/// A huge axis used to overflow its norm to infinity and be taken as the zero vector
/// divided by infinity; now it is normalised.
#[test]
fn huge_axis_components_are_normalised() {
    let text = std::fs::read_to_string(repo("tests/models/spart/kuka_iiwa.urdf")).unwrap();
    let d = Dir::new("axis");
    let huge = text.replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"0 0 1e300\"/>", 1);
    let m = model::load(d.model(&huge, FIXED)).unwrap();
    let j = m.bodies[1].joint.as_ref().unwrap();
    assert_eq!(j.axis, [0.0, 0.0, 1.0]);
}

/// Two revolute joints on one axis through one point, the first moving a link with a
/// tiny (but physical) inertia: every number is in range, but `H` has condition number
/// ~10¹⁴.
const ILL_CONDITIONED: &str = r#"<?xml version="1.0"?>
<robot name="ill">
  <link name="base"/>
  <link name="a">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="1e-8"/><inertia ixx="1e-14" ixy="0" ixz="0" iyy="1e-14" iyz="0" izz="1e-14"/></inertial>
  </link>
  <link name="b">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="10"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"#;

#[test]
fn ill_conditioned_inertia_matrix_is_refused_by_the_numeric_check() {
    let d = Dir::new("ill");
    let manifest = d.model(ILL_CONDITIONED, FIXED);
    let m = model::load(&manifest).expect("every number is in range");
    let msg = builder::generate_source(&m, &emit::EmitOptions::default())
        .unwrap_err()
        .to_string();
    assert_mentions(
        &msg,
        &["robot.urdf", "joint \"j", "condition number", "q = ["],
    );
    let out = codegen(&["eval", manifest.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2), "every error exits 2");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_mentions(&err, &["robot.urdf", "condition number"]);
    // The same model with a heavier first link passes.
    let fine = ILL_CONDITIONED
        .replace("value=\"1e-8\"", "value=\"1\"")
        .replace("\"1e-14\"", "\"0.01\"");
    let m = model::load(Dir::new("fine").model(&fine, FIXED)).unwrap();
    builder::generate_source(&m, &emit::EmitOptions::default()).expect("well conditioned");
}

/// Every vendored model passes the numeric check (the check rejects no real robot).
#[test]
fn vendored_models_pass_the_numeric_check() {
    let mut manifests = vec![repo("model/paper_robot.toml")];
    for dir in ["codegen/tests/golden/models"] {
        for e in std::fs::read_dir(repo(dir)).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "toml") {
                manifests.push(p);
            }
        }
    }
    for manifest in manifests {
        let m = model::load(&manifest).unwrap();
        let d = derive::derive(&m, derive::Mode::Specialized).unwrap();
        numeric::check(&m, &d).unwrap_or_else(|e| panic!("{}: {e}", manifest.display()));
    }
}

fn codegen(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_codegen"))
        .args(args)
        .output()
        .expect("run codegen")
}

#[test]
fn eval_refuses_a_non_finite_result_with_exit_status_2() {
    let paper = repo("model/paper_robot.toml");
    let paper = paper.to_str().unwrap();
    for json in [false, true] {
        let mut args = vec![
            "eval",
            paper,
            "--q",
            "0.5,0.5,0.5",
            "--qd",
            "1e308,1e308,1e308",
        ];
        if json {
            args.push("--json");
        }
        let out = codegen(&args);
        assert_eq!(out.status.code(), Some(2), "{out:?}");
        assert!(out.stdout.is_empty(), "nothing printed on stdout");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_mentions(
            &err,
            &["paper_robot", "C[", "not finite", "q = [0.5", "1e308"],
        );
        assert!(!err.contains("panicked"), "{err}");
    }
}
