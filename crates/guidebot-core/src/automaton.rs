//! The event-driven hybrid automaton of section 3.2.2: events (eqs. 13-15), the modes the robot
//! can be in, a pure transition table, and a supervisor that adds the minimum-dwell guard.

use bitflags::bitflags;

use crate::geometry::Side;

bitflags! {
    /// The events that fired in one tick.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    pub struct Events: u16 {
        /// AGE (eq. 13): within `d_0` of the final goal.
        const AT_GOAL = 1 << 0;
        /// AOE: some sensor reads nearer than its group's at-obstacle range.
        const AT_OBSTACLE = 1 << 1;
        /// PE (eq. 14): while following a wall, the goal is `ε` nearer than when it began.
        const PROGRESS = 1 << 2;
        /// SE (eq. 15) for the left wall: following it heads between go-to-goal and avoid.
        const SLIDING_LEFT = 1 << 3;
        /// SE (eq. 15) for the right wall.
        const SLIDING_RIGHT = 1 << 4;
        /// UE: some sensor reads nearer than its group's unsafe range.
        const UNSAFE = 1 << 5;
        /// DUE: some sensor reads nearer than its group's double-unsafe range.
        const DOUBLE_UNSAFE = 1 << 6;
        /// Guard, not one of the paper's six: nothing is seen in the lane towards the goal
        /// for `clear_distance`, so leaving the wall will not drive back into it.
        const CLEAR_SHOT = 1 << 7;
        /// An intermediary waypoint was passed this tick.
        const WAYPOINT = 1 << 8;
        /// Guard: an obstacle is seen in the lane towards the goal within `blocked_distance`,
        /// so going on means going round it. Nearer than the clear-shot distance, so entering
        /// and leaving follow-wall have a margin between them.
        const BLOCKED = 1 << 9;
        /// While following a wall: no sensor on the followed side reads anything this tick.
        const WALL_UNSEEN = 1 << 10;
        /// While following a wall: it has gone unseen for `wall_lost_ticks` ticks running.
        const WALL_LOST = 1 << 11;
        /// Held at rest at the start while the compass offset is averaged.
        const CALIBRATING = 1 << 12;
    }
}

impl Events {
    /// The kebab-case name of every event, in bit order.
    pub const NAMES: [(Events, &'static str); 13] = [
        (Events::AT_GOAL, "at-goal"),
        (Events::AT_OBSTACLE, "at-obstacle"),
        (Events::PROGRESS, "progress"),
        (Events::SLIDING_LEFT, "sliding-left"),
        (Events::SLIDING_RIGHT, "sliding-right"),
        (Events::UNSAFE, "unsafe"),
        (Events::DOUBLE_UNSAFE, "double-unsafe"),
        (Events::CLEAR_SHOT, "clear-shot"),
        (Events::WAYPOINT, "waypoint"),
        (Events::BLOCKED, "blocked"),
        (Events::WALL_UNSEEN, "wall-unseen"),
        (Events::WALL_LOST, "wall-lost"),
        (Events::CALIBRATING, "calibrating"),
    ];

    /// The kebab-case names of the events set, in bit order (`at-obstacle`, `blocked`, ...).
    pub fn names(self) -> impl Iterator<Item = &'static str> {
        Self::NAMES.into_iter().filter(move |(e, _)| self.contains(*e)).map(|(_, name)| name)
    }

    /// The sliding event for one side.
    pub const fn sliding(side: Side) -> Events {
        match side {
            Side::Left => Events::SLIDING_LEFT,
            Side::Right => Events::SLIDING_RIGHT,
        }
    }
}

/// What the automaton remembers while following a wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallState {
    /// Which side the wall is on, chosen on entry and kept until the wall is left.
    pub side: Side,
    /// `d_p` of eq. 14: the best distance to goal when following began, m.
    pub progress_dist: f32,
    /// Ticks in a row the followed side has seen nothing.
    pub unseen_ticks: u32,
}

impl WallState {
    /// A wall just entered on `side` with progress measured from `progress_dist`.
    pub const fn new(side: Side, progress_dist: f32) -> Self {
        Self { side, progress_dist, unseen_ticks: 0 }
    }
}

