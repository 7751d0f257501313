//! Field paths: which value of a world file an axis changes.
//!
//! A path is a key, then any number of `.key`, `[index]` or `[key=value]` steps:
//!
//! | path | addresses |
//! |---|---|
//! | `planner.k_ext` | `k_ext` in `[planner]` (a preset override; may be absent from the file) |
//! | `environment.current.speed_m_s` | the current's speed |
//! | `obstacles[name=O1].position` | the whole position of the obstacle named `O1` |
//! | `obstacles[name=O1].position[2]` | its depth |
//! | `obstacles[1].motion.velocity` | the velocity of the second obstacle (constant-velocity motion) |
//! | `obstacles[name=boat].motion.speed_m_s` | the speed of a `path` or `vessel` motion |
//! | `mission.waypoints[0][2]` | the depth of the first waypoint |
//! | `expect[kind=time_limit].at_most_s` | a threshold of an expectation |
//!
//! * `[i]` is a 0-based index into an array, which must exist.
//! * `[key=value]` picks the one table of an array of tables whose `key` equals `value`
//!   (compared with the string, or with the number or boolean written the same way); it
//!   must match exactly one element.
//! * Keys are bare (`A-Z a-z 0-9 _ -`) or quoted (`"k.with.dots"`).
//!
//! [`FieldPath::set`] replaces the value at the path in a [`toml::Table`] of the world.
//! Tables and keys missing on the way are created (so an axis can set a documented
//! default the world file leaves out, such as `planner.k_ext` under a preset), and the
//! caller is told which part was created: the sweep then has the world format itself
//! confirm the created field exists ([`crate::CaseRunner::check`]). Array elements are
//! never created, and a step through a value that is not a table or array is an error.

use std::fmt;

/// One step of a [`FieldPath`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Step {
    /// A key of a table.
    Key(String),
    /// An index into an array (0-based).
    Index(usize),
    /// The one table of an array of tables with `key = value`.
    Select {
        /// The key compared.
        key: String,
        /// The value it must have, as written in the path.
        value: String,
    },
}

/// A parsed field path such as `obstacles[name=O1].position[2]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldPath {
    text: String,
    steps: Vec<Step>,
}

/// Why a path could not be parsed or applied.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PathError {
    /// The path text is malformed.
    #[error("malformed path `{path}`: {message}")]
    Syntax {
        /// The path.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The path does not lead to a value of the world.
    #[error("`{path}`: {message}")]
    Missing {
        /// The path.
        path: String,
        /// What is missing, with what exists instead.
        message: String,
    },
}

impl FieldPath {
    /// Parses a path.
    pub fn parse(text: &str) -> Result<Self, PathError> {
        let err = |message: String| PathError::Syntax {
            path: text.to_string(),
            message,
        };
        let mut steps = Vec::new();
        let mut rest = text.trim();
        if rest.is_empty() {
            return Err(err("the path is empty".into()));
        }
        let mut expect_key = true;
        while !rest.is_empty() {
            if expect_key {
                let (key, after) = take_key(rest).map_err(err)?;
                steps.push(Step::Key(key));
                rest = after;
                expect_key = false;
            } else if let Some(after) = rest.strip_prefix('.') {
                rest = after;
                expect_key = true;
            } else if let Some(after) = rest.strip_prefix('[') {
                let close = after
                    .find(']')
                    .ok_or_else(|| err("`[` without its `]`".into()))?;
                let inner = after[..close].trim();
                if inner.contains('[') {
                    return Err(err(format!("`[{inner}]`: a `[` without its `]`")));
                }
                rest = &after[close + 1..];
                if let Some((k, v)) = inner.split_once('=') {
                    let (k, v) = (k.trim(), v.trim().trim_matches('"'));
                    if k.is_empty() || v.is_empty() {
                        return Err(err(format!("`[{inner}]` needs a key and a value")));
                    }
                    steps.push(Step::Select {
                        key: k.to_string(),
                        value: v.to_string(),
                    });
                } else {
                    let i = inner.parse::<usize>().map_err(|_| {
                        err(format!(
                            "`[{inner}]` is neither an index (`[2]`) nor a selector (`[name=O1]`)"
                        ))
                    })?;
                    steps.push(Step::Index(i));
                }
            } else {
                return Err(err(format!(
                    "unexpected `{}`; expected `.key`, `[index]` or `[key=value]`",
                    rest.chars().next().unwrap_or(' ')
                )));
            }
        }
        if expect_key {
            return Err(err("the path ends with `.`".into()));
        }
        Ok(Self {
            text: text.trim().to_string(),
            steps,
        })
    }

