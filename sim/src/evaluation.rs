//! Match evaluation against the simulator's truth: the estimator's position error at the
//! moment of control, and what became of each team's kicks.

use smallsize_types::Team;

use crate::field::in_defense_box;
use crate::{PhysicsWorld, Simulator};

/// A robot within this gap of another robot or a wall counts as in contact, m.
pub const CONTACT_GAP_M: f64 = 0.01;

/// The robots within [`CONTACT_GAP_M`] of another robot or a wall now: pushed or stopped
/// by something their commands do not know about.
pub fn robots_in_contact(world: &PhysicsWorld) -> impl Iterator<Item = (Team, u8)> + '_ {
    let r = world.params().robot.radius;
    let (robot_reach_sq, wall_reach_sq) =
        ((2.0 * r + CONTACT_GAP_M).powi(2), (r + CONTACT_GAP_M).powi(2));
    let robots: Vec<_> = world.robots().collect();
    let walls = world.walls();
    robots.clone().into_iter().filter_map(move |a| {
        let near_robot = robots.iter().any(|b| {
            (b.team != a.team || b.id != a.id)
                && (b.position - a.position).norm_squared() < robot_reach_sq
        });
        let near_wall = walls
            .iter()
            .any(|w| (w.closest_point(a.position) - a.position).norm_squared() < wall_reach_sq);
        (near_robot || near_wall).then_some((a.team, a.id))
    })
}

/// The team of the robot nearest to the ball if its centre is within `radius` (m) of the
/// ball's ground position: who has the ball now.
pub fn possession(world: &PhysicsWorld, radius: f64) -> Option<Team> {
    let ball = world.ball().position;
    world
        .robots()
        .map(|r| (r.team, (r.position - ball).norm()))
        .filter(|(_, d)| *d < radius)
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(team, _)| team)
}

/// Estimator figures over a match: position error at the moment of control, from the
/// simulator's true pose.
#[derive(Debug, Clone, Copy, Default)]
pub struct ErrorStats {
    sum_sq_compensated: f64,
    sum_sq_delayed: f64,
    samples: u64,
}

impl ErrorStats {
    /// Adds one robot-frame: squared errors of the compensated and the delayed pose, m².
    pub fn add(&mut self, compensated_sq: f64, delayed_sq: f64) {
        self.sum_sq_compensated += compensated_sq;
        self.sum_sq_delayed += delayed_sq;
        self.samples += 1;
    }
    /// Robot-frames counted.
    pub fn samples(&self) -> u64 {
        self.samples
    }
    /// RMS error of the compensated pose, m.
    pub fn rms_compensated(&self) -> f64 {
        (self.sum_sq_compensated / self.samples.max(1) as f64).sqrt()
    }
    /// RMS error of the raw (delayed) vision pose, m.
    pub fn rms_delayed(&self) -> f64 {
        (self.sum_sq_delayed / self.samples.max(1) as f64).sqrt()
    }
}

/// The estimator's error split by whether the robot's motion was predictable from its own
/// commands: every robot-frame lands in exactly one of the two.
#[derive(Debug, Clone, Copy, Default)]
pub struct EstimatorFigures {
    /// Robot-frames without a contact (robot–robot or robot–wall within
    /// [`CONTACT_GAP_M`], checked after every physics step) during the compensated window
    /// (the vision delay plus one frame).
    pub free: ErrorStats,
    /// Robot-frames with such a contact: the robot was pushed or stopped by something its
    /// commands do not know about, which no actuator model predicts.
    pub contact: ErrorStats,
}

impl EstimatorFigures {
    /// Both sets together.
    pub fn all(&self) -> ErrorStats {
        ErrorStats {
            sum_sq_compensated: self.free.sum_sq_compensated + self.contact.sum_sq_compensated,
            sum_sq_delayed: self.free.sum_sq_delayed + self.contact.sum_sq_delayed,
            samples: self.free.samples + self.contact.samples,
        }
    }
}

