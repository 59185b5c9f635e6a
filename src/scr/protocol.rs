//! The SCR messages: the client's identification and controls, the server's sensors.
//!
//! The text protocol of TORCS's `scr_server` robot (Loiacono, Cardamone & Lanzi, "Simulated Car
//! Racing Championship: Competition Software Manual", 2013, arXiv:1304.1672): one ASCII message per
//! UDP datagram, `message := item+`, `item := "(" tag (" " value)+ ")"`. Parsing here never fails:
//! what cannot be used is counted in [`Anomalies`] and leaves the previous value in place.

use std::fmt::Write as _;

/// Largest datagram the stock server reads, bytes; longer ones are dropped whole.
pub const MAX_DATAGRAM_BYTES: usize = 1000;
/// The server's answer to an identification.
pub const IDENTIFIED: &str = "***identified***";
/// Sent when the race ends.
pub const SHUTDOWN: &str = "***shutdown***";
/// Sent when the client asked for a restart (`meta 1`).
pub const RESTART: &str = "***restart***";
/// Number of range finders.
pub const RANGE_FINDERS: usize = 19;

/// A message as a datagram: its text NUL-terminated, as the stock server sends it.
pub fn nul_terminated(text: impl Into<String>) -> Vec<u8> {
    let mut bytes = text.into().into_bytes();
    bytes.push(0);
    bytes
}

/// The stock server's range-finder angles when the client sends none or malformed ones: −90° to
/// +90° in 10° steps, degrees (positive clockwise, to the right of the car's axis).
pub fn default_angles_deg() -> [f64; RANGE_FINDERS] {
    std::array::from_fn(|i| -90.0 + 10.0 * i as f64)
}

/// What could not be used in a client message (counted, never fatal).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Anomalies {
    /// Items with a tag this protocol does not have.
    pub unknown_tags: u32,
    /// Values that are not finite numbers, or items without a value.
    pub bad_values: u32,
    /// Values outside their range, clipped into it.
    pub clipped: u32,
    /// Text outside any `( … )` item, or an item left open.
    pub malformed: u32,
}

impl Anomalies {
    pub fn total(&self) -> u32 {
        self.unknown_tags + self.bad_values + self.clipped + self.malformed
    }

    pub fn add(&mut self, o: Anomalies) {
        self.unknown_tags += o.unknown_tags;
        self.bad_values += o.bad_values;
        self.clipped += o.clipped;
        self.malformed += o.malformed;
    }
}

/// The `(tag values…)` items of a message, in order; text outside items is counted as malformed.
pub fn items(msg: &str, anomalies: &mut Anomalies) -> Vec<(String, Vec<String>)> {
    let mut out = Vec::new();
    let mut rest = msg.trim_end_matches('\0');
    loop {
        let Some(open) = rest.find('(') else {
            if !rest.trim().is_empty() {
                anomalies.malformed += 1;
            }
            break;
        };
        if !rest[..open].trim().is_empty() {
            anomalies.malformed += 1;
        }
        let Some(close) = rest[open..].find(')') else {
            anomalies.malformed += 1;
            break;
        };
        let inner = &rest[open + 1..open + close];
        let mut words = inner.split_whitespace();
        match words.next() {
            Some(tag) => out.push((tag.to_string(), words.map(str::to_string).collect())),
            None => anomalies.malformed += 1,
        }
        rest = &rest[open + close + 1..];
    }
    out
}

/// A client's identification: `ID(init a1 … a19)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The text before the first item (e.g. `SCR`, `SCR-VIS`).
    pub id: String,
    /// The range finders' angles, degrees (positive clockwise).
    pub angles_deg: [f64; RANGE_FINDERS],
    /// The angles were missing or malformed and the stock default was used.
    pub default_angles: bool,
}

/// Parses an identification. Like the stock server, only the first three characters of the id are
/// compared (`SCR`); `None` when the message is not one. Missing, short or non-finite angles fall
/// back to [`default_angles_deg`].
pub fn parse_identification(msg: &str) -> Option<Identification> {
    let msg = msg.trim_end_matches('\0').trim_start();
    if !msg.starts_with("SCR") {
        return None;
    }
    let id = msg[..msg.find('(').unwrap_or(msg.len())].trim().to_string();
    let mut a = Anomalies::default();
    let parsed: Option<[f64; RANGE_FINDERS]> =
        items(msg, &mut a).into_iter().find(|(tag, _)| tag == "init").and_then(|(_, v)| {
            let nums: Vec<f64> = v.iter().filter_map(|s| s.parse::<f64>().ok()).collect();
            (nums.len() == RANGE_FINDERS
                && v.len() == RANGE_FINDERS
                && nums.iter().all(|x| x.is_finite() && x.abs() <= 180.0))
            .then(|| std::array::from_fn(|i| nums[i]))
        });
    Some(Identification {
        id,
        angles_deg: parsed.unwrap_or_else(default_angles_deg),
        default_angles: parsed.is_none(),
    })
}

