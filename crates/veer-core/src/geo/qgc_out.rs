//! QGroundControl `.plan` documents out (DESIGN §9.6): the request's mission with the
//! answer's detours spliced in as NAV_WAYPOINT SimpleItems, `doJumpId`s renumbered and
//! DO_JUMP targets remapped, everything else copied verbatim.

use serde_json::{Map, Value, json};

use crate::math::{Real, Vec2};

/// MAV_CMD_NAV_WAYPOINT: the mission item a detour point is written as.
const NAV_WAYPOINT: u64 = 16;
/// MAV_CMD_DO_JUMP: param 1 is the target's `doJumpId`.
const DO_JUMP: u64 = 177;
/// MAV_FRAME_GLOBAL: altitude above mean sea level.
const FRAME_GLOBAL: u64 = 0;
/// A flown point this close to a mission waypoint (metres, local frame) is that waypoint;
/// the core copies waypoints, so they match exactly unless merged with an entry point.
const SAME_POINT_M: Real = 1e-6;

/// A waypoint of the mission and its arc length along the path, when there is one.
type Mark = Option<(usize, Real)>;

/// One point of the answer's path.
#[derive(Debug, Clone, Copy)]
pub struct FlownPoint {
    /// Where, in the local frame.
    pub local: Vec2,
    /// Latitude, degrees.
    pub latitude_deg: Real,
    /// Longitude, degrees.
    pub longitude_deg: Real,
    /// On the global path (a waypoint, or a detour's entry or exit) rather than a detour's.
    pub global: bool,
}

/// A mission's waypoint: its item index and its local position.
#[derive(Debug, Clone, Copy)]
pub struct MissionWaypoint {
    /// Index in `mission.items`.
    pub item: usize,
    /// Where, in the local frame.
    pub local: Vec2,
}

/// `doc` (the request field `field`) flown along `path`: items of waypoints the path visits
/// are kept with the non-spatial items after them, the path's other points become
/// NAV_WAYPOINT items in the frame of the leg they replace at its altitude (interpolated
/// along the leg when both ends share a frame). A skipped waypoint that is not a plain
/// NAV_WAYPOINT, has items after it or is a DO_JUMP target is refused, with its field path,
/// and so is a detour into or past a complex item's flight path.
pub fn replanned(
    field: &str,
    doc: &Value,
    waypoints: &[MissionWaypoint],
    path: &[FlownPoint],
) -> Result<Value, (String, String)> {
    let Some(items) = doc
        .get("mission")
        .and_then(|m| m.get("items"))
        .and_then(Value::as_array)
    else {
        return Ok(doc.clone());
    };
    let Some(first) = waypoints.first() else {
        return Ok(doc.clone());
    };
    let jump_targets: Vec<u64> = all_items(items)
        .filter(|i| command(i) == Some(DO_JUMP))
        .filter_map(|i| param(i, 0).map(|p| p as u64))
        .collect();
    // Each item with waypoints (a complex item has several) owns them and the non-spatial
    // items up to the next such item.
    let group = |k: usize| {
        let item = waypoints[k].item;
        let end = waypoints[k..]
            .iter()
            .find(|w| w.item != item)
            .map_or(items.len(), |w| w.item);
        item..end
    };
    let complex = |k: usize| is_complex(&items[waypoints[k].item]);
    let cut_into = |k: usize| {
        let item = &items[waypoints[k].item];
        let kind = item
            .get("complexItemType")
            .and_then(Value::as_str)
            .unwrap_or("complex item");
        (
            format!("{field}.mission.items[{}]", waypoints[k].item),
            format!(
                "a detour would cut into this {kind}'s flight path, which veer does not \
                 rewrite; move the obstacle's margin off it or plan without it (DESIGN §9.6)"
            ),
        )
    };
    // (old index or None for a new item, item).
    let mut out: Vec<(Option<usize>, Value)> = (0..first.item)
        .map(|i| (Some(i), items[i].clone()))
        .collect();
    let mut arc = 0.0;
    let mut previous: Option<(usize, Real)> = None;
    let mut pending: Vec<(FlownPoint, Real)> = Vec::new();
    let mut next = 0;
    let mut added = false;
    let mut dropped = false;
    for (i, pt) in path.iter().enumerate() {
        if i > 0 {
            arc += (pt.local - path[i - 1].local).norm();
        }
        let hit = pt
            .global
            .then(|| {
                (next..waypoints.len())
                    .find(|&k| (waypoints[k].local - pt.local).norm() <= SAME_POINT_M)
            })
            .flatten();
        let Some(k) = hit else {
            pending.push((*pt, arc));
            continue;
        };
        if let Some((p, _)) = previous
            && waypoints[p].item == waypoints[k].item
        {
            // Within one complex item nothing may be added or left out.
            if !pending.is_empty() || k != p + 1 {
                return Err(cut_into(k));
            }
            previous = Some((k, arc));
            next = k + 1;
            continue;
        }
        for s in next..k {
            if complex(s) {
                return Err(cut_into(s));
            }
            skippable(field, items, group(s), &jump_targets)?;
            dropped = true;
        }
        added |= !pending.is_empty();
        for (p, s) in pending.drain(..) {
            let leg = (previous, Some((k, arc)));
            out.push((None, new_item(items, waypoints, leg, p, s)));
        }
        out.extend(group(k).map(|j| (Some(j), items[j].clone())));
        previous = Some((k, arc));
        next = k + 1;
    }
    for s in next..waypoints.len() {
        if complex(s) {
            return Err(cut_into(s));
        }
        skippable(field, items, group(s), &jump_targets)?;
        dropped = true;
    }
    added |= !pending.is_empty();
    for (p, s) in pending.drain(..) {
        out.push((None, new_item(items, waypoints, (previous, None), p, s)));
    }
    if !added && !dropped {
        return Ok(doc.clone());
    }
    Ok(with_items(doc, renumbered(out)))
}

