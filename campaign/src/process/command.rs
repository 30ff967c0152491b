//! `[controller] command`: the words of an external controller's command line, with
//! their placeholders, split without a shell.

use std::path::{Path, PathBuf};
use std::time::Duration;

use attitude::model::VariableGroup;
use attitude::scenario::Scenario;

use crate::spec::SpecError;

/// How long a controller process may take for its run when `timeout` is not given \[s\].
pub const DEFAULT_TIMEOUT_S: f64 = 60.0;
/// The shortest `[controller] timeout` \[s\]: a process needs about a millisecond to start.
pub const MIN_TIMEOUT_S: f64 = 1e-3;
/// The longest `[controller] timeout` \[s\], about 115 days: past it a timeout means none.
pub const MAX_TIMEOUT_S: f64 = 1e7;

/// Where a run's controller process meets its plant, as the placeholders and the
/// environment hand it over.
#[derive(Debug, Clone, PartialEq)]
pub struct Meeting {
    /// The iceoryx2 service name of the run's plant service.
    pub service: String,
    /// The iceoryx2 prefix of its session.
    pub prefix: String,
    /// The plant's handle.
    pub plant: u64,
    /// The plant's model.
    pub model: &'static str,
    /// The communication step \[s\].
    pub step: f64,
    /// The stop time \[s\].
    pub stop: f64,
    /// The run.
    pub run: u64,
}

impl Meeting {
    /// The value of placeholder `name` (without braces), if it is one; numbers are
    /// written so that they read back as the same f64.
    fn value(&self, name: &str, scenario: &Scenario) -> Option<String> {
        Some(match name {
            "service" => self.service.clone(),
            "prefix" => self.prefix.clone(),
            "plant" => self.plant.to_string(),
            "model" => self.model.to_string(),
            "step" => format!("{:?}", self.step),
            "stop" => format!("{:?}", self.stop),
            "run" => self.run.to_string(),
            _ => {
                let variable = name.strip_prefix("nominal:")?;
                format!("{:?}", nominal_parameter(scenario, variable)?)
            }
        })
    }

    /// The environment a controller process is started with.
    pub fn environment(&self) -> [(&'static str, String); 7] {
        [
            ("ATTITUDE_SERVICE", self.service.clone()),
            ("ATTITUDE_IOX2_PREFIX", self.prefix.clone()),
            ("ATTITUDE_PLANT", self.plant.to_string()),
            ("ATTITUDE_MODEL", self.model.to_string()),
            ("ATTITUDE_STEP", format!("{:?}", self.step)),
            ("ATTITUDE_STOP", format!("{:?}", self.stop)),
            ("ATTITUDE_RUN", self.run.to_string()),
        ]
    }
}

/// An external controller's command, checked.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandSpec {
    /// The command as written.
    pub text: String,
    /// Its words, placeholders not yet replaced.
    pub words: Vec<String>,
    /// How long one run's process may take, from its start to its exit.
    pub timeout: Duration,
    /// Where a relative program path (one with a `/`) is taken from.
    pub base_dir: PathBuf,
}

impl CommandSpec {
    /// The command of `text`, its placeholders checked against `scenario`.
    pub fn new(text: &str, timeout_s: Option<f64>, scenario: &Scenario, base_dir: &Path) -> Result<Self, SpecError> {
        let invalid = |why: String| SpecError::Invalid(format!("controller.command: {why}"));
        let words = split_words(text).map_err(invalid)?;
        if words.is_empty() {
            return Err(invalid("the command is empty".into()));
        }
        let timeout_s = timeout_s.unwrap_or(DEFAULT_TIMEOUT_S);
        if !(MIN_TIMEOUT_S..=MAX_TIMEOUT_S).contains(&timeout_s) {
            return Err(SpecError::Invalid(format!(
                "controller.timeout must be from {MIN_TIMEOUT_S} s to {MAX_TIMEOUT_S:e} s (a run's longest wall-clock time) but is {timeout_s:?}"
            )));
        }
        let timeout = Duration::from_secs_f64(timeout_s);
        let spec = CommandSpec {
            text: text.to_string(),
            words,
            timeout,
            base_dir: base_dir.to_path_buf(),
        };
        let probe = Meeting {
            service: String::new(),
            prefix: String::new(),
            plant: 0,
            model: scenario.model.description.name,
            step: 0.0,
            stop: 0.0,
            run: 0,
        };
        spec.argv(&probe, scenario).map_err(invalid)?;
        Ok(spec)
    }

    /// The program's name, for titles.
    pub fn program(&self) -> &str {
        let first = self.words.first().map_or("", String::as_str);
        first.rsplit('/').next().unwrap_or(first)
    }