/// The automaton's state; variants carry what that state needs to remember.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mode {
    /// Straight for the goal.
    GoToGoal,
    /// Towards the goal, bent away from a nearby obstacle (eq. 7).
    Blended,
    /// Away from obstacles (eq. 6), when the goal lies behind them and no wall can be followed.
    AvoidObstacles,
    /// Around an obstacle, keeping it on one side (eqs. 8-12).
    FollowWall(WallState),
    /// Too close: crawl away from the obstacle. Remembers the wall being followed, if any,
    /// so the robot goes on round the same side once it is safe again.
    Unsafe(Option<WallState>),
    /// Far too close: stop and turn in place away from it (remembering the wall, as above).
    DoubleUnsafe(Option<WallState>),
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
    pub position: crate::geometry::Vec2,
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
    /// See [`Mode::AtGoal`].
    AtGoal,
    /// See [`Mode::Blocked`].
    Blocked,
}

impl Behavior {
    /// Every behavior, in [`index`](Self::index) order.
    pub const ALL: [Behavior; 9] = [
        Behavior::GoToGoal,
        Behavior::Blended,
        Behavior::AvoidObstacles,
        Behavior::FollowWallLeft,
        Behavior::FollowWallRight,
        Behavior::Unsafe,
        Behavior::DoubleUnsafe,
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
            _ => None,
        }
    }

    fn wall_mut(&mut self) -> Option<&mut WallState> {
        match self {
            Mode::FollowWall(wall) => Some(wall),
            Mode::Unsafe(wall) | Mode::DoubleUnsafe(wall) => wall.as_mut(),
            _ => None,
        }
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

/// The transition table: the mode that follows `mode` given this tick's events.
///
/// `entry_progress` is the `d_p` recorded if a wall is entered. In priority order:
/// at-goal; double-unsafe; unsafe (both remember a wall being followed); then, when following
/// a wall (or safe again after one), leave it on progress with a clear shot, or when the wall
/// has been lost; otherwise an obstacle that blocks the goal is followed on the sliding side
/// (or avoided when neither side slides), an obstacle that does not is blended past, and free
/// space is go-to-goal.
pub fn transition(mode: &Mode, events: Events, entry_progress: f32) -> Mode {
    if let Mode::Blocked(_) = mode {
        return *mode;
    }
    if events.contains(Events::AT_GOAL) || *mode == Mode::AtGoal {
        return Mode::AtGoal;
    }
    if events.contains(Events::DOUBLE_UNSAFE) {
        return Mode::DoubleUnsafe(mode.wall());
    }
    if events.contains(Events::UNSAFE) {
        return Mode::Unsafe(mode.wall());
    }
    let obstacle = events.contains(Events::AT_OBSTACLE);
    let leave_wall = (events.contains(Events::PROGRESS) && events.contains(Events::CLEAR_SHOT))
        || events.contains(Events::WALL_LOST);
    match mode.wall() {
        Some(wall) => {
            if leave_wall {
                if obstacle { Mode::Blended } else { Mode::GoToGoal }
            } else {
                Mode::FollowWall(wall)
            }
        }
        _ if !obstacle => Mode::GoToGoal,
        _ if !events.contains(Events::BLOCKED) => Mode::Blended,
        _ => {
            let side = if events.contains(Events::SLIDING_LEFT) {
                Some(Side::Left)
            } else if events.contains(Events::SLIDING_RIGHT) {
                Some(Side::Right)
            } else {
                None
            };
            match side {
                Some(side) => Mode::FollowWall(WallState::new(side, entry_progress)),
                None => Mode::AvoidObstacles,
            }
        }
    }
}

/// Runs the transition table with the Zeno guard and keeps the tallies.
///
/// A mode is held for at least `min_dwell` ticks before a transition, except into unsafe,
/// double-unsafe or at-goal, which are never delayed. A followed wall unseen for
/// `wall_lost_ticks` ticks in a row raises [`Events::WALL_LOST`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Supervisor {
    mode: Mode,
    ticks_in_mode: u32,
    min_dwell: u32,
    wall_lost_ticks: u32,
    switches: u32,
    /// The best distance to the current goal seen so far, m.
    best_dist: f32,
}

impl Supervisor {
    /// A supervisor starting in go-to-goal.
    pub const fn new(min_dwell: u32, wall_lost_ticks: u32) -> Self {
        Self {
            mode: Mode::GoToGoal,
            ticks_in_mode: 0,
            min_dwell,
            wall_lost_ticks,
            switches: 0,
            best_dist: f32::INFINITY,
        }
    }

