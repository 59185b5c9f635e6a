//! The studio's HTTP server (axum on a small tokio runtime): the page, and the JSON API it calls.
//!
//! | route | what |
//! |---|---|
//! | `GET /` | the editor page |
//! | `GET /api/track` | the opened file: its name and track spec |
//! | `POST /api/evaluate` `{spec}` | validation, length, QSS times, geometry; a valid draft becomes the current one |
//! | `GET /api/view/agent.png?s_m=S`, `…/people.png?s_m=S` | the camera at lap distance S on the current draft: the agent's 84x84 gray (upscaled 4x) and 336x336 RGB |
//! | `POST /api/drive` `{driver}` | starts a test drive of one lap on the current draft |
//! | `GET /api/drive` | its progress and result; `GET /api/drive/plot.png` the lap in the paper's layout |
//! | `POST /api/save` `{spec, file?}` | writes the track (a file name inside the tracks folder, default the opened file) |

use super::evaluate::{Evaluation, evaluate, problems};
use crate::driver::{DriveLimits, DriverKind, drive};
use crate::files::write_atomic;
use crate::render::output::{encode_png, upscale};
use crate::render::{RenderConfig, Renderer, camera_pose};
use crate::sim::{Sample, Sim, SimConfig, StartState};
use crate::track::{Track, TrackSpec};
use crate::vehicle::CarSpec;
use axum::extract::rejection::JsonRejection;
use axum::extract::{DefaultBodyLimit, Path as UrlPath, Query, State};
use axum::http::{StatusCode, header};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::{Deserialize, Serialize};
use std::net::{IpAddr, SocketAddr};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// The page (HTML, CSS and JavaScript in one file, no external resources).
const PAGE: &str = include_str!("page.html");
/// Largest request body, bytes (a 91-segment track is about 20 kB of JSON).
pub const MAX_BODY_BYTES: usize = 1 << 20;

/// What the studio serves.
#[derive(Debug, Clone)]
pub struct StudioConfig {
    /// The track file opened (and saved by default).
    pub file: PathBuf,
    /// Where files may be saved: names given in a save request resolve inside it.
    pub tracks_dir: PathBuf,
    pub car: CarSpec,
    pub sim: SimConfig,
    pub host: IpAddr,
    /// 0: any free port.
    pub port: u16,
}

struct Studio {
    cfg: StudioConfig,
    /// The opened file's text and spec (a save of an unchanged spec writes the text back).
    opened_text: Option<String>,
    opened_spec: TrackSpec,
    /// The last draft that built without problems, and its number (renderers follow it).
    current: Mutex<Option<(usize, Arc<Track>)>>,
    renderers: Mutex<Option<(usize, Renderer, Renderer)>>,
    drive: Arc<Mutex<DriveJob>>,
}

#[derive(Debug, Clone, Default, Serialize)]
struct DriveJob {
    running: bool,
    driver: String,
    /// Share of the lap driven, 0..1.
    progress: f64,
    done: bool,
    lap_time_s: Option<f64>,
    clean: Option<bool>,
    /// How the drive ended, or why it failed.
    message: String,
    #[serde(skip)]
    plot_png: Option<Vec<u8>>,
}

type Shared = Arc<Studio>;

/// An error answer: status and a plain-text message.
struct Fail(StatusCode, String);

impl IntoResponse for Fail {
    fn into_response(self) -> Response {
        (self.0, [(header::CONTENT_TYPE, "text/plain; charset=utf-8")], self.1).into_response()
    }
}

fn bad_body(r: JsonRejection) -> Fail {
    Fail(r.status(), format!("request body: {}", r.body_text()))
}

