//! The SCR server against a client written here from the protocol's text (the competition
//! manual): UDP on loopback, `SCR(init …)` → `***identified***`, then sensors out, controls in.

use griplimit::scr::{Pacing, RaceSummary, ScrConfig, ScrServer};
use griplimit::sim::SimConfig;
use std::collections::HashMap;
use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::thread::JoinHandle;
use std::time::Duration;

mod common;
use common::{car, track};

const ANGLES: &str = "-90 -75 -60 -45 -30 -20 -15 -10 -5 0 5 10 15 20 30 45 60 75 90";

fn config(cars: usize, laps: usize, max_time_s: Option<f64>) -> ScrConfig {
    ScrConfig {
        host: "127.0.0.1".parse().unwrap(),
        base_port: 0,
        cars,
        pacing: Pacing::LockStep,
        auto_gear: false,
        laps,
        max_time_s,
        client_timeout_s: 2.0,
        vision: false,
    }
}

/// Starts a server on the oval in a thread; its ports and the race's summary when it ends.
fn serve(cfg: ScrConfig) -> (Vec<u16>, JoinHandle<RaceSummary>) {
    let mut server = ScrServer::bind(cfg, track("oval"), &car(), &SimConfig::default()).unwrap();
    let ports = server.ports();
    let stop = Arc::new(AtomicBool::new(false));
    let h = std::thread::spawn(move || server.run(&stop, &mut |l| eprintln!("{l}")).unwrap());
    (ports, h)
}

struct Client {
    sock: UdpSocket,
    server: SocketAddr,
}

impl Client {
    fn new(port: u16) -> Self {
        let sock = UdpSocket::bind("127.0.0.1:0").unwrap();
        sock.set_read_timeout(Some(Duration::from_millis(200))).unwrap();
        Self { sock, server: format!("127.0.0.1:{port}").parse().unwrap() }
    }

    fn send(&self, msg: &str) {
        self.sock.send_to(msg.as_bytes(), self.server).unwrap();
    }

    fn recv(&self) -> Option<String> {
        let mut buf = [0u8; 65536];
        let n = self.sock.recv(&mut buf).ok()?;
        Some(String::from_utf8_lossy(&buf[..n]).trim_end_matches('\0').to_string())
    }

    /// Sends the identification until the server answers it, as the stock clients do.
    fn identify(&self, msg: &str) {
        for _ in 0..50 {
            self.send(msg);
            if let Some(r) = self.recv() {
                assert_eq!(r, "***identified***");
                return;
            }
        }
        panic!("no ***identified*** for {msg}");
    }

    /// The next sensor message (or a `***…***` notice as the only key).
    fn sensors(&self) -> HashMap<String, Vec<f64>> {
        for _ in 0..50 {
            if let Some(m) = self.recv() {
                return parse(&m);
            }
        }
        panic!("the server sent nothing");
    }
}

/// `(tag v v v)(tag v)…` → tag → values; a `***notice***` → notice → [].
fn parse(m: &str) -> HashMap<String, Vec<f64>> {
    if m.starts_with("***") {
        return HashMap::from([(m.to_string(), vec![])]);
    }
    m.split(')')
        .filter(|s| !s.is_empty())
        .map(|item| {
            let mut w = item.trim_start_matches('(').split(' ');
            let tag = w.next().unwrap().to_string();
            (tag, w.map(|x| x.parse::<f64>().unwrap()).collect())
        })
        .collect()
}

/// The championship's simplest driver: steer onto the track axis, hold a speed.
fn controls(s: &HashMap<String, Vec<f64>>, speed_kmh: f64) -> String {
    let steer = ((s["angle"][0] - 0.5 * s["trackPos"][0]) / 0.4).clamp(-1.0, 1.0);
    let v = s["speedX"][0];
    let (accel, brake) = if v < speed_kmh { (1.0, 0.0) } else { (0.0, 0.2) };
    let gear = match v {
        v if v < 60.0 => 1,
        v if v < 100.0 => 2,
        _ => 3,
    };
    format!("(accel {accel})(brake {brake})(gear {gear})(steer {steer})(clutch 0)(focus 0)(meta 0)")
}

