//! The HTTP server: one embedded page and a small JSON API, loopback by default.
//!
//! Safety: requests whose `Host` or `Origin` is not the server's own are refused (DNS
//! rebinding: a foreign page cannot reach the API through a name that resolves to 127.0.0.1);
//! bodies are capped; every computation is bounded by the caps of [`crate::input`] and
//! [`crate::engine`] and runs on the blocking pool behind a semaphore; nothing touches the file
//! system.

use crate::engine::{self, GainSets, PlantView, Rejection};
use crate::input::{DesignInput, PlantInput};
use axum::Router;
use axum::body::Bytes;
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{HeaderMap, StatusCode, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use delaystab::design::pid_region::PidRegion;
use delaystab::lti::Plant;
use delaystab::stability::gains::GainSet;
use std::collections::HashMap;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::sync::{Arc, Mutex};

/// Largest request body accepted (bytes).
pub const MAX_BODY: usize = 16 * 1024;
/// Computations running at once (more wait).
pub const MAX_CONCURRENT: usize = 4;
/// Slow computations (robustness scans, figures) running at once, on their own permits so
/// that slider answers never queue behind them.
pub const MAX_SLOW: usize = 1;
/// Plants whose view is kept.
pub const PLANT_CACHE: usize = 32;
/// Gain sets kept (per plant and delay).
pub const GAIN_CACHE: usize = 512;

const INDEX_HTML: &str = include_str!("../assets/index.html");
const APP_JS: &str = include_str!("../assets/app.js");
const APP_CSS: &str = include_str!("../assets/app.css");

/// How to run the designer.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Port (0: any free port).
    pub port: u16,
    /// Address to listen on (default 127.0.0.1).
    pub listen: IpAddr,
    /// The plant the page opens with.
    pub plant: Option<PlantInput>,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            port: 0,
            listen: IpAddr::V4(Ipv4Addr::LOCALHOST),
            plant: None,
        }
    }
}

/// Bounded caches of what does not depend on the sliders: keyed by the plant (its text, or its
/// expression with the delay in it).
#[derive(Default)]
struct Caches {
    parsed: Mutex<HashMap<String, Plant>>,
    plants: Mutex<HashMap<String, Arc<PlantView>>>,
    gains: Mutex<HashMap<String, Arc<GainSet>>>,
    curves: Mutex<HashMap<String, Arc<engine::UnitCurve>>>,
    pid_regions: Mutex<HashMap<String, Arc<PidRegion>>>,
}

fn cached<V: Clone>(map: &Mutex<HashMap<String, V>>, key: &str) -> Option<V> {
    map.lock()
        .unwrap_or_else(|p| p.into_inner())
        .get(key)
        .cloned()
}

/// Inserts with a bound: a full map is cleared first (memory stays flat under any load).
fn bounded_insert<V>(map: &Mutex<HashMap<String, V>>, cap: usize, key: String, v: V) {
    let mut m = map.lock().unwrap_or_else(|p| p.into_inner());
    if m.len() >= cap {
        m.clear();
    }
    m.insert(key, v);
}

impl GainSets for Caches {
    fn plant(&self, input: &PlantInput) -> Result<Plant, Rejection> {
        let key = format!("{:?}|{}", input.form, input.text);
        if let Some(p) = cached(&self.parsed, &key) {
            return Ok(p);
        }
        let p = engine::parse_plant(input)?;
        bounded_insert(&self.parsed, PLANT_CACHE, key, p.clone());
        Ok(p)
    }

    fn nyquist_curve(&self, plant: &Plant) -> Result<Arc<engine::UnitCurve>, delaystab::Error> {
        let key = plant.to_string();
        if let Some(c) = cached(&self.curves, &key) {
            return Ok(c);
        }
        let c = Arc::new(engine::unit_curve(plant)?);
        bounded_insert(&self.curves, GAIN_CACHE, key, c.clone());
        Ok(c)
    }

    fn gains(&self, plant: &Plant) -> Result<Arc<GainSet>, delaystab::Error> {
        let key = plant.to_string();
        if let Some(g) = self
            .gains
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get(&key)
        {
            return Ok(g.clone());
        }
        let g = Arc::new(delaystab::stability::gains::stabilizing_gains(plant)?);
        bounded_insert(&self.gains, GAIN_CACHE, key, g.clone());
        Ok(g)
    }

    fn pid_region(&self, d: &engine::Design) -> Result<Arc<PidRegion>, delaystab::Error> {
        let key = crate::pid::region_key(d);
        if let Some(r) = self
            .pid_regions
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get(&key)
        {
            return Ok(r.clone());
        }
        let r = Arc::new(crate::pid::compute_region(d)?);
        bounded_insert(&self.pid_regions, GAIN_CACHE, key, r.clone());
        Ok(r)
    }
}

