//! The viewer layout stored in every recording (a rerun blueprint):
//!
//! - left, a 3D view of the vehicle whose space origin is the heaviest body
//!   (the view frames the vehicle and follows it down the road or track),
//!   with the provenance and notes below it;
//! - right, a grid with one container per subsystem (body, each corner or
//!   indexed unit, drive and loads), each holding one time-series view per
//!   unit (one axis per unit; all rates of that unit together): the view
//!   takes the subsystem's entities and shows only the instances in that
//!   unit (a `SeriesLines` `visible_series` override per entity);
//! - maps and spectra (images logged at the end of the run) in a grid of
//!   their own, one view each.
//!
//! Sent at the end of the run, when the images are known; the viewer
//! (rerun 0.36) activates it on opening the file.

use crate::model::Model;
use crate::record::layout::Group;
use rerun::SeriesLines;
use rerun::blueprint::{
    Blueprint, BlueprintActivation, ContainerLike, Grid, Horizontal, Spatial2DView, Spatial3DView,
    TextDocumentView, TimeSeriesView, Vertical,
};

/// Builds the blueprint of a recording.
pub fn build(model: &Model, groups: &[Group], images: &[String], texts: &[String]) -> Blueprint {
    let origin = match crate::record::layout::followed_body(model) {
        Some(b) => format!("/vehicle/{}", model.bodies[b].name),
        None => "/vehicle".to_string(),
    };
    let view3d = Spatial3DView::new(format!("{} (following {origin})", model.name))
        .with_origin(origin.as_str())
        .with_contents(["/vehicle/**"]);
    let mut left: Vec<ContainerLike> = vec![view3d.into()];
    let mut docs = vec!["/provenance".to_string()];
    docs.extend(texts.iter().map(|t| format!("/{t}")));
    left.push(
        TextDocumentView::new("provenance and notes")
            .with_contents(docs)
            .into(),
    );
    let left = Vertical::new(left).with_row_shares([3.0f32, 1.0]);
    // Subsystems in order of first appearance; one view per unit.
    let mut subs: Vec<&str> = Vec::new();
    for g in groups {
        if !subs.contains(&g.subsystem.as_str()) {
            subs.push(&g.subsystem);
        }
    }
    let mut boxes: Vec<ContainerLike> = Vec::new();
    for s in &subs {
        let mut units: Vec<&str> = Vec::new();
        for g in groups.iter().filter(|g| g.subsystem == *s) {
            for u in &g.units {
                if !units.contains(u) {
                    units.push(u);
                }
            }
        }
        let views: Vec<ContainerLike> = units
            .iter()
            .map(|u| {
                let label = if u.is_empty() { "1" } else { u };
                let mut view = TimeSeriesView::new(format!("{s} [{label}]"));
                let mut ents = Vec::new();
                for g in groups
                    .iter()
                    .filter(|g| g.subsystem == *s && g.units.contains(u))
                {
                    let ent = format!("/{}", g.entity);
                    let shown =
                        SeriesLines::new().with_visible_series(g.units.iter().map(|x| x == u));
                    view = view.with_override(ent.as_str(), &shown);
                    ents.push(ent);
                }
                view.with_contents(ents).into()
            })
            .collect();
        boxes.push(Vertical::new(views).with_name(s.to_string()).into());
    }
    let signals = Grid::new(boxes).with_name("signals");
    let mut root: Vec<ContainerLike> = vec![left.into(), signals.into()];
    if !images.is_empty() {
        let maps: Vec<ContainerLike> = images
            .iter()
            .map(|e| {
                Spatial2DView::new(e.rsplit('/').next().unwrap_or(e).to_string())
                    .with_origin(format!("/{e}").as_str())
                    .into()
            })
            .collect();
        root.push(Grid::new(maps).with_name("maps and spectra").into());
    }
    Blueprint::new(Horizontal::new(root))
}

/// Sends the blueprint into the recording.
pub fn send(
    rec: &rerun::RecordingStream,
    model: &Model,
    groups: &[Group],
    images: &[String],
    texts: &[String],
) -> Result<(), String> {
    build(model, groups, images, texts)
        .send(rec, BlueprintActivation::default())
        .map_err(|e| e.to_string())
}
