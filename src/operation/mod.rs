//! Vehicle operation shared by road and rail vehicles: target speed profiles
//! and the speed controller ([`profile`]), and the road-load resistance laws
//! ([`resistance`]).
//!
//! Both are independent of the multibody core: plain f64 in, f64 out, with
//! explicit `advance`/`update` methods for the stateful parts.
pub mod profile;
pub mod resistance;
