//! Generates the SPART test models with `fxt_codegen::Builder`, exactly as a user crate
//! would from its own build.rs.
//!
//! The URDFs are SPART's, kept unmodified in `models/spart/` (LGPL-3.0 data files; see
//! `models/spart/README.md`). The manifests are written into `OUT_DIR`, pointing at them;
//! for `ManiSat_2Arm_2_2.urdf`, whose tensors no body can have, at a completed copy (see
//! [`flat_bodies`]).
use std::path::PathBuf;

/// (model name, URDF file, manifest body after the `urdf` key)
const MODELS: &[(&str, &str, &str)] = &[
    ("iiwa", "kuka_iiwa.urdf", "base = \"fixed\"\n"),
    (
        "iiwa_gravity",
        "kuka_iiwa.urdf",
        "base = \"fixed\"\ngravity = [0.0, 0.0, -9.81]\n",
    ),
    (
        "fixed_planar_4dof",
        "fixed_planar_4dof_manipulator.urdf",
        "base = \"fixed\"\ngravity = [0.0, -9.81, 0.0]\n",
    ),
    (
        "floating_planar_4dof",
        "floating_planar_4dof_manipulator.urdf",
        "base = \"free-floating\"\nattitude = \"actuated\"\n",
    ),
    (
        "floating_planar_4dof_free",
        "floating_planar_4dof_manipulator.urdf",
        "base = \"free-floating\"\nattitude = \"free\"\n",
    ),
    (
        "manisat_fixed",
        "ManiSat_2Arm_2_2.urdf",
        "base = \"fixed\"\ngravity = [0.0, -9.81, 0.0]\n",
    ),
    (
        "manisat",
        "ManiSat_2Arm_2_2.urdf",
        "base = \"free-floating\"\nattitude = \"actuated\"\n",
    ),
    (
        "manisat_free",
        "ManiSat_2Arm_2_2.urdf",
        "base = \"free-floating\"\nattitude = \"free\"\n",
    ),
    (
        "floating_7dof",
        "floating_7dof_manipulator.urdf",
        "base = \"free-floating\"\nattitude = \"free\"\n",
    ),
    (
        "floating_7dof_snapped",
        "floating_7dof_manipulator.urdf",
        "base = \"free-floating\"\nattitude = \"free\"\nangle_tolerance = 1e-5\n",
    ),
    (
        "sc_3dof",
        "SC_3DoF.urdf",
        "base = \"free-floating\"\nattitude = \"free\"\n",
    ),
    (
        "dual_iiwa",
        "2_iiwa_base.urdf",
        "base = \"free-floating\"\nattitude = \"free\"\n",
    ),
];

fn main() {
    let spart = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/spart");
    println!(
        "cargo:rustc-env=OUT_DIR_FOR_TESTS={}",
        std::env::var("OUT_DIR").expect("OUT_DIR")
    );
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("OUT_DIR"));
    let manifests = out.join("manifests");
    std::fs::create_dir_all(&manifests).expect("create manifests dir");
    let mut builder = fxt_codegen::Builder::new().aggregate("models.rs");
    let manisat = manifests.join(MANISAT_FLAT);
    let text = std::fs::read_to_string(spart.join(MANISAT)).expect("read ManiSat");
    match flat_bodies(&text) {
        Ok(flat) => std::fs::write(&manisat, flat).expect("write ManiSat variant"),
        Err(e) => {
            eprintln!("error: {MANISAT}: {e}");
            std::process::exit(1);
        }
    }
    for (name, urdf, rest) in MODELS {
        let path = manifests.join(format!("{name}.toml"));
        let urdf_path = if *urdf == MANISAT {
            manisat.clone()
        } else {
            spart.join(urdf)
        };
        let text = format!("urdf = {:?}\n{rest}", urdf_path.display().to_string());
        std::fs::write(&path, text).expect("write manifest");
        builder = builder.model(&path);
    }
    // A model whose names try to inject code: it must generate, compile and keep its
    // names as data (see tests/tests/hostile_names.rs).
    let hostile = manifests.join("hostile.toml");
    std::fs::write(&hostile, "urdf = \"hostile.urdf\"\nbase = \"fixed\"\n").expect("write");
    std::fs::write(manifests.join("hostile.urdf"), HOSTILE_URDF).expect("write");
    builder = builder.model(&hostile);
    // Models nobody tuned for: random serial arms from a fixed seed (see random_arm).
    for (name, seed, joints, manifest) in RANDOM_ARMS {
        let urdf = manifests.join(format!("{name}.urdf"));
        std::fs::write(&urdf, random_arm(*seed, *joints)).expect("write random arm");
        let path = manifests.join(format!("{name}.toml"));
        std::fs::write(&path, format!("urdf = \"{name}.urdf\"\n{manifest}"))
            .expect("write manifest");
        builder = builder.model(&path);
    }
    if let Err(e) = builder.compile() {
        eprintln!("error: {e}");
        std::process::exit(1);
    }
}

/// SPART's planar dual-arm tree. It gives every link only `izz` (`ixx = iyy = 0`): all its
/// planar dynamics need, but no body has that tensor (0 + 0 < izz breaks the triangle
/// inequality), so fxt-codegen rejects the file as shipped (`codegen/tests/bad_input.rs`).
const MANISAT: &str = "ManiSat_2Arm_2_2.urdf";
/// The variant the tests use, written into `OUT_DIR/manifests/` (see [`flat_bodies`]).
const MANISAT_FLAT: &str = "ManiSat_2Arm_2_2.flat.urdf";

