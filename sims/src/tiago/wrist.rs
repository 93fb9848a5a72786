//! Fix-up 3a: the wrist split at the F/T sensor, for models that fuse the wrist with the gripper.
//!
//! MuJoCo Menagerie's `pal_tiago` has one body, `arm_7_link` (1.00276 kg), for the last arm link,
//! the F/T sensor and the gripper, with the fingers as its children. A MuJoCo `force`/`torque`
//! sensor on a site measures the wrench between the site's body and its parent, i.e. what the
//! body's subtree weighs and feels; a site on that fused body would measure the whole wrist
//! and the fingers, and nothing of a push on the gripper that the wrist link takes itself.
//!
//! The split does on the spec what the bundled URDF does by hand:
//!
//! - `arm_7_link` keeps [`WRIST_FLANGE_MASS`] (the flange before the sensor), at its centre of
//!   mass, with the inertia scaled by the mass fraction;
//! - a new body [`tiago::FT_LINK`] is welded to it (no joint, never fused) at
//!   [`tiago::FT_OFFSET_Z`] along its z axis, with the rest of the mass at the same centre of
//!   mass and the rest of the inertia, so the compound inertia is the model's;
//! - the geoms of `arm_7_link` whose centre lies beyond the sensor plane and every child body
//!   (the fingers, with their joints and actuators) move to it.
//!
//! Geoms are recreated field by field (MuJoCo's spec API cannot move a geom to another body);
//! bodies are deep-copied under a frame of the new body (`mjs_attach`, which also copies the
//! actuators that drive their joints) with a temporary prefix, the originals deleted, and the
//! copies renamed back.

use mujoco_rs::prelude::*;
use mujoco_rs::wrappers::mj_editing::{Attach, MjsBody, MjsFrame, MjsGeom, SpecItem};
use taskc_stdlib::tiago;

use crate::error::SimError;

/// Mass left on `arm_7_link` before the sensor, kg: the bundled URDF's wrist flange.
pub const WRIST_FLANGE_MASS: f64 = 0.01;

/// Prefix of the copies while the originals still exist.
const PREFIX: &str = "taskc_split_";

/// Splits the wrist of a model that has `arm_7_link` but neither [`tiago::FT_LINK`] nor a site
/// named [`super::FT_SITE`]. Models that have either are left alone.
pub fn split_wrist(spec: &mut MjSpec, model_name: &str) -> Result<(), SimError> {
    if spec.body(tiago::FT_LINK).is_some() || spec.site(super::FT_SITE).is_some() {
        return Ok(());
    }
    let fail = |what: String| SimError::Mujoco {
        model: model_name.to_owned(),
        message: format!(
            "splitting `{}` at the wrist sensor: {what}",
            tiago::WRIST_LINK
        ),
    };
    let Some(wrist) = spec.body(tiago::WRIST_LINK) else {
        return Ok(());
    };
    let mass = wrist.mass();
    if !(mass.is_finite() && mass > 2.0 * WRIST_FLANGE_MASS) {
        return Ok(());
    }
    let ipos = *wrist.ipos();
    let iquat = *wrist.iquat();
    let inertia = *wrist.inertia();
    let fullinertia = *wrist.fullinertia();
    let children: Vec<String> = wrist
        .body_iter(false)
        .map(|b| b.name().to_owned())
        .collect();
    if children.iter().any(String::is_empty) {
        return Err(fail("it has an unnamed child body".into()));
    }
    let offset = tiago::FT_OFFSET_Z;
    let keep = WRIST_FLANGE_MASS / mass;
    let scaled = |v: [f64; 3], k: f64| v.map(|x| x * k);
    let scaled6 = |v: [f64; 6], k: f64| v.map(|x| x * k);

    let wrist_ptr: *mut MjsBody = spec
        .body_mut(tiago::WRIST_LINK)
        .ok_or_else(|| fail("the body vanished".into()))?;
    #[allow(unsafe_code)]
    // SAFETY: the pointer was taken just now from the live spec; each use below is a short
    // borrow and no two of them overlap.
    let wrist = unsafe { &mut *wrist_ptr };
    wrist.set_mass(WRIST_FLANGE_MASS);
    *wrist.inertia_mut() = scaled(inertia, keep);
    *wrist.fullinertia_mut() = scaled6(fullinertia, keep);
    wrist.set_explicitinertial(true);

    let ft = wrist
        .add_body()
        .with_name(tiago::FT_LINK)
        .with_pos([0.0, 0.0, offset])
        .with_quat([1.0, 0.0, 0.0, 0.0])
        .with_mass(mass - WRIST_FLANGE_MASS)
        .with_ipos([ipos[0], ipos[1], ipos[2] - offset])
        .with_iquat(iquat)
        .with_inertia(scaled(inertia, 1.0 - keep))
        .with_explicitinertial(true);
    *ft.fullinertia_mut() = scaled6(fullinertia, 1.0 - keep);
    ft.set_fuse(false);
    let ft_ptr: *mut MjsBody = ft;

    // Geoms beyond the sensor plane: recreated on the new body, then deleted.
    #[allow(unsafe_code)]
    // SAFETY: as above; `wrist` and `ft` are distinct bodies, borrowed one at a time.
    let (wrist, ft) = unsafe { (&mut *wrist_ptr, &mut *ft_ptr) };
    let mut moved = 0usize;
    for geom in wrist.geom_iter(false) {
        if geom.pos()[2] <= offset {
            continue;
        }
        copy_geom(geom, ft.add_geom(), offset);
        moved += 1;
    }
    for _ in 0..moved {
        let Some(geom) = wrist.geom_iter_mut(false).find(|g| g.pos()[2] > offset) else {
            break;
        };
        // SAFETY: a fresh handle, deleted once; nothing else borrowed across the call.
        #[allow(unsafe_code)]
        unsafe { geom.delete() }.map_err(|e| fail(e.to_string()))?;
    }

    // Child bodies: deep-copied under a frame that undoes the offset, originals deleted.
    let frame: *mut MjsFrame = ft.add_frame().with_pos([0.0, 0.0, -offset]);
    for name in &children {
        let child: *mut MjsBody = spec
            .body_mut(name)
            .ok_or_else(|| fail(format!("child `{name}` vanished")))?;
        #[allow(unsafe_code)]
        // SAFETY: the frame and the child are distinct live elements of the spec; MuJoCo copies
        // the child, and neither handle is used after the originals are deleted.
        unsafe {
            (*frame)
                .attach_by_deep_copy(&mut *child, PREFIX, "")
                .map_err(|e| fail(e.to_string()))?;
            (*child).delete().map_err(|e| fail(e.to_string()))?;
        }
    }
    unprefix(spec).map_err(|e| fail(e.to_string()))
}

