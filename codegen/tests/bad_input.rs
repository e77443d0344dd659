//! Bad model files get an error that names the file, the element and the value — never
//! a panic. Each case writes a small manifest + URDF into a temporary folder.

use fxt_codegen::model;
use std::path::PathBuf;

struct Case {
    dir: PathBuf,
}

impl Case {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("fxt-bad-{}-{}", name, std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        Case { dir }
    }
    fn write(&self, file: &str, text: &str) -> PathBuf {
        let p = self.dir.join(file);
        std::fs::write(&p, text).unwrap();
        p
    }
    /// Manifest for a free-floating actuated model with the given URDF body.
    fn load(&self, urdf: &str) -> String {
        self.write("robot.urdf", urdf);
        let m = self.write(
            "robot.toml",
            "urdf = \"robot.urdf\"\nbase = \"free-floating\"\nattitude = \"actuated\"\n",
        );
        match model::load(&m) {
            Ok(_) => panic!("expected an error"),
            Err(e) => e.to_string(),
        }
    }
}

impl Drop for Case {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

const INERTIAL: &str = r#"<inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/></inertial>"#;

fn link(name: &str) -> String {
    format!("<link name=\"{name}\">{INERTIAL}</link>")
}

fn joint(name: &str, ty: &str, parent: &str, child: &str) -> String {
    format!(
        "<joint name=\"{name}\" type=\"{ty}\"><parent link=\"{parent}\"/><child link=\"{child}\"/><origin xyz=\"1 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>"
    )
}

fn robot(parts: &[String]) -> String {
    format!(
        "<?xml version=\"1.0\"?><robot name=\"r\">{}</robot>",
        parts.concat()
    )
}

fn assert_mentions(msg: &str, needles: &[&str]) {
    for n in needles {
        assert!(
            msg.contains(n),
            "error message {msg:?} does not mention {n:?}"
        );
    }
}

#[test]
fn good_model_loads() {
    let c = Case::new("good");
    c.write(
        "robot.urdf",
        &robot(&[
            link("base"),
            link("a"),
            joint("j1", "revolute", "base", "a"),
        ]),
    );
    let m = c.write(
        "robot.toml",
        "urdf = \"robot.urdf\"\nbase = \"free-floating\"\nattitude = \"actuated\"\n",
    );
    let m = model::load(&m).expect("valid model");
    assert_eq!(m.coordinate_names(), ["base:theta", "j1"]);
    assert_eq!(
        m.inputs.len(),
        2,
        "manifest and URDF are both inputs for rerun-if-changed"
    );
}

#[test]
fn cycle_is_rejected() {
    let c = Case::new("cycle");
    let msg = c.load(&robot(&[
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a"),
        joint("j2", "revolute", "a", "b"),
        joint("j3", "revolute", "b", "a"),
    ]));
    assert_mentions(&msg, &["robot.urdf", "joint \"j3\"", "\"a\"", "not a tree"]);
}

#[test]
fn pure_cycle_without_root_is_rejected() {
    let c = Case::new("cycle2");
    let msg = c.load(&robot(&[
        link("a"),
        link("b"),
        joint("j1", "revolute", "a", "b"),
        joint("j2", "revolute", "b", "a"),
    ]));
    assert_mentions(&msg, &["robot.urdf", "cycle"]);
}

#[test]
fn several_roots_are_rejected() {
    let c = Case::new("roots");
    let msg = c.load(&robot(&[
        link("base"),
        link("a"),
        link("stray"),
        joint("j1", "revolute", "base", "a"),
    ]));
    assert_mentions(
        &msg,
        &["robot.urdf", "2 root links", "\"base\"", "\"stray\""],
    );
}

#[test]
fn joint_to_missing_link_is_rejected() {
    let c = Case::new("missing");
    let msg = c.load(&robot(&[
        link("base"),
        joint("j1", "revolute", "base", "ghost"),
    ]));
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "joint \"j1\"",
            "child link \"ghost\" does not exist",
        ],
    );
}