/// What became of one team's kicks in a match: each kick is followed until the next
/// touch of the ball, a goal or the next referee command.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct KickStats {
    /// Kicks fired.
    pub kicks: u32,
    /// Kicks whose ball left heading into the opponent's goal mouth.
    pub on_target: u32,
    /// Kicks that ended in a goal for the kicker's team.
    pub goals: u32,
    /// On-target kicks the opponent touched inside its defense area (the keeper's saves).
    pub saved: u32,
    /// Kicks an opponent touched outside its defense area (blocked or intercepted).
    pub intercepted: u32,
    /// Kicks a team-mate of the kicker touched next (passes received).
    pub received: u32,
}

impl std::fmt::Display for KickStats {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} kicks, {} on target, {} goals, {} saved by the keeper, {} intercepted, {} \
             received by a team-mate",
            self.kicks, self.on_target, self.goals, self.saved, self.intercepted, self.received
        )
    }
}

/// A kick being followed: the kicker's team index and whether it headed into the mouth.
#[derive(Debug, Clone, Copy)]
struct OpenKick {
    team: usize,
    id: u8,
    on_target: bool,
}

/// Follows kicks through the match for [`KickStats`].
#[derive(Debug, Default)]
pub struct KickTracker {
    stats: [KickStats; 2],
    open: Option<OpenKick>,
    score: (u32, u32),
    command_counter: u32,
}

impl KickTracker {
    /// A tracker that starts following kicks from the simulator's present state (its
    /// score and referee command are taken as the starting point).
    pub fn new(sim: &Simulator) -> Self {
        let referee = sim.referee();
        Self {
            score: (referee.score.blue, referee.score.yellow),
            command_counter: referee.command_counter,
            ..Self::default()
        }
    }

    /// The statistics so far, blue and yellow.
    pub fn stats(&self) -> [KickStats; 2] {
        self.stats
    }

    fn team_index(team: Team) -> usize {
        match team {
            Team::Blue => 0,
            Team::Yellow => 1,
        }
    }

