//! How a run's channels are laid out in a recording: each channel belongs to
//! a *subsystem* (the vehicle body, a corner or an indexed unit such as a
//! bogie, axle or drive, or the drive and loads without an index), read from
//! its sensor name. Channels of one subsystem and rate form a *group*: one
//! entity `signals/<subsystem>/<rate>hz` whose rows hold one value per
//! channel (a multi-instance scalar), sharing one time column whatever their
//! units (the blueprint shows each unit in a view of its own by selecting
//! instances; [`crate::record::blueprint`]).
//!
//! Subsystem rule, on the `_`-separated tokens of the sensor name: a corner
//! token (`fl`, `fr`, `rl`, `rr`, `lf`, `lr`, `rf`, `ml`, `mr`, and
//! `l`/`r` only together with an index) gives `corner_<token>`; otherwise the
//! first token ending in a digit gives `unit_<digits>` (`ab1_l_acc`,
//! `motor_1`, `pn1_acc` → `unit_1`); otherwise sensors of body motion go to
//! `body` and element or input sensors to `drive_and_loads`.

use crate::sensor::Channel;

const CORNERS: [&str; 9] = ["fl", "fr", "rl", "rr", "lf", "lr", "rf", "ml", "mr"];

/// Subsystem of a sensor (see the module doc); `motion`: the sensor measures
/// body or joint motion (not an element output or an input).
pub fn subsystem(sensor: &str, motion: bool) -> String {
    let toks: Vec<&str> = sensor.split('_').collect();
    if let Some(c) = toks.iter().find(|t| CORNERS.contains(t)) {
        return format!("corner_{c}");
    }
    for t in &toks {
        let digits: String = t
            .chars()
            .skip_while(|c| !c.is_ascii_digit())
            .take_while(|c| c.is_ascii_digit())
            .collect();
        if !digits.is_empty() {
            return format!("unit_{digits}");
        }
    }
    if motion {
        "body".into()
    } else {
        "drive_and_loads".into()
    }
}

/// A unit as an entity-path token: `m/s²` → `m_per_s2`, `` → `1`.
pub fn unit_token(unit: &str) -> String {
    if unit.is_empty() {
        return "1".into();
    }
    let mut s = String::new();
    for ch in unit.chars() {
        match ch {
            '/' => s.push_str("_per_"),
            '²' => s.push('2'),
            '³' => s.push('3'),
            '·' | ' ' | '*' => s.push('_'),
            c if c.is_ascii_alphanumeric() => s.push(c),
            _ => s.push('_'),
        }
    }
    s
}

fn rate_token(r: f64) -> String {
    if (r - r.round()).abs() < 1e-9 {
        format!("{}", r.round() as i64)
    } else {
        format!("{r}").replace('.', "p")
    }
}

/// One group of channels logged together.
#[derive(Clone, Debug)]
pub struct Group {
    pub entity: String,
    pub subsystem: String,
    pub rate_hz: f64,
    /// Channel indices, ascending.
    pub members: Vec<usize>,
    /// Unit of each member.
    pub units: Vec<&'static str>,
}

/// Groups of `channels` (in order of first appearance).
pub fn groups(channels: &[Channel]) -> Vec<Group> {
    let mut out: Vec<Group> = Vec::new();
    for (c, ch) in channels.iter().enumerate() {
        let sub = subsystem(&ch.sensor, ch.motion);
        let hit = out
            .iter_mut()
            .find(|g| g.subsystem == sub && (g.rate_hz - ch.rate_hz).abs() < 1e-9 * ch.rate_hz);
        match hit {
            Some(g) => {
                g.members.push(c);
                g.units.push(ch.unit);
            }
            None => out.push(Group {
                entity: format!("signals/{sub}/{}hz", rate_token(ch.rate_hz)),
                subsystem: sub,
                rate_hz: ch.rate_hz,
                members: vec![c],
                units: vec![ch.unit],
            }),
        }
    }
    out
}

/// The name a viewer shows for a channel: `name [unit]`.
pub fn series_name(ch: &Channel) -> String {
    if ch.unit.is_empty() {
        format!("{} [1]", ch.name)
    } else {
        format!("{} [{}]", ch.name, ch.unit)
    }
}

/// The body a 3D view follows: the heaviest body that is not the ground.
pub fn followed_body(model: &crate::model::Model) -> Option<usize> {
    (1..model.bodies.len()).max_by(|&a, &b| model.bodies[a].mass.total_cmp(&model.bodies[b].mass))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subsystems_of_the_shipped_sensor_names() {
        assert_eq!(subsystem("tyre_fl", false), "corner_fl");
        assert_eq!(subsystem("stator_acc_rr", true), "corner_rr");
        assert_eq!(subsystem("fl_rotor_acc", true), "corner_fl");
        assert_eq!(subsystem("acc_lf", true), "corner_lf");
        assert_eq!(subsystem("ab1_l_acc", true), "unit_1");
        assert_eq!(subsystem("motor_3_acc", true), "unit_3");
        assert_eq!(subsystem("wheel_1l", false), "unit_1");
        assert_eq!(subsystem("body_acc", true), "body");
        assert_eq!(subsystem("speed_target", false), "drive_and_loads");
        assert_eq!(unit_token("m/s²"), "m_per_s2");
        assert_eq!(unit_token("N·m"), "N_m");
    }
}
