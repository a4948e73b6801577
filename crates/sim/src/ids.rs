//! Typed indices. A broken joint changes state, never identity.

macro_rules! typed_id {
    ($(#[$doc:meta])* $name:ident) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
        pub struct $name(pub u32);

        impl $name {
            /// The index as `usize`, for indexing arrays.
            #[inline]
            pub fn idx(self) -> usize {
                self.0 as usize
            }
        }
    };
}

typed_id!(
    /// A block (one tetrahedron with its own four nodes).
    BlockId
);
typed_id!(
    /// A joint (an internal face shared by two blocks).
    JointId
);
typed_id!(
    /// A block node. Block `b` owns nodes `4b .. 4b+4`.
    NodeId
);
typed_id!(
    /// A flow knot: a mesh vertex, shared by all block nodes at that place.
    KnotId
);
typed_id!(
    /// A boundary face (outer side or borehole wall).
    FaceId
);
