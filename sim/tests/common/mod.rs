//! A scripted controller for both teams, from the true world: enough to play a match in
//! tests (it follows the referee, chases the ball and kicks at the goal).
#![allow(dead_code)]

use nalgebra::{Point2, Rotation2, Vector2};
use smallsize_sim::{KickRequest, RobotTruth, SimCommand, Simulator, formation, goal_mouth};
use smallsize_types::{GoalSide, RefereeCommand, Team, wrap_angle};

/// Body-velocity command that drives `r` toward `target` facing `heading`, at most `vmax`.
pub fn go_to(r: &RobotTruth, target: Point2<f64>, heading: f64, vmax: f64) -> SimCommand {
    let err = target - r.position;
    let mut v = err * 3.0;
    if v.norm() > vmax {
        v *= vmax / v.norm();
    }
    let omega = (wrap_angle(heading - r.orientation) * 4.0).clamp(-4.0, 4.0);
    SimCommand::velocity(Rotation2::new(-r.orientation) * v, omega)
}

/// Commands for every robot of both teams for the present referee state; `kicker` is
/// the team of the last kickoff or free kick (an AI remembers it across NormalStart).
pub fn scripted(sim: &Simulator, kicker: Option<Team>) -> Vec<(Team, u8, SimCommand)> {
    let field = sim.config().field;
    let ref_state = sim.referee();
    let ball = *sim.world().ball();
    let robots: Vec<RobotTruth> = sim.world().robots().copied().collect();
    let mut out = Vec::new();
    for team in [Team::Blue, Team::Yellow] {
        let own: GoalSide = ref_state.side_of(team);
        let goal = goal_mouth(&field, own.opposite());
        let home = formation(&field, own, robots.iter().filter(|r| r.team == team).count());
        let mine: Vec<&RobotTruth> = robots.iter().filter(|r| r.team == team).collect();
        // The chaser: nearest non-keeper to the ball.
        let chaser = mine
            .iter()
            .filter(|r| r.id != 0)
            .min_by(|a, b| {
                let da = (a.position - ball.position).norm();
                let db = (b.position - ball.position).norm();
                da.total_cmp(&db).then(a.id.cmp(&b.id))
            })
            .map(|r| r.id);
        let may_play = match ref_state.command {
            RefereeCommand::ForceStart => true,
            RefereeCommand::NormalStart => ref_state.ball_in_play || kicker == Some(team),
            RefereeCommand::DirectFree(t) => ref_state.ball_in_play || t == team,
            _ => false,
        };
        for (k, r) in mine.iter().enumerate() {
            let facing = (goal - r.position).y.atan2((goal - r.position).x);
            let cmd = match ref_state.command {
                RefereeCommand::Halt => SimCommand::stop(),
                _ if r.id == 0 => {
                    // keeper on its goal line, following the ball's y
                    let x = own.sign() * (field.length() / 2.0 - 0.15);
                    let y =
                        ball.position.y.clamp(-field.goal_width() / 2.0, field.goal_width() / 2.0);
                    go_to(r, Point2::new(x, y), facing, 1.4)
                }
                _ if may_play && Some(r.id) == chaser => attack(r, &ball.position, goal),
                RefereeCommand::PrepareKickoff(t) if t == team && Some(r.id) == chaser => {
                    let dir = (goal - ball.position).normalize();
                    go_to(r, ball.position - dir * 0.3, facing, 1.4)
                }
                _ => keep_away(r, ball.position, home[k.min(home.len() - 1)], facing),
            };
            out.push((team, r.id, cmd));
        }
    }
    out
}

/// Drives behind the ball on the line to `goal` and kicks when lined up.
fn attack(r: &RobotTruth, ball: &Point2<f64>, goal: Point2<f64>) -> SimCommand {
    let dir = (goal - ball).normalize();
    let heading = dir.y.atan2(dir.x);
    let behind = ball - dir * 0.11;
    let off_line = (r.position - behind).norm();
    let aligned = wrap_angle(heading - r.orientation).abs() < 0.15;
    if off_line < 0.04 && aligned {
        let mut cmd = SimCommand::velocity(Vector2::new(0.6, 0.0), 0.0);
        cmd.kick = Some(KickRequest::Flat { speed: 4.0 });
        cmd
    } else {
        // approach from behind: a point further back first if we are in front of the ball
        let ahead = (r.position - ball).dot(&dir) > -0.05;
        let via = if ahead && (r.position - ball).norm() < 0.4 {
            let side = Vector2::new(-dir.y, dir.x);
            let s = if (r.position - ball).dot(&side) >= 0.0 { 1.0 } else { -1.0 };
            ball - dir * 0.3 + side * (0.3 * s)
        } else {
            behind
        };
        go_to(r, via, heading, 2.0)
    }
}

/// Stays (or moves to) home, but keeps 0.7 m from the ball at under 1.4 m/s.
fn keep_away(r: &RobotTruth, ball: Point2<f64>, home: Point2<f64>, facing: f64) -> SimCommand {
    let away = r.position - ball;
    if away.norm() < 0.75 {
        let dir = if away.norm() > 1e-6 { away.normalize() } else { Vector2::x() };
        return go_to(r, ball + dir * 0.9, facing, 1.2);
    }
    let mut target = home;
    if (target - ball).norm() < 0.8 {
        target = ball + (target - ball).normalize() * 0.9;
    }
    go_to(r, target, facing, 1.2)
}

/// The scripted controller of both teams.
#[derive(Debug, Default)]
pub struct Scripted {
    kicker: Option<Team>,
}

impl Scripted {
    /// Sends the scripted commands for the present state (call at the AI's rate).
    pub fn control(&mut self, sim: &mut Simulator) {
        match sim.referee().command {
            RefereeCommand::PrepareKickoff(t) | RefereeCommand::DirectFree(t) => {
                self.kicker = Some(t)
            }
            RefereeCommand::Stop
            | RefereeCommand::BallPlacement(_)
            | RefereeCommand::ForceStart => self.kicker = None,
            _ => {}
        }
        for (team, id, cmd) in scripted(sim, self.kicker) {
            sim.set_command(team, id, &cmd).unwrap();
        }
    }
}