fn is_complex(item: &Value) -> bool {
    item.get("type").and_then(Value::as_str) == Some("ComplexItem")
}

/// A complex item's own mission items (a survey's `TransectStyleComplexItem.Items`).
fn inner_items(item: &Value) -> &[Value] {
    item.get("TransectStyleComplexItem")
        .and_then(|t| t.get("Items"))
        .and_then(Value::as_array)
        .map_or(&[], Vec::as_slice)
}

/// Every SimpleItem of the mission in sequence order, complex items' own included.
fn all_items(items: &[Value]) -> impl Iterator<Item = &Value> {
    items.iter().flat_map(|i| {
        if is_complex(i) {
            inner_items(i).iter().collect::<Vec<_>>()
        } else {
            vec![i]
        }
    })
}

fn command(item: &Value) -> Option<u64> {
    item.get("command").and_then(Value::as_u64)
}

/// Param `k + 1` of an item; params 5-7 of a mission version 1 item are its `coordinate`.
fn param(item: &Value, k: usize) -> Option<Real> {
    let params = item.get("params")?.as_array()?;
    if params.len() == 4 && k >= 4 {
        return item.get("coordinate")?.as_array()?.get(k - 4)?.as_f64();
    }
    params.get(k)?.as_f64()
}

/// Whether the waypoint whose items are `group` may be left out of the mission.
fn skippable(
    field: &str,
    items: &[Value],
    group: std::ops::Range<usize>,
    jump_targets: &[u64],
) -> Result<(), (String, String)> {
    for j in group.clone() {
        let item = &items[j];
        let at = format!("{field}.mission.items[{j}]");
        let why = if j == group.start && command(item) != Some(NAV_WAYPOINT) {
            Some(format!(
                "the detour skips this item (command {}), which is more than a waypoint",
                command(item).unwrap_or_default()
            ))
        } else if j > group.start {
            Some(format!(
                "the detour skips the waypoint before this item (command {}), which would \
                 then never run",
                command(item).unwrap_or_default()
            ))
        } else if item
            .get("doJumpId")
            .and_then(Value::as_u64)
            .is_some_and(|id| jump_targets.contains(&id))
        {
            Some("the detour skips this waypoint, which a DO_JUMP targets".into())
        } else {
            None
        };
        if let Some(why) = why {
            return Err((
                at,
                format!(
                    "{why}; move the item off the obstacle's margin or plan without it \
                     (DESIGN §9.6)"
                ),
            ));
        }
    }
    Ok(())
}

/// A NAV_WAYPOINT at `p`, `s` metres along the path, on the leg from the waypoint
/// `leg.0` to `leg.1` (each with its arc length).
fn new_item(
    items: &[Value],
    waypoints: &[MissionWaypoint],
    leg: (Mark, Mark),
    p: FlownPoint,
    s: Real,
) -> Value {
    // A complex item's end is its first or last own item.
    let end = |k: usize, last: bool| {
        let item = &items[waypoints[k].item];
        if is_complex(item) {
            let inner = inner_items(item);
            if last { inner.last() } else { inner.first() }
        } else {
            Some(item)
        }
    };
    let from = leg.0.and_then(|(k, a)| Some((end(k, true)?, a)));
    let to = leg.1.and_then(|(k, a)| Some((end(k, false)?, a)));
    let Some((template, _)) = from.or(to) else {
        return waypoint_item(None, FRAME_GLOBAL, p, None);
    };
    let frame = template
        .get("frame")
        .and_then(Value::as_u64)
        .unwrap_or(FRAME_GLOBAL);
    let altitude = match (from, to) {
        (Some((a, sa)), Some((b, sb)))
            if b.get("frame").and_then(Value::as_u64) == Some(frame) && sb > sa =>
        {
            match (param(a, 6), param(b, 6)) {
                (Some(za), Some(zb)) => Some(za + (zb - za) * ((s - sa) / (sb - sa))),
                (za, _) => za,
            }
        }
        _ => param(template, 6),
    };
    waypoint_item(Some(template), frame, p, altitude)
}