#[test]
fn duplicate_names_are_rejected() {
    let c = Case::new("dup");
    let msg = c.load(&robot(&[
        link("base"),
        link("a"),
        link("a"),
        joint("j1", "revolute", "base", "a"),
    ]));
    assert_mentions(&msg, &["robot.urdf", "link \"a\"", "duplicate"]);
    let msg = c.load(&robot(&[
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a"),
        joint("j1", "revolute", "a", "b"),
    ]));
    assert_mentions(&msg, &["joint \"j1\"", "duplicate"]);
}

#[test]
fn unsupported_joint_types_are_rejected() {
    for ty in ["planar", "floating"] {
        let c = Case::new(ty);
        let msg = c.load(&robot(&[
            link("base"),
            link("a"),
            joint("j1", ty, "base", "a"),
        ]));
        assert_mentions(&msg, &["robot.urdf", "joint \"j1\"", ty, "not supported"]);
    }
}

#[test]
fn moving_link_without_inertial_is_rejected() {
    let c = Case::new("noinertial");
    let msg = c.load(&robot(&[
        link("base"),
        "<link name=\"a\"/>".into(),
        joint("j1", "revolute", "base", "a"),
    ]));
    assert_mentions(&msg, &["robot.urdf", "link \"a\"", "no <inertial>"]);
}

fn with_inertial(mass: &str, inertia: &str) -> String {
    robot(&[
        link("base"),
        format!("<link name=\"a\"><inertial><origin xyz=\"0.5 0 0\" rpy=\"0 0 0\"/><mass value=\"{mass}\"/><inertia {inertia}/></inertial></link>"),
        // A non-planar second joint makes this a spatial model, where the full tensor counts.
        link("b"),
        joint("j1", "revolute", "base", "a"),
        "<joint name=\"j2\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1 0 0\" rpy=\"0 0 0\"/><axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>".into(),
    ])
}

fn fixed_load(c: &Case, urdf: &str) -> String {
    c.write("robot.urdf", urdf);
    let m = c.write("robot.toml", "urdf = \"robot.urdf\"\nbase = \"fixed\"\n");
    model::load(&m)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_else(|| panic!("expected an error"))
}

#[test]
fn impossible_masses_and_inertias_are_rejected() {
    let c = Case::new("inertia");
    let ok = "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.2\"";
    let msg = fixed_load(&c, &with_inertial("0", ok));
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "link \"a\" <inertial>/<mass>",
            "value 0",
            "> 0",
        ],
    );
    let msg = fixed_load(&c, &with_inertial("-3", ok));
    assert_mentions(&msg, &["value -3"]);
    // not positive definite
    let msg = fixed_load(
        &c,
        &with_inertial(
            "1",
            "ixx=\"0.1\" ixy=\"0.5\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.2\"",
        ),
    );
    assert_mentions(
        &msg,
        &[
            "link \"a\" <inertial>/<inertia>",
            "ixy=0.5",
            "not positive definite",
        ],
    );
    // triangle inequality
    let msg = fixed_load(
        &c,
        &with_inertial(
            "1",
            "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.5\"",
        ),
    );
    assert_mentions(
        &msg,
        &[
            "link \"a\" <inertial>/<inertia>",
            "izz=0.5",
            "triangle inequality",
        ],
    );
}

/// Two links on parallel z axes, offsets in the x–y plane: a planar model, whose
/// dynamics see only each link's mass and `izz`.
fn planar_with_inertial(inertia: &str) -> String {
    robot(&[
        link("base"),
        format!("<link name=\"a\"><inertial><origin xyz=\"0.5 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/><inertia {inertia}/></inertial></link>"),
        link("b"),
        joint("j1", "revolute", "base", "a"),
        joint("j2", "revolute", "a", "b"),
    ])
}

