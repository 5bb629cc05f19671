//! A look-ahead for going to the goal through clutter: an A* search, over a small grid round
//! the robot drawn from the obstacle memory, for the shortest way to the goal — or, when the
//! goal lies beyond the grid, to the grid's edge and then straight on to it (VFH*'s and
//! TangentBug's idea: steer by where a way leads, not only by which lane is free now).
//!
//! The grid lives on the stack for the one call (about 7 KiB) and nothing of it is kept: the
//! navigator keeps the answer, a point to head for.

use heapless::binary_heap::{BinaryHeap, Min};

use crate::geometry::{Side, Vec2, length};
use crate::math;

/// Cells along each side of the grid.
const SIDE: usize = 32;
/// Cells in the grid.
const CELLS: usize = SIDE * SIDE;
/// Width of a cell, m.
pub(crate) const CELL: f32 = 0.1;
/// Half the grid's width: it reaches this far from the robot each way, m.
pub(crate) const REACH: f32 = SIDE as f32 * CELL / 2.0;
/// Cells within this much more than the clearance of an obstacle cost more to cross, so a
/// way keeps to the middle of a gap rather than grazing one side of it, m.
const NEAR: f32 = 0.12;
/// What crossing such a cell adds, in tenths of the step's cost.
const NEAR_COST: u32 = 5;
/// Cost units per metre (a straight step between cells costs 10, a diagonal one 14).
const PER_METRE: f32 = 100.0;
/// How many cells the search may have waiting at once; a search that needs more gives up.
const OPEN: usize = 1024;
/// Bits of a search entry that hold the cell's index.
const INDEX_BITS: u32 = 10;
const INDEX_MASK: u32 = (1 << INDEX_BITS) - 1;
/// The largest estimate an entry holds (about 40 km): a goal farther counts as that far.
const MAX_ESTIMATE: u32 = (u32::MAX >> INDEX_BITS) / 2;

// Every cell's index fits its bits, and a way across the grid fits a cell's `u16` cost.
const _: () = assert!(CELLS <= 1 << INDEX_BITS && (CELLS as u32) * 14 < u16::MAX as u32);

// The eight neighbours of a cell, (di, dj, cost): straight steps cost 10, diagonal 14.
const NEIGHBOURS: [(i32, i32, u32); 8] = [
    (1, 0, 10),
    (-1, 0, 10),
    (0, 1, 10),
    (0, -1, 10),
    (1, 1, 14),
    (1, -1, 14),
    (-1, 1, 14),
    (-1, -1, 14),
];

/// The look-ahead's answer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Way {
    /// A point on the way, about `lookahead` m along it, robot frame.
    pub towards: Vec2,
    /// Length of the way: along the grid to its edge (or the goal), then straight to the
    /// goal, m.
    pub length: f32,
    /// How far from the goal the way's part in the grid ends, m (0 when it ends at the goal).
    pub reach: f32,
}

