//! The SCR race server: one car per UDP port, every control step the sensors out and the
//! controls in, in real time or in lock-step with the clients.
//!
//! The cars race in one world (a [`Race`]): they collide with each other and with the barriers,
//! see each other in their `opponents` sensors, and are ordered by distance raced into the race
//! position. The race clock is one for all; a car's restart (`meta 1`) puts it back on its grid
//! slot (or behind it, if another car stands there) and starts its laps and distance afresh.

use super::protocol::{
    self, Anomalies, ClientControls, IDENTIFIED, MAX_DATAGRAM_BYTES, RANGE_FINDERS, RESTART,
    SHUTDOWN, nul_terminated,
};
use super::sensors;
use crate::render::{ImageFormat, RenderConfig, Renderer, camera_pose};
use crate::sim::{Race, SimConfig, StartState};
use crate::track::Track;
use crate::vehicle::{CarSpec, Controls};
use std::io;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, mpsc};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How the race clock relates to the wall clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Pacing {
    /// One control step per control period of wall time; a client's reply is waited for up to
    /// [`REAL_TIME_REPLY_WAIT`] (the stock server's 10 ms), else its last controls are kept.
    RealTime,
    /// Every control step waits for every connected client's reply: as fast as the clients think.
    LockStep,
}

/// How long a real-time tick waits for the replies.
pub const REAL_TIME_REPLY_WAIT: Duration = Duration::from_millis(10);
/// Grid: distance between consecutive cars, m, and their alternating lateral offset as a fraction
/// of the half width.
const GRID_GAP_M: f64 = 8.0;
const GRID_SIDE: f64 = 0.4;

/// The server's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct ScrConfig {
    /// Address the sockets bind to (127.0.0.1 unless told otherwise).
    pub host: IpAddr,
    /// Port of car 0; car i listens on `base_port + i` (0: any free ports, for tests).
    pub base_port: u16,
    pub cars: usize,
    pub pacing: Pacing,
    /// Keep the car's automatic gearbox even when a client sends a gear.
    pub auto_gear: bool,
    /// Laps of the race (it ends when the leader completes them); 0: no lap limit.
    pub laps: usize,
    /// Simulated time after which the race ends, s.
    pub max_time_s: Option<f64>,
    /// A client silent for this long (wall time) is dropped: its car brakes to a stop and the
    /// port accepts a new identification, s.
    pub client_timeout_s: f64,
    /// Add the car's camera image to every sensor message (vtorcs's `-vision`): [`VISION_SIZE`]²
    /// RGB from the renderer the agent learns from.
    pub vision: bool,
}

/// Side of the vision image, pixels (vtorcs's 64x64).
pub const VISION_SIZE: u32 = 64;

impl ScrConfig {
    /// Checks the settings; the message names the option.
    pub fn validate(&self) -> Result<(), String> {
        if !(1..=10).contains(&self.cars) {
            return Err(format!("--cars: expected 1 to 10 cars, got {}", self.cars));
        }
        if self.base_port != 0 && self.base_port as usize + self.cars > 65536 {
            return Err(format!(
                "--port: {} + {} cars runs past port 65535",
                self.base_port, self.cars
            ));
        }
        if !(self.client_timeout_s > 0.0 && self.client_timeout_s.is_finite()) {
            return Err(format!(
                "--client-timeout-s: expected a positive time, got {}",
                self.client_timeout_s
            ));
        }
        if let Some(t) = self.max_time_s
            && !(t > 0.0 && t.is_finite())
        {
            return Err(format!("--max-time-s: expected a positive time, got {t}"));
        }
        Ok(())
    }
}