impl Caches {
    fn plant_view(&self, plant: &Plant) -> Result<Arc<PlantView>, Rejection> {
        let key = plant.to_string();
        if let Some(v) = self
            .plants
            .lock()
            .unwrap_or_else(|p| p.into_inner())
            .get(&key)
        {
            return Ok(v.clone());
        }
        let v = Arc::new(engine::plant_view_with(plant, self)?);
        bounded_insert(&self.plants, PLANT_CACHE, key, v.clone());
        Ok(v)
    }
}

struct AppState {
    addr: SocketAddr,
    listen: IpAddr,
    caches: Caches,
    permits: tokio::sync::Semaphore,
    slow_permits: tokio::sync::Semaphore,
    initial: Option<PlantInput>,
}

/// A bound server, not yet serving.
pub struct Server {
    listener: tokio::net::TcpListener,
    app: Router,
    addr: SocketAddr,
}

impl Server {
    /// Binds the listening socket.
    ///
    /// # Errors
    /// The socket cannot be bound.
    pub async fn bind(opts: &ServeOptions) -> std::io::Result<Server> {
        let listener = tokio::net::TcpListener::bind((opts.listen, opts.port)).await?;
        let addr = listener.local_addr()?;
        let state = Arc::new(AppState {
            addr,
            listen: opts.listen,
            caches: Caches::default(),
            permits: tokio::sync::Semaphore::new(MAX_CONCURRENT),
            slow_permits: tokio::sync::Semaphore::new(MAX_SLOW),
            initial: opts.plant.clone(),
        });
        Ok(Server {
            listener,
            app: router(state),
            addr,
        })
    }

    /// The bound address.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        match self.addr.ip() {
            IpAddr::V4(ip) if ip.is_unspecified() => {
                format!("http://127.0.0.1:{}/", self.addr.port())
            }
            IpAddr::V6(ip) if ip.is_unspecified() => format!("http://[::1]:{}/", self.addr.port()),
            _ => format!("http://{}/", self.addr),
        }
    }

    /// Serves until the process ends.
    ///
    /// # Errors
    /// I/O errors of the listener.
    pub async fn run(self) -> std::io::Result<()> {
        use axum::serve::ListenerExt;
        // No Nagle delay: an answer's last segment goes out at once.
        let listener = self.listener.tap_io(|tcp| {
            let _ = tcp.set_nodelay(true);
        });
        axum::serve(listener, self.app).await
    }
}

/// Binds, prints the URL (and a warning off loopback), optionally opens it, and serves.
///
/// # Errors
/// The socket cannot be bound, or the runtime cannot start.
pub fn serve(opts: &ServeOptions, open: bool) -> std::io::Result<()> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()?;
    rt.block_on(async {
        let server = Server::bind(opts).await?;
        let url = server.url();
        if !opts.listen.is_loopback() {
            eprintln!(
                "warning: listening on {} — the designer is reachable from other machines \
                 (no authentication)",
                server.addr()
            );
        }
        println!("delaystab designer: {url}");
        if open {
            open_browser(&url);
        }
        server.run().await
    })
}

/// Starts the server on its own thread (tests, benchmarks) and returns its address.
///
/// # Errors
/// The socket cannot be bound.
pub fn spawn(opts: ServeOptions) -> std::io::Result<SocketAddr> {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let rt = match tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .enable_all()
            .build()
        {
            Ok(rt) => rt,
            Err(e) => {
                let _ = tx.send(Err(e));
                return;
            }
        };
        rt.block_on(async move {
            match Server::bind(&opts).await {
                Ok(s) => {
                    let _ = tx.send(Ok(s.addr()));
                    let _ = s.run().await;
                }
                Err(e) => {
                    let _ = tx.send(Err(e));
                }
            }
        });
    });
    rx.recv()
        .unwrap_or_else(|_| Err(std::io::Error::other("server thread ended")))
}

/// `xdg-open URL` when it exists; best effort, silent on failure.
fn open_browser(url: &str) {
    let found = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("xdg-open").is_file()));
    if found {
        let _ = std::process::Command::new("xdg-open")
            .arg(url)
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn();
    }
}

