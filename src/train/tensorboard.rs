//! A minimal TensorBoard event-file writer (scalars only), so `tensorboard --logdir runs/` shows a
//! run without any Python at training time.
//!
//! Kept by hand: scalars need a few fields of two protocol-buffer messages, fewer lines than a
//! protobuf crate and its generated types would add to the build.
//!
//! Format: TFRecord framing (u64 length, masked CRC-32C of the length, the bytes, masked CRC-32C of
//! the bytes) around `tensorflow.Event` protocol buffers: `wall_time` (field 1, double), `step`
//! (field 2, int64), `file_version` (field 3, string, first record) and `summary` (field 5) holding
//! `Summary.Value { tag (1, string), simple_value (2, float) }`.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::Path;

/// CRC-32C (Castagnoli) of `data`, as TFRecord frames it.
pub fn crc32c(data: &[u8]) -> u32 {
    crc32c::crc32c(data)
}

fn masked(crc: u32) -> u32 {
    crc.rotate_right(15).wrapping_add(0xA282_EAD8)
}

fn varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

fn key(out: &mut Vec<u8>, field: u32, wire: u8) {
    varint(out, ((field as u64) << 3) | wire as u64);
}

fn bytes_field(out: &mut Vec<u8>, field: u32, b: &[u8]) {
    key(out, field, 2);
    varint(out, b.len() as u64);
    out.extend_from_slice(b);
}

/// Appends scalar events to `events.out.tfevents.<time>.griplimit` in a run folder.
pub struct EventWriter {
    out: BufWriter<File>,
    path: std::path::PathBuf,
}

/// The event file of a run folder, if there is one.
pub fn event_file(dir: &Path) -> Option<std::path::PathBuf> {
    std::fs::read_dir(dir).ok()?.filter_map(|e| e.ok()).map(|e| e.path()).find(|p| {
        p.file_name()
            .and_then(|n| n.to_str())
            .is_some_and(|n| n.starts_with("events.out.tfevents."))
    })
}

impl EventWriter {
    /// Opens (appending) the event file of `dir`; a new file gets the version record.
    pub fn open(dir: &Path) -> std::io::Result<Self> {
        std::fs::create_dir_all(dir)?;
        let existing = event_file(dir);
        let (path, fresh) = match existing {
            Some(p) => (p, false),
            None => {
                let t = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_secs())
                    .unwrap_or(0);
                (dir.join(format!("events.out.tfevents.{t}.griplimit")), true)
            }
        };
        let f = OpenOptions::new().create(true).append(true).open(&path)?;
        let mut w = Self { out: BufWriter::new(f), path };
        if fresh {
            let mut ev = Vec::new();
            key(&mut ev, 1, 1);
            ev.extend_from_slice(&wall_time().to_le_bytes());
            bytes_field(&mut ev, 3, b"brain.Event:2");
            w.record(&ev)?;
        }
        Ok(w)
    }

    fn record(&mut self, data: &[u8]) -> std::io::Result<()> {
        let len = (data.len() as u64).to_le_bytes();
        self.out.write_all(&len)?;
        self.out.write_all(&masked(crc32c(&len)).to_le_bytes())?;
        self.out.write_all(data)?;
        self.out.write_all(&masked(crc32c(data)).to_le_bytes())
    }

    /// Writes scalars `(tag, value)` at `step`.
    pub fn scalars(&mut self, step: u64, values: &[(&str, f64)]) -> std::io::Result<()> {
        let mut summary = Vec::new();
        for (tag, v) in values {
            if !v.is_finite() {
                continue;
            }
            let mut val = Vec::new();
            bytes_field(&mut val, 1, tag.as_bytes());
            key(&mut val, 2, 5);
            val.extend_from_slice(&(*v as f32).to_le_bytes());
            bytes_field(&mut summary, 1, &val);
        }
        let mut ev = Vec::new();
        key(&mut ev, 1, 1);
        ev.extend_from_slice(&wall_time().to_le_bytes());
        key(&mut ev, 2, 0);
        varint(&mut ev, step);
        bytes_field(&mut ev, 5, &summary);
        self.record(&ev)
    }

    pub fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }

    /// Bytes in the file once what is buffered is written and synced to disk.
    pub fn synced_len(&mut self) -> std::io::Result<u64> {
        self.flush()?;
        self.out.get_ref().sync_data()?;
        Ok(std::fs::metadata(&self.path)?.len())
    }
}