/// The controls a client sends; tags it leaves out keep their previous values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClientControls {
    /// Throttle pedal, [0, 1].
    pub accel: f64,
    /// Brake pedal, [0, 1].
    pub brake: f64,
    /// Clutch pedal, [0, 1] (reported, not simulated: the car's clutch is automatic).
    pub clutch: f64,
    /// Requested gear, −1 (reverse) … 6; `None` until the client sends one.
    pub gear: Option<i32>,
    /// Steering, [−1, 1] of the steering lock, positive to the left.
    pub steer: f64,
    /// Focus direction, degrees from the car's axis, positive clockwise (the five focus sensors
    /// look at `focus_deg` −2° … +2°; beyond ±90° they read −1).
    pub focus_deg: f64,
    /// `meta 1`: the client asks for a restart.
    pub restart: bool,
}

impl Default for ClientControls {
    fn default() -> Self {
        Self {
            accel: 0.0,
            brake: 0.0,
            clutch: 0.0,
            gear: None,
            steer: 0.0,
            focus_deg: 0.0,
            restart: false,
        }
    }
}

/// Parses a control message on top of `previous` (the restart request does not carry over).
pub fn parse_controls(msg: &str, previous: &ClientControls) -> (ClientControls, Anomalies) {
    let mut a = Anomalies::default();
    let mut c = ClientControls { restart: false, ..*previous };
    for (tag, values) in items(msg, &mut a) {
        let value = match values.first().map(|s| s.parse::<f64>()) {
            Some(Ok(x)) if x.is_finite() => x,
            _ => {
                if ["accel", "brake", "clutch", "gear", "steer", "focus", "meta"]
                    .contains(&tag.as_str())
                {
                    a.bad_values += 1;
                } else {
                    a.unknown_tags += 1;
                }
                continue;
            }
        };
        let mut clip = |x: f64, lo: f64, hi: f64| {
            if x < lo || x > hi {
                a.clipped += 1;
            }
            x.clamp(lo, hi)
        };
        match tag.as_str() {
            "accel" => c.accel = clip(value, 0.0, 1.0),
            "brake" => c.brake = clip(value, 0.0, 1.0),
            "clutch" => c.clutch = clip(value, 0.0, 1.0),
            "steer" => c.steer = clip(value, -1.0, 1.0),
            "gear" => c.gear = Some(clip(value.round(), -1.0, 6.0) as i32),
            "focus" => c.focus_deg = clip(value, -180.0, 180.0),
            "meta" => c.restart = value.round() == 1.0,
            _ => a.unknown_tags += 1,
        }
    }
    (c, a)
}

/// One tick's sensors for a client, in the units of the protocol.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorMessage {
    /// Track direction minus the car's yaw, rad, in [−π, π].
    pub angle_rad: f64,
    pub cur_lap_time_s: f64,
    /// Damage, TORCS points.
    pub damage: f64,
    /// Lap distance of the car, m.
    pub dist_from_start_m: f64,
    /// Distance driven since the start, m.
    pub dist_raced_m: f64,
    /// Fuel, l (the sim has no fuel model: 0).
    pub fuel_l: f64,
    /// Gear, 1–6 (0 neutral, −1 reverse).
    pub gear: i32,
    pub last_lap_time_s: f64,
    /// Nearest other car in each of 36 sectors of 10°, m (200 when none).
    pub opponents_m: [f64; 36],
    /// Position in the race, 1-based.
    pub race_pos: usize,
    pub rpm: f64,
    /// Velocity in the car frame, km/h (x forward, y left, z up).
    pub speed_kmh: [f64; 3],
    /// The range finders at the client's angles, m (−1 off the track).
    pub track_m: [f64; RANGE_FINDERS],
    /// Lateral offset over the half width: 0 on the centreline, +1 at the left edge.
    pub track_pos: f64,
    /// Wheel spin, rad/s (FL, FR, RL, RR).
    pub wheel_spin_radps: [f64; 4],
    /// Height of the car's centre of mass above the track surface, m.
    pub z_m: f64,
    /// The focus sensors, m (−1 when the focus is beyond ±90° or the car off the road).
    pub focus_m: [f64; 5],
    /// The camera image (the `-vision` option): 64x64 RGB, interleaved, the bottom row first (the
    /// order of vtorcs's glReadPixels output).
    pub image_rgb: Option<Vec<u8>>,
}