    /// The command line of one run: every placeholder replaced, the program taken
    /// from the spec's directory when it is a relative path.
    pub fn argv(&self, meeting: &Meeting, scenario: &Scenario) -> Result<Vec<String>, String> {
        let mut argv = self
            .words
            .iter()
            .map(|w| substitute(w, meeting, scenario))
            .collect::<Result<Vec<_>, _>>()?;
        if argv[0].contains('/') && Path::new(&argv[0]).is_relative() {
            argv[0] = self.base_dir.join(&argv[0]).to_string_lossy().into_owned();
        }
        Ok(argv)
    }
}

/// The scenario's nominal value of plant parameter `name`.
fn nominal_parameter(scenario: &Scenario, name: &str) -> Option<f64> {
    match scenario.model.description.find(name)? {
        (VariableGroup::Parameter, i) => scenario.parameters.get(i).copied(),
        _ => None,
    }
}

/// `word` with each `{name}` replaced by its value, and `{{` and `}}` by a brace (so
/// that an awk program or a JSON argument can be written in the command).
fn substitute(word: &str, meeting: &Meeting, scenario: &Scenario) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = word;
    while let Some(at) = rest.find(['{', '}']) {
        out.push_str(&rest[..at]);
        let brace = rest.as_bytes()[at];
        if rest[at + 1..].starts_with(brace as char) {
            out.push(brace as char);
            rest = &rest[at + 2..];
            continue;
        }
        if brace == b'}' {
            // A lone closing brace stands for itself.
            out.push('}');
            rest = &rest[at + 1..];
            continue;
        }
        let Some(close) = rest[at..].find('}') else {
            return Err(format!(
                "\"{word}\" opens a placeholder with {{ that no }} closes (write {{{{ for a brace)"
            ));
        };
        let name = &rest[at + 1..at + close];
        let value = meeting.value(name, scenario).ok_or_else(|| {
            format!(
                "{{{name}}} is not a placeholder (service, plant, prefix, model, step, stop, run, or nominal:PARAMETER of the plant; write {{{{ and }}}} for braces)"
            )
        })?;
        out.push_str(&value);
        rest = &rest[at + close + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

/// The words of `text`: split at white space, except within single or double quotes,
/// which group and are removed; no other character is special.
pub fn split_words(text: &str) -> Result<Vec<String>, String> {
    let mut words = Vec::new();
    let mut word: Option<String> = None;
    let mut quote: Option<char> = None;
    for ch in text.chars() {
        match (quote, ch) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.get_or_insert_default().push(c),
            (None, '\'' | '"') => {
                quote = Some(ch);
                word.get_or_insert_default();
            }
            (None, c) if c.is_whitespace() => words.extend(word.take()),
            (None, c) => word.get_or_insert_default().push(c),
        }
    }
    if quote.is_some() {
        return Err(format!("a quote is not closed in \"{text}\""));
    }
    words.extend(word);
    Ok(words)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_split_at_white_space_and_group_in_quotes() {
        assert_eq!(
            split_words(r#"sh -c "echo 'a b' >&2; exit 3"  x''"#).unwrap(),
            vec!["sh", "-c", "echo 'a b' >&2; exit 3", "x"]
        );
        assert!(split_words("a 'b").unwrap_err().contains("not closed"));
        assert!(split_words("  ").unwrap().is_empty());
    }

    #[test]
    fn placeholders_are_replaced_and_unknown_ones_refused() {
        let scenario = Scenario::load("ex13_2").unwrap();
        let spec = CommandSpec::new(
            "./bin/ctl --plant {plant} --at={service}/{run} --h {step} --j {nominal:J_xx}",
            None,
            &scenario,
            Path::new("/spec"),
        )
        .unwrap();
        let m = Meeting {
            service: "s".into(),
            prefix: "p".into(),
            plant: 42,
            model: "RigidSpacecraft",
            step: 0.1,
            stop: 1.0,
            run: 3,
        };
        assert_eq!(
            spec.argv(&m, &scenario).unwrap(),
            vec![
                "/spec/./bin/ctl",
                "--plant",
                "42",
                "--at=s/3",
                "--h",
                "0.1",
                "--j",
                "4000.0"
            ]
        );
        let bad = CommandSpec::new("ctl {handle}", None, &scenario, Path::new(".")).unwrap_err();
        assert!(bad.to_string().contains("{handle} is not a placeholder"), "{bad}");
        let braces = CommandSpec::new(
            "awk 'BEGIN{{exit {run}}}' '{{\"a\": {plant}}}'",
            None,
            &scenario,
            Path::new("/spec"),
        )
        .unwrap();
        assert_eq!(
            braces.argv(&m, &scenario).unwrap(),
            vec!["awk", "BEGIN{exit 3}", "{\"a\": 42}"]
        );
        let bad = CommandSpec::new("ctl", Some(0.0), &scenario, Path::new(".")).unwrap_err();
        assert!(bad.to_string().contains("controller.timeout"), "{bad}");
    }
}