#[test]
fn planar_models_validate_the_whole_inertia_tensor() {
    let c = Case::new("planar-inertia");
    // The same file with a physical tensor loads, and is planar.
    c.write(
        "robot.urdf",
        &planar_with_inertial("ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"0.2\""),
    );
    let m = c.write("robot.toml", "urdf = \"robot.urdf\"\nbase = \"fixed\"\n");
    assert!(model::load(&m).expect("valid model").planar.is_some());
    // A negative principal moment, though the moment about the plane normal is positive.
    let msg = c.load(&planar_with_inertial(
        "ixx=\"-1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.2\"",
    ));
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "link \"a\" <inertial>/<inertia>",
            "ixx=-1 ixy=0 ixz=0 iyy=0.2 iyz=0 izz=0.2",
            "not positive definite",
            "[-1.0, 0.2, 0.2]",
        ],
    );
    // Principal moments 0.1, 0.1, 5: no body has them.
    let msg = fixed_load(
        &c,
        &planar_with_inertial("ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.1\" iyz=\"0\" izz=\"5\""),
    );
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "link \"a\" <inertial>/<inertia>",
            "ixx=0.1 ixy=0 ixz=0 iyy=0.1 iyz=0 izz=5",
            "breaks the triangle inequality: principal moments 0.1 + 0.1 < 5",
        ],
    );
}

#[test]
fn inertias_that_do_not_enter_the_dynamics_are_validated_too() {
    // The base of a fixed-base model never moves, but its tensor must still be physical.
    let c = Case::new("static-inertia");
    let msg = fixed_load(
        &c,
        &robot(&[
            "<link name=\"base\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"3\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"3\"/></inertial></link>".into(),
            link("a"),
            joint("j1", "revolute", "base", "a"),
        ]),
    );
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "link \"base\" <inertial>/<inertia>",
            "izz=3",
            "principal moments 1 + 1 < 3",
        ],
    );
}

#[test]
fn spart_manisat_as_shipped_is_rejected() {
    // SPART's planar dual-arm tree gives only izz (ixx = iyy = 0). Its planar dynamics
    // would not notice, but no body has that tensor; tests/build.rs generates the
    // ManiSat test models from a copy with ixx = iyy = izz / 2 instead.
    let urdf = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/models/spart/ManiSat_2Arm_2_2.urdf")
        .canonicalize()
        .expect("the vendored SPART file");
    let c = Case::new("manisat");
    let m = c.write(
        "robot.toml",
        &format!(
            "urdf = {:?}\nbase = \"fixed\"\n",
            urdf.display().to_string()
        ),
    );
    let msg = model::load(&m).unwrap_err().to_string();
    assert_mentions(
        &msg,
        &[
            "ManiSat_2Arm_2_2.urdf",
            "link \"Base-Spacecraft\" <inertial>/<inertia>",
            "ixx=0 ixy=0 ixz=0 iyy=0 iyz=0 izz=0.285",
            "not positive definite",
        ],
    );
}

#[test]
fn zero_axis_is_rejected() {
    let c = Case::new("axis");
    let urdf = robot(&[
        link("base"),
        link("a"),
        "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/><axis xyz=\"0 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>".into(),
    ]);
    let msg = c.load(&urdf);
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "joint \"j1\"",
            "axis xyz=\"0 0 0\"",
            "zero vector",
        ],
    );
}

#[test]
fn non_finite_values_are_rejected() {
    let c = Case::new("nan");
    let urdf = robot(&[
        link("base"),
        "<link name=\"a\"><inertial><origin xyz=\"NaN 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/><inertia ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.2\"/></inertial></link>".into(),
        joint("j1", "revolute", "base", "a"),
    ]);
    let msg = c.load(&urdf);
    assert_mentions(
        &msg,
        &["robot.urdf", "link \"a\" <inertial>", "<origin xyz>", "NaN"],
    );
    let urdf = robot(&[
        link("base"),
        link("a"),
        "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/><origin xyz=\"inf 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>".into(),
    ]);
    let msg = c.load(&urdf);
    assert_mentions(&msg, &["joint \"j1\"", "<origin xyz>", "inf"]);
}

