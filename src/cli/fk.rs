//! `clamp fk`: forward kinematics of a robot at one configuration.

use super::args;
use crate::robot::file::load_robot;
use crate::robot::urdf::UrdfChainOptions;
use crate::robot::RobotModel;
use clap::Args;

/// Forward kinematics at one configuration.
///
/// Every link frame's origin, every body sphere's
/// centre and radius, and the end-effector point's position (and velocity with --vel), in the
/// world frame, metres.
#[derive(Args, Debug)]
#[command(after_help = robot_help())]
pub struct FkArgs {
    /// A built-in robot name, a robot file (.json) or a URDF (.urdf)
    #[arg(long, value_name = "R")]
    robot: String,
    #[command(flatten)]
    chain: ChainArgs,
    /// Joint values, comma-separated (rad for revolute, m for prismatic joints)
    #[arg(long, value_name = "Q", allow_hyphen_values = true)]
    conf: String,
    /// Joint velocities, comma-separated; adds the end-effector velocity J_p(q) q̇
    #[arg(long, value_name = "QD", allow_hyphen_values = true)]
    vel: Option<String>,
    /// Print JSON instead of a table
    #[arg(long)]
    json: bool,
}

/// The list of built-in robots, for `--help`.
pub fn robot_help() -> String {
    let mut text = String::from("Built-in robots:\n");
    for (name, _, description) in crate::robot::builtin::BUILTIN_ROBOTS {
        text += &format!("  {name:<14} {description}\n");
    }
    text
}

/// The URDF chain flags every command with `--robot` takes.
#[derive(clap::Args, Debug)]
pub struct ChainArgs {
    /// URDF only: the chain's base link [default: the tree's root]
    #[arg(long, value_name = "LINK")]
    pub base_link: Option<String>,
    /// URDF only: the chain's tip link, the end effector [default: the only leaf]
    #[arg(long, value_name = "LINK")]
    pub tip_link: Option<String>,
}

impl ChainArgs {
    /// Loads `robot` (a built-in name, a robot file or a URDF) with these chain options.
    pub fn robot(&self, robot: &str) -> anyhow::Result<RobotModel> {
        let options = UrdfChainOptions {
            base_link: self.base_link.clone(),
            tip_link: self.tip_link.clone(),
        };
        Ok(load_robot(robot, &options)?)
    }
}

#[derive(serde::Serialize)]
struct SphereOut {
    link: usize,
    center: [f64; 3],
    radius: f64,
}

#[derive(serde::Serialize)]
struct FkOut {
    robot: String,
    dof: usize,
    link_origins: Vec<[f64; 3]>,
    spheres: Vec<SphereOut>,
    end_effector_position: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    end_effector_velocity: Option<Vec<f64>>,
}

pub fn run(a: FkArgs) -> anyhow::Result<()> {
    let robot = a.chain.robot(&a.robot)?;
    let q = args::vector("--conf", &a.conf)?;
    robot.check_dof("--conf", q.as_slice())?;
    let qd = match &a.vel {
        Some(text) => {
            let v = args::vector("--vel", text)?;
            robot.check_dof("--vel", v.as_slice())?;
            Some(v)
        }
        None => None,
    };
    let poses = robot.link_poses(q.as_slice())?;
    let centers = robot.sphere_centers(q.as_slice())?;
    let (p, _) = robot.end_effector_position(q.as_slice())?;
    let k = robot.workspace_dim();
    let velocity = match &qd {
        Some(v) => Some(
            robot
                .workspace_state(q.as_slice(), v.as_slice())?
                .state
                .rows(k, k)
                .iter()
                .copied()
                .collect(),
        ),
        None => None,
    };
    let out = FkOut {
        robot: robot.name().to_string(),
        dof: robot.dof(),
        link_origins: poses.iter().map(|t| t.translation.vector.into()).collect(),
        spheres: robot
            .spheres()
            .iter()
            .zip(&centers)
            .map(|(s, c)| SphereOut {
                link: s.link,
                center: (*c).into(),
                radius: s.radius,
            })
            .collect(),
        end_effector_position: p.iter().copied().collect(),
        end_effector_velocity: velocity,
    };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let v3 = |v: &[f64; 3]| format!("{:>10.6} {:>10.6} {:>10.6}", v[0], v[1], v[2]);
    println!("robot {} ({} dof)", out.robot, out.dof);
    println!("link origins (m):");
    for (i, o) in out.link_origins.iter().enumerate() {
        println!("  link {i:<3} {}", v3(o));
    }
    println!("body spheres (m): link, centre, radius");
    for (i, s) in out.spheres.iter().enumerate() {
        println!(
            "  {i:<4} {:<3} {}  r {:.4}",
            s.link,
            v3(&s.center),
            s.radius
        );
    }
    let row = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:>10.6}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    println!(
        "end effector position (m):     {}",
        row(&out.end_effector_position)
    );
    if let Some(v) = &out.end_effector_velocity {
        println!("end effector velocity (m/s):   {}", row(v));
    }
    Ok(())
}
