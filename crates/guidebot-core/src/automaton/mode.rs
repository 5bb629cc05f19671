//! The modes the robot can be in, the behavior each runs, and what they remember.

use crate::geometry::{Side, Vec2};

/// What the automaton remembers while following a boundary: the Bug algorithms' bookkeeping.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallState {
    /// Which side the boundary is on, chosen on entry and kept until it is left.
    pub side: Side,
    /// Where following began (the hit point), odometry frame, m; moved on after each full
    /// turn along the boundary that did not end there.
    pub hit: Vec2,
    /// `d_followed`: the least distance to the goal of any point of the boundary seen while
    /// following it, m. Leaving needs a free way to a point `ε` nearer than this.
    pub followed_dist: f32,
    /// Distance to the goal when following began, m.
    pub start_dist: f32,
    /// Distance driven since the hit point, m.
    pub travelled: f32,
    /// How far the robot has turned since the hit point, rad (counter-clockwise positive):
    /// about a full turn when it has gone round an obstacle.
    pub turning: f32,
    /// Whether the robot has been far enough from the hit point that coming back to it means
    /// it went round.
    pub away: bool,
    /// Whether this is the other way round, taken after going round twice without a leave.
    pub turned: bool,
    /// Whether `followed_dist` was relaxed after going round once without a leave.
    pub relaxed: bool,
    /// The nearest to the goal a leave could have got since the anchor, m.
    pub best_reach: f32,
    /// Ticks in a row the followed side has shown nothing near.
    pub unseen_ticks: u32,
}

impl WallState {
    /// A boundary met at `hit` on `side`, with `followed_dist` the goal distance of the point
    /// that blocked the way.
    pub const fn new(side: Side, hit: Vec2, followed_dist: f32) -> Self {
        Self {
            side,
            hit,
            followed_dist,
            start_dist: followed_dist,
            travelled: 0.0,
            turning: 0.0,
            away: false,
            turned: false,
            relaxed: false,
            best_reach: f32::INFINITY,
            unseen_ticks: 0,
        }
    }

    /// The same boundary followed the other way from `here`, after going round it once.
    pub const fn turned_back(self, here: Vec2) -> Self {
        Self {
            side: self.side.opposite(),
            hit: here,
            travelled: 0.0,
            turning: 0.0,
            away: false,
            turned: true,
            best_reach: f32::INFINITY,
            unseen_ticks: 0,
            ..self
        }
    }
}

/// The stages of the escape manoeuvre, run when the robot makes no net progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EscapeStage {
    /// Turning in place to face the most open direction.
    Turn,
    /// Driving that way for a short distance.
    Drive,
    /// Backing off a little along what is known to be free behind.
    Back,
}

/// What the escape manoeuvre remembers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EscapeState {
    /// Where it is in the manoeuvre.
    pub stage: EscapeStage,
    /// The heading to face, odometry frame, rad.
    pub heading: f32,
    /// Distance driven in this stage, m.
    pub travelled: f32,
    /// Time in this stage, s.
    pub elapsed: f32,
    /// The boundary being followed when the robot got stuck, if any, to go back to.
    pub wall: Option<WallState>,
}

/// The automaton's state; variants carry what that state needs to remember.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Straight for the goal.
    GoToGoal,
    /// Towards the goal, bent away from a nearby obstacle (eq. 7).
    Blended,
    /// Away from obstacles (eq. 6), when the goal lies behind them and no side can be followed.
    AvoidObstacles,
    /// Around an obstacle, keeping it on one side (eqs. 8-12).
    FollowWall(WallState),
    /// Too close: crawl away from the obstacle. Remembers the wall being followed, if any,
    /// so the robot goes on round the same side once it is safe again.
    Unsafe(Option<WallState>),
    /// Far too close: stop and turn in place away from it (remembering the wall, as above).
    DoubleUnsafe(Option<WallState>),
    /// No net progress: a defined manoeuvre to get going again.
    Escape(EscapeState),
    /// The final goal is reached: wheels stopped.
    AtGoal,
    /// The navigator gave up on the goal: wheels stopped, and where and why kept.
    Blocked(Blockage),
}

/// Why the navigator gave up on its goal.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum BlockReason {
    /// The obstacle in the way was followed round on both sides back to where it was met, with
    /// no way towards the goal found (Bug1's test): the goal cannot be reached from here.
    Unreachable,
    /// Hemmed in: no way on was found for the whole escape time.
    Boxed,
}