fn wall_time() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// Reads back the scalar events of a file: (step, tag, value). Checks both CRCs of every record.
pub fn read_scalars(path: &Path) -> std::io::Result<Vec<(u64, String, f32)>> {
    let data = std::fs::read(path)?;
    let bad = |m: &str| {
        std::io::Error::new(std::io::ErrorKind::InvalidData, format!("{}: {m}", path.display()))
    };
    let mut out = Vec::new();
    let mut i = 0;
    while i < data.len() {
        if i + 12 > data.len() {
            return Err(bad("truncated record header"));
        }
        let len = u64::from_le_bytes(data[i..i + 8].try_into().unwrap()) as usize;
        if masked(crc32c(&data[i..i + 8]))
            != u32::from_le_bytes(data[i + 8..i + 12].try_into().unwrap())
        {
            return Err(bad("length CRC mismatch"));
        }
        let body = data.get(i + 12..i + 12 + len).ok_or_else(|| bad("truncated record"))?;
        let crc =
            data.get(i + 12 + len..i + 16 + len).ok_or_else(|| bad("truncated record CRC"))?;
        if masked(crc32c(body)) != u32::from_le_bytes(crc.try_into().unwrap()) {
            return Err(bad("data CRC mismatch"));
        }
        parse_event(body, &mut out).ok_or_else(|| bad("malformed event"))?;
        i += 16 + len;
    }
    Ok(out)
}

fn read_varint(b: &[u8], i: &mut usize) -> Option<u64> {
    let mut v = 0u64;
    let mut shift = 0;
    loop {
        let byte = *b.get(*i)?;
        *i += 1;
        v |= ((byte & 0x7F) as u64) << shift;
        if byte & 0x80 == 0 {
            return Some(v);
        }
        shift += 7;
    }
}

/// A protobuf field as read: number, wire type, bytes (length-delimited) and value (varint/fixed).
type Field<'a> = (u32, u8, &'a [u8], u64);

fn fields(b: &[u8]) -> Option<Vec<Field<'_>>> {
    let mut i = 0;
    let mut out = Vec::new();
    while i < b.len() {
        let k = read_varint(b, &mut i)?;
        let (field, wire) = ((k >> 3) as u32, (k & 7) as u8);
        match wire {
            0 => {
                let v = read_varint(b, &mut i)?;
                out.push((field, wire, &b[0..0], v));
            }
            1 => {
                out.push((field, wire, b.get(i..i + 8)?, 0));
                i += 8;
            }
            2 => {
                let n = read_varint(b, &mut i)? as usize;
                out.push((field, wire, b.get(i..i + n)?, 0));
                i += n;
            }
            5 => {
                out.push((field, wire, b.get(i..i + 4)?, 0));
                i += 4;
            }
            _ => return None,
        }
    }
    Some(out)
}

fn parse_event(b: &[u8], out: &mut Vec<(u64, String, f32)>) -> Option<()> {
    let f = fields(b)?;
    let step = f.iter().find(|x| x.0 == 2).map(|x| x.3).unwrap_or(0);
    for (_, _, summary, _) in f.iter().filter(|x| x.0 == 5) {
        for (_, _, value, _) in fields(summary)?.iter().filter(|x| x.0 == 1) {
            let vf = fields(value)?;
            let tag = String::from_utf8(vf.iter().find(|x| x.0 == 1)?.2.to_vec()).ok()?;
            let v = f32::from_le_bytes(vf.iter().find(|x| x.0 == 2)?.2.try_into().ok()?);
            out.push((step, tag, v));
        }
    }
    Some(())
}
