//! Writing frames: PNG files and animated GIFs.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

/// Writes an 8-bit grayscale (1 channel) or RGB (3 channels) image as PNG.
pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    channels: usize,
    data: &[u8],
) -> std::io::Result<()> {
    png_to(BufWriter::new(File::create(path)?), width, height, channels, data)
}

/// The PNG file of an 8-bit grayscale (1 channel) or RGB (3 channels) image, in memory.
pub fn encode_png(
    width: u32,
    height: u32,
    channels: usize,
    data: &[u8],
) -> std::io::Result<Vec<u8>> {
    let mut out = Vec::new();
    png_to(&mut out, width, height, channels, data)?;
    Ok(out)
}

fn png_to(
    w: impl std::io::Write,
    width: u32,
    height: u32,
    channels: usize,
    data: &[u8],
) -> std::io::Result<()> {
    let mut enc = png::Encoder::new(w, width, height);
    enc.set_color(if channels == 1 { png::ColorType::Grayscale } else { png::ColorType::Rgb });
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header().map_err(std::io::Error::other)?;
    writer.write_image_data(data).map_err(std::io::Error::other)?;
    writer.finish().map_err(std::io::Error::other)
}

/// Nearest-neighbour upscaling by an integer factor.
pub fn upscale(
    width: usize,
    height: usize,
    channels: usize,
    data: &[u8],
    factor: usize,
) -> Vec<u8> {
    let mut out = Vec::with_capacity(data.len() * factor * factor);
    for y in 0..height * factor {
        let row = &data[(y / factor) * width * channels..(y / factor + 1) * width * channels];
        for x in 0..width * factor {
            let p = (x / factor) * channels;
            out.extend_from_slice(&row[p..p + channels]);
        }
    }
    out
}

/// An animated GIF of RGB frames.
pub struct GifWriter {
    enc: gif::Encoder<BufWriter<File>>,
    width: u16,
    height: u16,
    delay_cs: u16,
}

impl GifWriter {
    /// `frame_time_s` is the time between frames.
    pub fn create(
        path: &Path,
        width: u16,
        height: u16,
        frame_time_s: f64,
    ) -> std::io::Result<Self> {
        let mut enc = gif::Encoder::new(BufWriter::new(File::create(path)?), width, height, &[])
            .map_err(std::io::Error::other)?;
        enc.set_repeat(gif::Repeat::Infinite).map_err(std::io::Error::other)?;
        Ok(Self { enc, width, height, delay_cs: (frame_time_s * 100.0).round().max(2.0) as u16 })
    }

    pub fn push_rgb(&mut self, rgb: &[u8]) -> std::io::Result<()> {
        let mut f = gif::Frame::from_rgb_speed(self.width, self.height, rgb, 10);
        f.delay = self.delay_cs;
        self.enc.write_frame(&f).map_err(std::io::Error::other)
    }
}
