//! Mission Planner's `QGC WPL 110` text missions (`.waypoints`, DESIGN §9.6), read as and
//! written from the `.plan` documents the rest of the front end handles: a header line,
//! then one line per item with 12 tab-separated fields: index, current, frame, command,
//! params 1-4, latitude, longitude, altitude, autocontinue. Line 0 is the home position.

use serde_json::{Value, json};

/// The first line of a `QGC WPL 110` file.
pub const HEADER: &str = "QGC WPL 110";

/// Whether `text` is a `QGC WPL 110` mission.
#[must_use]
pub fn is_wpl(text: &str) -> bool {
    text.trim_start().starts_with(HEADER)
}

/// The `.plan` document of the mission `text` (`name` is the file's, for messages): its
/// home line as the planned home, its other lines as SimpleItems numbered by their index,
/// so DO_JUMP targets (an index in this format) stay valid. Every problem names its line.
pub fn to_plan(name: &str, text: &str) -> Result<Value, Vec<(String, String)>> {
    let mut bad = Vec::new();
    let mut home = None;
    let mut items = Vec::new();
    let mut lines = text.lines().enumerate();
    if lines.next().is_none_or(|(_, l)| l.trim() != HEADER) {
        bad.push((format!("{name}:1"), format!("must be `{HEADER}`")));
    }
    for (n, line) in lines {
        let at = format!("{name}:{}", n + 1);
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() != 12 {
            bad.push((at, format!("needs 12 fields, got {}", fields.len())));
            continue;
        }
        let numbers: Result<Vec<f64>, _> = fields.iter().map(|f| f.parse::<f64>()).collect();
        let Ok(v) = numbers.map_err(|e| bad.push((at.clone(), format!("not a number: {e}"))))
        else {
            continue;
        };
        if !v.iter().all(|x| x.is_finite()) {
            bad.push((at, "every field must be a finite number".into()));
            continue;
        }
        let integer = |x: f64| (x >= 0.0 && x.fract() == 0.0).then_some(x as u64);
        let (Some(index), Some(frame), Some(command)) =
            (integer(v[0]), integer(v[2]), integer(v[3]))
        else {
            bad.push((
                at,
                "index, frame and command must be whole numbers ≥ 0".into(),
            ));
            continue;
        };
        if index == 0 {
            home = Some(json!([v[8], v[9], v[10]]));
            continue;
        }
        items.push(json!({
            "autoContinue": v[11] != 0.0,
            "command": command,
            "doJumpId": index,
            "frame": frame,
            "params": [v[4], v[5], v[6], v[7], v[8], v[9], v[10]],
            "type": "SimpleItem",
        }));
    }
    if items.is_empty() && bad.is_empty() {
        bad.push((name.to_string(), "has no mission items".into()));
    }
    if !bad.is_empty() {
        return Err(bad);
    }
    let mut mission = json!({ "version": 2, "items": items });
    if let Some(h) = home {
        mission["plannedHomePosition"] = h;
    }
    Ok(json!({
        "fileType": "Plan",
        "groundStation": "veer (from QGC WPL 110)",
        "version": 1,
        "mission": mission,
    }))
}

/// The `.plan` document `doc` as `QGC WPL 110` text: the planned home as line 0, the
/// SimpleItems after it numbered from 1 (their `doJumpId`s, as veer writes them).
#[must_use]
pub fn from_plan(doc: &Value) -> String {
    let number = |v: Option<&Value>| v.and_then(Value::as_f64).unwrap_or(0.0);
    let mut out = format!("{HEADER}\n");
    let home = doc
        .get("mission")
        .and_then(|m| m.get("plannedHomePosition"));
    let h = |k: usize| number(home.and_then(|h| h.get(k)));
    out.push_str(&format!(
        "0\t1\t0\t16\t0\t0\t0\t0\t{}\t{}\t{}\t1\n",
        h(0),
        h(1),
        h(2)
    ));
    let items = doc
        .get("mission")
        .and_then(|m| m.get("items"))
        .and_then(Value::as_array)
        .map_or(&[][..], Vec::as_slice);
    for (i, item) in items.iter().enumerate() {
        let p = |k: usize| number(item.get("params").and_then(|p| p.get(k)));
        let auto = item
            .get("autoContinue")
            .and_then(Value::as_bool)
            .unwrap_or(true);
        out.push_str(&format!(
            "{}\t0\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n",
            i + 1,
            number(item.get("frame")),
            number(item.get("command")),
            p(0),
            p(1),
            p(2),
            p(3),
            p(4),
            p(5),
            p(6),
            u8::from(auto)
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const MISSION: &str = "QGC WPL 110\n\
        0\t1\t0\t16\t0\t0\t0\t0\t47.3977420\t8.5455940\t488.0\t1\n\
        1\t0\t3\t22\t15\t0\t0\t0\t0\t0\t30\t1\n\
        2\t0\t3\t16\t0\t0\t0\t0\t47.3977420\t8.5522220\t30\t1\n\
        3\t0\t2\t177\t2\t1\t0\t0\t0\t0\t0\t1\n";

    #[test]
    fn a_mission_reads_as_a_plan_and_writes_back_the_same_numbers() {
        let plan = to_plan("m.waypoints", MISSION).expect("a mission");
        assert_eq!(
            plan["mission"]["plannedHomePosition"],
            json!([47.397742, 8.545594, 488.0])
        );
        let items = plan["mission"]["items"].as_array().expect("items");
        assert_eq!(items.len(), 3);
        assert_eq!(items[1]["params"][5], json!(8.552222));
        assert_eq!(items[2]["command"], json!(177));
        assert_eq!(items[2]["doJumpId"], json!(3));
        let text = from_plan(&plan);
        let again = to_plan("again", &text).expect("a mission");
        assert_eq!(again, plan);
        assert!(text.starts_with("QGC WPL 110\n0\t1\t0\t16\t"));
    }

    #[test]
    fn a_bad_line_is_named() {
        let bad = to_plan("m.waypoints", "QGC WPL 110\n1\t0\t3\t16\t0\t0\n").expect_err("bad");
        assert_eq!(bad[0].0, "m.waypoints:2");
        let bad = to_plan("m.waypoints", "QGC WPL 100\n").expect_err("bad");
        assert_eq!(bad[0].0, "m.waypoints:1");
    }
}
