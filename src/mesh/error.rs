//! Errors for building a mesh from triangles, files or Bevy meshes.

use super::ValidationError;
use std::path::PathBuf;
use thiserror::Error;

/// Why a mesh cannot be built (and so cannot be cut). Each variant says what is
/// wrong, where (input triangle and vertex indices, as in the source data), and
/// its message says how to fix it.
#[derive(Debug, Error)]
pub enum MeshError {
    /// There is nothing to build: no vertices or no triangles.
    #[error("the mesh is empty ({what}); give it at least one triangle")]
    Empty {
        /// What is missing.
        what: &'static str,
    },
    /// A triangle names a vertex that does not exist.
    #[error(
        "triangle {triangle} corner {corner} uses vertex index {index}, but there are only {vertex_count} vertices; fix the index buffer"
    )]
    IndexOutOfRange {
        /// Input triangle index.
        triangle: usize,
        /// Corner (0, 1 or 2).
        corner: usize,
        /// The bad index.
        index: u32,
        /// How many vertices there are.
        vertex_count: usize,
    },
    /// A vertex position is NaN or infinite.
    #[error("vertex {vertex} has a non-finite position {position:?}; remove or fix it")]
    NonFinitePosition {
        /// Input vertex index.
        vertex: usize,
        /// The bad position.
        position: [f64; 3],
    },
    /// A texture coordinate is NaN or infinite.
    #[error("triangle {triangle} corner {corner} has a non-finite texture coordinate; fix the UVs")]
    NonFiniteUv {
        /// Input triangle index.
        triangle: usize,
        /// Corner (0, 1 or 2).
        corner: usize,
    },
    /// A triangle has zero area (a repeated or collinear corner).
    #[error(
        "triangle {triangle} (vertices {vertices:?}) has zero area; remove degenerate triangles (most modelling tools can 'merge by distance' and 'delete degenerate')"
    )]
    ZeroAreaTriangle {
        /// Input triangle index.
        triangle: usize,
        /// Its input vertex indices.
        vertices: [u32; 3],
    },
    /// A triangle has an angle within rounding of 0° (below
    /// [`crate::geom::DEGENERATE_ANGLE_DEG`]): a sliver, as good as zero area.
    #[error(
        "triangle {triangle} (vertices {vertices:?}) is a sliver with angles {angles_deg:?} degrees; below {}° counts as degenerate: dissolve it (most modelling tools can 'merge by distance' and 'dissolve degenerate')",
        crate::geom::DEGENERATE_ANGLE_DEG
    )]
    SliverTriangle {
        /// Input triangle index.
        triangle: usize,
        /// Its input vertex indices.
        vertices: [u32; 3],
        /// Its angles at the three corners, in degrees.
        angles_deg: [f64; 3],
    },
    /// Two triangles have the same three corners.
    #[error("triangles {first} and {second} have the same corners; remove one of them")]
    DuplicateTriangle {
        /// The first of the two input triangles.
        first: usize,
        /// The second.
        second: usize,
    },
    /// An edge is shared by three or more triangles.
    #[error(
        "the edge between vertices {a} and {b} is shared by {} triangles ({triangles:?}); a cuttable surface needs at most two per edge",
        triangles.len()
    )]
    NonManifoldEdge {
        /// Input vertex index of one end.
        a: usize,
        /// Input vertex index of the other end.
        b: usize,
        /// The input triangles sharing it.
        triangles: Vec<usize>,
    },
    /// The triangles around a vertex do not form one fan (two cones touching at
    /// a point, or two boundary gaps meeting there).
    #[error(
        "vertex {vertex} at {position:?} is non-manifold: its triangles form more than one fan; split the vertex or remove the extra triangles"
    )]
    NonManifoldVertex {
        /// Input vertex index.
        vertex: usize,
        /// Its position.
        position: [f64; 3],
    },
    /// Two triangles sharing an edge run it in the same direction.
    #[error(
        "triangles {first} and {second} share the edge {a}–{b} in the same direction: their orientations disagree; recompute consistent winding (e.g. 'recalculate normals outside')"
    )]
    InconsistentOrientation {
        /// Input vertex index of one end.
        a: usize,
        /// Input vertex index of the other end.
        b: usize,
        /// One triangle.
        first: usize,
        /// The other.
        second: usize,
    },
    /// In a planar mesh (all z = 0), a triangle is folded over the others.
    #[error(
        "triangle {triangle} is folded over (its winding in the plane disagrees with triangle 0's); fix its corner order"
    )]
    InvertedTriangle {
        /// Input triangle index.
        triangle: usize,
    },
    /// The data is not made of triangles (points, lines, strips or fans that
    /// are not supported).
    #[error(
        "the mesh has {primitive} primitives; only triangle lists can be cut (triangulate it first)"
    )]
    NonTrianglePrimitive {
        /// What was found.
        primitive: String,
    },
    /// A required vertex attribute is missing.
    #[error("the mesh has no {attribute} attribute; a cuttable mesh needs vertex positions")]
    MissingAttribute {
        /// The attribute's name.
        attribute: &'static str,
    },
    /// The Bevy mesh's data lives only in the render world (its asset usage is
    /// `RENDER_WORLD` alone), so it cannot be read or cut.
    #[error(
        "the mesh's vertex data was moved to the render world; create or load it with RenderAssetUsages::MAIN_WORLD | RenderAssetUsages::RENDER_WORLD (the default) so it can be cut"
    )]
    NotInMainWorld,
    /// The file extension is not one this crate reads.
    #[error("{path}: unsupported mesh format; use .obj, .gltf or .glb", path = path.display())]
    UnsupportedFormat {
        /// The file.
        path: PathBuf,
    },
    /// The file cannot be read.
    #[error("{path}: cannot read the file: {source}", path = path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not a well-formed mesh file.
    #[error("{path}: malformed file: {message}", path = path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// What the parser said.
        message: String,
    },
    /// A glTF buffer names a file outside the folder of the glTF file (an
    /// absolute path, a `..` that leaves the folder, or another scheme than
    /// `data:`): the loader reads only the file's own folder.
    #[error(
        "{path}: buffer {buffer} names \"{uri}\", {why}; put the buffer beside the .gltf file \
         (a relative path inside its folder) or embed it as a data: URI",
        path = path.display()
    )]
    UriOutsideFolder {
        /// The glTF file.
        path: PathBuf,
        /// The buffer's index.
        buffer: usize,
        /// The URI as written.
        uri: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A glTF node is its own ancestor, or is the child of two nodes: the
    /// node hierarchy must be a forest.
    #[error(
        "{path}: node {node} is reached twice in the node hierarchy (a cycle, or two \
         parents); give each node at most one parent",
        path = path.display()
    )]
    NodeCycle {
        /// The glTF file.
        path: PathBuf,
        /// The node reached twice.
        node: usize,
    },
    /// A glTF label (`file.glb#Mesh2/Primitive0`, `#Mesh2`, `#Scene0`) that
    /// the file does not have, or that is not one of these forms.
    #[error(
        "{path}: no {label:?} in the file; name Scene0..Scene{last_scene}, Mesh0..Mesh{last_mesh} or MeshN/PrimitiveM (as Bevy's GltfAssetLabel writes them)",
        path = path.display(),
        last_scene = scenes.saturating_sub(1),
        last_mesh = meshes.saturating_sub(1)
    )]
    NoSuchLabel {
        /// The glTF file.
        path: PathBuf,
        /// The label asked for (after the `#`).
        label: String,
        /// How many scenes the file has.
        scenes: usize,
        /// How many meshes the file has.
        meshes: usize,
    },
    /// A glTF accessor reads past its buffer view or its buffer, or has no
    /// buffer view.
    #[error(
        "{path}: accessor {accessor} ({what}) reads {needed} bytes where its data holds \
         {available}; fix its count, offset or buffer view",
        path = path.display()
    )]
    AccessorOutOfBounds {
        /// The glTF file.
        path: PathBuf,
        /// The accessor's index.
        accessor: usize,
        /// What it is used for (`POSITION`, `indices`, `TEXCOORD_0`).
        what: &'static str,
        /// Bytes it would read, from the start of its data.
        needed: usize,
        /// Bytes there are.
        available: usize,
    },
    /// A glTF accessor the loader needs is sparse (or has no buffer view),
    /// which this loader does not read.
    #[error(
        "{path}: accessor {accessor} ({what}) is sparse or has no buffer view; export the \
         mesh with dense accessors",
        path = path.display()
    )]
    SparseAccessor {
        /// The glTF file.
        path: PathBuf,
        /// The accessor's index.
        accessor: usize,
        /// What it is used for.
        what: &'static str,
    },
    /// A generator spec (`grid:5x5`, …) is malformed.
    #[error(transparent)]
    Spec(#[from] super::generate::SpecError),
    /// The mesh was built but fails an invariant (a bug in this crate if it
    /// ever appears; please report it with the mesh).
    #[error("bevy_incision bug: the built mesh is invalid: {0}")]
    Invalid(#[from] ValidationError),
}
