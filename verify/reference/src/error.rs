//! Errors of the reference implementation.

use std::path::PathBuf;

/// Everything that can go wrong while building a [`super::ReferenceModel`].
///
/// Every message names the URDF source (the file path, or `<string>` for
/// [`super::ReferenceModel::from_urdf_str`]), the offending element and the value.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// The URDF file could not be read.
    #[error("{}: cannot read URDF file: {source}", path.display())]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// The underlying I/O error.
        #[source]
        source: std::io::Error,
    },

    /// urdf-rs rejected the XML.
    #[error("{src}: cannot parse URDF: {message}")]
    Parse {
        /// The URDF source.
        src: String,
        /// urdf-rs's message.
        message: String,
    },

    /// The robot has no link at all.
    #[error("{src}: the URDF has no <link>")]
    NoLinks {
        /// The URDF source.
        src: String,
    },

    /// Two `<link>` elements share a name.
    #[error("{src}: <link name=\"{link}\"> is defined more than once")]
    DuplicateLink {
        /// The URDF source.
        src: String,
        /// The repeated link name.
        link: String,
    },

    /// Two `<joint>` elements share a name.
    #[error("{src}: <joint name=\"{joint}\"> is defined more than once")]
    DuplicateJoint {
        /// The URDF source.
        src: String,
        /// The repeated joint name.
        joint: String,
    },

    /// A joint refers to a link that does not exist.
    #[error("{src}: <joint name=\"{joint}\">: <{role} link=\"{link}\"> names no <link>")]
    UnknownLink {
        /// The URDF source.
        src: String,
        /// The joint.
        joint: String,
        /// `parent` or `child`.
        role: &'static str,
        /// The missing link name.
        link: String,
    },

    /// A link is the child of more than one joint.
    #[error("{src}: <link name=\"{link}\"> is the child of several joints: {joints:?}")]
    MultipleParents {
        /// The URDF source.
        src: String,
        /// The link.
        link: String,
        /// The joints that name it as child.
        joints: Vec<String>,
    },

    /// No link, or more than one, is free of a parent joint.
    #[error(
        "{src}: expected exactly one root link (a link that is no joint's child), found {roots:?}"
    )]
    Root {
        /// The URDF source.
        src: String,
        /// The candidate roots (empty if there is none).
        roots: Vec<String>,
    },

    /// Some links cannot be reached from the root (the joints form a cycle).
    #[error("{src}: links {links:?} are not reachable from the root link '{root}' (cycle?)")]
    Unreachable {
        /// The URDF source.
        src: String,
        /// The root link.
        root: String,
        /// The unreachable links.
        links: Vec<String>,
    },

    /// A joint type that cannot appear inside the tree.
    #[error(
        "{src}: <joint name=\"{joint}\" type=\"{kind}\">: joint type '{kind}' is not supported \
         inside the tree (only revolute, continuous, prismatic and fixed; the base is given by BaseKind)"
    )]
    UnsupportedJoint {
        /// The URDF source.
        src: String,
        /// The joint.
        joint: String,
        /// The URDF type string.
        kind: String,
    },

    /// A movable joint with a zero axis.
    #[error("{src}: <joint name=\"{joint}\">: <axis xyz=\"{} {} {}\"> has zero length", axis[0], axis[1], axis[2])]
    ZeroAxis {
        /// The URDF source.
        src: String,
        /// The joint.
        joint: String,
        /// The given axis.
        axis: [f64; 3],
    },

    /// A NaN or infinite number.
    #[error("{src}: {element}: {attribute} has the non-finite value {value}")]
    NonFinite {
        /// The URDF source.
        src: String,
        /// The element, e.g. `<link name="L1"> <inertial>`.
        element: String,
        /// The attribute, e.g. `mass value`.
        attribute: String,
        /// The value.
        value: f64,
    },

    /// A negative link mass.
    #[error("{src}: <link name=\"{link}\"> <inertial> <mass value=\"{mass}\">: mass must not be negative")]
    NegativeMass {
        /// The URDF source.
        src: String,
        /// The link.
        link: String,
        /// The mass.
        mass: f64,
    },

    /// The requested base kind cannot be modelled for this robot.
    #[error("{src}: base kind {base} is not supported for this robot: {reason}")]
    UnsupportedBase {
        /// The URDF source.
        src: String,
        /// The requested base kind, in words.
        base: String,
        /// Why.
        reason: String,
    },

    /// The inertia block of the eliminated base coordinates is singular.
    #[error(
        "{src}: the base inertia block ({block}) is singular at q = 0, so the base velocity \
         cannot be eliminated by momentum conservation: {detail}"
    )]
    SingularBase {
        /// The URDF source.
        src: String,
        /// Which block, e.g. `H_xx (planar base translation)`.
        block: String,
        /// The block's values.
        detail: String,
    },
}
