//! Self-collision: which pairs of the robot's own bodies can touch, for the self-collision factor
//! (GPMP2's SelfCollisionArm, on body spheres) and for `clamp check` (on the exact shapes).
//!
//! Every body sphere and collision shape belongs to a *body*, the URDF link it comes from (when
//! the model knows it, [`RobotModel::with_body_names`]; otherwise the name of the chain link it
//! rides on), and rides on a chain link (its `link` index). A pair is checked when
//! - its bodies ride on chain links that are neither the same link nor neighbours (links i and
//!   i + 1, joined by one joint): bodies on one link never move against each other, and
//!   neighbours meet at their joint by construction;
//! - the robot's allowed list does not name its two bodies (link-name pairs: a robot file's
//!   `allowed_collisions`, an SRDF's `<disable_collisions link1=".." link2=".."/>`);
//! - and they do not already touch in the reference configuration
//!   ([`RobotModel::reference_configuration`]). Such a pair touches because of how the robot is
//!   built or covered (the sphere covers of a compact wrist overlap), not because of how it
//!   moves: it would be "in collision" in nearly every configuration, so a factor on it could
//!   never be satisfied and every trajectory would fail the check.
//!
//! Whether plan, reproduce and check use self-collision by default ([`SelfCollisionMode::Auto`]):
//! yes for robots that declare a collision model of their own (a URDF's collision shapes, or an
//! allowed list or SRDF in the robot file), no for robots defined by body spheres alone (the
//! built-in GPMP2 and CLAMP arms), whose answers must stay GPMP2's and CLAMP's.

use super::{RobotError, RobotModel};
use std::collections::BTreeSet;
use std::path::Path;

/// Whether a problem or a check includes self-collision.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SelfCollisionMode {
    /// On for robots that declare a collision model of their own
    /// ([`RobotModel::declares_self_collision`]), off otherwise.
    #[default]
    Auto,
    /// On for every robot, whether or not it declares a collision model (the pairs checked are
    /// [`RobotModel::self_collision_pairs`]).
    On,
    /// Off.
    Off,
}

impl SelfCollisionMode {
    /// Whether self-collision is included for `robot` in this mode.
    pub fn enabled_for(self, robot: &RobotModel) -> bool {
        match self {
            SelfCollisionMode::Auto => robot.declares_self_collision(),
            SelfCollisionMode::On => true,
            SelfCollisionMode::Off => false,
        }
    }
}

/// What a robot model knows about its self-collisions.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SelfCollisionModel {
    /// Body-name pairs never checked, each with the smaller name first.
    allowed: BTreeSet<(String, String)>,
    /// Whether the robot's description gave an allowed list or an SRDF (even an empty one).
    declared: bool,
    /// The body of every sphere and every collision shape; empty: the chain link's name.
    sphere_bodies: Vec<String>,
    shape_bodies: Vec<String>,
}

impl SelfCollisionModel {
    /// The same allowed list and declaration, without per-sphere bodies (for new spheres).
    pub(super) fn without_sphere_bodies(&self) -> Self {
        Self {
            sphere_bodies: Vec::new(),
            ..self.clone()
        }
    }

    /// Forgets the shapes' bodies (for new shapes).
    pub(super) fn clear_shape_bodies(&mut self) {
        self.shape_bodies.clear();
    }
}

fn ordered(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_string(), b.to_string())
    } else {
        (b.to_string(), a.to_string())
    }
}

impl RobotModel {
    /// The same robot with `pairs` of body names added to its allowed list; the robot then
    /// declares self-collision ([`Self::declares_self_collision`]) even when `pairs` is empty.
    pub fn with_allowed_collisions(
        mut self,
        pairs: impl IntoIterator<Item = (String, String)>,
    ) -> Self {
        let model = &mut self.self_collision;
        model.declared = true;
        model
            .allowed
            .extend(pairs.into_iter().map(|(a, b)| ordered(&a, &b)));
        self
    }

    /// The allowed list: body-name pairs (smaller name first) never checked for self-collision.
    pub fn allowed_collisions(&self) -> impl Iterator<Item = (&str, &str)> {
        self.self_collision
            .allowed
            .iter()
            .map(|(a, b)| (a.as_str(), b.as_str()))
    }

    /// Whether the robot declares a collision model of its own: exact collision shapes (a URDF)
    /// or an allowed list (a robot file's `allowed_collisions` or `srdf`).
    pub fn declares_self_collision(&self) -> bool {
        self.self_collision.declared || self.has_exact_collision_shapes()
    }

    /// The same robot with the body (the URDF link) of every body sphere and of every exact
    /// collision shape named, in their order; an empty list keeps the chain links' names.
    pub fn with_body_names(
        mut self,
        sphere_bodies: Vec<String>,
        shape_bodies: Vec<String>,
    ) -> Result<Self, RobotError> {
        let shapes = self.collision.len();
        for (what, names, expected) in [
            ("sphere bodies", &sphere_bodies, self.spheres().len()),
            ("shape bodies", &shape_bodies, shapes),
        ] {
            if !names.is_empty() && names.len() != expected {
                return Err(RobotError::Invalid {
                    robot: self.name().to_string(),
                    field: what.into(),
                    reason: format!("{} names for {expected}", names.len()),
                });
            }
        }
        self.self_collision.sphere_bodies = sphere_bodies;
        self.self_collision.shape_bodies = shape_bodies;
        Ok(self)
    }

    /// The body (URDF link name) body sphere `s` belongs to.
    pub fn sphere_body(&self, s: usize) -> &str {
        match self.self_collision.sphere_bodies.get(s) {
            Some(name) => name,
            None => &self.joints()[self.spheres()[s].link].link_name,
        }
    }

