//! Proptest twins of the coverage-guided fuzz targets: the same target bodies
//! (`fuzz/targets.rs`) on the committed seeds and regressions, on random mutations of the
//! seeds, and on random bytes, so that CI runs them on every change. `cargo fuzz` explores
//! much further (RELIABILITY.md has the commands and the figures).

#[path = "../fuzz/targets.rs"]
mod targets;

use std::path::Path;

use proptest::prelude::*;

fn files(dir: &str) -> Vec<Vec<u8>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz").join(dir);
    let mut paths: Vec<_> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(Result::ok)
        .map(|e| e.path())
        .collect();
    paths.sort();
    paths.iter().map(|p| std::fs::read(p).unwrap()).collect()
}

fn seeds(target: &str) -> Vec<Vec<u8>> {
    let mut all = files(&format!("seeds/{target}"));
    if Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/regressions")
        .join(target)
        .exists()
    {
        all.extend(files(&format!("regressions/{target}")));
    }
    assert!(!all.is_empty(), "no seeds for {target}");
    all
}

/// A seed with a few bytes overwritten, inserted or cut: the mutations libFuzzer starts
/// from.
fn mutated(target: &'static str) -> impl Strategy<Value = Vec<u8>> {
    let seeds = seeds(target);
    (
        0..seeds.len(),
        prop::collection::vec((any::<usize>(), any::<u8>(), 0u8..3), 1..6),
    )
        .prop_map(move |(i, edits)| {
            let mut b = seeds[i].clone();
            for (at, byte, kind) in edits {
                if b.is_empty() {
                    b.push(byte);
                    continue;
                }
                let at = at % b.len();
                match kind {
                    0 => b[at] = byte,
                    1 => b.insert(at, byte),
                    _ => b.truncate(at.max(1)),
                }
            }
            b
        })
}

/// Numbers that break arithmetic or sit on a limit's edge.
fn hostile_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-1.0),
        Just(1e-300),
        Just(1e7),
        Just(1e7 + 1.0),
        Just(-1e7),
        Just(1e12),
        Just(4_294_967_296.0),
        -100.0..100.0f64,
        -1e7..1e7f64,
    ]
}

/// A seed request, parsed, with a few structural edits (a number replaced, a field removed,
/// an array element duplicated or dropped), serialised again: requests that pass parsing
/// and reach validation and planning, which random bytes rarely do.
fn edited_json() -> impl Strategy<Value = serde_json::Value> {
    let seeds: Vec<serde_json::Value> = seeds("plan_json")
        .iter()
        .filter_map(|b| serde_json::from_slice(b).ok())
        .collect();
    (
        0..seeds.len(),
        prop::collection::vec(
            (any::<prop::sample::Index>(), 0u8..4, hostile_number()),
            1..5,
        ),
    )
        .prop_map(move |(i, edits)| {
            let mut v = seeds[i].clone();
            for (pick, kind, number) in edits {
                let mut spots = Vec::new();
                collect(&v, String::new(), &mut spots);
                let spot = pick.get(&spots).clone();
                if let Some(target) = v.pointer_mut(&spot) {
                    match (kind, target) {
                        (0, t @ serde_json::Value::Number(_)) => *t = number.into(),
                        (1, serde_json::Value::Object(m)) if !m.is_empty() => {
                            let key = m.keys().nth(pick.index(m.len())).cloned();
                            key.map(|k| m.remove(&k));
                        }
                        (2, serde_json::Value::Array(a)) if !a.is_empty() => {
                            let e = a[pick.index(a.len())].clone();
                            a.push(e);
                        }
                        (3, serde_json::Value::Array(a)) if !a.is_empty() => {
                            a.remove(pick.index(a.len()));
                        }
                        (_, t @ serde_json::Value::Number(_)) => *t = number.into(),
                        _ => {}
                    }
                }
            }
            v
        })
}

/// Every JSON pointer in `v`.
fn collect(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        serde_json::Value::Object(m) => {
            for (k, c) in m {
                collect(c, format!("{at}/{k}"), out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                collect(c, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// The same edited requests as protobuf, for the gRPC decoding target.
fn edited_protobuf() -> impl Strategy<Value = Vec<u8>> {
    edited_json().prop_filter_map("not a request", |v| {
        let req: veer_core::model::PlanRequest = serde_json::from_value(v).ok()?;
        let mut bytes = vec![0u8];
        bytes.extend(prost::Message::encode_to_vec(
            &veer::grpc::convert::plan_request_out(req),
        ));
        Some(bytes)
    })
}

/// Eight-byte floats drawn from the values that break filters, for the UKF target.
fn hostile_floats() -> impl Strategy<Value = Vec<u8>> {
    let value = prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(1.0),
        Just(-1.0),
        Just(f64::MAX),
        Just(f64::MIN),
        Just(f64::MIN_POSITIVE),
        Just(1e-300),
        Just(1e300),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        -1e6..1e6f64,
        any::<f64>(),
    ];
    prop::collection::vec(value, 0..80)
        .prop_map(|v| v.iter().flat_map(|f| f.to_le_bytes()).collect())
}

#[test]
fn seeds_and_regressions_pass_every_target() {
    for s in seeds("plan_json") {
        targets::plan_json(&s);
    }
    for s in seeds("grpc_decode") {
        targets::grpc_decode(&s);
    }
    for s in seeds("ukf") {
        targets::ukf(&s);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(600))]

    #[test]
    fn plan_json_twin(data in prop_oneof![
        3 => edited_json().prop_map(|v| v.to_string().into_bytes()),
        1 => mutated("plan_json"),
        1 => prop::collection::vec(any::<u8>(), 0..512),
    ]) {
        targets::plan_json(&data);
    }

    #[test]
    fn grpc_decode_twin(data in prop_oneof![
        2 => edited_protobuf(),
        1 => mutated("grpc_decode"),
        1 => prop::collection::vec(any::<u8>(), 0..512),
    ]) {
        targets::grpc_decode(&data);
    }

    #[test]
    fn ukf_twin(data in prop_oneof![mutated("ukf"), hostile_floats()]) {
        targets::ukf(&data);
    }
}
