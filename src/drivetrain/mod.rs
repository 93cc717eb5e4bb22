//! Drivetrain: the traction gear mesh law with time-varying mesh stiffness
//! ([`gear_mesh`]), its force element ([`gear_mesh_element`]) and the
//! torsional shaft coupling ([`shaft_coupling`]).
pub mod gear_mesh;
pub mod gear_mesh_element;
pub mod shaft_coupling;

pub use gear_mesh::{GearMesh, GearMeshSpec, MeshForce, MeshLayout, MeshState, MeshWrench3d};
