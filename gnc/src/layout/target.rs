//! Where a recording goes: the one parser of a Rerun target, shared by the simulator's
//! `--rerun` option and the driver's `[log] rerun` key.

use alloc::borrow::ToOwned;
use alloc::string::String;
use core::fmt;
use core::str::FromStr;

/// Where a Rerun recording goes: `off | spawn | connect[=URL] | save=FILE`.
///
/// The text form is what the simulator's `--rerun` option and the driver's
/// `[log] rerun` key take; [`FromStr`] parses it and [`Display`](fmt::Display) writes it
/// back. A user that does not support every form (the driver streams or saves, it
/// neither spawns a viewer nor takes `off`) rejects the rest after parsing.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum RerunTarget {
    /// No recording.
    #[default]
    Off,
    /// Start a Rerun viewer (the `rerun` executable on `PATH`) and stream to it.
    Spawn,
    /// Stream to a running viewer; `None` is Rerun's default
    /// (`rerun+http://127.0.0.1:9876/proxy`).
    Connect(Option<String>),
    /// Write an `.rrd` file, the path as given (a user resolves it against its own
    /// base directory; no file system here).
    Save(String),
}

impl RerunTarget {
    /// Whether anything is recorded.
    pub fn is_off(&self) -> bool {
        matches!(self, Self::Off)
    }
}

/// Why a Rerun target could not be parsed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ParseTargetError {
    /// Not one of the known forms.
    #[error(
        "unknown Rerun target `{0}`: expected `off`, `spawn`, `connect`, `connect=URL` or `save=FILE`"
    )]
    Unknown(String),
    /// `connect=` without a URL.
    #[error(
        "`connect=` needs a URL, e.g. `connect=rerun+http://127.0.0.1:9876/proxy` (or plain `connect` for that default)"
    )]
    EmptyUrl,
    /// `save=` without a file name.
    #[error("`save=` needs a file name, e.g. `save=runs/my-run.rrd`")]
    EmptyFile,
}

impl FromStr for RerunTarget {
    type Err = ParseTargetError;

    /// Parses `off`, `spawn`, `connect`, `connect=URL` or `save=FILE` (surrounding
    /// white space ignored, case significant).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let s = s.trim();
        match s {
            "off" => return Ok(Self::Off),
            "spawn" => return Ok(Self::Spawn),
            "connect" => return Ok(Self::Connect(None)),
            _ => {}
        }
        if let Some(url) = s.strip_prefix("connect=") {
            let url = url.trim();
            return if url.is_empty() {
                Err(ParseTargetError::EmptyUrl)
            } else {
                Ok(Self::Connect(Some(url.to_owned())))
            };
        }
        if let Some(file) = s.strip_prefix("save=") {
            return if file.trim().is_empty() {
                Err(ParseTargetError::EmptyFile)
            } else {
                Ok(Self::Save(file.to_owned()))
            };
        }
        Err(ParseTargetError::Unknown(s.to_owned()))
    }
}

impl fmt::Display for RerunTarget {
    /// The inverse of [`FromStr`]: `off`, `spawn`, `connect`, `connect=URL`, `save=FILE`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Off => f.write_str("off"),
            Self::Spawn => f.write_str("spawn"),
            Self::Connect(None) => f.write_str("connect"),
            Self::Connect(Some(url)) => write!(f, "connect={url}"),
            Self::Save(path) => write!(f, "save={path}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use alloc::string::ToString;

    #[test]
    fn parses_every_documented_form() {
        assert_eq!("off".parse(), Ok(RerunTarget::Off));
        assert_eq!(" spawn ".parse(), Ok(RerunTarget::Spawn));
        assert_eq!("connect".parse(), Ok(RerunTarget::Connect(None)));
        assert_eq!(
            "connect=rerun+http://10.0.0.2:9876/proxy".parse(),
            Ok(RerunTarget::Connect(Some(
                "rerun+http://10.0.0.2:9876/proxy".to_owned()
            )))
        );
        assert_eq!(
            "save=runs/a b.rrd".parse(),
            Ok(RerunTarget::Save("runs/a b.rrd".to_owned()))
        );
    }

    #[test]
    fn rejects_malformed_values_with_a_clear_message() {
        assert_eq!(
            "connect=".parse::<RerunTarget>(),
            Err(ParseTargetError::EmptyUrl)
        );
        assert_eq!(
            "connect=  ".parse::<RerunTarget>(),
            Err(ParseTargetError::EmptyUrl)
        );
        assert_eq!(
            "save=".parse::<RerunTarget>(),
            Err(ParseTargetError::EmptyFile)
        );
        assert_eq!(
            "save= ".parse::<RerunTarget>(),
            Err(ParseTargetError::EmptyFile)
        );
        let err = "viewer".parse::<RerunTarget>().unwrap_err();
        assert_eq!(err, ParseTargetError::Unknown("viewer".to_owned()));
        let text = err.to_string();
        for form in ["off", "spawn", "connect=URL", "save=FILE"] {
            assert!(text.contains(form), "{text} should name {form}");
        }
        // Case matters, as for every other CLI value.
        assert!("Spawn".parse::<RerunTarget>().is_err());
    }

    #[test]
    fn display_round_trips() {
        for t in [
            RerunTarget::Off,
            RerunTarget::Spawn,
            RerunTarget::Connect(None),
            RerunTarget::Connect(Some("rerun+http://h:1/proxy".into())),
            RerunTarget::Save("runs/x.rrd".into()),
        ] {
            assert_eq!(t.to_string().parse::<RerunTarget>(), Ok(t));
        }
    }
}