    /// Reads one physics step's kicks, touches, the score and the referee command.
    pub fn step(&mut self, sim: &Simulator) {
        let referee = sim.referee();
        let score = (referee.score.blue, referee.score.yellow);
        if score != self.score {
            if let Some(k) = self.open.take() {
                let scored =
                    if k.team == 0 { score.0 > self.score.0 } else { score.1 > self.score.1 };
                if scored {
                    self.stats[k.team].goals += 1;
                }
            }
            self.score = score;
        }
        if referee.command_counter != self.command_counter {
            self.command_counter = referee.command_counter;
            self.open = None;
        }
        let world = sim.world();
        let field = &sim.config().field;
        let kicks = world.kicks();
        for &(team, id) in world.touches() {
            let Some(k) = self.open else { break };
            let t = Self::team_index(team);
            if kicks.iter().any(|e| e.team == team && e.id == id) || (t == k.team && id == k.id) {
                continue;
            }
            if t == k.team {
                self.stats[k.team].received += 1;
            } else {
                let p = world.robot(team, id).map(|r| r.position);
                let keeper_side = referee.side_of(team);
                if k.on_target && p.is_some_and(|p| in_defense_box(field, keeper_side, p, 0.1)) {
                    self.stats[k.team].saved += 1;
                } else {
                    self.stats[k.team].intercepted += 1;
                }
            }
            self.open = None;
        }
        for e in kicks {
            let t = Self::team_index(e.team);
            let ball = world.ball();
            let goal_x = referee.side_of(e.team).opposite().sign() * 0.5 * field.length();
            let dx = goal_x - ball.position.x;
            let on_target = ball.velocity.x * dx > 0.0 && {
                let y = ball.position.y + ball.velocity.y * dx / ball.velocity.x;
                y.abs() < field.goal_width() / 2.0
            };
            self.stats[t].kicks += 1;
            if on_target {
                self.stats[t].on_target += 1;
            }
            self.open = Some(OpenKick { team: t, id: e.id, on_target });
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::{Point2, Vector2};

    use super::*;
    use crate::{BallTruth, KickRequest, SimCommand, SimConfig, Teleport};

    /// A blue robot at `x` facing the yellow goal (`heading` off straight), the ball on
    /// its kicker face and a flat kick armed; optional blue team-mate or yellow robot 1 m
    /// ahead on the kick's line. Returns blue's statistics after 1 s.
    fn kick_once(heading: f64, mate_ahead: Option<Team>) -> KickStats {
        let mut sim = Simulator::with_teams(SimConfig::division_b(), 3, 0).unwrap();
        let sign = sim.referee().side_of(Team::Blue).opposite().sign();
        let theta = if sign > 0.0 { heading } else { std::f64::consts::PI + heading };
        let dir = Vector2::new(theta.cos(), theta.sin());
        let at = Point2::new(sign * 1.0, 0.0);
        sim.teleport(Teleport::Robot { team: Team::Blue, id: 0, position: at, orientation: theta })
            .unwrap();
        if let Some(team) = mate_ahead {
            let p = at + dir * 1.0;
            sim.teleport(Teleport::Robot { team, id: 1, position: p, orientation: theta }).unwrap();
        }
        sim.teleport(Teleport::Ball(BallTruth::at_rest(at + dir * (0.075 + 0.0215)))).unwrap();
        let mut cmd = SimCommand::velocity(Vector2::new(0.3, 0.0), 0.0);
        cmd.kick = Some(KickRequest::Flat { speed: 4.0 });
        sim.set_command(Team::Blue, 0, &cmd).unwrap();
        let mut tracker = KickTracker::new(&sim);
        while sim.time() < 1.0 {
            sim.step();
            tracker.step(&sim);
        }
        tracker.stats()[0]
    }

    #[test]
    fn kick_statistics_follow_each_kick_to_its_next_touch() {
        let straight = kick_once(0.0, None);
        assert_eq!((straight.kicks, straight.on_target), (1, 1), "{straight:?}");
        // 0.5 rad off from 3.5 m: the ray meets the goal line ~1.9 m from the centre.
        let wide = kick_once(0.5, None);
        assert_eq!((wide.kicks, wide.on_target), (1, 0), "{wide:?}");
        let pass = kick_once(0.0, Some(Team::Blue));
        assert_eq!((pass.kicks, pass.received, pass.intercepted), (1, 1, 0), "{pass:?}");
        let blocked = kick_once(0.0, Some(Team::Yellow));
        assert_eq!(
            (blocked.kicks, blocked.received, blocked.intercepted),
            (1, 0, 1),
            "{blocked:?}"
        );
    }

    #[test]
    fn contacts_and_possession_from_the_positions() {
        let field = smallsize_types::FieldGeometry::division_b();
        let mut world =
            PhysicsWorld::for_field(crate::PhysicsParams::default(), &field, 1).unwrap();
        let r = world.params().robot.radius;
        world.place_robot(Team::Blue, 0, Point2::new(0.0, 0.0), 0.0).unwrap();
        // Just inside the contact gap of blue 0, and one alone.
        world.place_robot(Team::Yellow, 1, Point2::new(2.0 * r + 0.005, 0.0), 0.0).unwrap();
        world.place_robot(Team::Yellow, 2, Point2::new(2.0, 1.0), 0.0).unwrap();
        // Beside the wall (the walls stand at the boundary width outside the lines).
        let wall_x = 0.5 * field.length() + field.boundary_width();
        world.place_robot(Team::Blue, 3, Point2::new(wall_x - r - 0.005, 0.0), 0.0).unwrap();
        let mut touching: Vec<_> = robots_in_contact(&world).collect();
        touching.sort();
        assert_eq!(touching, vec![(Team::Blue, 0), (Team::Blue, 3), (Team::Yellow, 1)]);
        world.place_ball(BallTruth::at_rest(Point2::new(2.1, 1.0))).unwrap();
        assert_eq!(possession(&world, 0.2), Some(Team::Yellow));
        assert_eq!(possession(&world, 0.05), None);
    }

    #[test]
    fn error_statistics_are_root_mean_squares() {
        let mut e = ErrorStats::default();
        assert_eq!(e.rms_compensated(), 0.0);
        e.add(0.01, 0.04);
        e.add(0.03, 0.12);
        assert_eq!(e.samples(), 2);
        assert!((e.rms_compensated() - 0.02f64.sqrt()).abs() < 1e-15);
        assert!((e.rms_delayed() - 0.08f64.sqrt()).abs() < 1e-15);
        let f = EstimatorFigures { free: e, contact: e };
        assert_eq!(f.all().samples(), 4);
        assert!((f.all().rms_delayed() - e.rms_delayed()).abs() < 1e-15);
    }
}
