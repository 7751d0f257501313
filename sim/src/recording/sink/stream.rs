//! The Rerun stream: opening it at a target (a spawned viewer, a viewer to connect to,
//! or an `.rrd` file) and logging into it without ever stopping a run.

use rerun::{EntityPath, RecordingStream, RecordingStreamBuilder};

use crate::recording::colors::Rgba;
use crate::recording::series::re_log_warn;
use crate::recording::{RecordingError, RerunTarget};

pub(super) fn color(c: Rgba) -> rerun::Color {
    rerun::Color::from_unmultiplied_rgba(c[0], c[1], c[2], c[3])
}

/// Log `arch` at `path` (static or at the current time), reporting but not
/// propagating failures: a recording never stops a run.
pub(super) fn put(
    rec: &RecordingStream,
    path: impl Into<EntityPath>,
    arch: &dyn rerun::AsComponents,
    stat: bool,
) {
    let path = path.into();
    let result = if stat {
        rec.log_static(path, arch)
    } else {
        rec.log(path, arch)
    };
    if let Err(err) = result {
        re_log_warn(&err);
    }
}

/// How long [`RerunTarget::Connect`] waits for the viewer to accept the connection.
const CONNECT_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(5);

/// Wait until a viewer accepts a gRPC connection at `url`, at most `timeout`.
fn wait_for_viewer(url: &str, timeout: std::time::Duration) -> Result<(), RecordingError> {
    use rerun::external::re_uri::RedapUri;
    use rerun::sink::GrpcSinkConnectionState as State;
    let not_a_viewer = |source| RecordingError::Start {
        target: format!("connect={url}"),
        source,
        hint: " (a viewer's URL looks like rerun+http://HOST:PORT/proxy)",
    };
    let uri = match url.parse::<RedapUri>() {
        Ok(RedapUri::Proxy(uri)) => uri,
        Ok(_) => return Err(not_a_viewer(rerun::RecordingStreamError::NotAProxyEndpoint)),
        Err(e) => return Err(not_a_viewer(e.into())),
    };
    let probe = rerun::sink::GrpcSink::new(uri);
    let start = std::time::Instant::now();
    loop {
        match probe.status() {
            State::Connected => return Ok(()),
            State::Disconnected(_) => break,
            State::Connecting { .. } if start.elapsed() >= timeout => break,
            State::Connecting { .. } => std::thread::sleep(std::time::Duration::from_millis(50)),
        }
    }
    Err(RecordingError::NoViewer {
        url: url.to_owned(),
        waited_s: start.elapsed().as_secs_f64(),
    })
}

/// Opens the stream of `builder` at `target`; `None` for [`RerunTarget::Off`].
pub(super) fn open(
    target: &RerunTarget,
    mut builder: RecordingStreamBuilder,
) -> Result<Option<RecordingStream>, RecordingError> {
    let start_err = |source, hint| RecordingError::Start {
        target: target.to_string(),
        source,
        hint,
    };
    let rec = match target {
        RerunTarget::Off => return Ok(None),
        // Rerun's own error says how to install the viewer.
        RerunTarget::Spawn => builder.spawn().map_err(|e| start_err(e, ""))?,
        RerunTarget::Connect(url) => {
            let url = url
                .clone()
                .unwrap_or_else(|| rerun::DEFAULT_CONNECT_URL.to_owned());
            // Rerun's gRPC sink blocks the logging thread while it has no
            // viewer to send to: refuse to start rather than hang the run.
            wait_for_viewer(&url, CONNECT_TIMEOUT)?;
            builder.connect_grpc_opts(url).map_err(|e| {
                start_err(
                    e,
                    " (a viewer's URL looks like rerun+http://HOST:PORT/proxy)",
                )
            })?
        }
        RerunTarget::Save(path) => {
            let path = std::path::Path::new(path);
            // A file is read as a whole later: batch rows into few, large
            // chunks (the viewer loads a few hundred chunks much faster than
            // thousands of small ones).
            builder = builder.batcher_config(rerun::log::ChunkBatcherConfig {
                flush_tick: std::time::Duration::from_secs(2),
                flush_num_bytes: 8 * 1024 * 1024,
                ..rerun::log::ChunkBatcherConfig::DEFAULT
            });
            if let Some(dir) = path.parent()
                && !dir.as_os_str().is_empty()
            {
                std::fs::create_dir_all(dir).map_err(|source| RecordingError::CreateDir {
                    path: dir.to_path_buf(),
                    source,
                })?;
            }
            builder.save(path).map_err(|e| start_err(e, ""))?
        }
    };
    Ok(Some(rec))
}
