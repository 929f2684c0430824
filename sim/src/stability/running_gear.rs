//! Which wheelsets run in which bogie: a wheelset belongs to the bogie frame
//! (body kind `bogie`) that a suspension element connects it to; a wheelset
//! connected to no bogie frame (the teaching `wheelset` model, a two-axle
//! wagon) forms a group of its own. Used to report per bogie where the
//! ramp-down run's wheelsets settle and which bogie dominates a linear mode.

use vehicle_models::Vehicle;
use vehicle_models::schema::BodyKind;

/// One bogie (or a lone wheelset) and the wheelsets it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningGear {
    /// Name of the bogie frame body, or of the lone wheelset.
    pub name: String,
    /// Whether `name` is a bogie frame.
    pub is_bogie: bool,
    /// Positions of its wheelsets in [`Vehicle::wheelsets`] (front to rear).
    pub wheelsets: Vec<usize>,
}

/// The bogies of `vehicle` with their wheelsets, in the order of their first
/// wheelset (front to rear).
pub fn running_gear(vehicle: &Vehicle) -> Vec<RunningGear> {
    let mut out: Vec<RunningGear> = Vec::new();
    for (k, &w) in vehicle.wheelsets().iter().enumerate() {
        let ws_name = vehicle.bodies[w].name.as_str();
        let bogie = vehicle.elements.iter().find_map(|e| {
            let (a, b) = e.bodies();
            let other = if a == ws_name {
                b
            } else if b == ws_name {
                a
            } else {
                return None;
            };
            let i = vehicle.body_index(other)?;
            (vehicle.bodies[i].kind == BodyKind::Bogie).then(|| other.to_string())
        });
        match bogie {
            Some(name) => match out.iter_mut().find(|g| g.is_bogie && g.name == name) {
                Some(g) => g.wheelsets.push(k),
                None => out.push(RunningGear {
                    name,
                    is_bogie: true,
                    wheelsets: vec![k],
                }),
            },
            None => out.push(RunningGear {
                name: ws_name.to_string(),
                is_bogie: false,
                wheelsets: vec![k],
            }),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crh380a_has_two_bogies_of_two_wheelsets() {
        let v = vehicle_models::builtin::load("crh380a").unwrap();
        let g = running_gear(&v);
        assert_eq!(g.len(), 2, "{g:?}");
        assert_eq!((g[0].name.as_str(), g[0].is_bogie), ("bf1", true));
        assert_eq!(g[0].wheelsets, vec![0, 1]);
        assert_eq!((g[1].name.as_str(), g[1].is_bogie), ("bf2", true));
        assert_eq!(g[1].wheelsets, vec![2, 3]);
    }

    #[test]
    fn a_lone_wheelset_is_its_own_group() {
        let v = vehicle_models::builtin::load("wheelset").unwrap();
        let g = running_gear(&v);
        assert_eq!(g.len(), 1, "{g:?}");
        assert!(!g[0].is_bogie);
        assert_eq!(g[0].wheelsets, vec![0]);
    }
}
