//! The event-driven hybrid automaton of section 3.2.2: events (eqs. 13-15), the modes the robot
//! can be in, a pure transition table, and a supervisor that adds the minimum-dwell guard.

mod events;
mod mode;
mod supervisor;

pub use events::Events;
pub use mode::{
    Behavior, BlockReason, Blockage, EscapeStage, EscapeState, Mode, Transition, WallState,
};
pub(crate) use supervisor::Supervisor;

use crate::geometry::Side;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Vec2;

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