#[test]
fn manifest_errors_name_the_key() {
    let c = Case::new("manifest");
    c.write(
        "robot.urdf",
        &robot(&[
            link("base"),
            link("a"),
            joint("j1", "revolute", "base", "a"),
        ]),
    );
    let m = c.write(
        "robot.toml",
        "urdf = \"robot.urdf\"\nbase = \"fixed\"\ncolour = \"red\"\n",
    );
    let msg = model::load(&m).unwrap_err().to_string();
    assert_mentions(&msg, &["robot.toml", "colour"]);
    let m = c.write("robot.toml", "urdf = \"robot.urdf\"\nbase = \"hovering\"\n");
    let msg = model::load(&m).unwrap_err().to_string();
    assert_mentions(&msg, &["robot.toml", "hovering"]);
    let m = c.write(
        "robot.toml",
        "urdf = \"robot.urdf\"\nbase = \"free-floating\"\nattitude = \"sideways\"\n",
    );
    let msg = model::load(&m).unwrap_err().to_string();
    assert_mentions(&msg, &["robot.toml", "sideways"]);
    let m = c.write(
        "robot.toml",
        "urdf = \"robot.urdf\"\nbase = \"free-floating\"\n",
    );
    let msg = model::load(&m).unwrap_err().to_string();
    assert_mentions(&msg, &["robot.toml", "attitude"]);
    let m = c.write("robot.toml", "urdf = \"missing.urdf\"\nbase = \"fixed\"\n");
    let msg = model::load(&m).unwrap_err().to_string();
    assert_mentions(&msg, &["missing.urdf", "cannot read"]);
    let m = c.write(
        "robot.toml",
        "urdf = \"robot.urdf\"\nbase = \"fixed\"\ngravity = [0, 0, nan]\n",
    );
    let msg = model::load(&m).unwrap_err().to_string();
    assert_mentions(&msg, &["robot.toml", "gravity", "NaN"]);
    for bad in ["0.1", "-1e-6", "nan"] {
        let m = c.write(
            "robot.toml",
            &format!("urdf = \"robot.urdf\"\nbase = \"fixed\"\nangle_tolerance = {bad}\n"),
        );
        let msg = model::load(&m).unwrap_err().to_string();
        assert_mentions(&msg, &["robot.toml", "angle_tolerance", "between 0 and"]);
    }
}

#[test]
fn malformed_xml_is_rejected() {
    let c = Case::new("xml");
    let msg = c.load("<robot name=\"r\"><link name=\"base\"></robot>");
    assert_mentions(&msg, &["robot.urdf", "URDF"]);
}

#[test]
fn bad_model_fails_the_builder_like_cargo_build() {
    // fxt-generated's build.rs runs exactly this; an error exits the build script with it.
    let c = Case::new("builder");
    c.write(
        "robot.urdf",
        &robot(&[link("base"), joint("j1", "revolute", "base", "ghost")]),
    );
    c.write("robot.toml", "urdf = \"robot.urdf\"\nbase = \"fixed\"\n");
    let out = c.dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    let err = fxt_codegen::Builder::new()
        .models_in(&c.dir)
        .out_dir(&out)
        .quiet()
        .compile()
        .unwrap_err();
    assert_mentions(&err.to_string(), &["robot.urdf", "joint \"j1\"", "ghost"]);
}