/// What the server counted.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ScrStats {
    /// Control steps simulated.
    pub ticks: u64,
    /// Datagrams received.
    pub datagrams: u64,
    /// Datagrams over [`MAX_DATAGRAM_BYTES`], dropped whole.
    pub oversized: u64,
    /// Datagrams from an address other than the car's client, or before it identified, that were
    /// no identification.
    pub foreign: u64,
    /// What could not be used inside control messages.
    pub anomalies: Anomalies,
    /// Gears the car does not have (neutral, reverse): the automatic gearbox chose instead.
    pub unsupported_gears: u64,
    pub identifications: u64,
    pub restarts: u64,
    /// Clients dropped after [`ScrConfig::client_timeout_s`] of silence.
    pub timeouts: u64,
    /// Lock-step ticks that went on without some client's reply.
    pub late_replies: u64,
}

/// How the race ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RaceSummary {
    /// Simulated time of the race, s.
    pub time_s: f64,
    /// Per car, its completed laps' times, s.
    pub lap_times_s: Vec<Vec<f64>>,
    /// Per car, the distance it drove, m.
    pub distance_m: Vec<f64>,
    pub stats: ScrStats,
    /// Why the race ended.
    pub end: String,
}

struct Slot {
    /// The car's grid slot.
    start: StartState,
    client: Option<SocketAddr>,
    angles_deg: [f64; RANGE_FINDERS],
    controls: ClientControls,
    /// A reply to this tick's sensors arrived.
    replied: bool,
    last_heard: Instant,
}

struct Incoming {
    car: usize,
    from: SocketAddr,
    bytes: Vec<u8>,
}

/// A bound server, ready to [`ScrServer::run`] a race.
pub struct ScrServer {
    config: ScrConfig,
    race: Race,
    slots: Vec<Slot>,
    sockets: Vec<UdpSocket>,
    rx: mpsc::Receiver<Incoming>,
    stop_receivers: Arc<AtomicBool>,
    receivers: Vec<JoinHandle<()>>,
    stats: ScrStats,
    renderer: Option<Renderer>,
}

impl ScrServer {
    /// Binds one UDP socket per car and places the cars on a grid behind the start line.
    pub fn bind(
        config: ScrConfig,
        track: Arc<Track>,
        car: &CarSpec,
        sim_cfg: &SimConfig,
    ) -> io::Result<Self> {
        config.validate().map_err(io::Error::other)?;
        let (tx, rx) = mpsc::channel();
        let stop_receivers = Arc::new(AtomicBool::new(false));
        let mut sockets = Vec::new();
        let mut receivers = Vec::new();
        let mut slots = Vec::new();
        let mut starts = Vec::new();
        for i in 0..config.cars {
            let port = if config.base_port == 0 { 0 } else { config.base_port + i as u16 };
            let sock = UdpSocket::bind(SocketAddr::new(config.host, port)).map_err(|e| {
                io::Error::new(
                    e.kind(),
                    format!("cannot bind {}:{port} for car {i}: {e}", config.host),
                )
            })?;
            let rsock = sock.try_clone()?;
            rsock.set_read_timeout(Some(Duration::from_millis(50)))?;
            let (tx, stop) = (tx.clone(), stop_receivers.clone());
            receivers.push(std::thread::spawn(move || receive(i, rsock, tx, stop)));
            sockets.push(sock);
            let half_w = track.frame(0.0).half_width_m;
            let start = StartState {
                s_m: (-GRID_GAP_M * i as f64).rem_euclid(track.length_m),
                lateral_m: if i % 2 == 0 { GRID_SIDE } else { -GRID_SIDE }
                    * half_w
                    * if config.cars > 1 { 1.0 } else { 0.0 },
                ..StartState::at(0.0)
            };
            starts.push(start);
            slots.push(Slot {
                start,
                client: None,
                angles_deg: protocol::default_angles_deg(),
                controls: ClientControls::default(),
                replied: false,
                last_heard: Instant::now(),
            });
        }
        let renderer = if config.vision {
            let rc = RenderConfig {
                width: VISION_SIZE,
                height: VISION_SIZE,
                format: ImageFormat::Rgb,
                ..RenderConfig::agent(config.cars as u32)
            };
            Some(
                Renderer::new(&track, rc)
                    .map_err(|e| io::Error::other(format!("--vision: {e}")))?,
            )
        } else {
            None
        };
        Ok(Self {
            renderer,
            config,
            race: Race::new(track, car, sim_cfg.clone(), &starts),
            slots,
            sockets,
            rx,
            stop_receivers,
            receivers,
            stats: ScrStats::default(),
        })
    }