/// Copies every field of a geom that matters to the simulation, shifting it by `-dz` along z.
fn copy_geom(from: &MjsGeom, to: &mut MjsGeom, dz: f64) {
    let p = from.pos();
    *to.pos_mut() = [p[0], p[1], p[2] - dz];
    *to.quat_mut() = *from.quat();
    *to.size_mut() = *from.size();
    *to.rgba_mut() = *from.rgba();
    *to.friction_mut() = *from.friction();
    *to.solref_mut() = *from.solref();
    *to.solimp_mut() = *from.solimp();
    to.set_type(from.type_());
    to.set_group(from.group());
    to.set_contype(from.contype());
    to.set_conaffinity(from.conaffinity());
    to.set_condim(from.condim());
    to.set_priority(from.priority());
    to.set_solmix(from.solmix());
    to.set_margin(from.margin());
    to.set_gap(from.gap());
    to.set_mass(from.mass());
    to.set_density(from.density());
    to.set_meshname(from.meshname());
    to.set_material(from.material());
    if !from.name().is_empty() {
        // The original still holds the name; the copy takes it after the original is deleted.
        let _ = to.set_name(&format!("{PREFIX}{}", from.name()));
    }
}

/// Drops [`PREFIX`] from every name that carries it (bodies, joints, geoms, sites, actuators and
/// their targets, excluded body pairs).
fn unprefix(spec: &mut MjSpec) -> Result<(), MjEditError> {
    let strip = |n: &str| n.strip_prefix(PREFIX).map(str::to_owned);
    let bodies: Vec<String> = spec
        .body_iter()
        .filter(|b| b.name().starts_with(PREFIX))
        .map(|b| b.name().to_owned())
        .collect();
    for name in bodies {
        if let (Some(n), Some(b)) = (strip(&name), spec.body_mut(&name)) {
            b.set_name(&n)?;
        }
    }
    for j in spec.joint_iter_mut() {
        if let Some(n) = strip(j.name()) {
            j.set_name(&n)?;
        }
    }
    for g in spec.geom_iter_mut() {
        if let Some(n) = strip(g.name()) {
            g.set_name(&n)?;
        }
    }
    for s in spec.site_iter_mut() {
        if let Some(n) = strip(s.name()) {
            s.set_name(&n)?;
        }
    }
    for a in spec.actuator_iter_mut() {
        if let Some(n) = strip(a.name()) {
            a.set_name(&n)?;
        }
        if let Some(t) = strip(a.target()) {
            a.set_target(&t);
        }
    }
    for e in spec.exclude_iter_mut() {
        if let Some(n) = strip(e.bodyname1()) {
            e.set_bodyname1(&n);
        }
        if let Some(n) = strip(e.bodyname2()) {
            e.set_bodyname2(&n);
        }
    }
    Ok(())
}
