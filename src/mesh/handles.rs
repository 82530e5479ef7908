//! Typed `u32` handles into a [`SurfaceMesh`](super::SurfaceMesh).

use std::fmt;

macro_rules! handle {
    ($(#[$doc:meta])* $name:ident, $prefix:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub u32);

        impl $name {
            /// The handle's index into the mesh's arrays.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// The handle with the given array index.
            #[inline]
            pub fn from_index(index: usize) -> Self {
                Self(u32::try_from(index).expect(concat!(
                    "bevy_incision bug: more than u32::MAX ",
                    stringify!($name),
                    "s"
                )))
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                write!(f, concat!($prefix, "{}"), self.0)
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Debug::fmt(self, f)
            }
        }
    };
}

handle!(
    /// A vertex (a *node* in the paper's words).
    VertexId,
    "v"
);
handle!(
    /// A triangle.
    FaceId,
    "f"
);
handle!(
    /// A half-edge: one direction of an edge. Its twin is `h ^ 1`.
    HalfEdgeId,
    "h"
);
handle!(
    /// An undirected edge: the pair of half-edges `2e` and `2e + 1`.
    EdgeId,
    "e"
);

impl HalfEdgeId {
    /// The opposite half-edge of the same edge.
    #[inline]
    pub fn twin(self) -> Self {
        Self(self.0 ^ 1)
    }

    /// The edge this half-edge belongs to.
    #[inline]
    pub fn edge(self) -> EdgeId {
        EdgeId(self.0 >> 1)
    }
}

impl EdgeId {
    /// The edge's first half-edge (`2e`).
    #[inline]
    pub fn halfedge(self) -> HalfEdgeId {
        HalfEdgeId(self.0 << 1)
    }

    /// The edge's two half-edges, `2e` and `2e + 1`.
    #[inline]
    pub fn halfedges(self) -> [HalfEdgeId; 2] {
        [HalfEdgeId(self.0 << 1), HalfEdgeId((self.0 << 1) | 1)]
    }
}
