//! Manifest key `angle_tolerance`: rpy angles within it of a multiple of π/2 are taken as
//! exactly that multiple. A model written with `1.5708`/`3.1416` and a tolerance of 1e-5
//! must give the same H and C (evaluated from the symbolic form) as the same model
//! written with exact multiples of π/2, with fewer operations; without the key the angles
//! are kept as written (and H differs at the 1e-6 level).

use fxt_codegen::derive::{derive, Mode};
use fxt_codegen::expr::Env;
use fxt_codegen::model;

/// A spatial 3-link arm on a free-floating base, with quarter-turn joint origins written
/// as `quarter` and half turns as `half`.
fn arm(quarter: &str, half: &str) -> String {
    let link = |name: &str, m: f64, c: &str| {
        format!(
            "<link name=\"{name}\"><inertial><origin xyz=\"{c}\" rpy=\"0 {quarter} 0\"/><mass value=\"{m}\"/><inertia ixx=\"0.3\" ixy=\"0.01\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.25\"/></inertial></link>"
        )
    };
    let joint = |name: &str, p: &str, ch: &str, xyz: &str, rpy: &str| {
        format!(
            "<joint name=\"{name}\" type=\"revolute\"><parent link=\"{p}\"/><child link=\"{ch}\"/><origin xyz=\"{xyz}\" rpy=\"{rpy}\"/><axis xyz=\"0 0 1\"/><limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint>"
        )
    };
    format!(
        "<?xml version=\"1.0\"?><robot name=\"arm\">{}{}{}{}{}{}{}</robot>",
        "<link name=\"base\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"100\"/><inertia ixx=\"20\" ixy=\"0\" ixz=\"0\" iyy=\"25\" iyz=\"0\" izz=\"30\"/></inertial></link>",
        link("l1", 5.0, "0 0.05 0.2"),
        link("l2", 4.0, "0.3 0 0.02"),
        link("l3", 3.0, "0.1 0.02 0.2"),
        joint("j1", "base", "l1", "0.5 0 0.3", &format!("{half} -{quarter} 0")),
        joint("j2", "l1", "l2", "0 0.1 0.4", &format!("-{quarter} 0 0")),
        joint("j3", "l2", "l3", "0.6 0 0", &format!("{quarter} {half} 0")),
    )
}

fn write(dir: &std::path::Path, name: &str, urdf: &str, extra: &str) -> std::path::PathBuf {
    std::fs::write(dir.join(format!("{name}.urdf")), urdf).unwrap();
    let m = dir.join(format!("{name}.toml"));
    std::fs::write(
        &m,
        format!("urdf = \"{name}.urdf\"\nbase = \"free-floating\"\nattitude = \"free\"\n{extra}"),
    )
    .unwrap();
    m
}

/// H and C (row-major, concatenated) at one state, from the symbolic form.
fn h_and_c(m: &model::Robot, q: &[f64], qd: &[f64]) -> (Vec<f64>, usize) {
    let d = derive(m, Mode::Specialized).unwrap();
    let mut roots: Vec<_> = d.mass.iter().flatten().copied().collect();
    roots.extend(d.coriolis.iter().flatten().copied());
    let free = |id| !d.graph.is_stateful(id);
    let ops = d.graph.op_count(&roots, free).total();
    let env = Env {
        params: &[],
        q,
        qd,
        qdd: &[],
        tau: &[],
    };
    (d.graph.evaluate(&roots, &env), ops)
}

#[test]
fn tolerance_takes_rounded_quarter_turns_as_exact() {
    let dir = std::env::temp_dir().join(format!("fxt-angle-tol-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let exact = model::load(write(
        &dir,
        "exact",
        &arm(
            &std::f64::consts::FRAC_PI_2.to_string(),
            &std::f64::consts::PI.to_string(),
        ),
        "",
    ))
    .unwrap();
    let rounded_text = arm("1.5708", "3.1416");
    let snapped = model::load(write(
        &dir,
        "snapped",
        &rounded_text,
        "angle_tolerance = 1e-5\n",
    ))
    .unwrap();
    let literal = model::load(write(&dir, "literal", &rounded_text, "")).unwrap();
    assert!(exact.snapped_angles.is_empty() && literal.snapped_angles.is_empty());
    // Joint origins: j1 roll + pitch, j2 roll, j3 roll + pitch; inertial pitch of 3 links.
    assert_eq!(
        snapped.snapped_angles.len(),
        8,
        "{:?}",
        snapped.snapped_angles
    );

    let mut worst_literal: f64 = 0.0;
    for (q, qd) in [
        ([0.3, -0.7, 1.1], [0.2, -0.4, 0.9]),
        ([-1.2, 0.4, 2.5], [-0.3, 0.8, 0.1]),
    ] {
        let (a, ops_exact) = h_and_c(&exact, &q, &qd);
        let (b, ops_snapped) = h_and_c(&snapped, &q, &qd);
        let (c, ops_literal) = h_and_c(&literal, &q, &qd);
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-12 * scale, "snapped {y} vs exact {x}");
        }
        for (x, y) in a.iter().zip(&c) {
            worst_literal = worst_literal.max((x - y).abs() / scale);
        }
        assert_eq!(ops_snapped, ops_exact);
        assert!(ops_snapped < ops_literal, "{ops_snapped} vs {ops_literal}");
    }
    // Without the key, 1.5708 is data: the model differs from the exact one.
    assert!(worst_literal > 1e-7, "{worst_literal}");
    std::fs::remove_dir_all(&dir).ok();
}