/// The shortest way from the robot (the origin) to `goal` (robot frame) that keeps
/// `clearance` m from every point of `obstacles` (robot frame) within the grid, or `None` if
/// the obstacles wall the robot in.
///
/// Cells nothing is known of are free. The robot's own cell is free whatever is near, so a
/// robot pressed against something can still find the way out. With a `side`, the cells on
/// that side of the line to the goal cost a fifth less than the others, so of two ways round
/// an obstacle about as long, the search keeps to the one taken before.
pub(crate) fn find_way(
    obstacles: &[Vec2],
    goal: Vec2,
    clearance: f32,
    lookahead: f32,
    side: Option<Side>,
) -> Option<Way> {
    if !(goal.x.is_finite() && goal.y.is_finite()) {
        return None;
    }
    let (blocked, near) = inflate(obstacles, clearance);
    let start = cell_of(Vec2::zeros())?;
    let goal_cell = cell_of(goal);
    // Heuristic: the straight distance from a cell's centre to the goal, in cost units.
    let to_goal = |cell: usize| -> u32 {
        let d = length(goal - centre(cell)) * PER_METRE;
        if d.is_finite() { d.min(MAX_ESTIMATE as f32) as u32 } else { MAX_ESTIMATE }
    };
    let mut cost = [u16::MAX; CELLS];
    let mut parent = [u8::MAX; CELLS];
    // Each entry is the estimate shifted left past the cell's index, so the least estimate
    // comes first.
    let mut open: BinaryHeap<u32, Min, OPEN> = BinaryHeap::new();
    cost[start] = 0;
    open.push(key(to_goal(start), start)).ok()?;
    while let Some(entry) = open.pop() {
        let (estimate, cell) = (entry >> INDEX_BITS, (entry & INDEX_MASK) as usize);
        let here = u32::from(cost[cell]);
        if estimate > here + to_goal(cell) {
            continue; // a stale entry: the cell was reached more cheaply since
        }
        let (i, j) = (cell % SIDE, cell / SIDE);
        let at_edge = i == 0 || j == 0 || i == SIDE - 1 || j == SIDE - 1;
        if Some(cell) == goal_cell || (goal_cell.is_none() && at_edge) {
            let reach = if Some(cell) == goal_cell { 0 } else { to_goal(cell) };
            return Some(Way {
                towards: point_along(&parent, &cost, cell, lookahead),
                length: estimate as f32 / PER_METRE,
                reach: reach as f32 / PER_METRE,
            });
        }
        for (k, &(di, dj, step)) in NEIGHBOURS.iter().enumerate() {
            let (ni, nj) = (i as i32 + di, j as i32 + dj);
            if !(0..SIDE as i32).contains(&ni) || !(0..SIDE as i32).contains(&nj) {
                continue;
            }
            let next = nj as usize * SIDE + ni as usize;
            if is_set(&blocked, next) && Some(next) != goal_cell {
                continue;
            }
            let off_side = side
                .is_some_and(|side| crate::geometry::cross(goal, centre(next)) * side.sign() < 0.0);
            let mut reached = here + if off_side { step + step / 4 } else { step };
            if is_set(&near, next) {
                reached += step * NEAR_COST / 10;
            }
            if reached < u32::from(cost[next]) {
                cost[next] = reached as u16;
                parent[next] = k as u8;
                if open.push(key(reached + to_goal(next), next)).is_err() {
                    return None;
                }
            }
        }
    }
    None
}

/// A search entry: the estimate, then the cell.
fn key(estimate: u32, cell: usize) -> u32 {
    (estimate.min(MAX_ESTIMATE) << INDEX_BITS) | cell as u32
}

/// The cells within `clearance` of any obstacle, and those within [`NEAR`] more, a bit each.
fn inflate(obstacles: &[Vec2], clearance: f32) -> ([u32; SIDE], [u32; SIDE]) {
    let mut blocked = [0u32; SIDE];
    let mut near = [0u32; SIDE];
    let clearance = if clearance.is_finite() { clearance.max(0.0) } else { 0.0 };
    let soft = clearance + NEAR;
    let reach = (soft / CELL) as i32 + 1;
    for p in obstacles {
        let Some(cell) = cell_of(*p) else { continue };
        let (ci, cj) = ((cell % SIDE) as i32, (cell / SIDE) as i32);
        for dj in -reach..=reach {
            for di in -reach..=reach {
                let (i, j) = (ci + di, cj + dj);
                if !(0..SIDE as i32).contains(&i) || !(0..SIDE as i32).contains(&j) {
                    continue;
                }
                let index = j as usize * SIDE + i as usize;
                let d2 = (centre(index) - p).norm_squared();
                if d2 <= clearance * clearance {
                    blocked[j as usize] |= 1 << i;
                } else if d2 <= soft * soft {
                    near[j as usize] |= 1 << i;
                }
            }
        }
    }
    // The robot's own cell is always free: it is where the way starts.
    if let Some(start) = cell_of(Vec2::zeros()) {
        blocked[start / SIDE] &= !(1 << (start % SIDE));
    }
    (blocked, near)
}

fn is_set(bits: &[u32; SIDE], cell: usize) -> bool {
    bits[cell / SIDE] & (1 << (cell % SIDE)) != 0
}

/// The cell holding a point (robot frame), if the grid reaches it.
fn cell_of(p: Vec2) -> Option<usize> {
    let (fi, fj) = (math::floor((p.x + REACH) / CELL), math::floor((p.y + REACH) / CELL));
    let inside = |f: f32| f >= 0.0 && f < SIDE as f32;
    (inside(fi) && inside(fj)).then(|| fj as usize * SIDE + fi as usize)
}