/// A NAV_WAYPOINT SimpleItem with the altitude keys of `template` (QGroundControl 4 writes
/// `Altitude`, `AltitudeMode` and `AMSLAltAboveTerrain` besides the params).
fn waypoint_item(
    template: Option<&Value>,
    frame: u64,
    p: FlownPoint,
    altitude: Option<Real>,
) -> Value {
    let mut item = Map::new();
    if let Some(t) = template {
        if t.get("Altitude").is_some() {
            item.insert("Altitude".into(), json!(altitude));
        }
        if let Some(mode) = t.get("AltitudeMode") {
            item.insert("AltitudeMode".into(), mode.clone());
        }
        if t.get("AMSLAltAboveTerrain").is_some() {
            item.insert("AMSLAltAboveTerrain".into(), Value::Null);
        }
    }
    item.insert("autoContinue".into(), json!(true));
    item.insert("command".into(), json!(NAV_WAYPOINT));
    item.insert("doJumpId".into(), json!(0));
    item.insert("frame".into(), json!(frame));
    if template.is_some_and(|t| t.get("coordinate").is_some()) {
        // Mission version 1: the position beside 4 params.
        item.insert(
            "coordinate".into(),
            json!([p.latitude_deg, p.longitude_deg, altitude]),
        );
        item.insert("params".into(), json!([0, 0, 0, null]));
    } else {
        item.insert(
            "params".into(),
            json!([0, 0, 0, null, p.latitude_deg, p.longitude_deg, altitude]),
        );
    }
    item.insert("type".into(), json!("SimpleItem"));
    Value::Object(item)
}

/// Items numbered 1, 2, … in sequence order (QGroundControl's sequence, the planned home
/// being 0; a complex item's own items take their numbers in it), DO_JUMP targets following
/// their items.
fn renumbered(mut out: Vec<(Option<usize>, Value)>) -> Vec<Value> {
    // Old number → new, for the items that were there before.
    let mut ids = std::collections::HashMap::new();
    let mut n = 0u64;
    for (old, item) in &out {
        let own = if is_complex(item) {
            inner_items(item).iter().collect()
        } else {
            vec![item]
        };
        for i in own {
            n += 1;
            if let (Some(_), Some(id)) = (old, i.get("doJumpId").and_then(Value::as_u64)) {
                ids.insert(id, n);
            }
        }
    }
    let mut n = 0u64;
    let mut number = |i: &mut Value| {
        n += 1;
        if let Some(obj) = i.as_object_mut() {
            if obj.contains_key("doJumpId") {
                obj.insert("doJumpId".into(), json!(n));
            }
            let jump = obj.get("command").and_then(Value::as_u64) == Some(DO_JUMP);
            if let Some(params) = obj.get_mut("params").and_then(Value::as_array_mut)
                && jump
                && let Some(target) = params
                    .first()
                    .and_then(Value::as_f64)
                    .and_then(|t| ids.get(&(t as u64)))
            {
                params[0] = json!(target);
            }
        }
    };
    for (_, item) in &mut out {
        if is_complex(item) {
            if let Some(inner) = item
                .get_mut("TransectStyleComplexItem")
                .and_then(|t| t.get_mut("Items"))
                .and_then(Value::as_array_mut)
            {
                inner.iter_mut().for_each(&mut number);
            }
        } else {
            number(item);
        }
    }
    out.into_iter().map(|(_, item)| item).collect()
}

fn with_items(doc: &Value, items: Vec<Value>) -> Value {
    let mut doc = doc.clone();
    if let Some(m) = doc.get_mut("mission").and_then(Value::as_object_mut) {
        m.insert("items".into(), Value::Array(items));
    }
    doc
}

/// A `.plan` for a mission given as a list of positions (no `qgc_plan` in the request):
/// one NAV_WAYPOINT per position, altitudes above mean sea level (MAV_FRAME_GLOBAL), the
/// first position as the planned home.
#[must_use]
pub fn from_positions(positions: &[(Real, Real, Option<Real>)], speed: Real) -> Value {
    let items: Vec<Value> = positions
        .iter()
        .enumerate()
        .map(|(i, &(lat, lon, alt))| {
            let p = FlownPoint {
                local: Vec2::zeros(),
                latitude_deg: lat,
                longitude_deg: lon,
                global: true,
            };
            let mut item = waypoint_item(None, FRAME_GLOBAL, p, alt);
            item["doJumpId"] = json!(i + 1);
            item
        })
        .collect();
    let home = positions
        .first()
        .map_or(json!([0, 0, 0]), |&(lat, lon, alt)| {
            json!([lat, lon, alt.unwrap_or(0.0)])
        });
    json!({
        "fileType": "Plan",
        "groundStation": "veer",
        "version": 1,
        "mission": {
            "version": 2,
            "firmwareType": 0,
            "vehicleType": 0,
            "cruiseSpeed": speed,
            "hoverSpeed": speed,
            "plannedHomePosition": home,
            "items": items,
        },
        "geoFence": { "version": 2, "polygons": [], "circles": [] },
        "rallyPoints": { "version": 2, "points": [] },
    })
}
