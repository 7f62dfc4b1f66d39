//! Verify: the ground-truth contacts of an executed motion over continuous time
//! ([`crate::sim::contact`]), each classified, under the contact policy.

use crate::frame::CollisionMsg;
use crate::math::{bearing, controller_angle_deg};
use crate::params::ContactPolicy;
use crate::robot::StepPlan;
use crate::sim::{avoidance, contact, Sim};

/// Distance between an obstacle's predicted and true centre above which its motion since the
/// decision is taken to have left the prediction (by a bounce), m.
const UNFORESEEN_M: f64 = 1e-6;

/// Ground-truth contacts of an executed motion.
#[derive(Debug, Clone, Default)]
pub struct Contacts {
    /// The contact that ends the run.
    pub hit: Option<CollisionMsg>,
    /// Contacts the policy ignores, before the hit, in time order.
    pub ignored: Vec<CollisionMsg>,
}

impl Sim<'_> {
    /// Verify: the ground-truth contacts of a motion over continuous time, under the
    /// contact policy.
    pub(in crate::sim) fn verify(&self, plan: &StepPlan) -> Contacts {
        let policy = self.setup.model.contacts;
        let counts = |t: f64, i: usize| match policy {
            ContactPolicy::All => true,
            ContactPolicy::Paper => {
                let c = self.classify(plan, t, i);
                c.robot_moving && !c.from_behind
            }
        };
        let mut ignored = Vec::new();
        let hit = contact::first_contact(
            plan,
            self.traj,
            self.setup.robot.radius_m,
            counts,
            &mut ignored,
        )
        .map(|(t, i)| self.classify(plan, t, i));
        let end = hit.as_ref().map(|h| h.t).unwrap_or(f64::INFINITY);
        let mut ignored: Vec<CollisionMsg> = ignored
            .into_iter()
            .filter(|(t, _)| *t < end)
            .map(|(t, i)| self.classify(plan, t, i))
            .collect();
        ignored.sort_by(|a, b| a.t.total_cmp(&b.t));
        Contacts { hit, ignored }
    }

    /// Classifies a contact of the plan with obstacle `i` at `tc`.
    fn classify(&self, plan: &StepPlan, tc: f64, i: usize) -> CollisionMsg {
        let (p, heading, speed) = plan.at(tc);
        let op = self.traj.position(i, tc);
        let angle = controller_angle_deg(heading, bearing(op - p));
        let at_decision = self.traj.snapshot_of(i, plan.t0);
        let predicted = avoidance::Predictor::new(&self.setup.model, plan.t0).at(&at_decision, tc);
        CollisionMsg {
            obstacle: self.traj.id(i),
            t: tc,
            x: p.x,
            y: p.y,
            robot_moving: speed > 1e-9,
            contact_angle_deg: angle,
            from_behind: angle.abs() > 90.0,
            unforeseen_bounce: (predicted - op).norm() > UNFORESEEN_M,
        }
    }
}
