//! `clamp fk`: forward kinematics of a robot at one configuration.

use super::args;
use crate::robot::file::load_robot;
use crate::robot::fk_report::FkReport;
use crate::robot::urdf::UrdfChainOptions;
use crate::robot::RobotModel;
use clap::Args;

/// Forward kinematics at one configuration.
///
/// Every link frame's origin (by its URDF or robot-file name), the joints held off the chain,
/// every body sphere's centre and radius, the tool frame's position and orientation (quaternion
/// and roll, pitch, yaw), and the end-effector point's position (and velocity with --vel), in
/// the world frame, metres. Robot descriptions: docs/robots.md.
#[derive(Args, Debug)]
#[command(after_help = robot_help())]
pub struct FkArgs {
    /// A built-in robot name, a robot file (.json) or a URDF (.urdf); docs/robots.md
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
    let mut text = String::from("Built-in robots (robot files and URDFs: docs/robots.md):\n");
    for (name, _, description) in crate::robot::builtin::BUILTIN_ROBOTS {
        text += &format!("  {name:<14} {description}\n");
    }
    text
}

/// The flags every command with `--robot` takes: the URDF chain, and limits that replace the
/// description's.
#[derive(clap::Args, Debug)]
pub struct ChainArgs {
    /// URDF only: the chain's base link [default: the tree's root]
    #[arg(long, value_name = "LINK")]
    pub base_link: Option<String>,
    /// URDF only: the chain's tip link, the end effector [default: the only leaf]
    #[arg(long, value_name = "LINK")]
    pub tip_link: Option<String>,
    /// URDF only: hold a joint off the chain (a finger, a side branch) at VALUE (rad or m);
    /// repeatable [default: the joint it mimics, else zero clamped into its limits]
    #[arg(long, value_name = "JOINT=VALUE", value_parser = parse_hold)]
    pub hold: Vec<(String, f64)>,
    /// URDF meshes: find ROS package NAME (`package://NAME/...`) in folder DIR; repeatable.
    /// Tried before ROS_PACKAGE_PATH, AMENT_PREFIX_PATH and the URDF's parent folders
    /// (docs/robots.md)
    #[arg(long = "package", value_name = "NAME=DIR", value_parser = parse_package)]
    pub packages: Vec<(String, std::path::PathBuf)>,
    /// Replace the robot's velocity limits |q̇| (rad/s, m/s): one value for every joint or one
    /// per joint, e.g. a controller's. The planners' velocity-limit factors, retiming and the
    /// check use them
    #[arg(long, value_name = "V[,V..]", allow_hyphen_values = true)]
    pub max_velocity: Option<String>,
    /// Set the robot's acceleration limits |q̈| (rad/s², m/s²): one value for every joint or
    /// one per joint. URDF has no field for them; retiming (--retime) and the check use them
    #[arg(long, value_name = "A[,A..]", allow_hyphen_values = true)]
    pub max_acceleration: Option<String>,
}

/// A limit flag's values for `n` joints: one value repeated, or one per joint, each > 0.
fn per_joint(flag: &str, text: &str, n: usize) -> anyhow::Result<Vec<f64>> {
    let v = super::args::vector(flag, text)?;
    let values = match v.len() {
        1 => vec![v[0]; n],
        len if len == n => v.as_slice().to_vec(),
        len => {
            anyhow::bail!("{flag} has {len} values; give one for every joint or {n}, one per joint")
        }
    };
    if let Some(bad) = values.iter().find(|x| **x <= 0.0) {
        anyhow::bail!("{flag}: {bad} is not a limit; every value must be > 0");
    }
    Ok(values)
}

fn parse_package(text: &str) -> Result<(String, std::path::PathBuf), String> {
    let (name, dir) = text
        .split_once('=')
        .ok_or_else(|| format!("{text:?} is not NAME=DIR"))?;
    let name = name.trim();
    if name.is_empty() || name.contains('/') {
        return Err(format!("{text:?}: {name:?} is not a package name"));
    }
    if dir.is_empty() {
        return Err(format!("{text:?}: the folder is empty"));
    }
    Ok((name.to_string(), std::path::PathBuf::from(dir)))
}

fn parse_hold(text: &str) -> Result<(String, f64), String> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| format!("{text:?} is not JOINT=VALUE"))?;
    let value: f64 = value
        .trim()
        .parse()
        .map_err(|e| format!("{text:?}: value {value:?} is not a number ({e})"))?;
    if !value.is_finite() {
        return Err(format!("{text:?}: value must be finite"));
    }
    Ok((name.trim().to_string(), value))
}

impl ChainArgs {
    /// Loads `robot` (a built-in name, a robot file or a URDF) with these chain options.
    pub fn robot(&self, robot: &str) -> anyhow::Result<RobotModel> {
        let options = UrdfChainOptions {
            base_link: self.base_link.clone(),
            tip_link: self.tip_link.clone(),
            hold: self.hold.iter().cloned().collect(),
            packages: self.packages.iter().cloned().collect(),
            // The one place the CLI reads ROS_PACKAGE_PATH and AMENT_PREFIX_PATH.
            package_env: Some(crate::robot::package::PackageEnv::from_process()),
        };
        let mut model = load_robot(robot, &options)?;
        if self.max_velocity.is_some() || self.max_acceleration.is_some() {
            let n = model.dof();
            let mut limits = model.limits().clone();
            if let Some(text) = &self.max_velocity {
                limits.velocity = per_joint("--max-velocity", text, n)?;
            }
            if let Some(text) = &self.max_acceleration {
                limits.acceleration = per_joint("--max-acceleration", text, n)?;
            }
            model = model.with_limits(limits)?;
        }
        for w in model.warnings() {
            eprintln!("clamp: warning: robot {}: {w}", model.name());
        }
        Ok(model)
    }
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
    let out = FkReport::new(
        &robot,
        q.as_slice(),
        qd.as_ref().map(|v| v.as_slice()),
        ("--conf", "--vel"),
    )?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    let v3 = |v: &[f64; 3]| format!("{:>10.6} {:>10.6} {:>10.6}", v[0], v[1], v[2]);
    println!("robot {} ({} dof)", out.robot, out.dof);
    let width = out.links.iter().map(|l| l.name.len()).max().unwrap_or(4);
    println!("link origins (m): index, link (moved by joint), origin");
    for (i, l) in out.links.iter().enumerate() {
        println!(
            "  {i:<3} {:<width$}  {}   ({})",
            l.name,
            v3(&l.origin),
            l.joint
        );
    }
    if !out.held_joints.is_empty() {
        println!("held joints (not planned):");
        for h in &out.held_joints {
            println!("  {:<width$}  {}", h.joint, h.value);
        }
    }
    println!("body spheres (m): index, link, centre, radius");
    for (i, s) in out.spheres.iter().enumerate() {
        println!(
            "  {i:<4} {:<width$} {}  r {:.4}",
            s.link_name,
            v3(&s.center),
            s.radius
        );
    }
    let t = &out.tool;
    println!("tool frame ({}):", t.link);
    println!("  position (m)                 {}", v3(&t.position));
    println!(
        "  quaternion (x, y, z, w)      {:>10.6} {:>10.6} {:>10.6} {:>10.6}",
        t.quaternion_xyzw[0], t.quaternion_xyzw[1], t.quaternion_xyzw[2], t.quaternion_xyzw[3]
    );
    println!("  roll, pitch, yaw (rad)       {}", v3(&t.rpy));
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
