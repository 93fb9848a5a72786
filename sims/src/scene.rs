//! The scenes of the thesis's experiments: a floor, a table in front of the robot, and cubes.
//!
//! | scene | cubes | experiment |
//! |---|---|---|
//! | `grasp` | `A` alone | grasp cube A (thesis 3.4, Fig. 3.10) |
//! | `stack` | `A` on top of `B` | trace the stack of cubes (thesis 3.3, Fig. 3.4; B.2) |
//! | `rectangle` | `A`, `B`, `C`, `D` at the corners of a rectangle | move between four cubes (App. B) |
//! | `empty` | none, no table | free motion |
//!
//! Cubes are free bodies named `cube_A` … `cube_D`, 5 cm on a side, 50 g: a task script can
//! name them as goals. The table is static.

use std::str::FromStr;

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_model::MjtGeomBase;

use crate::error::SimError;
use crate::tiago::SCENE_COLLISION;

/// Edge of a cube, m.
pub const CUBE_SIZE: f64 = 0.05;
/// Mass of a cube, kg.
pub const CUBE_MASS: f64 = 0.05;
/// Height of the table top above the floor, m.
pub const TABLE_HEIGHT: f64 = 0.60;
/// Centre of the table top in the base frame (x forward, y left), m.
pub const TABLE_CENTRE: [f64; 2] = [0.80, 0.0];
/// Half extents of the table top (x, y), m.
pub const TABLE_HALF: [f64; 2] = [0.30, 0.50];
/// Thickness of the table top, m.
const TABLE_TOP: f64 = 0.04;

/// What a run may change of a scene (`taskc run --table-height`, `--table-friction`): the
/// robustness cases of the wiping experiment. The defaults are the scene as documented above.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SceneParams {
    /// Height of the table top above the floor, m. Cubes rest on it.
    pub table_height: f64,
    /// Sliding friction coefficient of every contact with the table (the table's geom has
    /// priority over the robot's and the cubes', so its coefficient is the contact's; MuJoCo's
    /// default is 1).
    pub table_friction: f64,
    /// Time constant of every contact with the table, s: MuJoCo's `solref[0]` (damping ratio 1),
    /// 0.02 by default; larger is softer (a mat, a sponge under the hand).
    pub table_softness: f64,
}

impl Default for SceneParams {
    fn default() -> Self {
        SceneParams {
            table_height: TABLE_HEIGHT,
            table_friction: DEFAULT_FRICTION,
            table_softness: DEFAULT_SOFTNESS,
        }
    }
}

impl SceneParams {
    /// Checks the values: a table height in 0.2–1.5 m (the arm's reach), a friction coefficient
    /// in (0, 10]. The error says what is wrong in the command line's terms.
    pub fn check(&self) -> Result<(), String> {
        if !(self.table_height.is_finite() && (0.2..=1.5).contains(&self.table_height)) {
            return Err(format!(
                "the table height must be 0.2–1.5 m, not {} m",
                self.table_height
            ));
        }
        if !(self.table_friction.is_finite()
            && self.table_friction > 0.0
            && self.table_friction <= 10.0)
        {
            return Err(format!(
                "the table's friction coefficient must be in (0, 10], not {}",
                self.table_friction
            ));
        }
        if !(self.table_softness.is_finite() && (0.004..=1.0).contains(&self.table_softness)) {
            return Err(format!(
                "the table's contact time constant must be 0.004–1 s (at least twice the 2 ms \
                 physics step), not {} s",
                self.table_softness
            ));
        }
        Ok(())
    }
}

/// MuJoCo's default contact time constant (`solref[0]`), s.
pub const DEFAULT_SOFTNESS: f64 = 0.02;
/// MuJoCo's default sliding friction coefficient.
pub const DEFAULT_FRICTION: f64 = 1.0;
/// Torsional and rolling friction of the table (MuJoCo's defaults).
const TABLE_SPIN_ROLL: [f64; 2] = [0.005, 0.0001];

