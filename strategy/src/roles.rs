//! Player roles (thesis §5.2, "player states") and which roles each game state needs.

use crate::referee::{GameState, Side, Upcoming};

/// Position within a group of defenders or blockers, as seen from our goal looking at
/// the ball.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Slot {
    /// Left of the ball–goal line.
    Left,
    /// On the ball–goal line.
    Middle,
    /// Right of the ball–goal line.
    Right,
}

/// A player role.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    /// Protects the goal from inside the defense area.
    Goalkeeper,
    /// Defender on the defense-area boundary.
    Defender(Slot),
    /// Ball blocker on the circle `X` cm around the ball.
    BallBlocker(Slot),
    /// The attacker at the ball: shoots or passes.
    BallFollower,
    /// Waits at a receiving position; the index orders several waiters.
    BallWaiter(u8),
    /// Marks a dangerous opponent; the index orders several markers.
    DangerousRobotBlocker(u8),
    /// Carries the ball to the ball placement position.
    BallPlacer,
    /// Stands still (halt).
    Halted,
}

/// Slots for a group of `k` robots, left to right.
pub(crate) fn slots(k: usize) -> &'static [Slot] {
    match k {
        0 => &[],
        1 => &[Slot::Middle],
        2 => &[Slot::Left, Slot::Right],
        _ => &[Slot::Left, Slot::Middle, Slot::Right],
    }
}

#[derive(Clone, Copy)]
enum Pick {
    Follower,
    Defender,
    Blocker,
    Waiter,
    Marker,
    Placer,
}

