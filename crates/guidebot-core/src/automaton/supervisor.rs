//! The supervisor: the transition table run with the minimum-dwell guard.

use super::{Entries, Events, Mode, Transition, transition};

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
