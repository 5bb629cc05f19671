//! The event-driven hybrid automaton of section 3.2.2: events (eqs. 13-15), the modes the robot
//! can be in, a pure transition table, and a supervisor that adds the minimum-dwell guard.

use bitflags::bitflags;

use crate::geometry::{Side, Vec2};

bitflags! {
    /// The events that fired in one tick.
    #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
    #[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
    pub struct Events: u32 {
        /// AGE (eq. 13): within `d_0` of the final goal.
        const AT_GOAL = 1 << 0;
        /// AOE: something is nearer the footprint than its zone's at-obstacle range.
        const AT_OBSTACLE = 1 << 1;
        /// PE (eq. 14, read as TangentBug does): while following a boundary, the free way
        /// towards the goal reaches a point `ε` nearer the goal than any point of the
        /// boundary followed so far.
        const PROGRESS = 1 << 2;
        /// SE (eq. 15): the boundary ahead is to be followed on the left.
        const SLIDING_LEFT = 1 << 3;
        /// SE (eq. 15): the boundary ahead is to be followed on the right.
        const SLIDING_RIGHT = 1 << 4;
        /// UE: something is nearer the footprint than its zone's unsafe range.
        const UNSAFE = 1 << 5;
        /// DUE: something is nearer the footprint than its zone's double-unsafe range.
        const DOUBLE_UNSAFE = 1 << 6;
        /// Guard: the lane towards the goal is free for `clear_distance` (or to the goal) and,
        /// while following, the goal lies on the free side of the boundary, so leaving will
        /// not drive back into it.
        const CLEAR_SHOT = 1 << 7;
        /// An intermediary waypoint was passed this tick.
        const WAYPOINT = 1 << 8;
        /// Guard: the lane towards the goal is not clear and the look-ahead finds no way round,
        /// or its way has grown longer than the shortest seen (TangentBug's local minimum), or
        /// the robot has headed for the goal for a long while without getting nearer: going
        /// on means following the boundary.
        const BLOCKED = 1 << 9;
        /// While following: nothing of the boundary is remembered near enough this tick.
        const WALL_UNSEEN = 1 << 10;
        /// While following: the boundary has gone unseen for `wall_lost_ticks` ticks running.
        const WALL_LOST = 1 << 11;
        /// Held at rest at the start while the compass offset is averaged.
        const CALIBRATING = 1 << 12;
        /// While following: back where the boundary was met, having gone round it without a
        /// leave (Bug1's test).
        const LOOPED = 1 << 13;
        /// No net progress for `stall_time`: the robot is stuck or dithering.
        const STUCK = 1 << 14;
        /// The escape manoeuvre is done.
        const ESCAPED = 1 << 15;
        /// Escapes have not got the robot anywhere for long enough: it gives up.
        const GIVE_UP = 1 << 16;
    }
}