/// Serves until the process ends; `on_ready` gets the address once the socket is bound.
pub fn serve(cfg: StudioConfig, on_ready: impl FnOnce(SocketAddr)) -> std::io::Result<()> {
    let (opened_text, opened_spec) = match std::fs::read_to_string(&cfg.file) {
        Ok(text) => {
            let t = Track::from_toml_str(&text, &cfg.file).map_err(std::io::Error::other)?;
            (Some(text), t.spec)
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            // a new file: start from a generated circuit
            let spec = crate::track::generate::generate(&Default::default())
                .map_err(std::io::Error::other)?;
            (None, spec)
        }
        Err(e) => {
            return Err(std::io::Error::new(e.kind(), format!("{}: {e}", cfg.file.display())));
        }
    };
    let studio = Arc::new(Studio {
        cfg,
        opened_text,
        opened_spec,
        current: Mutex::new(None),
        renderers: Mutex::new(None),
        drive: Arc::new(Mutex::new(DriveJob::default())),
    });
    let app = Router::new()
        .route("/", get(|| async { Html(PAGE) }))
        .route("/api/track", get(get_track))
        .route("/api/evaluate", post(post_evaluate))
        .route("/api/view/{kind}", get(get_view))
        .route("/api/drive", post(post_drive).get(get_drive))
        .route("/api/drive/plot.png", get(get_drive_plot))
        .route("/api/save", post(post_save))
        .layer(DefaultBodyLimit::max(MAX_BODY_BYTES))
        .with_state(studio.clone());
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_io().build()?;
    rt.block_on(async move {
        let addr = SocketAddr::new(studio.cfg.host, studio.cfg.port);
        let listener = tokio::net::TcpListener::bind(addr)
            .await
            .map_err(|e| std::io::Error::new(e.kind(), format!("cannot bind {addr}: {e}")))?;
        on_ready(listener.local_addr()?);
        axum::serve(listener, app).await
    })
}

#[derive(Serialize)]
struct TrackAnswer {
    file: String,
    spec: TrackSpec,
    tracks_dir: String,
}