/// The roles needed in `state` (with `upcoming` from `next_command`) for `robots` robots
/// of ours on the field, in order of priority: with fewer robots the list is cut from the
/// end. The goalkeeper comes first whenever there is a robot. The result has exactly
/// `robots` entries.
///
/// Running play with 6 robots: goalkeeper, follower, two defenders, a waiter and a marker;
/// with 11: goalkeeper, follower, three defenders, three waiters and three markers. In stop
/// and opponent set pieces three blockers take the place of the follower.
pub fn roles_for(state: &GameState, upcoming: Option<Upcoming>, robots: usize) -> Vec<Role> {
    use Pick::*;
    if robots == 0 {
        return Vec::new();
    }
    if matches!(state, GameState::Halt) {
        return vec![Role::Halted; robots];
    }
    let we_kick_next = matches!(
        upcoming,
        Some(
            Upcoming::FreeKick(Side::Us)
                | Upcoming::Kickoff(Side::Us)
                | Upcoming::Penalty(Side::Us)
        )
    );
    // Field-player picks in priority order; repeated patterns fill big teams.
    let attack: &[Pick] =
        &[Follower, Defender, Defender, Waiter, Marker, Defender, Waiter, Marker, Waiter, Marker];
    let guard: &[Pick] =
        &[Blocker, Defender, Defender, Blocker, Blocker, Defender, Marker, Marker, Waiter, Waiter];
    let placing: &[Pick] =
        &[Placer, Defender, Defender, Waiter, Marker, Defender, Waiter, Marker, Waiter, Marker];
    let penalty: &[Pick] =
        &[Follower, Waiter, Waiter, Waiter, Waiter, Waiter, Waiter, Waiter, Waiter, Waiter];
    let defend_penalty: &[Pick] = &[Waiter; 10];
    let picks: &[Pick] = match state {
        GameState::Running
        | GameState::FreeKick(Side::Us)
        | GameState::PrepareKickoff(Side::Us)
        | GameState::Kickoff(Side::Us) => attack,
        GameState::Stop | GameState::Timeout if we_kick_next => attack,
        GameState::BallPlacement(Side::Us, _) => placing,
        GameState::PreparePenalty(Side::Us) | GameState::Penalty(Side::Us) => penalty,
        GameState::PreparePenalty(Side::Them) | GameState::Penalty(Side::Them) => defend_penalty,
        _ => guard,
    };
    let field = robots - 1;
    let mut chosen: Vec<Pick> = (0..field).map(|i| picks[i % picks.len()]).collect();
    // Beyond ten field players (not in the rules) repeat waiters.
    for p in chosen.iter_mut().skip(picks.len()) {
        *p = Waiter;
    }
    let count = |k: fn(&Pick) -> bool| chosen.iter().filter(|p| k(p)).count();
    let defenders = count(|p| matches!(p, Defender));
    let blockers = count(|p| matches!(p, Blocker));
    let (mut d, mut b, mut w, mut m) = (0usize, 0usize, 0u8, 0u8);
    let def_slots = slots(defenders.min(3));
    let blk_slots = slots(blockers.min(3));
    let mut out = vec![Role::Goalkeeper];
    for p in chosen {
        out.push(match p {
            Follower => Role::BallFollower,
            Placer => Role::BallPlacer,
            Defender if d < def_slots.len() => {
                d += 1;
                Role::Defender(def_slots[d - 1])
            }
            Blocker if b < blk_slots.len() => {
                b += 1;
                Role::BallBlocker(blk_slots[b - 1])
            }
            Marker => {
                m += 1;
                Role::DangerousRobotBlocker(m - 1)
            }
            _ => {
                w += 1;
                Role::BallWaiter(w - 1)
            }
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point2;

    #[test]
    fn six_and_eleven_robot_teams() {
        let six = roles_for(&GameState::Running, None, 6);
        assert_eq!(
            six,
            vec![
                Role::Goalkeeper,
                Role::BallFollower,
                Role::Defender(Slot::Left),
                Role::Defender(Slot::Right),
                Role::BallWaiter(0),
                Role::DangerousRobotBlocker(0),
            ]
        );
        let eleven = roles_for(&GameState::Running, None, 11);
        assert_eq!(eleven.len(), 11);
        for s in [Slot::Left, Slot::Middle, Slot::Right] {
            assert!(eleven.contains(&Role::Defender(s)));
        }
        let stop = roles_for(&GameState::Stop, None, 6);
        for s in [Slot::Left, Slot::Middle, Slot::Right] {
            assert!(stop.contains(&Role::BallBlocker(s)));
        }
        assert!(!stop.contains(&Role::BallFollower));
    }

    #[test]
    fn every_state_and_size_gives_distinct_roles() {
        let states = [
            GameState::Halt,
            GameState::Stop,
            GameState::Timeout,
            GameState::Running,
            GameState::PrepareKickoff(Side::Us),
            GameState::PrepareKickoff(Side::Them),
            GameState::Kickoff(Side::Us),
            GameState::Kickoff(Side::Them),
            GameState::PreparePenalty(Side::Us),
            GameState::PreparePenalty(Side::Them),
            GameState::Penalty(Side::Us),
            GameState::Penalty(Side::Them),
            GameState::FreeKick(Side::Us),
            GameState::FreeKick(Side::Them),
            GameState::BallPlacement(Side::Us, Point2::origin()),
            GameState::BallPlacement(Side::Them, Point2::origin()),
        ];
        for s in states {
            for n in 0..=12 {
                let roles = roles_for(&s, Some(Upcoming::FreeKick(Side::Us)), n);
                assert_eq!(roles.len(), n);
                if s != GameState::Halt {
                    let mut sorted = roles.clone();
                    sorted.sort();
                    sorted.dedup();
                    assert_eq!(sorted.len(), n, "{s:?} {n}: {roles:?}");
                    if n > 0 {
                        assert_eq!(roles[0], Role::Goalkeeper);
                    }
                }
            }
        }
    }

    #[test]
    fn missing_robots_drop_low_priority_roles() {
        let three = roles_for(&GameState::Running, None, 3);
        assert_eq!(three, vec![Role::Goalkeeper, Role::BallFollower, Role::Defender(Slot::Middle)]);
        let two = roles_for(&GameState::Stop, None, 2);
        assert_eq!(two, vec![Role::Goalkeeper, Role::BallBlocker(Slot::Middle)]);
    }
}