    /// The body collision shape `k` of [`Self::collision_shapes`] belongs to.
    pub fn shape_body(&self, k: usize) -> &str {
        if self.has_exact_collision_shapes() {
            match self.self_collision.shape_bodies.get(k) {
                Some(name) => name,
                None => &self.joints()[self.collision[k].link].link_name,
            }
        } else {
            self.sphere_body(k)
        }
    }

    /// Every name a body can have: the chain links and the bodies of spheres and shapes.
    pub fn body_names(&self) -> BTreeSet<&str> {
        let model = &self.self_collision;
        self.joints()
            .iter()
            .map(|j| j.link_name.as_str())
            .chain(model.sphere_bodies.iter().map(String::as_str))
            .chain(model.shape_bodies.iter().map(String::as_str))
            .collect()
    }

    /// Whether the allowed list names the bodies `a` and `b`.
    pub fn collision_allowed(&self, a: &str, b: &str) -> bool {
        self.self_collision.allowed.contains(&ordered(a, b))
    }

    /// The configuration the reference-contact rule looks at: every joint at zero, clamped
    /// into its limits (the pose the description is drawn in, where it is a valid one).
    pub fn reference_configuration(&self) -> Vec<f64> {
        let l = self.limits();
        (0..self.dof())
            .map(|i| 0.0_f64.clamp(l.lower[i], l.upper[i]))
            .collect()
    }

    /// The pairs (a, b), a < b, of items on chain links `links` with bodies `body` that pass
    /// the link and allowed-list rules of the module documentation.
    pub(crate) fn candidate_pairs<'a>(
        &self,
        links: &[usize],
        body: impl Fn(usize) -> &'a str,
    ) -> Vec<(usize, usize)> {
        let mut out = Vec::new();
        for a in 0..links.len() {
            for b in a + 1..links.len() {
                if links[a].abs_diff(links[b]) < 2 || self.collision_allowed(body(a), body(b)) {
                    continue;
                }
                out.push((a, b));
            }
        }
        out
    }

    /// The body-sphere pairs (a, b), a < b, of the self-collision factor: spheres on links that
    /// are not neighbours, bodies the allowed list does not name, apart in the reference
    /// configuration (see the module documentation).
    pub fn self_collision_pairs(&self) -> Vec<(usize, usize)> {
        let links: Vec<usize> = self.spheres().iter().map(|s| s.link).collect();
        let candidates = self.candidate_pairs(&links, |s| self.sphere_body(s));
        if candidates.is_empty() {
            return candidates;
        }
        let centers = self
            .sphere_centers(&self.reference_configuration())
            .expect("the reference configuration has one value per joint");
        let spheres = self.spheres();
        candidates
            .into_iter()
            .filter(|&(a, b)| {
                (centers[a] - centers[b]).norm() > spheres[a].radius + spheres[b].radius
            })
            .collect()
    }
}

/// The link pairs of an SRDF's `<disable_collisions link1=".." link2=".."/>` elements; `source`
/// names the document in errors.
pub fn srdf_disabled_pairs(text: &str, source: &str) -> Result<Vec<(String, String)>, RobotError> {
    use quick_xml::events::Event;
    let bad = |reason: String| RobotError::File {
        path: source.to_string(),
        reason,
    };
    let mut reader = quick_xml::Reader::from_str(text);
    let mut pairs = Vec::new();
    loop {
        let event = reader.read_event().map_err(|e| {
            bad(format!(
                "not a valid SRDF (at byte {}): {e}",
                reader.buffer_position()
            ))
        })?;
        match event {
            Event::Eof => break,
            Event::Start(e) | Event::Empty(e)
                if e.local_name().as_ref() == b"disable_collisions" =>
            {
                let (mut link1, mut link2) = (None, None);
                for attribute in e.attributes() {
                    let attribute =
                        attribute.map_err(|e| bad(format!("disable_collisions: {e}")))?;
                    let value = attribute
                        .unescape_value()
                        .map_err(|e| bad(format!("disable_collisions: {e}")))?
                        .into_owned();
                    match attribute.key.local_name().as_ref() {
                        b"link1" => link1 = Some(value),
                        b"link2" => link2 = Some(value),
                        _ => {}
                    }
                }
                match (link1, link2) {
                    (Some(a), Some(b)) => pairs.push((a, b)),
                    _ => {
                        return Err(bad(format!(
                            "<disable_collisions> element {} needs link1 and link2",
                            pairs.len() + 1
                        )))
                    }
                }
            }
            _ => {}
        }
    }
    Ok(pairs)
}

/// [`srdf_disabled_pairs`] of a file.
pub fn load_srdf(path: &Path) -> Result<Vec<(String, String)>, RobotError> {
    let text = crate::input_file::read_to_string(path).map_err(|e| RobotError::File {
        path: path.display().to_string(),
        reason: format!("cannot read: {e}"),
    })?;
    srdf_disabled_pairs(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srdf_disable_collisions_are_read_with_their_links() {
        let text = r#"<?xml version="1.0"?>
            <robot name="r">
              <!-- <disable_collisions link1="commented" link2="out"/> -->
              <disable_collisions link1="a" link2="b" reason="Adjacent"/>
              <disable_collisions link2="d" link1="c"></disable_collisions>
            </robot>"#;
        let pairs = srdf_disabled_pairs(text, "r.srdf").unwrap();
        assert_eq!(
            pairs,
            vec![("a".into(), "b".into()), ("c".into(), "d".into())]
        );
        let err = srdf_disabled_pairs(r#"<robot><disable_collisions link1="a"/></robot>"#, "x")
            .unwrap_err();
        assert!(err.to_string().contains("needs link1 and link2"), "{err}");
        assert!(srdf_disabled_pairs("<robot><a></b></robot>", "x").is_err());
    }
}
