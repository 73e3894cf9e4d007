//! Thousands of mutated case files (wrong types, missing and unknown keys, NaN, ±∞, negative,
//! zero and huge values, and random combinations of these): each one either loads, and then builds
//! a tank without a panic, or is refused with a message that names a field. Never a panic.

use std::panic::{catch_unwind, AssertUnwindSafe};

use slosh::case::{Case, CaseError, DEFAULT_CASE_TOML};
use slosh::sph::simulation::TankSimulation;
use toml::Value;

/// A small deterministic generator (SplitMix64), so a failure names a reproducible seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Dotted paths of every leaf (numbers, strings, booleans, array elements) of a TOML table.
fn leaves(v: &Value, prefix: &str, out: &mut Vec<String>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                let p = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                leaves(v, &p, out);
            }
        }
        Value::Array(a) if a.iter().all(|x| !x.is_table()) => {
            out.push(prefix.to_string());
            for (i, v) in a.iter().enumerate() {
                leaves(v, &format!("{prefix}[{i}]"), out);
            }
        }
        Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                leaves(v, &format!("{prefix}[{i}]"), out);
            }
        }
        _ => out.push(prefix.to_string()),
    }
}

/// The parent container of `path` and the last step (`Ok(key)` or `Err(index)`).
fn parent<'a>(root: &'a mut Value, path: &str) -> Option<(&'a mut Value, Result<String, usize>)> {
    let mut steps: Vec<Result<String, usize>> = Vec::new();
    for part in path.split('.') {
        let (name, rest) = part.split_once('[').map_or((part, ""), |(n, r)| (n, r));
        steps.push(Ok(name.to_string()));
        for idx in rest.split('[').filter(|s| !s.is_empty()) {
            steps.push(Err(idx.trim_end_matches(']').parse().ok()?));
        }
    }
    let last = steps.pop()?;
    let mut node = root;
    for s in steps {
        node = match s {
            Ok(k) => node.get_mut(k.as_str())?,
            Err(i) => node.get_mut(i)?,
        };
    }
    Some((node, last))
}

/// The last key name of a path (`probes.velocity[3][1]` → `velocity`).
fn leaf_name(path: &str) -> &str {
    let last = path.rsplit('.').next().unwrap_or(path);
    last.split('[').next().unwrap_or(last)
}

const MUTATIONS: usize = 12;

/// Applies mutation `kind` at `path`; returns false when it does not apply there.
fn mutate(root: &mut Value, path: &str, kind: usize) -> bool {
    let Some((node, last)) = parent(root, path) else { return false };
    let slot = match &last {
        Ok(k) => node.get_mut(k.as_str()),
        Err(i) => node.get_mut(*i),
    };
    let Some(slot) = slot else { return false };
    let old = slot.clone();
    let scaled = |f: f64| -> Value {
        match &old {
            Value::Float(x) => Value::Float(x * f),
            Value::Integer(x) => Value::Float(*x as f64 * f),
            other => other.clone(),
        }
    };
    *slot = match kind {
        0 => Value::String("oops".into()),
        1 => Value::Boolean(true),
        2 => Value::Array(vec![Value::Float(1.0)]),
        3 => Value::Float(f64::NAN),
        4 => Value::Float(f64::INFINITY),
        5 => Value::Float(-1.0),
        6 => Value::Float(0.0),
        7 => Value::Float(1e300),
        8 => scaled(-1.0),
        9 => scaled(100.0),
        10 => scaled(0.01),
        _ => {
            // Missing key (or an emptied array element list).
            match (node, last) {
                (Value::Table(t), Ok(k)) => {
                    t.remove(&k);
                }
                (Value::Array(a), Err(i)) => {
                    a.remove(i);
                }
                _ => return false,
            }
            return true;
        }
    };
    true
}

enum Outcome {
    Loaded,
    RefusedNamingIt,
    RefusedNamingAnother,
}

/// Loads `text`; panics (the test's failure) if loading or building the tank panics or if a
/// refusal names no field.
fn check(text: &str, mutated: &[String], seed: u64) -> Outcome {
    let result = catch_unwind(AssertUnwindSafe(|| Case::from_toml_str(text)));
    let result = result.unwrap_or_else(|_| panic!("seed {seed}: loading panicked\n{text}"));
    match result {
        Ok(case) => {
            // Build the tank when it is small enough to be cheap: no panic either.
            let cells = case.tank.length * case.tank.height / (case.resolution.dp.powi(2));
            if cells < 60_000.0 {
                let built = catch_unwind(AssertUnwindSafe(|| TankSimulation::new(&case)));
                assert!(built.is_ok(), "seed {seed}: a case that loads panics when built\n{text}");
            }
            Outcome::Loaded
        }
        Err(e) => {
            let msg = e.to_string();
            if mutated.iter().any(|p| msg.contains(leaf_name(p))) {
                Outcome::RefusedNamingIt
            } else if let CaseError::Range { field, .. } = &e {
                // A consistency check names the dependent field (probes outside a tank made
                // shorter, say): it must still be a real field path.
                assert!(!field.is_empty(), "seed {seed}: {msg}");
                Outcome::RefusedNamingAnother
            } else {
                panic!("seed {seed}: refusal names none of {mutated:?}: {msg}\n{text}");
            }
        }
    }
}

#[test]
fn mutated_case_files_load_or_are_refused_naming_the_field() {
    let base: Value = toml::from_str(DEFAULT_CASE_TOML).unwrap();
    let mut paths = Vec::new();
    leaves(&base, "", &mut paths);
    assert!(paths.len() > 40, "{paths:?}");
    let (mut loaded, mut named, mut other, mut total) = (0, 0, 0, 0);
    let mut tally = |o: Outcome| match o {
        Outcome::Loaded => loaded += 1,
        Outcome::RefusedNamingIt => named += 1,
        Outcome::RefusedNamingAnother => other += 1,
    };

    // Every single mutation at every leaf.
    for path in &paths {
        for kind in 0..MUTATIONS {
            let mut v = base.clone();
            if mutate(&mut v, path, kind) {
                tally(check(
                    &toml::to_string(&v).unwrap(),
                    std::slice::from_ref(path),
                    kind as u64,
                ));
                total += 1;
            }
        }
    }
    // Unknown keys in every table.
    for table in ["", "tank", "fluid", "resolution", "gravity", "excitation", "baffle", "probes"] {
        let mut v = base.clone();
        let t = if table.is_empty() { Some(&mut v) } else { v.get_mut(table) };
        t.unwrap().as_table_mut().unwrap().insert("lenght".into(), Value::Float(1.0));
        tally(check(&toml::to_string(&v).unwrap(), &["lenght".into()], 0));
        total += 1;
    }
    // Random combinations of two to four mutations.
    let mut rng = Rng(0x5105);
    for seed in 0..3000u64 {
        let mut v = base.clone();
        let mut mutated = Vec::new();
        for _ in 0..2 + rng.below(3) {
            let path = &paths[rng.below(paths.len())];
            if mutate(&mut v, path, rng.below(MUTATIONS)) {
                mutated.push(path.clone());
            }
        }
        tally(check(&toml::to_string(&v).unwrap(), &mutated, 1000 + seed));
        total += 1;
    }
    eprintln!(
        "{total} mutated cases: {loaded} loaded, {named} refused naming the mutated field, \
         {other} refused naming a dependent field"
    );
    assert!(named > total / 2, "most mutations must be refused by name");
}