fn derive_err(c: &Case, urdf: &str, manifest: &str) -> String {
    c.write("robot.urdf", urdf);
    let m = c.write("robot.toml", manifest);
    let model = model::load(&m).expect("model loads");
    match fxt_codegen::derive::derive(&model, fxt_codegen::derive::Mode::Specialized) {
        Ok(_) => panic!("expected a derivation error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn spatial_actuated_attitude_is_rejected_with_the_reason() {
    let c = Case::new("spatial-actuated");
    let urdf = with_inertial(
        "1",
        "ixx=\"0.1\" ixy=\"0\" ixz=\"0\" iyy=\"0.2\" iyz=\"0\" izz=\"0.2\"",
    );
    let msg = derive_err(
        &c,
        &urdf,
        "urdf = \"robot.urdf\"\nbase = \"free-floating\"\nattitude = \"actuated\"\n",
    );
    assert_mentions(
        &msg,
        &[
            "robot.toml",
            "attitude",
            "actuated",
            "spatial",
            "attitude = \"free\"",
        ],
    );
}

#[test]
fn singular_base_block_is_rejected() {
    // Planar, free attitude: a base with a vanishing rotational inertia (physical, but
    // 1e-15 of its mass in kg·m²) and a link of the same kind sitting on the base's centre
    // of mass: the locked inertia about the COM is numerically zero.
    let c = Case::new("singular-base");
    let tiny = "<inertia ixx=\"1e-15\" ixy=\"0\" ixz=\"0\" iyy=\"1e-15\" iyz=\"0\" izz=\"1e-15\"/>";
    let urdf = robot(&[
        format!("<link name=\"base\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/>{tiny}</inertial></link>"),
        format!("<link name=\"a\"><inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"1\"/>{tiny}</inertial></link>"),
        "<joint name=\"j1\" type=\"revolute\"><parent link=\"base\"/><child link=\"a\"/><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/></joint>".into(),
    ]);
    let msg = derive_err(
        &c,
        &urdf,
        "urdf = \"robot.urdf\"\nbase = \"free-floating\"\nattitude = \"free\"\n",
    );
    assert_mentions(
        &msg,
        &[
            "robot.urdf",
            "base link \"base\"",
            "H0 is singular",
            "rotation",
        ],
    );
}

#[test]
fn too_large_for_the_expanded_strategy_gets_a_hint() {
    let c = Case::new("too-large");
    // A free attitude divides by a configuration-dependent pivot: not a trigonometric
    // polynomial, so the expanded form cannot represent it.
    let urdf = robot(&[
        link("base"),
        link("a"),
        link("b"),
        joint("j1", "revolute", "base", "a"),
        joint("j2", "revolute", "a", "b"),
    ]);
    let msg = derive_err(
        &c,
        &urdf,
        "urdf = \"robot.urdf\"\nbase = \"free-floating\"\nattitude = \"free\"\nstrategy = \"expanded\"\n",
    );
    assert_mentions(
        &msg,
        &[
            "robot.toml",
            "strategy",
            "too large for the expanded form",
            "use strategy = \"recursive\"",
        ],
    );
}

#[test]
fn joint_limits_are_read_and_checked() {
    // Read: lower < upper gives position limits; a continuous joint has none.
    let c = Case::new("limits");
    c.write(
        "robot.urdf",
        &robot(&[
            link("base"),
            link("a"),
            link("b"),
            joint("j1", "revolute", "base", "a"),
            joint("j2", "continuous", "a", "b"),
        ]),
    );
    let m = c.write("robot.toml", "urdf = \"robot.urdf\"\nbase = \"fixed\"\n");
    let lim = model::load(&m).expect("loads").coordinate_limits();
    assert_eq!(lim[0].1.position, Some((-1.0, 1.0)));
    assert_eq!((lim[0].1.effort, lim[0].1.velocity), (Some(1.0), Some(1.0)));
    assert_eq!(lim[1].1.position, None, "continuous joints are unlimited");
    // Checked: lower above upper names the joint and both values.
    let bad = robot(&[
        link("base"),
        link("a"),
        joint("j1", "revolute", "base", "a")
            .replace("lower=\"-1\" upper=\"1\"", "lower=\"2\" upper=\"1\""),
    ]);
    let msg = c.load(&bad);
    assert_mentions(
        &msg,
        &["robot.urdf", "joint \"j1\"", "lower=\"2\"", "upper=\"1\""],
    );
}
