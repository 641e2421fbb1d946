//! Results a person can look at: a chosen trajectory sampled at a control rate ([`samples`],
//! [`export`]) or as a ROS joint trajectory ([`joint_trajectory`]), the paper's published
//! values ([`paper`]), and, with the `plots` feature, pictures (`plot`, `figures`) and the
//! reproduction report (`run_report`). Choosing one solution of a front is
//! [`crate::pareto::decision`].

pub mod export;
#[cfg(feature = "plots")]
pub mod figures;
pub mod joint_labels;
pub mod joint_trajectory;
pub mod paper;
#[cfg(feature = "plots")]
pub mod plot;
#[cfg(feature = "plots")]
pub mod run_report;
pub mod samples;