    /// The path as written.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// Its steps.
    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// Whether this is exactly the single key path `a.b` given as `["a", "b"]`.
    pub fn is_keys(&self, keys: &[&str]) -> bool {
        self.steps.len() == keys.len()
            && self
                .steps
                .iter()
                .zip(keys)
                .all(|(s, k)| matches!(s, Step::Key(x) if x == k))
    }

    /// The value at this path, if there is one.
    pub fn get<'a>(&self, root: &'a toml::Table) -> Option<&'a toml::Value> {
        let mut table = Some(root);
        let mut value: Option<&toml::Value> = None;
        for step in &self.steps {
            match step {
                Step::Key(k) => {
                    let t = match (table, value) {
                        (Some(t), None) => t,
                        (_, Some(toml::Value::Table(t))) => t,
                        _ => return None,
                    };
                    value = Some(t.get(k)?);
                    table = None;
                }
                Step::Index(i) => {
                    let toml::Value::Array(a) = value? else {
                        return None;
                    };
                    value = Some(a.get(*i)?);
                }
                Step::Select { key, value: want } => {
                    let toml::Value::Array(a) = value? else {
                        return None;
                    };
                    let mut hits = a.iter().filter(|e| selects(e, key, want));
                    let hit = hits.next()?;
                    if hits.next().is_some() {
                        return None;
                    }
                    value = Some(hit);
                }
            }
        }
        value
    }

    /// Sets the value at this path in `root` to `new`.
    ///
    /// Returns the prefix of the path that did not exist before and was created (`None`
    /// when the path existed); see the module docs for what may be created.
    pub fn set(
        &self,
        root: &mut toml::Table,
        new: toml::Value,
    ) -> Result<Option<String>, PathError> {
        let mut created: Option<String> = None;
        let mut here = String::new();
        set_in_table(root, &self.steps, new, &mut here, &mut created, &self.text)?;
        Ok(created)
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

fn take_key(s: &str) -> Result<(String, &str), String> {
    if let Some(after) = s.strip_prefix('"') {
        let end = after
            .find('"')
            .ok_or_else(|| "a quoted key without its closing `\"`".to_string())?;
        return Ok((after[..end].to_string(), &after[end + 1..]));
    }
    let end = s
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '-'))
        .unwrap_or(s.len());
    if end == 0 {
        return Err(format!(
            "expected a key at `{}`",
            s.chars().take(12).collect::<String>()
        ));
    }
    Ok((s[..end].to_string(), &s[end..]))
}

/// Whether array element `e` is a table whose `key` is written as `want`.
fn selects(e: &toml::Value, key: &str, want: &str) -> bool {
    let Some(v) = e.as_table().and_then(|t| t.get(key)) else {
        return false;
    };
    match v {
        toml::Value::String(s) => s == want,
        toml::Value::Integer(i) => i.to_string() == want,
        toml::Value::Float(x) => x.to_string() == want,
        toml::Value::Boolean(b) => b.to_string() == want,
        _ => false,
    }
}