/// The centre of a cell, robot frame.
fn centre(cell: usize) -> Vec2 {
    let (i, j) = ((cell % SIDE) as f32, (cell / SIDE) as f32);
    Vec2::new((i + 0.5) * CELL - REACH, (j + 0.5) * CELL - REACH)
}

/// Walking back from `end` along the parents, the first cell no farther than `lookahead` from
/// the start along the way; its centre.
fn point_along(parent: &[u8; CELLS], cost: &[u16; CELLS], end: usize, lookahead: f32) -> Vec2 {
    let limit = (lookahead.max(0.0) * PER_METRE).min(f32::from(u16::MAX)) as u16;
    let mut cell = end;
    // A way is at most one visit per cell long.
    for _ in 0..CELLS {
        if cost[cell] <= limit {
            break;
        }
        let Some(&(di, dj, _)) = NEIGHBOURS.get(usize::from(parent[cell])) else { break };
        let (i, j) = ((cell % SIDE) as i32 - di, (cell / SIDE) as i32 - dj);
        cell = j as usize * SIDE + i as usize;
    }
    centre(cell)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn in_the_open_the_way_is_straight() {
        let way = find_way(&[], Vec2::new(5.0, 0.0), 0.25, 0.7, None).expect("open");
        assert!(way.towards.x > 0.5 && way.towards.y.abs() < 0.1, "{way:?}");
        assert!((way.length - 5.0).abs() < 0.2, "{way:?}");
        let near = find_way(&[], Vec2::new(0.8, 0.8), 0.25, 0.7, None).expect("open");
        assert!(near.towards.x > 0.3 && near.towards.y > 0.3);
    }

    #[test]
    fn a_wall_ahead_is_gone_round_through_its_gap() {
        // A wall across the way at x = 1 from y = -1.6 to 0.5; the gap is on the left.
        let wall: heapless::Vec<Vec2, 64> =
            (0..43).map(|k| Vec2::new(1.0, -1.6 + 0.05 * k as f32)).collect();
        let way = find_way(&wall, Vec2::new(4.0, 0.0), 0.25, 0.7, None).expect("round the end");
        assert!(way.towards.y > 0.2, "heads for the gap: {way:?}");
        assert!(way.length > 4.0);
    }

    #[test]
    fn of_two_ways_about_as_long_the_side_taken_before_is_kept() {
        // A post dead ahead: either way round is as short.
        let post: heapless::Vec<Vec2, 16> = (0..12)
            .map(|k| {
                let a = k as f32 * core::f32::consts::TAU / 12.0;
                Vec2::new(1.0 + 0.1 * math::cos(a), 0.1 * math::sin(a))
            })
            .collect();
        let goal = Vec2::new(4.0, 0.0);
        let left = find_way(&post, goal, 0.25, 0.7, Some(Side::Left)).expect("round");
        let right = find_way(&post, goal, 0.25, 0.7, Some(Side::Right)).expect("round");
        assert!(left.towards.y > 0.05 && right.towards.y < -0.05, "{left:?} {right:?}");
    }

    #[test]
    fn a_way_through_a_gap_keeps_to_its_middle() {
        // Two posts 0.8 m apart at x = 1, the goal beyond them off to the right: the shortest
        // way passes the gap at y = -0.17, grazing the right-hand post (0.23 m from it); the
        // way taken passes within 5 cm of the middle, where no cell costs more.
        let posts: heapless::Vec<Vec2, 8> =
            [Vec2::new(1.0, 0.4), Vec2::new(1.0, -0.4)].into_iter().collect();
        let way = find_way(&posts, Vec2::new(2.0, -0.6), 0.23, 1.0, None).expect("through");
        assert!((way.towards.x - 1.0).abs() < 0.1 && way.towards.y > -0.08, "{way:?}");
    }

    #[test]
    fn walled_in_there_is_no_way() {
        let ring: heapless::Vec<Vec2, 128> = (0..100)
            .map(|k| {
                let a = k as f32 * core::f32::consts::TAU / 100.0;
                Vec2::new(math::cos(a), math::sin(a)) * 0.8
            })
            .collect();
        assert_eq!(find_way(&ring, Vec2::new(4.0, 0.0), 0.25, 0.7, None), None);
        assert_eq!(find_way(&[], Vec2::new(f32::NAN, 0.0), 0.25, 0.7, None), None);
    }
}