/// The scenes there are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scene {
    /// Cube A on the table.
    #[default]
    Grasp,
    /// Cube A stacked on cube B.
    Stack,
    /// Cubes A–D at the corners of a rectangle.
    Rectangle,
    /// The table alone (wiping, Table 3.5).
    Table,
    /// Floor only.
    Empty,
}

impl Scene {
    /// All scenes, in the order shown to users.
    pub const ALL: [Scene; 5] = [
        Scene::Grasp,
        Scene::Stack,
        Scene::Rectangle,
        Scene::Table,
        Scene::Empty,
    ];

    /// The scene's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scene::Grasp => "grasp",
            Scene::Stack => "stack",
            Scene::Rectangle => "rectangle",
            Scene::Table => "table",
            Scene::Empty => "empty",
        }
    }

    /// The cubes of the scene: name and centre in the world (= base) frame.
    pub fn cubes(self) -> Vec<(&'static str, [f64; 3])> {
        self.cubes_on(TABLE_HEIGHT)
    }

    /// As [`Scene::cubes`], on a table top `table_height` above the floor.
    pub fn cubes_on(self, table_height: f64) -> Vec<(&'static str, [f64; 3])> {
        let on_table = table_height + CUBE_SIZE / 2.0;
        let [cx, cy] = [TABLE_CENTRE[0] - 0.15, TABLE_CENTRE[1]];
        match self {
            Scene::Grasp => vec![("cube_A", [cx, cy, on_table])],
            Scene::Stack => vec![
                ("cube_B", [cx, cy, on_table]),
                ("cube_A", [cx, cy, on_table + CUBE_SIZE]),
            ],
            Scene::Rectangle => vec![
                ("cube_A", [cx, cy + 0.15, on_table]),
                ("cube_B", [cx, cy - 0.15, on_table]),
                ("cube_C", [cx + 0.20, cy - 0.15, on_table]),
                ("cube_D", [cx + 0.20, cy + 0.15, on_table]),
            ],
            Scene::Table | Scene::Empty => vec![],
        }
    }

    /// Adds floor, table and cubes to a spec. A model that has a geom named `floor` keeps its
    /// own floor; one that already has a body or geom of the scene's names is refused.
    pub fn add_to(self, spec: &mut MjSpec) -> Result<(), SimError> {
        self.add_with(spec, &SceneParams::default())
    }

    /// As [`Scene::add_to`], with the table's height and friction of `params` (checked by
    /// [`SceneParams::check`]: an invalid one is [`SimError::SceneParams`]).
    pub fn add_with(self, spec: &mut MjSpec, params: &SceneParams) -> Result<(), SimError> {
        params.check().map_err(SimError::SceneParams)?;
        let height = params.table_height;
        let clash = |what: &str, name: &str| SimError::SceneClash {
            scene: self.name(),
            what: format!("{what} `{name}`"),
        };
        if self != Scene::Empty {
            if spec.geom("table").is_some() {
                return Err(clash("geom", "table"));
            }
            for (name, _) in self.cubes() {
                if spec.body(name).is_some() {
                    return Err(clash("body", name));
                }
                if spec.geom(&format!("{name}_geom")).is_some() {
                    return Err(clash("geom", &format!("{name}_geom")));
                }
            }
        }
        let has_floor = spec.geom("floor").is_some();
        let world = spec.world_body_mut();
        if !has_floor {
            let floor = world
                .add_geom()
                .with_name("floor")
                .with_type(MjtGeomBase::mjGEOM_PLANE)
                .with_size([5.0, 5.0, 0.1])
                .with_rgba([0.55, 0.6, 0.65, 1.0]);
            floor.set_contype(SCENE_COLLISION.0);
            floor.set_conaffinity(SCENE_COLLISION.1);
        }
        if self == Scene::Empty {
            return Ok(());
        }
        let table = world
            .add_geom()
            .with_name("table")
            .with_type(MjtGeomBase::mjGEOM_BOX)
            .with_size([TABLE_HALF[0], TABLE_HALF[1], TABLE_TOP / 2.0])
            .with_pos([TABLE_CENTRE[0], TABLE_CENTRE[1], height - TABLE_TOP / 2.0])
            .with_rgba([0.6, 0.45, 0.3, 1.0]);
        table.set_contype(SCENE_COLLISION.0);
        table.set_conaffinity(SCENE_COLLISION.1);
        *table.friction_mut() = [
            params.table_friction,
            TABLE_SPIN_ROLL[0],
            TABLE_SPIN_ROLL[1],
        ];
        table.set_priority(1);
        *table.solref_mut() = [params.table_softness, 1.0];
        let leg_half = (height - TABLE_TOP) / 2.0;
        for (k, (sx, sy)) in [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
            .into_iter()
            .enumerate()
        {
            let leg = world
                .add_geom()
                .with_name(&format!("table_leg_{}", k + 1))
                .with_type(MjtGeomBase::mjGEOM_BOX)
                .with_size([0.02, 0.02, leg_half])
                .with_pos([
                    TABLE_CENTRE[0] + sx * (TABLE_HALF[0] - 0.03),
                    TABLE_CENTRE[1] + sy * (TABLE_HALF[1] - 0.03),
                    leg_half,
                ])
                .with_rgba([0.5, 0.38, 0.25, 1.0]);
            leg.set_contype(SCENE_COLLISION.0);
            leg.set_conaffinity(SCENE_COLLISION.1);
        }
        for (i, (name, pos)) in self.cubes_on(height).into_iter().enumerate() {
            // Solid cube: I = m·a²/6 about every axis through the centre. Given explicitly, since
            // the bundled model compiles with inertiafromgeom off.
            let inertia = CUBE_MASS * CUBE_SIZE * CUBE_SIZE / 6.0;
            let body = world
                .add_body()
                .with_name(name)
                .with_pos(pos)
                .with_mass(CUBE_MASS)
                .with_inertia([inertia; 3])
                .with_ipos([0.0; 3])
                .with_iquat([1.0, 0.0, 0.0, 0.0])
                .with_explicitinertial(true);
            body.add_free_joint();
            let half = CUBE_SIZE / 2.0;
            let shade = 0.15 * i as f32;
            let geom = body
                .add_geom()
                .with_name(&format!("{name}_geom"))
                .with_type(MjtGeomBase::mjGEOM_BOX)
                .with_size([half, half, half])
                .with_rgba([0.85 - shade, 0.1 + shade, 0.1, 1.0]);
            geom.set_contype(SCENE_COLLISION.0);
            geom.set_conaffinity(SCENE_COLLISION.1);
        }
        Ok(())
    }
}

