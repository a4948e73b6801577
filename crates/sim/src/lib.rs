//! blockfrac's simulator: the distinct-element block model (blocks, joints, knots), the
//! joint laws, the mechanics, the joint flow, their coupling, the fictitious-joint
//! calibration, checkpoints and the coupled-run driver.
//!
//! Units are SI. Sign conventions (ARCHITECTURE.md): stress tensors tension-positive;
//! joint normal stress and fluid pressure compression-positive.
#![warn(missing_docs)]

pub mod calibration;
pub mod checkpoint;
pub mod coupling;
pub mod driver;
pub mod flow;
pub mod ids;
pub mod joint;
pub mod mech;
pub mod model;
pub mod output;
pub mod profile;
pub mod simd;
pub mod testing;

pub use ids::{BlockId, FaceId, JointId, KnotId, NodeId};
pub use model::{BlockModel, BoundaryFace, FaceTag, Frame, Joint, ModelError, SubContact, Well};