impl Events {
    /// The kebab-case name of every event, in bit order.
    pub const NAMES: [(Events, &'static str); 17] = [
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
        (Events::LOOPED, "looped"),
        (Events::STUCK, "stuck"),
        (Events::ESCAPED, "escaped"),
        (Events::GIVE_UP, "give-up"),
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

/// What a transition needs besides the events: the states it may enter, prepared by the
/// navigator only when the events call for them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Entries {
    /// The boundary to follow if one is entered (its side is the sliding event's).
    pub wall: WallState,
    /// The escape to run if the robot is stuck.
    pub escape: EscapeState,
    /// What to report if the navigator gives up.
    pub blockage: Blockage,
}

/// The transition table: the mode that follows `mode` given this tick's events.
///
/// In priority order: blocked and at-goal are final; then give-up; an escape runs until it is
/// done, and stuck starts one; then double-unsafe and unsafe (both remember a wall being
/// followed).
/// When following a wall (or after an interruption of it), leave it on progress with a clear
/// shot or once it is lost, and when it was gone round without a leave follow it the other
/// way, or give up (unreachable) if that was the second way round. Otherwise an obstacle that
/// blocks the goal is followed on the sliding side (avoided when no side slides), one that
/// does not is blended past, and free space is go-to-goal.
pub fn transition(mode: &Mode, events: Events, entries: &Entries) -> Mode {
    if mode.is_final() {
        return *mode;
    }
    if events.contains(Events::AT_GOAL) {
        return Mode::AtGoal;
    }
    if events.contains(Events::GIVE_UP) {
        return Mode::Blocked(entries.blockage);
    }
    // An escape runs to its end: the motion guard keeps it clear of what is near, and what
    // is near is what it escapes from.
    if let Mode::Escape(escape) = mode
        && !events.contains(Events::ESCAPED)
    {
        return Mode::Escape(*escape);
    }
    if events.contains(Events::STUCK) && !matches!(mode, Mode::Escape(_)) {
        return Mode::Escape(EscapeState { wall: mode.wall(), ..entries.escape });
    }
    if events.contains(Events::DOUBLE_UNSAFE) {
        return Mode::DoubleUnsafe(mode.wall());
    }
    if events.contains(Events::UNSAFE) {
        return Mode::Unsafe(mode.wall());
    }
    let obstacle = events.contains(Events::AT_OBSTACLE);
    let free = if obstacle { Mode::Blended } else { Mode::GoToGoal };
    match mode.wall() {
        Some(wall) if events.contains(Events::LOOPED) => {
            if wall.turned {
                let reason = BlockReason::Unreachable;
                Mode::Blocked(Blockage { reason, ..entries.blockage })
            } else {
                Mode::FollowWall(wall.turned_back(entries.wall.hit))
            }
        }
        Some(wall) => {
            let leave = (events.contains(Events::PROGRESS) && events.contains(Events::CLEAR_SHOT))
                || events.contains(Events::WALL_LOST);
            if leave { free } else { Mode::FollowWall(wall) }
        }
        None if !obstacle => Mode::GoToGoal,
        None if !events.contains(Events::BLOCKED) => Mode::Blended,
        None => {
            let side = if events.contains(Events::SLIDING_LEFT) {
                Some(Side::Left)
            } else if events.contains(Events::SLIDING_RIGHT) {
                Some(Side::Right)
            } else {
                None
            };
            match side {
                Some(side) => Mode::FollowWall(WallState { side, ..entries.wall }),
                None => Mode::AvoidObstacles,
            }
        }
    }
}

/// Runs the transition table with the Zeno guard and keeps the tallies.
///
/// A mode is held for at least `min_dwell` ticks before a transition, except into unsafe,
/// double-unsafe, escape or a final mode, which are never delayed. A followed wall unseen for
/// `wall_lost_ticks` ticks in a row raises [`Events::WALL_LOST`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Supervisor {
    mode: Mode,
    ticks_in_mode: u32,
    min_dwell: u32,
    wall_lost_ticks: u32,
    switches: u32,
}

impl Supervisor {
    /// A supervisor starting in go-to-goal.
    pub(crate) const fn new(min_dwell: u32, wall_lost_ticks: u32) -> Self {
        Self { mode: Mode::GoToGoal, ticks_in_mode: 0, min_dwell, wall_lost_ticks, switches: 0 }
    }

    /// The current mode.
    pub(crate) const fn mode(&self) -> &Mode {
        &self.mode
    }

    /// The current mode, mutably: for the navigator's bookkeeping of the state it carries.
    pub(crate) fn mode_mut(&mut self) -> &mut Mode {
        &mut self.mode
    }

    /// Behavior changes so far.
    pub(crate) const fn switches(&self) -> u32 {
        self.switches
    }

    /// Starts the route again from go-to-goal (the tallies are kept).
    pub(crate) fn restart(&mut self) {
        self.mode = Mode::GoToGoal;
        self.ticks_in_mode = 0;
    }