/// Every `<inertia>` with `ixx = iyy = 0` made that of a flat body in the x–y plane,
/// `ixx = iyy = izz / 2` (perpendicular-axis theorem). The planar dynamics see only the
/// mass and `izz`, so they are unchanged. Fails if the file holds no such element.
fn flat_bodies(text: &str) -> Result<String, String> {
    let mut changed = 0;
    let mut out = String::with_capacity(text.len());
    for line in text.split_inclusive('\n') {
        let flat =
            line.contains("<inertia ") && line.contains("ixx=\"0\"") && line.contains("iyy=\"0\"");
        if !flat {
            out.push_str(line);
            continue;
        }
        let izz = line
            .split("izz=\"")
            .nth(1)
            .and_then(|rest| rest.split('"').next())
            .and_then(|v| v.parse::<f64>().ok())
            .ok_or_else(|| format!("no readable izz in {:?}", line.trim()))?;
        let half = format!("{}", izz / 2.0);
        out.push_str(
            &line
                .replace("ixx=\"0\"", &format!("ixx=\"{half}\""))
                .replace("iyy=\"0\"", &format!("iyy=\"{half}\"")),
        );
        changed += 1;
    }
    if changed == 0 {
        return Err("no <inertia> with ixx = iyy = 0 to complete".into());
    }
    Ok(out)
}

/// Link and joint names that would break out of a string or identifier if pasted.
const HOSTILE_URDF: &str = r#"<?xml version="1.0"?>
<robot name="evil&quot;); } pub fn pwned() { panic!(&quot;">
  <link name="base"/>
  <joint name="j&quot;]; pub fn pwned() {} //" type="revolute">
    <parent link="base"/>
    <child link="l*/ pub mod x { } /*"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="l*/ pub mod x { } /*">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <joint name="r#type" type="revolute">
    <parent link="l*/ pub mod x { } /*"/>
    <child link="fn"/>
    <origin xyz="1 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <link name="fn">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.2"/>
    </inertial>
  </link>
</robot>
"#;

/// `(name, seed, joints, manifest after the urdf key)` of the random arms.
const RANDOM_ARMS: &[(&str, u64, usize, &str)] = &[
    (
        "random_fixed",
        0x5eed_0001,
        3,
        "base = \"fixed\"\ngravity = [0.0, 0.0, -9.81]\n",
    ),
    (
        "random_free",
        0x5eed_0002,
        3,
        "base = \"free-floating\"\nattitude = \"free\"\n",
    ),
];

/// A serial arm of `joints` revolute joints (one prismatic in the middle) drawn from
/// `seed` (xorshift64*): random joint axes and offsets, link masses 0.5–4 kg and inertia
/// tensors from random principal moments that meet the triangle inequality, rotated by
/// random `rpy`. The base is a 20–60 kg box. Deterministic, so tests can name it.
fn random_arm(seed: u64, joints: usize) -> String {
    let mut state = seed;
    let mut u = |lo: f64, hi: f64| {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        let x = (state.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * x
    };
    let inertial = |u: &mut dyn FnMut(f64, f64) -> f64, mass: f64, size: f64| {
        let (a, b) = (u(0.2, 1.0), u(0.2, 1.0));
        let c = u((a - b).abs() + 0.05, a + b - 0.05);
        let k = mass * size * size / 12.0;
        format!(
            "<inertial><origin xyz=\"{:.4} {:.4} {:.4}\" rpy=\"{:.4} {:.4} {:.4}\"/><mass value=\"{mass:.4}\"/><inertia ixx=\"{:.6}\" ixy=\"0\" ixz=\"0\" iyy=\"{:.6}\" iyz=\"0\" izz=\"{:.6}\"/></inertial>",
            u(-0.05, 0.05), u(-0.05, 0.05), u(0.05, 0.3) * size,
            u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0),
            k * a, k * b, k * c
        )
    };
    let base_mass = u(20.0, 60.0);
    let base = inertial(&mut u, base_mass, 1.0);
    let mut parts = vec![format!("<link name=\"base\">{base}</link>")];
    let mut parent = "base".to_string();
    for j in 0..joints {
        let name = format!("link{j}");
        let mass = u(0.5, 4.0);
        let size = u(0.3, 0.8);
        let body = inertial(&mut u, mass, size);
        parts.push(format!("<link name=\"{name}\">{body}</link>"));
        let axis = [u(-1.0, 1.0), u(-1.0, 1.0), u(-1.0, 1.0)];
        let kind = if j == joints / 2 && joints > 2 {
            "prismatic"
        } else {
            "revolute"
        };
        let (lo, hi) = if kind == "prismatic" {
            (-0.3, 0.3)
        } else {
            (-2.5, 2.5)
        };
        parts.push(format!(
            "<joint name=\"j{j}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{name}\"/><origin xyz=\"{:.4} {:.4} {:.4}\" rpy=\"{:.4} {:.4} {:.4}\"/><axis xyz=\"{:.4} {:.4} {:.4}\"/><limit lower=\"{lo}\" upper=\"{hi}\" effort=\"200\" velocity=\"3\"/></joint>",
            u(-0.1, 0.1), u(-0.1, 0.1), u(0.2, 0.6),
            u(-0.8, 0.8), u(-0.8, 0.8), u(-0.8, 0.8),
            axis[0], axis[1], axis[2]
        ));
        parent = name;
    }
    format!(
        "<?xml version=\"1.0\"?>\n<robot name=\"random_{seed:x}\">\n{}\n</robot>\n",
        parts.join("\n")
    )
}