    /// The current mode.
    pub const fn mode(&self) -> &Mode {
        &self.mode
    }

    /// Behavior changes so far.
    pub const fn switches(&self) -> u32 {
        self.switches
    }

    /// Whether the progress event (eq. 14) holds at distance `dist_to_goal` with margin
    /// `epsilon`; only ever while following a wall.
    ///
    /// `d_p` is the best distance to this goal seen before the wall was entered, so a robot
    /// can only leave a wall nearer the goal than it has ever been: it cannot circle an
    /// obstacle forever between two leave points (the Bug algorithms' argument).
    pub fn progress(&self, dist_to_goal: f32, epsilon: f32) -> bool {
        self.mode.wall().is_some_and(|wall| dist_to_goal <= wall.progress_dist - epsilon)
    }

    /// Forgets the progress record of the old goal when the target changes to a new one
    /// `dist_to_goal` m away; a wall being followed measures progress from here on.
    pub fn retarget(&mut self, dist_to_goal: f32) {
        self.best_dist = dist_to_goal;
        if let Some(wall) = self.mode.wall_mut() {
            wall.progress_dist = dist_to_goal;
        }
    }

    /// Advances one tick with this tick's events (adding [`Events::WALL_LOST`] when due);
    /// returns the transition taken, if any.
    pub fn update(&mut self, events: &mut Events, dist_to_goal: f32) -> Option<Transition> {
        self.ticks_in_mode = self.ticks_in_mode.saturating_add(1);
        if dist_to_goal < self.best_dist {
            self.best_dist = dist_to_goal;
        }
        if let Mode::FollowWall(wall) = &mut self.mode {
            wall.unseen_ticks = if events.contains(Events::WALL_UNSEEN) {
                wall.unseen_ticks.saturating_add(1)
            } else {
                0
            };
            if wall.unseen_ticks >= self.wall_lost_ticks {
                events.insert(Events::WALL_LOST);
            }
        }
        let next = transition(&self.mode, *events, self.best_dist);
        let (from, to) = (self.mode.behavior(), next.behavior());
        if from == to {
            return None;
        }
        let urgent = matches!(next, Mode::Unsafe(_) | Mode::DoubleUnsafe(_) | Mode::AtGoal);
        if !urgent && self.ticks_in_mode < self.min_dwell {
            return None;
        }
        self.mode = next;
        self.ticks_in_mode = 0;
        self.switches = self.switches.saturating_add(1);
        Some(Transition { from, to })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WALL_AHEAD: Events =
        Events::AT_OBSTACLE.union(Events::SLIDING_RIGHT).union(Events::BLOCKED);

    #[test]
    fn table() {
        use Mode::*;
        let fw = |side| FollowWall(WallState::new(side, 5.0));
        let blocked = Events::AT_OBSTACLE | Events::BLOCKED;
        let cases: [(Mode, Events, Mode); 18] = [
            (GoToGoal, Events::empty(), GoToGoal),
            (GoToGoal, Events::AT_GOAL | Events::UNSAFE, AtGoal),
            (GoToGoal, Events::AT_OBSTACLE | Events::CLEAR_SHOT, Blended),
            (GoToGoal, Events::AT_OBSTACLE | Events::SLIDING_RIGHT, Blended),
            (GoToGoal, WALL_AHEAD, fw(Side::Right)),
            (GoToGoal, blocked | Events::SLIDING_LEFT, fw(Side::Left)),
            (GoToGoal, blocked, AvoidObstacles),
            (fw(Side::Right), Events::WALL_LOST | Events::AT_OBSTACLE, Blended),
            (fw(Side::Right), Events::WALL_LOST, GoToGoal),
            (Blended, Events::UNSAFE | Events::DOUBLE_UNSAFE, DoubleUnsafe(None)),
            (fw(Side::Left), Events::UNSAFE, Unsafe(Some(WallState::new(Side::Left, 5.0)))),
            (Unsafe(Some(WallState::new(Side::Left, 5.0))), Events::AT_OBSTACLE, fw(Side::Left)),
            (Unsafe(None), Events::AT_OBSTACLE | Events::CLEAR_SHOT, Blended),
            (fw(Side::Left), Events::AT_OBSTACLE | Events::SLIDING_RIGHT, fw(Side::Left)),
            (fw(Side::Left), Events::PROGRESS, fw(Side::Left)),
            (fw(Side::Left), Events::PROGRESS | Events::CLEAR_SHOT, GoToGoal),
            (fw(Side::Left), Events::PROGRESS | Events::CLEAR_SHOT | Events::AT_OBSTACLE, Blended),
            (AtGoal, Events::empty(), AtGoal),
        ];
        for (from, events, to) in cases {
            assert_eq!(transition(&from, events, 5.0), to, "{from:?} + {events:?}");
        }
    }

    #[test]
    fn behavior_names_round_trip() {
        for b in Behavior::ALL {
            assert_eq!(Behavior::from_name(b.name()), Some(b));
        }
        assert_eq!(Behavior::from_name("dancing"), None);
    }

    #[test]
    fn every_event_has_a_name() {
        let all = Events::NAMES.iter().fold(Events::empty(), |acc, (e, _)| acc | *e);
        assert_eq!(all, Events::all());
        let mut names = (Events::AT_OBSTACLE | Events::BLOCKED).names();
        assert_eq!(
            (names.next(), names.next(), names.next()),
            (Some("at-obstacle"), Some("blocked"), None)
        );
    }

    #[test]
    fn dwell_holds_ordinary_switches_but_not_unsafe() {
        let mut s = Supervisor::new(3, 100);
        assert!(s.update(&mut WALL_AHEAD.clone(), 4.0).is_none(), "held for dwell");
        assert!(s.update(&mut WALL_AHEAD.clone(), 4.0).is_none());
        let t = s.update(&mut WALL_AHEAD.clone(), 4.0).expect("dwell elapsed");
        assert_eq!(t, Transition { from: Behavior::GoToGoal, to: Behavior::FollowWallRight });
        let t = s.update(&mut Events::UNSAFE.clone(), 4.0).expect("unsafe is never delayed");
        assert_eq!(t.to, Behavior::Unsafe);
        assert_eq!(s.switches(), 2);
    }

    #[test]
    fn progress_is_measured_from_the_best_distance() {
        let mut s = Supervisor::new(0, 100);
        s.update(&mut WALL_AHEAD.clone(), 4.0);
        assert!(!s.progress(3.95, 0.1));
        assert!(s.progress(3.9, 0.1));
        // Leave the wall at 3.5 m, come back to it at 3.8 m: progress is still counted from 3.5.
        s.update(&mut (Events::PROGRESS | Events::CLEAR_SHOT), 3.5);
        assert_eq!(s.mode().behavior(), Behavior::GoToGoal);
        s.update(&mut WALL_AHEAD.clone(), 3.8);
        assert!(!s.progress(3.5, 0.1));
        assert!(s.progress(3.4, 0.1));
    }

    #[test]
    fn retarget_resets_progress() {
        let mut s = Supervisor::new(0, 100);
        s.update(&mut WALL_AHEAD.clone(), 4.0);
        s.retarget(7.0);
        assert!(!s.progress(6.95, 0.1));
        assert!(s.progress(6.9, 0.1));
    }

    #[test]
    fn at_goal_is_absorbing() {
        let mut s = Supervisor::new(3, 100);
        s.update(&mut Events::AT_GOAL.clone(), 0.0);
        assert!(s.update(&mut Events::UNSAFE.clone(), 0.0).is_none());
        assert_eq!(s.mode().behavior(), Behavior::AtGoal);
    }

    #[test]
    fn a_wall_unseen_long_enough_is_lost() {
        let mut s = Supervisor::new(0, 3);
        s.update(&mut WALL_AHEAD.clone(), 4.0);
        for _ in 0..2 {
            let mut e = Events::WALL_UNSEEN;
            assert!(s.update(&mut e, 4.0).is_none());
            assert!(!e.contains(Events::WALL_LOST));
        }
        // Seen again: the count starts over.
        s.update(&mut Events::empty(), 4.0);
        for _ in 0..2 {
            s.update(&mut Events::WALL_UNSEEN.clone(), 4.0);
        }
        let mut e = Events::WALL_UNSEEN;
        let t = s.update(&mut e, 4.0).expect("lost");
        assert!(e.contains(Events::WALL_LOST));
        assert_eq!(t.to, Behavior::GoToGoal);
    }
}