impl SensorMessage {
    /// The message in the stock order, NUL-terminated as the stock server sends it.
    pub fn to_datagram(&self) -> Vec<u8> {
        let mut s = String::with_capacity(900);
        let num = |s: &mut String, x: f64| {
            let _ = write!(s, " {}", Fixed(x));
        };
        let item = |s: &mut String, tag: &str, xs: &[f64]| {
            s.push('(');
            s.push_str(tag);
            for &x in xs {
                num(s, x);
            }
            s.push(')');
        };
        item(&mut s, "angle", &[self.angle_rad]);
        item(&mut s, "curLapTime", &[self.cur_lap_time_s]);
        item(&mut s, "damage", &[self.damage]);
        item(&mut s, "distFromStart", &[self.dist_from_start_m]);
        item(&mut s, "distRaced", &[self.dist_raced_m]);
        item(&mut s, "fuel", &[self.fuel_l]);
        item(&mut s, "gear", &[self.gear as f64]);
        item(&mut s, "lastLapTime", &[self.last_lap_time_s]);
        item(&mut s, "opponents", &self.opponents_m);
        item(&mut s, "racePos", &[self.race_pos as f64]);
        item(&mut s, "rpm", &[self.rpm]);
        item(&mut s, "speedX", &[self.speed_kmh[0]]);
        item(&mut s, "speedY", &[self.speed_kmh[1]]);
        item(&mut s, "speedZ", &[self.speed_kmh[2]]);
        item(&mut s, "track", &self.track_m);
        item(&mut s, "trackPos", &[self.track_pos]);
        item(&mut s, "wheelSpinVel", &self.wheel_spin_radps);
        item(&mut s, "z", &[self.z_m]);
        item(&mut s, "focus", &self.focus_m);
        if let Some(img) = &self.image_rgb {
            s.push_str("(img");
            for b in img {
                let _ = write!(s, " {b}");
            }
            s.push(')');
        }
        nul_terminated(s)
    }
}

/// A number as the stock server prints it (`%g`-like: at most 6 significant digits, no exponent
/// for the ranges the sensors take).
struct Fixed(f64);

impl std::fmt::Display for Fixed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == x.trunc() && x.abs() < 1e9 {
            return write!(f, "{}", x as i64);
        }
        let digits = (5 - x.abs().log10().floor() as i32).clamp(0, 8) as usize;
        let t = format!("{x:.digits$}");
        let t = if t.contains('.') { t.trim_end_matches('0').trim_end_matches('.') } else { &t };
        f.write_str(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_print_short() {
        assert_eq!(Fixed(200.0).to_string(), "200");
        assert_eq!(Fixed(-1.0).to_string(), "-1");
        assert_eq!(Fixed(0.0123456789).to_string(), "0.0123457");
        assert_eq!(Fixed(3905.27).to_string(), "3905.27");
        assert_eq!(Fixed(-0.5).to_string(), "-0.5");
    }

    #[test]
    fn identification_takes_the_angles_or_falls_back_to_the_stock_ones() {
        let id = parse_identification(
            "SCR(init -45 -19 -12 -7 -4 -2.5 -1.7 -1 -.5 0 .5 1 1.7 2.5 4 7 12 19 45)\0",
        )
        .unwrap();
        assert_eq!((id.id.as_str(), id.default_angles), ("SCR", false));
        assert_eq!((id.angles_deg[0], id.angles_deg[8], id.angles_deg[18]), (-45.0, -0.5, 45.0));
        for bad in [
            "SCR-VIS(init 1 2 3)",
            "SCR",
            "SCR(init)",
            "SCR(init -90 nan 3)",
            "SCR(init 1e999 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0)",
        ] {
            let id = parse_identification(bad).unwrap();
            assert!(id.default_angles, "{bad}");
            assert_eq!(id.angles_deg, default_angles_deg());
        }
        assert!(parse_identification("(accel 1)").is_none());
        assert!(parse_identification("XYZ(init 0)").is_none());
    }

    #[test]
    fn controls_keep_what_is_missing_and_count_what_is_wrong() {
        let prev = ClientControls { accel: 0.4, gear: Some(3), ..ClientControls::default() };
        let (c, a) = parse_controls("(steer -0.25)(meta 0)", &prev);
        assert_eq!((c.accel, c.steer, c.gear, c.restart), (0.4, -0.25, Some(3), false));
        assert_eq!(a, Anomalies::default());
        let (c, a) = parse_controls(
            "(accel 7)(brake nan)(steer)(warp 9) junk (gear 2)(meta 1)(clutch",
            &prev,
        );
        assert_eq!((c.accel, c.brake, c.gear, c.restart), (1.0, 0.0, Some(2), true));
        assert_eq!(a, Anomalies { unknown_tags: 1, bad_values: 2, clipped: 1, malformed: 2 });
        // a restart request does not carry over to the next message
        assert!(!parse_controls("(accel 1)", &c).0.restart);
    }
}