async fn get_track(State(st): State<Shared>) -> Json<TrackAnswer> {
    Json(TrackAnswer {
        file: st.cfg.file.display().to_string(),
        spec: st.opened_spec.clone(),
        tracks_dir: st.cfg.tracks_dir.display().to_string(),
    })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvaluateRequest {
    spec: TrackSpec,
}

async fn post_evaluate(
    State(st): State<Shared>,
    body: Result<Json<EvaluateRequest>, JsonRejection>,
) -> Result<Json<Evaluation>, Fail> {
    let Json(req) = body.map_err(bad_body)?;
    let st2 = st.clone();
    let (eval, track) = tokio::task::spawn_blocking(move || {
        evaluate(&req.spec, &st2.cfg.car, st2.cfg.sim.gravity_mps2, Path::new("draft"))
    })
    .await
    .map_err(|e| Fail(StatusCode::INTERNAL_SERVER_ERROR, format!("evaluation failed: {e}")))?;
    if let (true, Some(t)) = (eval.ok, track) {
        let mut cur = lock(&st.current);
        let number = cur.as_ref().map_or(1, |c| c.0 + 1);
        *cur = Some((number, Arc::new(t)));
    }
    Ok(Json(eval))
}

/// The current draft and its number; 409 before any draft built.
fn current(st: &Studio) -> Result<(usize, Arc<Track>), Fail> {
    lock(&st.current).clone().ok_or_else(|| {
        Fail(StatusCode::CONFLICT, "no valid draft yet: evaluate a track that builds first".into())
    })
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    // a panic in another request leaves the data as it was: keep serving
    m.lock().unwrap_or_else(|p| p.into_inner())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ViewQuery {
    s_m: f64,
    /// The page's draft version: makes each view's URL new (not used here).
    #[serde(rename = "v")]
    _draft_version: Option<u64>,
}

async fn get_view(
    State(st): State<Shared>,
    UrlPath(kind): UrlPath<String>,
    q: Result<Query<ViewQuery>, axum::extract::rejection::QueryRejection>,
) -> Result<Response, Fail> {
    let Query(q) =
        q.map_err(|e| Fail(StatusCode::BAD_REQUEST, format!("query: {}", e.body_text())))?;
    if !q.s_m.is_finite() {
        return Err(Fail(
            StatusCode::BAD_REQUEST,
            "query: s_m: expected a finite distance in m".into(),
        ));
    }
    let agent = match kind.as_str() {
        "agent.png" => true,
        "people.png" => false,
        _ => {
            return Err(Fail(
                StatusCode::NOT_FOUND,
                format!("no view {kind:?}: agent.png or people.png"),
            ));
        }
    };
    let png = tokio::task::spawn_blocking(move || render_view(&st, q.s_m, agent))
        .await
        .map_err(|e| Fail(StatusCode::INTERNAL_SERVER_ERROR, format!("render failed: {e}")))??;
    Ok(([(header::CONTENT_TYPE, "image/png"), (header::CACHE_CONTROL, "no-store")], png)
        .into_response())
}

fn render_view(st: &Studio, s_m: f64, agent: bool) -> Result<Vec<u8>, Fail> {
    let (version, track) = current(st)?;
    let mut r = lock(&st.renderers);
    if r.as_ref().map(|x| x.0) != Some(version) {
        let a = Renderer::new(&track, RenderConfig::agent(1));
        let p = Renderer::new(&track, RenderConfig::people(336, 336));
        match (a, p) {
            (Ok(a), Ok(p)) => *r = Some((version, a, p)),
            (Err(e), _) | (_, Err(e)) => {
                return Err(Fail(StatusCode::SERVICE_UNAVAILABLE, format!("renderer: {e}")));
            }
        }
    }
    let Some((_, ra, rp)) = r.as_mut() else {
        return Err(Fail(StatusCode::INTERNAL_SERVER_ERROR, "renderer missing".into()));
    };
    let sim = Sim::new(track.clone(), &st.cfg.car, st.cfg.sim.clone(), StartState::at(s_m));
    let pose = camera_pose(sim.view(), &st.cfg.car.camera);
    let fail =
        |e: &dyn std::fmt::Display| Fail(StatusCode::INTERNAL_SERVER_ERROR, format!("render: {e}"));
    if agent {
        let img = ra.render(&[pose]).map_err(|e| fail(&e))?;
        let (w, h) = (ra.config.width as usize, ra.config.height as usize);
        encode_png(4 * w as u32, 4 * h as u32, 1, &upscale(w, h, 1, &img, 4)).map_err(|e| fail(&e))
    } else {
        let img = rp.render(&[pose]).map_err(|e| fail(&e))?;
        encode_png(rp.config.width, rp.config.height, 3, &img).map_err(|e| fail(&e))
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveRequest {
    driver: DriverName,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "lowercase")]
enum DriverName {
    Baseline,
    Racing,
}

async fn post_drive(
    State(st): State<Shared>,
    body: Result<Json<DriveRequest>, JsonRejection>,
) -> Result<Json<DriveJob>, Fail> {
    let Json(req) = body.map_err(bad_body)?;
    let (_, track) = current(&st)?;
    let kind = match req.driver {
        DriverName::Baseline => DriverKind::Baseline,
        DriverName::Racing => DriverKind::Racing,
    };
    {
        let mut job = lock(&st.drive);
        if job.running {
            return Err(Fail(StatusCode::CONFLICT, "a test drive is running".into()));
        }
        *job = DriveJob { running: true, driver: kind.name().into(), ..Default::default() };
    }
    let (car, sim_cfg, job) = (st.cfg.car.clone(), st.cfg.sim.clone(), st.drive.clone());
    std::thread::spawn(move || test_drive(track, car, sim_cfg, kind, job));
    Ok(Json(lock(&st.drive).clone()))
}

/// One lap from a standing start, the progress published as it goes, then the lap plot.
fn test_drive(
    track: Arc<Track>,
    car: CarSpec,
    sim_cfg: SimConfig,
    kind: DriverKind,
    job: Arc<Mutex<DriveJob>>,
) {
    let g = sim_cfg.gravity_mps2;
    let mut sim = Sim::new(track.clone(), &car, sim_cfg, StartState::at(0.0));
    let mut driver = kind.make(&track, &car, None, g);
    let limits = DriveLimits { laps: 1, max_lap_time_s: 600.0 };
    let mut samples: Vec<Sample> = Vec::new();
    let length = track.length_m;
    let result = drive(&mut sim, driver.as_mut(), &limits, None, |s, _| {
        samples.push(*s);
        if samples.len().is_multiple_of(20) {
            lock(&job).progress = (s.distance_m / length).clamp(0.0, 1.0);
        }
    });
    let plot =
        std::env::temp_dir().join(format!("griplimit-studio-{}-lap.png", std::process::id()));
    let plotted = crate::plot::laps::episode(&samples, &track, car.tire.radius_m, &plot)
        .and_then(|_| std::fs::read(&plot));
    let _ = std::fs::remove_file(&plot);
    let mut j = lock(&job);
    j.running = false;
    j.done = true;
    j.progress = 1.0;
    match result {
        Ok(summary) => {
            j.lap_time_s = summary.lap_times_s.first().copied();
            j.clean = Some(summary.clean());
            j.message = match summary.failure(&limits) {
                Some(f) => f,
                None => {
                    format!("lap done, {}", if summary.clean() { "clean" } else { "not clean" })
                }
            };
        }
        Err(e) => j.message = format!("drive failed: {e}"),
    }
    j.plot_png = plotted.ok();
}

async fn get_drive(State(st): State<Shared>) -> Json<DriveJob> {
    Json(lock(&st.drive).clone())
}

async fn get_drive_plot(State(st): State<Shared>) -> Result<Response, Fail> {
    let png = lock(&st.drive)
        .plot_png
        .clone()
        .ok_or_else(|| Fail(StatusCode::NOT_FOUND, "no test drive plotted yet".into()))?;
    Ok(([(header::CONTENT_TYPE, "image/png"), (header::CACHE_CONTROL, "no-store")], png)
        .into_response())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SaveRequest {
    spec: TrackSpec,
    /// A file name inside the tracks folder (`NAME.toml`); the opened file when absent.
    file: Option<String>,
}

#[derive(Serialize)]
struct SaveAnswer {
    file: String,
    backup: Option<String>,
    /// The text written is the opened file's, unchanged.
    unchanged: bool,
}

async fn post_save(
    State(st): State<Shared>,
    body: Result<Json<SaveRequest>, JsonRejection>,
) -> Result<Json<SaveAnswer>, Fail> {
    let Json(req) = body.map_err(bad_body)?;
    let target = match &req.file {
        None => st.cfg.file.clone(),
        Some(name) => {
            let ok = name.ends_with(".toml")
                && name.len() > 5
                && name.chars().all(|c| c.is_ascii_alphanumeric() || "_-.".contains(c))
                && !name.starts_with('.');
            if !ok {
                return Err(Fail(
                    StatusCode::BAD_REQUEST,
                    format!(
                        "file: {name:?} is not a file name inside the tracks folder (expected NAME.toml of letters, digits, _ - .)"
                    ),
                ));
            }
            st.cfg.tracks_dir.join(name)
        }
    };
    // the save needs the validation only, not the lap times the page shows
    let (issues, _) = problems(&req.spec, &st.cfg.car, &target);
    if !issues.is_empty() {
        let list: Vec<String> =
            issues.iter().map(|i| format!("{}: {}", i.field, i.message)).collect();
        return Err(Fail(
            StatusCode::UNPROCESSABLE_ENTITY,
            format!("not saved, the track has problems: {}", list.join("; ")),
        ));
    }
    let same = serde_json::to_value(&req.spec).ok() == serde_json::to_value(&st.opened_spec).ok();
    let text = match (&st.opened_text, same && target == st.cfg.file) {
        (Some(t), true) => t.clone(),
        (orig, _) => {
            // the opened file's leading comment lines stay at the top as they were
            let header: String = orig
                .as_deref()
                .unwrap_or("")
                .lines()
                .take_while(|l| l.starts_with('#'))
                .map(|l| format!("{l}\n"))
                .collect();
            let header = if header.is_empty() {
                "# Written by griplimit studio. Format: docs/tracks.md.\n".to_string()
            } else {
                header
            };
            let body = req.spec.to_toml("").map_err(|e| {
                Fail(StatusCode::INTERNAL_SERVER_ERROR, format!("cannot write TOML: {e}"))
            })?;
            header + &body
        }
    };
    let io = |e: std::io::Error| {
        Fail(StatusCode::INTERNAL_SERVER_ERROR, format!("{}: {e}", target.display()))
    };
    let mut backup = None;
    if target.exists() {
        let b = PathBuf::from(format!("{}.bak", target.display()));
        write_atomic(&b, &std::fs::read(&target).map_err(io)?).map_err(io)?;
        backup = Some(b.display().to_string());
    }
    write_atomic(&target, text.as_bytes()).map_err(io)?;
    Ok(Json(SaveAnswer {
        file: target.display().to_string(),
        backup,
        unchanged: st.opened_text.as_deref() == Some(text.as_str()),
    }))
}