#[test]
fn a_client_laps_the_oval_over_udp_and_the_race_ends_with_shutdown() {
    let (ports, server) = serve(config(1, 1, Some(400.0)));
    let c = Client::new(ports[0]);
    c.identify(&format!("SCR(init {ANGLES})"));
    let first = c.sensors();
    for (tag, n) in [
        ("angle", 1),
        ("curLapTime", 1),
        ("damage", 1),
        ("distFromStart", 1),
        ("distRaced", 1),
        ("fuel", 1),
        ("gear", 1),
        ("lastLapTime", 1),
        ("opponents", 36),
        ("racePos", 1),
        ("rpm", 1),
        ("speedX", 1),
        ("speedY", 1),
        ("speedZ", 1),
        ("track", 19),
        ("trackPos", 1),
        ("wheelSpinVel", 4),
        ("z", 1),
        ("focus", 5),
    ] {
        assert_eq!(first[tag].len(), n, "{tag}: {first:?}");
    }
    // on the centreline of a straight, the side range finders see half the road each way, and
    // straight ahead sees far
    let t = &first["track"];
    assert!((t[0] - t[18]).abs() < 0.5 && t[0] > 3.0 && t[0] < 10.0, "{t:?}");
    assert!(t[9] > 50.0, "{t:?}");
    assert!(first["opponents"].iter().all(|&d| d == 200.0));
    assert_eq!(first["racePos"][0], 1.0);
    assert_eq!(first["fuel"][0], 100.0);
    let mut s = first;
    let mut ticks = 0;
    let mut max_track_pos = 0.0f64;
    let mut fuel_l = 100.0;
    let mut gears = std::collections::BTreeSet::new();
    while !s.contains_key("***shutdown***") {
        c.send(&controls(&s, 70.0));
        s = c.sensors();
        if ticks == 0 {
            // the client looks straight ahead: the middle focus ray is the middle range finder
            let (f, t) = (&s["focus"], &s["track"]);
            assert!((f[2] - t[9]).abs() < 1.0 && f[0] > 0.0, "{f:?} {t:?}");
        }
        if let Some(tp) = s.get("trackPos") {
            max_track_pos = max_track_pos.max(tp[0].abs());
            gears.insert(s["gear"][0] as i64);
            assert!(s["fuel"][0] <= fuel_l, "fuel rose: {} after {fuel_l}", s["fuel"][0]);
            fuel_l = s["fuel"][0];
        }
        ticks += 1;
        assert!(ticks < 8000, "no shutdown after {ticks} ticks");
    }
    let summary = server.join().unwrap();
    assert_eq!(summary.lap_times_s[0].len(), 1, "{summary:?}");
    assert!(max_track_pos < 1.0, "the simple driver left the road: {max_track_pos}");
    // a lap of the oval at 70 km/h burns a fraction of a litre
    assert!((99.0..100.0).contains(&fuel_l), "{fuel_l} l left");
    // the client's gears were used (it never asks for more than 3)
    assert!(gears.contains(&2) && !gears.contains(&4), "{gears:?}");
    assert_eq!(summary.stats.anomalies.total(), 0, "{:?}", summary.stats);
    assert_eq!(summary.stats.late_replies, 0);
}

#[test]
fn a_client_pressing_both_pedals_brakes_against_the_throttle() {
    // TORCS's two pedals reach the car apart: accel 1 with brake 1 brakes hard, where their
    // difference (0) would only coast
    let (ports, server) = serve(config(1, 0, Some(6.0)));
    let c = Client::new(ports[0]);
    c.identify(&format!("SCR(init {ANGLES})"));
    let mut s = c.sensors();
    let phase = |msg: &str, ticks: usize, s: &mut HashMap<String, Vec<f64>>| {
        let v0 = s["speedX"][0];
        for _ in 0..ticks {
            c.send(msg);
            *s = c.sensors();
        }
        v0 - s["speedX"][0]
    };
    phase("(accel 1)(gear 1)(steer 0)", 40, &mut s);
    assert!(s["speedX"][0] > 20.0, "launched: {} km/h", s["speedX"][0]);
    let coast = phase("(accel 0)(brake 0)(gear 1)(steer 0)", 10, &mut s);
    let both = phase("(accel 1)(brake 1)(gear 1)(steer 0)", 10, &mut s);
    assert!(both > coast + 5.0, "speed lost in 0.5 s: both pedals {both}, coasting {coast} km/h");
    while !s.contains_key("***shutdown***") {
        c.send("(brake 1)");
        s = c.sensors();
    }
    server.join().unwrap();
}

#[test]
fn bad_datagrams_are_counted_and_a_restart_needs_a_new_identification() {
    let (ports, server) = serve(config(1, 0, Some(3.0)));
    let c = Client::new(ports[0]);
    // before identifying, controls are not taken
    c.send("(accel 1)");
    // malformed angles: the stock default applies (still identified)
    c.identify("SCR-VIS(init -90 nan 3)");
    let s = c.sensors();
    assert_eq!(s["track"].len(), 19);
    for bad in ["(accel 5)(steer nan)(bogus 1)(brake", "garbage without items", "(gear 0)", "()"] {
        c.send(bad);
        c.sensors();
    }
    c.sock.send_to(&[0xff, 0xfe, 0x00, 0x28, 0x29], c.server).unwrap();
    c.sensors();
    // an oversized datagram is dropped whole: the tick waits for the next one
    c.sock.send_to(&vec![b'('; 5000], c.server).unwrap();
    c.send("(accel 0.2)");
    c.sensors();
    c.send("(meta 1)");
    let mut notice = c.sensors();
    while !notice.contains_key("***restart***") {
        notice = c.sensors();
    }
    // a restarted car's port waits for a new identification; a fresh socket (new address) may take it
    let c2 = Client::new(ports[0]);
    c2.identify(&format!("SCR(init {ANGLES})"));
    let mut s = c2.sensors();
    assert!(s["distRaced"][0].abs() < 0.5, "the car restarted at the grid: {s:?}");
    while !s.contains_key("***shutdown***") {
        c2.send("(accel 0.3)(steer 0)");
        s = c2.sensors();
    }
    let st = server.join().unwrap().stats;
    assert_eq!(st.restarts, 1, "{st:?}");
    assert!(st.oversized >= 1 && st.foreign >= 1, "{st:?}");
    assert!(st.anomalies.clipped >= 1 && st.anomalies.bad_values >= 1, "{st:?}");
    assert!(st.anomalies.unknown_tags >= 1 && st.anomalies.malformed >= 2, "{st:?}");
    assert!(st.unsupported_gears >= 1, "{st:?}");
    assert_eq!(st.identifications, 2, "{st:?}");
}

