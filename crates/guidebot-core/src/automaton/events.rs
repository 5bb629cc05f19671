//! The automaton's events (eqs. 13-15 and the navigator's own), one bit each.

use bitflags::bitflags;

use crate::geometry::Side;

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
