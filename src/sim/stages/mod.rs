//! The stages of one time step, each a function with a typed input and output (the layout of
//! rapier's `PhysicsPipeline::step`), one file a stage: [`Sim::sense`], [`Sim::plan`],
//! [`Sim::avoid`], [`Sim::execute`], [`Sim::emit`] and [`Sim::verify`] (ground-truth
//! contacts). The order they run in is written once, in the module `sim`'s documentation.
//!
//! [`Sim::sense`]: crate::sim::Sim::sense
//! [`Sim::plan`]: crate::sim::Sim::plan
//! [`Sim::avoid`]: crate::sim::Sim::avoid
//! [`Sim::execute`]: crate::sim::Sim::execute
//! [`Sim::verify`]: crate::sim::Sim::verify
//! [`Sim::emit`]: crate::sim::Sim::emit

mod avoid;
mod emit;
mod execute;
mod plan;
mod sense;
mod verify;

pub use avoid::Avoided;
pub(super) use emit::obstacles_msg;
pub use execute::Executed;
pub use plan::Planned;
pub use sense::Sensed;
pub use verify::Contacts;
