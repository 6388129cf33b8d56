//! The walk's own controller ([`GaitController`]): the gait's joint targets with the
//! Newton-Euler feed-forward of the distributor's ground forces on the feet of
//! [`FeedforwardFeet`].

use hexapod_kin::{JointVector, Robot};

use crate::control::{Checks, Command, ControlInput, Controller};
use crate::engine::{SimConfig, SimError};

/// Which feet the feed-forward plans the ground's forces for (serialized by its
/// [`FeedforwardFeet::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FeedforwardFeet {
    /// The feet that are down at the start of the step. A foot the gait has just lifted keeps
    /// its share of the weight until it leaves the ground.
    #[default]
    Down,
    /// The feet that are down and in the gait's stance: a foot is unloaded as soon as the gait
    /// lifts it. On the paper's walk the swing feet then carry half as much (1.6 against
    /// 3.2 N), and the robot walks 80 % of the plan against 81 % (README, "The paper's walk").
    DownInStance,
}

impl FeedforwardFeet {
    /// Every choice.
    pub const ALL: [FeedforwardFeet; 2] = [FeedforwardFeet::Down, FeedforwardFeet::DownInStance];

    /// The choice's name in configurations (TOML, Python): `down` or `down-in-stance`.
    pub fn name(self) -> &'static str {
        match self {
            FeedforwardFeet::Down => "down",
            FeedforwardFeet::DownInStance => "down-in-stance",
        }
    }

    /// The choice of this [`FeedforwardFeet::name`].
    pub fn from_name(name: &str) -> Option<FeedforwardFeet> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// The walk's own controller: the gait's joint targets and, with
/// [`WalkConfig::feedforward`], the Newton-Euler torques of the planned joint motion from the
/// sensed base state with the distributor's forces of [`WalkConfig::feedforward_feet`].
pub struct GaitController {
    feet: FeedforwardFeet,
    /// The feed-forward's dynamics and distributor; `None` without feed-forward.
    checks: Option<Checks>,
}

impl GaitController {
    /// The controller of `robot` in the world of `sim`, with the feed-forward of the ground
    /// forces on `feedforward`'s feet, or without feed-forward (`None`): the gait's targets
    /// alone.
    pub fn new(
        robot: &Robot,
        sim: &SimConfig,
        feedforward: Option<FeedforwardFeet>,
    ) -> Result<GaitController, SimError> {
        Ok(GaitController {
            feet: feedforward.unwrap_or_default(),
            checks: match feedforward {
                Some(_) => Some(Checks::new(robot, sim)?),
                None => None,
            },
        })
    }
}

impl Controller for GaitController {
    fn control(&mut self, input: &ControlInput<'_>) -> Result<Command, SimError> {
        let Some(checks) = &mut self.checks else {
            return Ok(Command::Targets {
                targets: input.gait.q,
                feedforward: None,
            });
        };
        checks.count_on(input.working);
        if checks.robot().total_mass() != input.robot.total_mass() {
            checks.set_robot(input.robot);
        }
        let down = checks.feet_down(input.sensors);
        let feet = match self.feet {
            FeedforwardFeet::Down => down,
            FeedforwardFeet::DownInStance => std::array::from_fn(|i| {
                down[i] && input.gait.phases[i] == hexapod_kin::LegPhase::Stance
            }),
        };
        // The walk's cross-check solved the same request (the working feet down) when it ran:
        // one request, one set of leg Jacobians per step.
        let forces = match input.predicted_forces {
            Some(forces) if feet == down => Some(*forces),
            _ => {
                let mut request = checks.request(input.sensors);
                request.stance = feet;
                checks.predict(&request)
            }
        };
        let feedforward = forces
            .and_then(|f| checks.feedforward(input.sensors, input.gait, &f))
            .unwrap_or_else(JointVector::zeros);
        Ok(Command::Targets {
            targets: input.gait.q,
            feedforward: Some(feedforward),
        })
    }
}