    /// The ports the cars listen on, in car order.
    pub fn ports(&self) -> Vec<u16> {
        self.sockets.iter().map(|s| s.local_addr().map(|a| a.port()).unwrap_or(0)).collect()
    }

    /// Runs the race: waits for every car's client, then steps until the race ends or `stop` is
    /// set; `log` gets one plain line per event and a status line every 10 s.
    pub fn run(
        &mut self,
        stop: &AtomicBool,
        log: &mut dyn FnMut(String),
    ) -> io::Result<RaceSummary> {
        log(format!(
            "serve-scr: {} car(s) on ports {:?} ({}), waiting for the clients",
            self.slots.len(),
            self.ports(),
            match self.config.pacing {
                Pacing::RealTime => "real time",
                Pacing::LockStep => "lock-step",
            }
        ));
        // the race starts when every car has its client
        while self.slots.iter().any(|s| s.client.is_none()) {
            if stop.load(Ordering::Relaxed) {
                return Ok(self.finish("stopped before the start", log));
            }
            if let Ok(m) = self.rx.recv_timeout(Duration::from_millis(100)) {
                self.handle(m, log);
            }
        }
        // the clock of silence starts with the first sensors: a client that identified early
        // has had nothing to answer while it waited for the others
        let start = Instant::now();
        for s in &mut self.slots {
            s.last_heard = start;
        }
        log("serve-scr: all clients identified, race started".into());
        let period = Duration::from_secs_f64(self.race.config.control_dt_s());
        let mut last_status = Instant::now();
        loop {
            if stop.load(Ordering::Relaxed) {
                return Ok(self.finish("stopped", log));
            }
            if let Some(end) = self.race_over() {
                return Ok(self.finish(&end, log));
            }
            if self.slots.iter().all(|s| s.client.is_none()) {
                // nobody to race: wait for a client rather than simulate an empty race
                if let Ok(m) = self.rx.recv_timeout(Duration::from_millis(100)) {
                    self.handle(m, log);
                }
                continue;
            }
            let tick_start = Instant::now();
            self.send_sensors()?;
            self.collect_replies(tick_start, log);
            self.drop_silent_clients(log);
            self.apply_and_step(log);
            if self.config.pacing == Pacing::RealTime {
                let spent = tick_start.elapsed();
                if spent < period {
                    std::thread::sleep(period - spent);
                }
            }
            if last_status.elapsed() >= Duration::from_secs(10) {
                last_status = Instant::now();
                log(self.status_line());
            }
        }
    }

    fn status_line(&self) -> String {
        let s = &self.stats;
        format!(
            "serve-scr: t = {:.1} s, {} ticks, laps {:?}, {} datagrams ({} oversized, {} foreign, {} anomalies), {} timeouts",
            self.race.time_s,
            s.ticks,
            self.race.cars.iter().map(|c| c.odometer.laps.len()).collect::<Vec<_>>(),
            s.datagrams,
            s.oversized,
            s.foreign,
            s.anomalies.total(),
            s.timeouts
        )
    }

    fn race_over(&self) -> Option<String> {
        if self.config.laps > 0
            && let Some(i) =
                self.race.cars.iter().position(|c| c.odometer.laps.len() >= self.config.laps)
        {
            return Some(format!("car {i} completed {} lap(s)", self.config.laps));
        }
        if let Some(t) = self.config.max_time_s
            // (the clock adds up control periods: allow its rounding)
            && self.race.time_s >= t - 1e-9
        {
            return Some(format!("time limit of {t} s reached"));
        }
        None
    }

