//! `clamp learn`'s obstacle-weighting flags: the scenes the demonstrations were recorded in, and
//! the weight's ε and σ (docs/learning.md).

use crate::demonstration::TrainingSet;
use crate::skill::{self, DemoSceneFiles, LearnSettings, ObstacleWeighting, Skill};
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct ObstacleWeightArgs {
    /// The scene every demonstration was recorded in: a JSON scene file (.json, exact distances)
    /// or a field saved by `clamp sdf --out`. Samples closer than --obstacle-epsilon to its
    /// obstacles weigh less in the fit, w = exp(-(epsilon - d)^2 / (2 sigma)), so that the skill
    /// does not learn the detours around them
    #[arg(long, value_name = "SCENE", conflicts_with_all = ["demo_scenes", "auto"])]
    pub demo_scene: Option<PathBuf>,
    /// One scene per demonstration (as --demo-scene), comma-separated, in the order the
    /// demonstrations are read: files as given, a directory's CSV files by name
    #[arg(
        long,
        value_name = "A,B,..",
        value_delimiter = ',',
        conflicts_with = "auto"
    )]
    pub demo_scenes: Option<Vec<PathBuf>>,
    /// Obstacle weighting: samples closer than this to an obstacle are down-weighted, metres
    /// [default: 0.3, CLAMP's]
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub obstacle_epsilon: Option<f64>,
    /// Obstacle weighting: how fast the weight falls inside epsilon, m² [default: 0.001,
    /// CLAMP's]
    #[arg(long, value_name = "F", allow_negative_numbers = true)]
    pub obstacle_sigma: Option<f64>,
}

impl ObstacleWeightArgs {
    /// Learns `set` with `settings`: obstacle-weighted when the flags name a scene, as
    /// [`skill::learn`] otherwise.
    pub fn learn(&self, set: &TrainingSet, settings: &LearnSettings) -> anyhow::Result<Skill> {
        let files = match (&self.demo_scene, &self.demo_scenes) {
            (Some(one), _) => DemoSceneFiles::Shared(one.clone()),
            (None, Some(list)) => DemoSceneFiles::PerDemo(list.clone()),
            (None, None) => {
                if self.obstacle_epsilon.is_some() || self.obstacle_sigma.is_some() {
                    anyhow::bail!(
                        "--obstacle-epsilon and --obstacle-sigma weigh samples by their distance \
                         to the scene they were recorded in: give --demo-scene or --demo-scenes"
                    );
                }
                return Ok(skill::learn(set, settings)?);
            }
        };
        let defaults = ObstacleWeighting::default();
        let weighting = ObstacleWeighting {
            epsilon: self.obstacle_epsilon.unwrap_or(defaults.epsilon),
            sigma: self.obstacle_sigma.unwrap_or(defaults.sigma),
        };
        let (skill, _) = skill::learn_recorded_in(set, settings, &files, &weighting)?;
        Ok(skill)
    }
}