    /// Advances one tick with this tick's events (adding [`Events::WALL_LOST`] when due);
    /// returns the transition taken, if any.
    pub(crate) fn update(&mut self, events: &mut Events, entries: &Entries) -> Option<Transition> {
        self.ticks_in_mode = self.ticks_in_mode.saturating_add(1);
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
        let next = transition(&self.mode, *events, entries);
        let (from, to) = (self.mode.behavior(), next.behavior());
        if next == self.mode {
            return None;
        }
        let urgent = matches!(
            next,
            Mode::Unsafe(_)
                | Mode::DoubleUnsafe(_)
                | Mode::Escape(_)
                | Mode::AtGoal
                | Mode::Blocked(_)
        ) || matches!(self.mode, Mode::Escape(_));
        // A change within one behavior (the wall followed the other way round keeps its
        // behavior only if the side is the same) is not a switch and not held back.
        if from == to {
            self.mode = next;
            return None;
        }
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

    fn wall(side: Side) -> WallState {
        WallState::new(side, Vec2::new(1.0, 2.0), 5.0)
    }

    fn entries() -> Entries {
        Entries {
            wall: wall(Side::Left),
            escape: EscapeState {
                stage: EscapeStage::Turn,
                heading: 0.5,
                travelled: 0.0,
                elapsed: 0.0,
                wall: None,
            },
            blockage: Blockage {
                reason: BlockReason::Boxed,
                position: Vec2::new(3.0, 4.0),
                target: 0,
            },
        }
    }

    #[test]
    fn table() {
        use Mode::*;
        let fw = |side| FollowWall(wall(side));
        let blocked = Events::AT_OBSTACLE | Events::BLOCKED;
        let escape = Escape(entries().escape);
        let escape_wall = Escape(EscapeState { wall: Some(wall(Side::Left)), ..entries().escape });
        let turned = FollowWall(wall(Side::Left).turned_back(Vec2::new(1.0, 2.0)));
        let unreachable =
            Blocked(Blockage { reason: BlockReason::Unreachable, ..entries().blockage });
        let cases: [(Mode, Events, Mode); 30] = [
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
            (fw(Side::Left), Events::UNSAFE, Unsafe(Some(wall(Side::Left)))),
            (Unsafe(Some(wall(Side::Left))), Events::AT_OBSTACLE, fw(Side::Left)),
            (Unsafe(None), Events::AT_OBSTACLE | Events::CLEAR_SHOT, Blended),
            (fw(Side::Left), Events::AT_OBSTACLE | Events::SLIDING_RIGHT, fw(Side::Left)),
            (fw(Side::Left), Events::PROGRESS, fw(Side::Left)),
            (fw(Side::Left), Events::PROGRESS | Events::CLEAR_SHOT, GoToGoal),
            (fw(Side::Left), Events::PROGRESS | Events::CLEAR_SHOT | Events::AT_OBSTACLE, Blended),
            // Gone round without a leave: the other way, then give up.
            (fw(Side::Left), Events::LOOPED, turned),
            (turned, Events::LOOPED | Events::PROGRESS, unreachable),
            // Stuck: escape, remembering the wall; the escape runs to its end.
            (Blended, Events::STUCK | Events::UNSAFE, escape),
            (fw(Side::Left), Events::STUCK, escape_wall),
            (escape, Events::DOUBLE_UNSAFE | Events::STUCK, escape),
            (escape, Events::ESCAPED | Events::UNSAFE, Unsafe(None)),
            (escape_wall, Events::ESCAPED | Events::AT_OBSTACLE, fw(Side::Left)),
            (escape, Events::ESCAPED, GoToGoal),
            (escape, Events::GIVE_UP, Blocked(entries().blockage)),
            (Blended, Events::GIVE_UP | Events::DOUBLE_UNSAFE, Blocked(entries().blockage)),
            (AtGoal, Events::empty(), AtGoal),
            (AtGoal, Events::GIVE_UP, AtGoal),
            (unreachable, Events::AT_GOAL, unreachable),
        ];
        for (from, events, to) in cases {
            assert_eq!(transition(&from, events, &entries()), to, "{from:?} + {events:?}");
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
        assert!(s.update(&mut WALL_AHEAD.clone(), &entries()).is_none(), "held for dwell");
        assert!(s.update(&mut WALL_AHEAD.clone(), &entries()).is_none());
        let t = s.update(&mut WALL_AHEAD.clone(), &entries()).expect("dwell elapsed");
        assert_eq!(t, Transition { from: Behavior::GoToGoal, to: Behavior::FollowWallRight });
        let t = s.update(&mut Events::UNSAFE.clone(), &entries()).expect("never delayed");
        assert_eq!(t.to, Behavior::Unsafe);
        assert_eq!(s.switches(), 2);
    }

    #[test]
    fn final_modes_are_absorbing() {
        let mut s = Supervisor::new(3, 100);
        s.update(&mut Events::AT_GOAL.clone(), &entries());
        assert!(s.update(&mut Events::UNSAFE.clone(), &entries()).is_none());
        assert_eq!(s.mode().behavior(), Behavior::AtGoal);
        let mut s = Supervisor::new(3, 100);
        s.update(&mut Events::GIVE_UP.clone(), &entries());
        assert!(s.update(&mut Events::AT_GOAL.clone(), &entries()).is_none());
        assert_eq!(s.mode().behavior(), Behavior::Blocked);
        assert!(s.mode().is_final());
    }

    #[test]
    fn a_wall_unseen_long_enough_is_lost() {
        let mut s = Supervisor::new(0, 3);
        s.update(&mut WALL_AHEAD.clone(), &entries());
        for _ in 0..2 {
            let mut e = Events::WALL_UNSEEN;
            assert!(s.update(&mut e, &entries()).is_none());
            assert!(!e.contains(Events::WALL_LOST));
        }
        // Seen again: the count starts over.
        s.update(&mut Events::empty(), &entries());
        for _ in 0..2 {
            s.update(&mut Events::WALL_UNSEEN.clone(), &entries());
        }
        let mut e = Events::WALL_UNSEEN;
        let t = s.update(&mut e, &entries()).expect("lost");
        assert!(e.contains(Events::WALL_LOST));
        assert_eq!(t.to, Behavior::GoToGoal);
    }
}