impl BlockReason {
    /// A short kebab-case name.
    pub const fn name(self) -> &'static str {
        match self {
            BlockReason::Unreachable => "unreachable",
            BlockReason::Boxed => "boxed",
        }
    }
}

/// Where and why the navigator gave up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blockage {
    /// Why.
    pub reason: BlockReason,
    /// The pose estimate's position when it gave up, world frame, m.
    pub position: Vec2,
    /// Index in the route of the point it could not reach.
    pub target: usize,
}

/// The behavior a [`Mode`] runs, without its memory: for logs, metrics and tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Behavior {
    /// See [`Mode::GoToGoal`].
    GoToGoal,
    /// See [`Mode::Blended`].
    Blended,
    /// See [`Mode::AvoidObstacles`].
    AvoidObstacles,
    /// [`Mode::FollowWall`] with the wall on the left.
    FollowWallLeft,
    /// [`Mode::FollowWall`] with the wall on the right.
    FollowWallRight,
    /// See [`Mode::Unsafe`].
    Unsafe,
    /// See [`Mode::DoubleUnsafe`].
    DoubleUnsafe,
    /// See [`Mode::Escape`].
    Escape,
    /// See [`Mode::AtGoal`].
    AtGoal,
    /// See [`Mode::Blocked`].
    Blocked,
}

impl Behavior {
    /// Every behavior, in [`index`](Self::index) order.
    pub const ALL: [Behavior; 10] = [
        Behavior::GoToGoal,
        Behavior::Blended,
        Behavior::AvoidObstacles,
        Behavior::FollowWallLeft,
        Behavior::FollowWallRight,
        Behavior::Unsafe,
        Behavior::DoubleUnsafe,
        Behavior::Escape,
        Behavior::AtGoal,
        Behavior::Blocked,
    ];

    /// A dense index, for per-behavior tallies.
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The behavior with this [`name`](Self::name), if any.
    pub fn from_name(name: &str) -> Option<Behavior> {
        Self::ALL.into_iter().find(|b| b.name() == name)
    }

    /// A short kebab-case name.
    pub const fn name(self) -> &'static str {
        match self {
            Behavior::GoToGoal => "go-to-goal",
            Behavior::Blended => "blended",
            Behavior::AvoidObstacles => "avoid-obstacles",
            Behavior::FollowWallLeft => "follow-wall-left",
            Behavior::FollowWallRight => "follow-wall-right",
            Behavior::Unsafe => "unsafe",
            Behavior::DoubleUnsafe => "double-unsafe",
            Behavior::Escape => "escape",
            Behavior::AtGoal => "at-goal",
            Behavior::Blocked => "blocked",
        }
    }
}

impl core::fmt::Display for Behavior {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl Mode {
    /// The wall being followed, or interrupted by an unsafe behavior, if any.
    pub const fn wall(&self) -> Option<WallState> {
        match self {
            Mode::FollowWall(wall) => Some(*wall),
            Mode::Unsafe(wall) | Mode::DoubleUnsafe(wall) => *wall,
            Mode::Escape(escape) => escape.wall,
            _ => None,
        }
    }

    /// The remembered wall, mutably.
    pub(crate) fn wall_mut(&mut self) -> Option<&mut WallState> {
        match self {
            Mode::FollowWall(wall) => Some(wall),
            Mode::Unsafe(wall) | Mode::DoubleUnsafe(wall) => wall.as_mut(),
            Mode::Escape(escape) => escape.wall.as_mut(),
            _ => None,
        }
    }

    /// Whether the mode has finished with the route: at the goal, or given up.
    pub const fn is_final(&self) -> bool {
        matches!(self, Mode::AtGoal | Mode::Blocked(_))
    }

    /// The behavior this mode runs.
    pub const fn behavior(&self) -> Behavior {
        match self {
            Mode::GoToGoal => Behavior::GoToGoal,
            Mode::Blended => Behavior::Blended,
            Mode::AvoidObstacles => Behavior::AvoidObstacles,
            Mode::FollowWall(WallState { side: Side::Left, .. }) => Behavior::FollowWallLeft,
            Mode::FollowWall(WallState { side: Side::Right, .. }) => Behavior::FollowWallRight,
            Mode::Unsafe(_) => Behavior::Unsafe,
            Mode::DoubleUnsafe(_) => Behavior::DoubleUnsafe,
            Mode::Escape(_) => Behavior::Escape,
            Mode::AtGoal => Behavior::AtGoal,
            Mode::Blocked(_) => Behavior::Blocked,
        }
    }
}

/// A change of behavior.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// The behavior left.
    pub from: Behavior,
    /// The behavior entered.
    pub to: Behavior,
}