fn router(state: Arc<AppState>) -> Router {
    Router::new()
        .route("/", get(|| async { html(INDEX_HTML) }))
        .route(
            "/app.js",
            get(|| async { asset("text/javascript; charset=utf-8", APP_JS) }),
        )
        .route(
            "/app.css",
            get(|| async { asset("text/css; charset=utf-8", APP_CSS) }),
        )
        .route("/api/config", get(config))
        .route("/api/plant", post(plant))
        .route("/api/evaluate", post(evaluate))
        .route("/api/robustness", post(robustness))
        .route("/api/export", post(export))
        .route("/api/figures", post(figures))
        .route("/api/tune", post(tune))
        .layer(DefaultBodyLimit::max(MAX_BODY))
        .layer(middleware::from_fn_with_state(state.clone(), same_origin))
        .with_state(state)
}

fn html(body: &'static str) -> Response {
    asset("text/html; charset=utf-8", body)
}

fn asset(kind: &'static str, body: &'static str) -> Response {
    (
        [
            (header::CONTENT_TYPE, kind),
            (
                header::CONTENT_SECURITY_POLICY,
                "default-src 'self'; img-src 'self' data: blob:; style-src 'self'; \
                 connect-src 'self'; frame-ancestors 'none'",
            ),
            (header::X_CONTENT_TYPE_OPTIONS, "nosniff"),
        ],
        body,
    )
        .into_response()
}

/// True when `host` (a `Host` header value, `name:port`) names this server: a loopback
/// address or `localhost`, or the listening address, at the server's port. Names other than
/// `localhost` are refused, so a rebinding attacker's domain never matches.
pub fn host_allowed(host: &str, port: u16, listen: IpAddr) -> bool {
    let (name, p) = match host.rsplit_once(':') {
        Some((n, p)) if !n.is_empty() && !p.contains(']') => (n, p),
        _ => return false,
    };
    if p.parse::<u16>().ok() != Some(port) {
        return false;
    }
    if name.eq_ignore_ascii_case("localhost") {
        return true;
    }
    let bare = name
        .strip_prefix('[')
        .and_then(|n| n.strip_suffix(']'))
        .unwrap_or(name);
    match bare.parse::<IpAddr>() {
        Ok(ip) => ip.is_loopback() || ip == listen || listen.is_unspecified(),
        Err(_) => false,
    }
}

async fn same_origin(
    State(st): State<Arc<AppState>>,
    headers: HeaderMap,
    req: Request,
    next: Next,
) -> Response {
    let port = st.addr.port();
    let host_ok = headers
        .get(header::HOST)
        .and_then(|h| h.to_str().ok())
        .is_some_and(|h| host_allowed(h, port, st.listen));
    let origin_ok = match headers.get(header::ORIGIN) {
        None => true,
        Some(o) => o
            .to_str()
            .ok()
            .and_then(|o| o.strip_prefix("http://"))
            .is_some_and(|h| host_allowed(h, port, st.listen)),
    };
    if !(host_ok && origin_ok) {
        return (
            StatusCode::FORBIDDEN,
            "forbidden: Host or Origin is not this designer's own address\n",
        )
            .into_response();
    }
    next.run(req).await
}

fn reject(r: Rejection) -> Response {
    let status = if r.input_error {
        StatusCode::BAD_REQUEST
    } else {
        StatusCode::UNPROCESSABLE_ENTITY
    };
    (status, axum::Json(r)).into_response()
}

fn parse_body<T: serde::de::DeserializeOwned>(body: &Bytes) -> Result<T, Response> {
    serde_json::from_slice(body).map_err(|e| {
        reject(Rejection::from_error(
            "request",
            delaystab::Error::invalid_input("request", e.to_string()),
        ))
    })
}

/// Runs `f` on the blocking pool behind the semaphore.
async fn compute<T, F>(st: &Arc<AppState>, f: F) -> Response
where
    T: serde::Serialize + Send + 'static,
    F: FnOnce(&AppState) -> Result<T, Rejection> + Send + 'static,
{
    compute_on(st, false, f).await
}