impl FromStr for Scene {
    type Err = SimError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Scene::ALL
            .into_iter()
            .find(|scene| scene.name() == s)
            .ok_or_else(|| SimError::UnknownScene {
                name: s.to_owned(),
                known: Scene::ALL.map(Scene::name).join(", "),
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_choices() {
        for scene in Scene::ALL {
            assert_eq!(scene.name().parse::<Scene>().unwrap(), scene);
        }
        let err = "kitchen".parse::<Scene>().unwrap_err().to_string();
        assert_eq!(
            err,
            "unknown scene `kitchen`; the scenes are: grasp, stack, rectangle, table, empty"
        );
    }

    #[test]
    fn cubes_rest_on_the_table_or_on_each_other_without_overlap() {
        for scene in Scene::ALL {
            let cubes = scene.cubes();
            for (i, (_, a)) in cubes.iter().enumerate() {
                assert!(a[2] >= TABLE_HEIGHT + CUBE_SIZE / 2.0 - 1e-12);
                for (_, b) in &cubes[i + 1..] {
                    let gap = (0..3).map(|k| (a[k] - b[k]).abs()).fold(0.0, f64::max);
                    assert!(gap >= CUBE_SIZE - 1e-12, "{scene:?}: cubes overlap");
                }
            }
        }
        assert_eq!(Scene::Stack.cubes()[1].0, "cube_A");
    }
}
