//! `[model] kind = "ts_plant"`: a plant given as Takagi–Sugeno matrices in `[model.ts]`
//! (`src/models/ts_plant.rs`), with no URDF and no physical counterpart: analytic plant only.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::Deserialize;

use super::{BuiltRobot, RobotSpec};
use crate::context::{analytic_only, RobotContext};
use crate::error::Result;
use crate::models::ts_plant::{TsPlant, TsPlantSection};
use crate::robot::RobotDescription;

#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TsPlantRobotSection {
    /// The plant's rules, premise memberships and disturbance model.
    pub ts: Option<Box<TsPlantSection>>,
    /// Never given: read only to say that a T-S plant has no URDF.
    urdf: Option<PathBuf>,
}

impl RobotSpec for TsPlantRobotSection {
    fn urdf(&self) -> Option<&Path> {
        None
    }

    fn build(&self, cx: &RobotContext) -> Result<BuiltRobot> {
        let (None, Some(ts)) = (&self.urdf, &self.ts) else {
            return Err(cx.file.error(
                &["model"],
                "a ts_plant has its matrices in [model.ts] and no URDF",
                "remove `urdf` and give [model.ts] (rules, c, memberships, disturbance)",
            ));
        };
        // An empty robot: a single `world` link, nothing to draw or simulate.
        let robot = Arc::new(RobotDescription::from_source(
            cx.file.path,
            "<robot name=\"ts_plant\"><link name=\"world\"/></robot>".into(),
        )?);
        let plant = TsPlant::from_section(ts).map_err(|why| {
            cx.file
                .error(&["model", "ts"], why, "see docs/scenarios.md, the `ts_plant` row")
        })?;
        analytic_only(&cx.file, cx.plants, &["run", "plants"], "a T-S matrix plant")?;
        let mut built = BuiltRobot::plain(robot, Arc::new(plant));
        built.parts.insert(Arc::new(TsPlantSection::clone(ts)));
        Ok(built)
    }
}