    fn finish(&mut self, end: &str, log: &mut dyn FnMut(String)) -> RaceSummary {
        for (i, s) in self.slots.iter_mut().enumerate() {
            if let Some(c) = s.client.take() {
                let _ = self.sockets[i].send_to(&nul_terminated(SHUTDOWN), c);
            }
        }
        log(format!("serve-scr: race over ({end})"));
        log(self.status_line());
        RaceSummary {
            time_s: self.race.time_s,
            lap_times_s: self.race.cars.iter().map(|c| c.odometer.laps.clone()).collect(),
            distance_m: self.race.cars.iter().map(|c| c.odometer.distance_m).collect(),
            stats: self.stats.clone(),
            end: end.to_string(),
        }
    }

    fn send_sensors(&mut self) -> io::Result<()> {
        let views = self.race.views();
        let progress: Vec<f64> = (0..views.len()).map(|i| self.progress_m(i)).collect();
        let mut messages: Vec<Option<protocol::SensorMessage>> = self
            .slots
            .iter()
            .enumerate()
            .map(|(i, s)| {
                s.client.map(|_| {
                    sensors::read(&views, &progress, i, &s.angles_deg, s.controls.focus_deg)
                })
            })
            .collect();
        // the camera of each car that has a client, in one batch
        let viewers: Vec<usize> = (0..messages.len()).filter(|&i| messages[i].is_some()).collect();
        if let Some(r) = self.renderer.as_mut()
            && !viewers.is_empty()
        {
            let cams: Vec<_> = viewers
                .iter()
                .map(|&i| camera_pose(self.race.view(i), &self.race.cars[i].car.spec.camera))
                .collect();
            let frames = r.render(&cams).map_err(|e| io::Error::other(format!("vision: {e}")))?;
            let row = 3 * VISION_SIZE as usize;
            for (&i, f) in viewers.iter().zip(frames.chunks(row * VISION_SIZE as usize)) {
                // vtorcs sends glReadPixels' order: the bottom row first
                let img: Vec<u8> = f.chunks(row).rev().flatten().copied().collect();
                if let Some(m) = messages[i].as_mut() {
                    m.image_rgb = Some(img);
                }
            }
        }
        for (i, m) in messages.into_iter().enumerate() {
            let m = m.map(|m| m.to_datagram());
            if let (Some(m), Some(c)) = (m, self.slots[i].client) {
                // a client that went away shows up as silence, not as a send error
                let _ = self.sockets[i].send_to(&m, c);
            }
            self.slots[i].replied = false;
        }
        Ok(())
    }

    fn collect_replies(&mut self, tick_start: Instant, log: &mut dyn FnMut(String)) {
        let deadline = match self.config.pacing {
            Pacing::RealTime => tick_start + REAL_TIME_REPLY_WAIT,
            Pacing::LockStep => tick_start + Duration::from_secs_f64(self.config.client_timeout_s),
        };
        loop {
            let waiting = self.slots.iter().any(|s| s.client.is_some() && !s.replied);
            if !waiting {
                break;
            }
            let now = Instant::now();
            if now >= deadline {
                if self.config.pacing == Pacing::LockStep {
                    self.stats.late_replies += 1;
                }
                break;
            }
            match self.rx.recv_timeout(deadline - now) {
                Ok(m) => self.handle(m, log),
                Err(mpsc::RecvTimeoutError::Timeout) => {}
                Err(mpsc::RecvTimeoutError::Disconnected) => break,
            }
        }
        // what else came in (identifications on free ports, late replies)
        while let Ok(m) = self.rx.try_recv() {
            self.handle(m, log);
        }
    }

    fn drop_silent_clients(&mut self, log: &mut dyn FnMut(String)) {
        let limit = Duration::from_secs_f64(self.config.client_timeout_s);
        for (i, s) in self.slots.iter_mut().enumerate() {
            if s.client.is_some() && s.last_heard.elapsed() > limit {
                log(format!(
                    "serve-scr: car {i}: client {} silent for {:.1} s, dropped (the car brakes)",
                    s.client.unwrap(),
                    s.last_heard.elapsed().as_secs_f64()
                ));
                s.client = None;
                s.controls = ClientControls { brake: 1.0, ..ClientControls::default() };
                self.stats.timeouts += 1;
            }
        }
    }