#[test]
fn two_cars_see_each_other_and_a_silent_client_is_dropped() {
    let mut cfg = config(2, 0, Some(4.0));
    // long enough for a test thread on a loaded 2-core machine, short enough to keep the test quick
    cfg.client_timeout_s = 1.0;
    let (ports, server) = serve(cfg);
    let (a, b) = (Client::new(ports[0]), Client::new(ports[1]));
    // the race starts once both are identified
    a.identify(&format!("SCR(init {ANGLES})"));
    b.identify(&format!("SCR(init {ANGLES})"));
    let (sa, sb) = (a.sensors(), b.sensors());
    // the grid is staggered: car 1 starts 8 m behind car 0 and 4.8 m to its right, so it sees car 0
    // about 31° to its left (sector 14 of 36, counted clockwise from straight behind) and car 0
    // sees car 1 about 149° to its right (sector 32)
    let near = |s: &HashMap<String, Vec<f64>>| {
        let o = &s["opponents"];
        let k = (0..36).min_by(|&i, &j| o[i].partial_cmp(&o[j]).unwrap()).unwrap();
        (k, o[k])
    };
    let (ka, da) = near(&sa);
    let (kb, db) = near(&sb);
    assert!((31..=33).contains(&ka) && (8.5..10.0).contains(&da), "car 0: {ka} {da}");
    assert!((13..=15).contains(&kb) && (8.5..10.0).contains(&db), "car 1: {kb} {db}");
    assert_eq!((sa["racePos"][0], sb["racePos"][0]), (1.0, 2.0));
    // b goes silent; a keeps racing to the end
    let mut s = sa;
    let mut ticks = 0;
    while !s.contains_key("***shutdown***") {
        a.send(&controls(&s, 50.0));
        s = a.sensors();
        ticks += 1;
    }
    let summary = server.join().unwrap();
    assert_eq!(summary.stats.timeouts, 1, "{:?}", summary.stats);
    assert!(ticks >= 70, "{ticks}");
    assert!(summary.distance_m[0] > summary.distance_m[1], "{summary:?}");
}

#[test]
fn a_load_of_four_cars_with_four_clients_runs_every_tick() {
    let (ports, server) = serve(config(4, 0, Some(5.0)));
    let handles: Vec<_> = ports
        .into_iter()
        .map(|p| {
            std::thread::spawn(move || {
                let c = Client::new(p);
                c.identify(&format!("SCR(init {ANGLES})"));
                let mut n = 0;
                let mut s = c.sensors();
                while !s.contains_key("***shutdown***") {
                    c.send(&controls(&s, 40.0));
                    s = c.sensors();
                    n += 1;
                }
                n
            })
        })
        .collect();
    let counts: Vec<usize> = handles.into_iter().map(|h| h.join().unwrap()).collect();
    let summary = server.join().unwrap();
    // 5 s at 20 Hz: every client answered every tick
    assert_eq!(summary.stats.ticks, 100, "{:?}", summary.stats);
    assert!(counts.iter().all(|&n| n == 100), "{counts:?}");
    assert_eq!(summary.stats.late_replies, 0);
}

#[test]
fn with_vision_every_message_carries_the_camera_image() {
    let mut cfg = config(1, 0, Some(1.0));
    cfg.vision = true;
    let (ports, server) = serve(cfg);
    let c = Client::new(ports[0]);
    c.identify(&format!("SCR(init {ANGLES})"));
    let s = c.sensors();
    let img = &s["img"];
    assert_eq!(img.len(), 64 * 64 * 3);
    assert!(img.iter().all(|&v| (0.0..=255.0).contains(&v) && v == v.trunc()));
    // bottom row first (vtorcs's order): the road at the start of the buffer, the sky at its end
    let mean = |rows: std::ops::Range<usize>| {
        let px = &img[rows.start * 192..rows.end * 192];
        px.iter().sum::<f64>() / px.len() as f64
    };
    let blue_minus_red = |rows: std::ops::Range<usize>| {
        let px = &img[rows.start * 192..rows.end * 192];
        px.chunks(3).map(|p| p[2] - p[0]).sum::<f64>() / (px.len() / 3) as f64
    };
    assert!(blue_minus_red(56..64) > blue_minus_red(0..8) + 10.0, "sky on top");
    assert!((mean(0..64) - mean(0..1)).abs() > 1.0, "an image, not a flat colour");
    let mut s = s;
    while !s.contains_key("***shutdown***") {
        c.send("(accel 0.5)(steer 0)");
        s = c.sensors();
    }
    server.join().unwrap();
}
