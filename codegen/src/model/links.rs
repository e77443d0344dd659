//! Reading one `<link>`'s `<inertial>`: checked whether or not it enters the dynamics, and
//! turned into parameters (mass, centre of mass, inertia components) when it does.

use super::params::{ParamTable, Rotations};
use super::validate::{self, model_error, MAX_ANGLE, MAX_INERTIA, MAX_LENGTH};
use super::{names::sanitize, Inertial};
use crate::error::{Error, Result};
use std::collections::HashSet;
use std::path::Path;

/// Names of the links that have an `<inertial>` element. urdf-rs fills a missing
/// `<inertial>` with zeros, so presence has to be read from the XML itself.
pub(super) fn with_inertial(text: &str, path: &Path) -> Result<HashSet<String>> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    let mut current_link: Option<String> = None;
    let mut found = HashSet::new();
    loop {
        let ev = reader.read_event().map_err(|e| Error::UrdfSyntax {
            path: path.to_path_buf(),
            message: format!("at byte {}: {e}", reader.buffer_position()),
        })?;
        match ev {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let is_empty = matches!(ev, Event::Empty(_));
                let tag = e.name().as_ref().to_vec();
                if depth == 1 && tag == b"link" && !is_empty {
                    current_link = Some(
                        e.attributes()
                            .flatten()
                            .find(|a| a.key.as_ref() == b"name")
                            .map(|a| String::from_utf8_lossy(&a.value).into_owned())
                            .unwrap_or_default(),
                    );
                } else if depth == 2 && tag == b"inertial" {
                    if let Some(l) = &current_link {
                        found.insert(l.clone());
                    }
                }
                if !is_empty {
                    depth += 1;
                }
            }
            Event::End(_) => {
                depth = depth.saturating_sub(1);
                if depth == 1 {
                    current_link = None;
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(found)
}

/// How a link is held: this decides what its `<inertial>` must be and whether it enters
/// the dynamics.
#[derive(Clone, Copy)]
pub(super) struct Mounting {
    /// The link moves (false: rigidly attached to a fixed base).
    pub moves: bool,
    /// The link hangs on a fixed joint (it is merged into its parent's body).
    pub by_fixed_joint: bool,
}

/// The link's `<inertial>` (`present`: the element is written). Every `<inertial>`
/// written is checked, also where it does not enter the dynamics (a link rigidly attached
/// to a fixed base): the file must describe physical bodies whatever the model reduces
/// to. Links attached by a fixed joint or to a fixed base may be massless frames; a link
/// with its own movable joint, and a free-floating base, need mass.
pub(super) fn inertial(
    path: &Path,
    link: &urdf_rs::Link,
    present: bool,
    mounting: Mounting,
    params: &mut ParamTable,
    rotations: &mut Rotations,
) -> Result<Option<Inertial>> {
    let name = &link.name;
    let el = format!("link \"{name}\"");
    let needs_mass = mounting.moves && !mounting.by_fixed_joint;
    if !present {
        if needs_mass {
            return Err(model_error(
                path,
                el,
                "moves but has no <inertial> (a moving body needs mass and inertia)",
            ));
        }
        return Ok(None);
    }
    let i = &link.inertial;
    let el = format!("{el} <inertial>");
    let xyz = &i.origin.xyz.0;
    validate::in_range(path, &el, "<origin xyz>", xyz, MAX_LENGTH, "length (m)")?;
    let rpy = &i.origin.rpy.0;
    validate::in_range(path, &el, "<origin rpy>", rpy, MAX_ANGLE, "angle (rad)")?;
    validate::finite(path, &el, "<mass value>", &[i.mass.value])?;
    let t = &i.inertia;
    let tensor = [t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz];
    let quantity = "moment of inertia (kg·m²)";
    validate::in_range(path, &el, "<inertia>", &tensor, MAX_INERTIA, quantity)?;
    let mass = i.mass.value;
    validate::mass(path, name, mass, !needs_mass)?;
    validate::inertia_tensor(path, name, mass, &tensor)?;
    if !mounting.moves {
        return Ok(None); // rigidly attached to a fixed base: irrelevant to the dynamics
    }
    let field = sanitize(name);
    let mass = params.add(
        format!("{field}_mass"),
        format!("link \"{name}\" mass (kg)"),
        mass,
    );
    let com = [0, 1, 2].map(|k| {
        let axis = ["x", "y", "z"][k];
        params.add(
            format!("{field}_com_{axis}"),
            format!("link \"{name}\" centre of mass {axis} in the link frame (m)"),
            i.origin.xyz.0[k],
        )
    });
    let components = ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"];
    let inertia = [0, 1, 2, 3, 4, 5].map(|k| {
        params.add(
            format!("{field}_{}", components[k]),
            format!(
                "link \"{name}\" inertia {} about the centre of mass (kg·m²)",
                components[k]
            ),
            tensor[k],
        )
    });
    Ok(Some(Inertial {
        mass,
        com,
        com_rotation: rotations.rpy(format!("{el} <origin rpy>"), &i.origin.rpy.0),
        inertia,
    }))
}