    fn apply_and_step(&mut self, log: &mut dyn FnMut(String)) {
        let mut controls = Vec::with_capacity(self.slots.len());
        for (i, s) in self.slots.iter_mut().enumerate() {
            if s.controls.restart {
                self.race.reset_car(i, s.start);
                s.controls = ClientControls::default();
                if let Some(c) = s.client.take() {
                    let _ = self.sockets[i].send_to(&nul_terminated(RESTART), c);
                }
                self.stats.restarts += 1;
                log(format!("serve-scr: car {i} restarted; its port waits for an identification"));
                controls.push(Controls::default());
                continue;
            }
            let c = &s.controls;
            self.race.cars[i].car.powertrain.requested_gear = match (self.config.auto_gear, c.gear)
            {
                (false, Some(g)) if g >= 1 => Some(g as usize),
                (false, Some(_)) => {
                    self.stats.unsupported_gears += 1;
                    None
                }
                _ => None,
            };
            controls.push(Controls::pedals(c.accel, c.brake, c.steer));
        }
        self.race.step(&controls);
        self.stats.ticks += 1;
    }

    /// Car `i`'s distance in the race: driven from where it was placed, less that spot's distance
    /// behind the line, m.
    fn progress_m(&self, i: usize) -> f64 {
        let rc = &self.race.cars[i];
        let length = self.race.track.length_m;
        let behind = (length - rc.start.s_m) % length;
        rc.odometer.distance_m - behind
    }

    /// One datagram for car `m.car`.
    fn handle(&mut self, m: Incoming, log: &mut dyn FnMut(String)) {
        self.stats.datagrams += 1;
        let slot = &mut self.slots[m.car];
        let from_client = slot.client == Some(m.from);
        if m.bytes.len() > MAX_DATAGRAM_BYTES {
            self.stats.oversized += 1;
            if from_client {
                slot.last_heard = Instant::now();
            }
            return;
        }
        let text = String::from_utf8_lossy(&m.bytes);
        if let Some(id) = protocol::parse_identification(&text) {
            if slot.client.is_none() || from_client {
                slot.client = Some(m.from);
                slot.angles_deg = id.angles_deg;
                slot.last_heard = Instant::now();
                slot.replied = true;
                self.stats.identifications += 1;
                let _ = self.sockets[m.car].send_to(&nul_terminated(IDENTIFIED), m.from);
                log(format!(
                    "serve-scr: car {}: client {} identified as {:?}{}",
                    m.car,
                    m.from,
                    id.id,
                    if id.default_angles { " (default range-finder angles)" } else { "" }
                ));
            } else {
                self.stats.foreign += 1;
            }
            return;
        }
        if !from_client {
            self.stats.foreign += 1;
            return;
        }
        let (c, a) = protocol::parse_controls(&text, &slot.controls);
        self.stats.anomalies.add(a);
        slot.controls = c;
        slot.replied = true;
        slot.last_heard = Instant::now();
    }
}

impl Drop for ScrServer {
    fn drop(&mut self) {
        self.stop_receivers.store(true, Ordering::Relaxed);
        for h in self.receivers.drain(..) {
            let _ = h.join();
        }
    }
}

/// Reads one socket until `stop`, forwarding every datagram (an oversized one keeps one byte
/// more than the limit, so the server can tell).
fn receive(car: usize, sock: UdpSocket, tx: mpsc::Sender<Incoming>, stop: Arc<AtomicBool>) {
    let mut buf = vec![0u8; MAX_DATAGRAM_BYTES + 1];
    while !stop.load(Ordering::Relaxed) {
        match sock.recv_from(&mut buf) {
            Ok((n, from)) => {
                if tx.send(Incoming { car, from, bytes: buf[..n].to_vec() }).is_err() {
                    break;
                }
            }
            Err(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut) => {}
            // e.g. an ICMP port-unreachable from a client that went away: keep listening
            Err(_) => {}
        }
    }
}