fn kind_of(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

fn push_step(here: &mut String, step: &Step) {
    match step {
        Step::Key(k) => {
            if !here.is_empty() {
                here.push('.');
            }
            here.push_str(k);
        }
        Step::Index(i) => here.push_str(&format!("[{i}]")),
        Step::Select { key, value } => here.push_str(&format!("[{key}={value}]")),
    }
}

fn set_in_table(
    table: &mut toml::Table,
    steps: &[Step],
    new: toml::Value,
    here: &mut String,
    created: &mut Option<String>,
    path: &str,
) -> Result<(), PathError> {
    let missing = |message: String| PathError::Missing {
        path: path.to_string(),
        message,
    };
    let Some((Step::Key(k), rest)) = steps.split_first() else {
        let at = if here.is_empty() { "the world" } else { here };
        return Err(missing(format!(
            "{at} is a table: address its fields by `.key`, not by `[...]`"
        )));
    };
    push_step(here, &steps[0]);
    if rest.is_empty() {
        if !table.contains_key(k) && created.is_none() {
            *created = Some(here.clone());
        }
        table.insert(k.clone(), new);
        return Ok(());
    }
    if !table.contains_key(k) {
        if !matches!(rest[0], Step::Key(_)) {
            return Err(missing(format!("`{here}` does not exist in the world")));
        }
        if created.is_none() {
            *created = Some(here.clone());
        }
        table.insert(k.clone(), toml::Value::Table(toml::Table::new()));
    }
    let Some(child) = table.get_mut(k) else {
        return Err(missing(format!("`{here}` does not exist in the world")));
    };
    set_in_value(child, rest, new, here, created, path)
}

fn set_in_value(
    value: &mut toml::Value,
    steps: &[Step],
    new: toml::Value,
    here: &mut String,
    created: &mut Option<String>,
    path: &str,
) -> Result<(), PathError> {
    let missing = |message: String| PathError::Missing {
        path: path.to_string(),
        message,
    };
    match (&steps[0], value) {
        (Step::Key(_), toml::Value::Table(t)) => set_in_table(t, steps, new, here, created, path),
        (Step::Index(i), toml::Value::Array(a)) => {
            let len = a.len();
            let at = here.clone();
            push_step(here, &steps[0]);
            let Some(elem) = a.get_mut(*i) else {
                return Err(missing(format!(
                    "index {i} is out of range: `{at}` has {len} element{}",
                    if len == 1 { "" } else { "s" }
                )));
            };
            finish_or_descend(elem, &steps[1..], new, here, created, path)
        }
        (Step::Select { key, value: want }, toml::Value::Array(a)) => {
            let at = here.clone();
            push_step(here, &steps[0]);
            let hits: Vec<usize> = (0..a.len())
                .filter(|&j| selects(&a[j], key, want))
                .collect();
            match hits.as_slice() {
                [j] => finish_or_descend(&mut a[*j], &steps[1..], new, here, created, path),
                [] => {
                    let have: Vec<String> = a
                        .iter()
                        .filter_map(|e| e.as_table().and_then(|t| t.get(key)))
                        .map(|v| match v {
                            toml::Value::String(s) => s.clone(),
                            other => other.to_string(),
                        })
                        .collect();
                    Err(missing(format!(
                        "no element of `{at}` has {key} = \"{want}\"{}",
                        if have.is_empty() {
                            format!(" (its elements have no `{key}`)")
                        } else {
                            format!("; there are: {}", have.join(", "))
                        }
                    )))
                }
                many => Err(missing(format!(
                    "{} elements of `{at}` have {key} = \"{want}\"; use an index instead",
                    many.len()
                ))),
            }
        }
        (step, v) => {
            let what = match step {
                Step::Key(k) => format!("`.{k}`"),
                Step::Index(i) => format!("`[{i}]`"),
                Step::Select { key, value } => format!("`[{key}={value}]`"),
            };
            Err(missing(format!(
                "`{here}` is {}, so {what} cannot be applied to it",
                kind_of(v)
            )))
        }
    }
}

fn finish_or_descend(
    elem: &mut toml::Value,
    rest: &[Step],
    new: toml::Value,
    here: &mut String,
    created: &mut Option<String>,
    path: &str,
) -> Result<(), PathError> {
    if rest.is_empty() {
        *elem = new;
        Ok(())
    } else {
        set_in_value(elem, rest, new, here, created, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const WORLD: &str = r#"
[world]
duration_s = 10
[planner]
preset = "field"
[environment]
current = { speed_m_s = 0.1, direction_deg = 90 }
[[obstacles]]
name = "O1"
position = [8.0, 19.0, 2.0]
[[obstacles]]
name = "O2"
position = [3.0, 15.0, 4.0]
motion = { kind = "constant_velocity", velocity = [0.0, 0.5, 0.0] }
[mission]
waypoints = [[8.0, 15.0, 3.0], [8.0, 22.0, 3.0]]
"#;

    fn world() -> toml::Table {
        WORLD.parse().unwrap()
    }

    fn set(path: &str, v: toml::Value) -> Result<(toml::Table, Option<String>), PathError> {
        let mut w = world();
        let created = FieldPath::parse(path)?.set(&mut w, v)?;
        Ok((w, created))
    }

    #[test]
    fn parses_keys_indices_and_selectors() {
        let p = FieldPath::parse("obstacles[name=O1].position[2]").unwrap();
        assert_eq!(
            p.steps(),
            &[
                Step::Key("obstacles".into()),
                Step::Select {
                    key: "name".into(),
                    value: "O1".into()
                },
                Step::Key("position".into()),
                Step::Index(2),
            ]
        );
        let q = FieldPath::parse("\"a.b\".c").unwrap();
        assert_eq!(q.steps(), &[Step::Key("a.b".into()), Step::Key("c".into())]);
        for bad in [
            "",
            "a.",
            ".a",
            "a[",
            "a[x]",
            "a[=3]",
            "a b",
            "a..b",
            "a[k=v.b[0]",
        ] {
            assert!(
                matches!(FieldPath::parse(bad), Err(PathError::Syntax { .. })),
                "{bad:?} parsed"
            );
        }
    }

    #[test]
    fn sets_existing_values_in_place() {
        let (w, created) = set("environment.current.speed_m_s", 0.3.into()).unwrap();
        assert_eq!(created, None);
        let p = FieldPath::parse("environment.current.speed_m_s").unwrap();
        assert_eq!(p.get(&w), Some(&toml::Value::Float(0.3)));
        let (w, _) = set("obstacles[name=O2].position[2]", 6.0.into()).unwrap();
        assert_eq!(
            w["obstacles"].as_array().unwrap()[1]["position"]
                .as_array()
                .unwrap()[2],
            toml::Value::Float(6.0)
        );
        let v: toml::Value = toml::Value::Array(vec![0.0.into(), 1.0.into(), 0.0.into()]);
        let (w, created) = set("obstacles[1].motion.velocity", v.clone()).unwrap();
        assert_eq!(created, None);
        assert_eq!(w["obstacles"][1]["motion"]["velocity"], v);
        let (w, _) = set("mission.waypoints[1][2]", 5.0.into()).unwrap();
        assert_eq!(w["mission"]["waypoints"][1][2], toml::Value::Float(5.0));
    }

    #[test]
    fn reports_what_it_created() {
        let (w, created) = set("planner.k_ext", 5.0.into()).unwrap();
        assert_eq!(created.as_deref(), Some("planner.k_ext"));
        assert_eq!(w["planner"]["k_ext"], toml::Value::Float(5.0));
        assert_eq!(w["planner"]["preset"], toml::Value::String("field".into()));
        let (w, created) = set("environment.waves.hs_m", 0.5.into()).unwrap();
        assert_eq!(created.as_deref(), Some("environment.waves"));
        assert_eq!(w["environment"]["waves"]["hs_m"], toml::Value::Float(0.5));
        let (_, created) = set("obstacles[name=O1].motion.velocity", 1.0.into()).unwrap();
        assert_eq!(created.as_deref(), Some("obstacles[name=O1].motion"));
    }

    #[test]
    fn refuses_paths_that_cannot_exist() {
        let e = set("obstacles[name=O9].position", 1.0.into()).unwrap_err();
        assert!(e.to_string().contains("there are: O1, O2"), "{e}");
        let e = set("obstacles[5].position", 1.0.into()).unwrap_err();
        assert!(e.to_string().contains("out of range"), "{e}");
        assert!(e.to_string().contains("2 elements"), "{e}");
        let e = set("obstacles[name=O1].position[3]", 1.0.into()).unwrap_err();
        assert!(e.to_string().contains("index 3"), "{e}");
        let e = set("world.duration_s.x", 1.0.into()).unwrap_err();
        assert!(e.to_string().contains("is an integer"), "{e}");
        let e = set("planner[0]", 1.0.into()).unwrap_err();
        assert!(e.to_string().contains("is a table"), "{e}");
        let e = set("nothing[0].x", 1.0.into()).unwrap_err();
        assert!(e.to_string().contains("does not exist"), "{e}");
    }

    #[test]
    fn get_follows_the_same_steps() {
        let w = world();
        let p = FieldPath::parse("obstacles[name=O2].motion.velocity[1]").unwrap();
        assert_eq!(p.get(&w), Some(&toml::Value::Float(0.5)));
        assert_eq!(FieldPath::parse("planner.k_ext").unwrap().get(&w), None);
        assert!(
            FieldPath::parse("world.seed")
                .unwrap()
                .is_keys(&["world", "seed"])
        );
    }
}