/// Runs `f` on the blocking pool behind the fast or the slow semaphore.
async fn compute_on<T, F>(st: &Arc<AppState>, slow: bool, f: F) -> Response
where
    T: serde::Serialize + Send + 'static,
    F: FnOnce(&AppState) -> Result<T, Rejection> + Send + 'static,
{
    let sem = if slow { &st.slow_permits } else { &st.permits };
    let Ok(_permit) = sem.acquire().await else {
        return StatusCode::SERVICE_UNAVAILABLE.into_response();
    };
    let st2 = st.clone();
    // Computed and serialised on the blocking pool; the times go out as `Server-Timing`
    // (the browser reads them in its resource timing).
    let work = move || {
        let t0 = std::time::Instant::now();
        let v = f(&st2)?;
        let t1 = std::time::Instant::now();
        let body = serde_json::to_vec(&v).map_err(|e| {
            Rejection::from_error(
                "design",
                delaystab::Error::NotCertified {
                    what: "JSON answer",
                    detail: e.to_string(),
                },
            )
        })?;
        let ms = |d: std::time::Duration| d.as_secs_f64() * 1e3;
        let timing = format!(
            "compute;dur={:.3}, json;dur={:.3}",
            ms(t1 - t0),
            ms(t1.elapsed())
        );
        Ok::<_, Rejection>((body, timing))
    };
    match tokio::task::spawn_blocking(work).await {
        Ok(Ok((body, timing))) => (
            [
                (header::CONTENT_TYPE, "application/json".to_string()),
                (header::HeaderName::from_static("server-timing"), timing),
            ],
            body,
        )
            .into_response(),
        Ok(Err(r)) => reject(r),
        Err(_) => (StatusCode::INTERNAL_SERVER_ERROR, "internal error\n").into_response(),
    }
}

async fn config(State(st): State<Arc<AppState>>) -> Response {
    axum::Json(serde_json::json!({
        "plant": st.initial,
        "pid_module": true,
    }))
    .into_response()
}

async fn plant(State(st): State<Arc<AppState>>, body: Bytes) -> Response {
    let input: PlantInput = match parse_body(&body) {
        Ok(i) => i,
        Err(r) => return r,
    };
    compute(&st, move |st| {
        let p = st.caches.plant(&input)?;
        st.caches.plant_view(&p)
    })
    .await
}

async fn evaluate(State(st): State<Arc<AppState>>, body: Bytes) -> Response {
    let input: DesignInput = match parse_body(&body) {
        Ok(i) => i,
        Err(r) => return r,
    };
    compute(&st, move |st| {
        let d = engine::design_with(&input, &st.caches)?;
        engine::evaluate(&d, input.seq, &st.caches)
    })
    .await
}

async fn robustness(State(st): State<Arc<AppState>>, body: Bytes) -> Response {
    let input: DesignInput = match parse_body(&body) {
        Ok(i) => i,
        Err(r) => return r,
    };
    compute_on(&st, true, move |_| {
        let d = engine::design(&input)?;
        engine::robustness(&d, input.seq)
    })
    .await
}

async fn export(State(st): State<Arc<AppState>>, body: Bytes) -> Response {
    let input: DesignInput = match parse_body(&body) {
        Ok(i) => i,
        Err(r) => return r,
    };
    compute(&st, move |_| {
        let d = engine::design(&input)?;
        Ok(serde_json::json!({
            "toml": engine::scenario_toml(&d)?,
            "cli": engine::cli_command(&d),
        }))
    })
    .await
}

async fn figures(State(st): State<Arc<AppState>>, body: Bytes) -> Response {
    let input: DesignInput = match parse_body(&body) {
        Ok(i) => i,
        Err(r) => return r,
    };
    compute_on(&st, true, move |st| {
        let d = engine::design(&input)?;
        let view = st.caches.plant_view(&d.plant)?;
        let files = engine::figures(&d, &view)?;
        Ok(serde_json::json!({
            "files": files
                .into_iter()
                .map(|(name, content)| serde_json::json!({"name": name, "content": content}))
                .collect::<Vec<_>>(),
        }))
    })
    .await
}

async fn tune(State(st): State<Arc<AppState>>, body: Bytes) -> Response {
    let input: crate::pid::TuneInput = match parse_body(&body) {
        Ok(i) => i,
        Err(r) => return r,
    };
    // Tuning takes about a second: on the slow permit, never ahead of slider answers.
    compute_on(&st, true, move |_| {
        let d = engine::design(&input.design)?;
        engine::tune(&d, &input.objective, input.ms)
    })
    .await
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hosts_of_this_server_only() {
        let lo = IpAddr::V4(Ipv4Addr::LOCALHOST);
        assert!(host_allowed("127.0.0.1:8080", 8080, lo));
        assert!(host_allowed("localhost:8080", 8080, lo));
        assert!(host_allowed("[::1]:8080", 8080, lo));
        assert!(!host_allowed("127.0.0.1:8081", 8080, lo));
        assert!(!host_allowed("evil.example:8080", 8080, lo));
        assert!(!host_allowed("127.0.0.1", 8080, lo));
        assert!(!host_allowed("192.168.1.2:8080", 8080, lo));
        let any = IpAddr::V4(Ipv4Addr::UNSPECIFIED);
        assert!(host_allowed("192.168.1.2:8080", 8080, any));
        assert!(!host_allowed("rebind.example:8080", 8080, any));
    }
}
