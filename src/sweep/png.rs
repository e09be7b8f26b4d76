//! A minimal PNG writer and rasteriser for result plots: 8-bit palette images,
//! "Up"-filtered rows, a zlib stream of one fixed-Huffman deflate block holding
//! literals and distance-1 runs (plots are mostly flat colour, so runs compress
//! them well), CRC-32 and Adler-32. No dependency.
//!
//! Format facts (PNG spec, RFC 1950/1951): signature 89 50 4E 47 0D 0A 1A 0A;
//! chunks length(BE)·type·data·CRC-32(type‖data); IHDR colour type 3 = palette;
//! filter type 2 = Up; fixed Huffman literal codes 0–143: 8 bits from 0x30,
//! 144–255: 9 bits from 0x190, 256–279: 7 bits from 0, 280–287: 8 bits from 0xC0.

use crate::error::{Error, Result};
use std::path::Path;

/// A palette image.
#[derive(Debug, Clone)]
pub struct Canvas {
    /// Width, px.
    pub width: usize,
    /// Height, px.
    pub height: usize,
    /// Palette (RGB), at most 256 entries.
    pub palette: Vec<[u8; 3]>,
    /// Palette index per pixel, row-major from the top-left.
    pub pixels: Vec<u8>,
}

impl Canvas {
    /// A canvas filled with palette entry 0.
    pub fn new(width: usize, height: usize, palette: Vec<[u8; 3]>) -> Canvas {
        Canvas {
            width,
            height,
            palette,
            pixels: vec![0; width * height],
        }
    }

    /// Set one pixel (ignored outside the canvas).
    pub fn set(&mut self, x: i64, y: i64, c: u8) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            self.pixels[y as usize * self.width + x as usize] = c;
        }
    }

    /// Fill the rectangle [x0, x1) × [y0, y1) (any order of corners).
    pub fn rect(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: u8) {
        let (xa, xb) = (x0.min(x1).round() as i64, x0.max(x1).round() as i64);
        let (ya, yb) = (y0.min(y1).round() as i64, y0.max(y1).round() as i64);
        for y in ya..yb {
            for x in xa..xb {
                self.set(x, y, c);
            }
        }
    }

    /// A line `width` px thick (square pen stepped at half-pixel spacing).
    pub fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), width: f64, c: u8) {
        let n = ((x1 - x0).hypot(y1 - y0) * 2.0).ceil().max(1.0) as usize;
        let h = width / 2.0;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            self.rect(x - h, y - h, x + h, y + h, c);
        }
    }

    /// A filled disc.
    pub fn disc(&mut self, cx: f64, cy: f64, r: f64, c: u8) {
        let (xa, xb) = ((cx - r).floor() as i64, (cx + r).ceil() as i64);
        let (ya, yb) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in ya..=yb {
            for x in xa..=xb {
                let (dx, dy) = (x as f64 + 0.5 - cx, y as f64 + 0.5 - cy);
                if dx * dx + dy * dy <= r * r {
                    self.set(x, y, c);
                }
            }
        }
    }

    /// A filled upward triangle of half-size `r`.
    pub fn triangle(&mut self, cx: f64, cy: f64, r: f64, c: u8) {
        let (ya, yb) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in ya..yb {
            let f = (y as f64 + 0.5 - (cy - r)) / (2.0 * r);
            let half = f * r;
            self.rect(cx - half, y as f64, cx + half, y as f64 + 1.0, c);
        }
    }

    /// A filled downward triangle of half-size `r` (apex at the bottom).
    pub fn down_triangle(&mut self, cx: f64, cy: f64, r: f64, c: u8) {
        let (ya, yb) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in ya..yb {
            let f = ((cy + r) - (y as f64 + 0.5)) / (2.0 * r);
            let half = f * r;
            if half > 0.0 {
                self.rect(cx - half, y as f64, cx + half, y as f64 + 1.0, c);
            }
        }
    }

    /// A filled diamond of half-size `r`.
    pub fn diamond(&mut self, cx: f64, cy: f64, r: f64, c: u8) {
        let (ya, yb) = ((cy - r).floor() as i64, (cy + r).ceil() as i64);
        for y in ya..yb {
            let half = r - (y as f64 + 0.5 - cy).abs();
            if half > 0.0 {
                self.rect(cx - half, y as f64, cx + half, y as f64 + 1.0, c);
            }
        }
    }

    /// Text in a 3×5 pixel font (digits, capital letters, lower case drawn as
    /// capitals, ` .,:-/()=`) scaled by `scale`, left-aligned at (x, y) top;
    /// returns the width drawn, px. Other characters leave a gap.
    pub fn text(&mut self, x: f64, y: f64, s: &str, scale: f64, c: u8) -> f64 {
        let mut cx = x;
        for ch in s.chars() {
            if let Some(g) = glyph(ch.to_ascii_uppercase()) {
                for (row, bits) in g.iter().enumerate() {
                    for col in 0..3 {
                        if bits & (0b100 >> col) != 0 {
                            let (px, py) = (cx + col as f64 * scale, y + row as f64 * scale);
                            self.rect(px, py, px + scale, py + scale, c);
                        }
                    }
                }
            }
            cx += 4.0 * scale;
        }
        cx - x
    }

    /// Encode as PNG.
    pub fn encode(&self) -> Vec<u8> {
        let mut raw = Vec::with_capacity((self.width + 1) * self.height);
        for y in 0..self.height {
            raw.push(2); // filter: Up (flat colour becomes runs of zeros)
            let row = &self.pixels[y * self.width..(y + 1) * self.width];
            if y == 0 {
                raw.extend_from_slice(row);
            } else {
                let up = &self.pixels[(y - 1) * self.width..y * self.width];
                raw.extend(row.iter().zip(up).map(|(a, b)| a.wrapping_sub(*b)));
            }
        }
        let mut out = vec![0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
        let mut ihdr = Vec::new();
        ihdr.extend_from_slice(&(self.width as u32).to_be_bytes());
        ihdr.extend_from_slice(&(self.height as u32).to_be_bytes());
        ihdr.extend_from_slice(&[8, 3, 0, 0, 0]); // depth 8, palette, deflate, filter 0, no interlace
        chunk(&mut out, b"IHDR", &ihdr);
        let plte: Vec<u8> = self.palette.iter().flatten().copied().collect();
        chunk(&mut out, b"PLTE", &plte);
        chunk(&mut out, b"IDAT", &zlib(&raw));
        chunk(&mut out, b"IEND", &[]);
        out
    }

    /// Write as PNG via `path.partial` and a rename.
    pub fn write(&self, path: &Path) -> Result<()> {
        super::store::write_atomic(path, &self.encode())
            .map_err(|e| Error::Run(format!("writing {}: {e}", path.display())))
    }
}

fn glyph(c: char) -> Option<[u8; 5]> {
    Some(match c {
        '0' => [7, 5, 5, 5, 7],
        '1' => [2, 6, 2, 2, 7],
        '2' => [7, 1, 7, 4, 7],
        '3' => [7, 1, 3, 1, 7],
        '4' => [5, 5, 7, 1, 1],
        '5' => [7, 4, 7, 1, 7],
        '6' => [7, 4, 7, 5, 7],
        '7' => [7, 1, 1, 2, 2],
        '8' => [7, 5, 7, 5, 7],
        '9' => [7, 5, 7, 1, 7],
        '.' => [0, 0, 0, 0, 2],
        '-' => [0, 0, 7, 0, 0],
        ' ' => [0, 0, 0, 0, 0],
        ',' => [0, 0, 0, 2, 4],
        ':' => [0, 2, 0, 2, 0],
        '/' => [1, 1, 2, 4, 4],
        '(' => [1, 2, 2, 2, 1],
        ')' => [4, 2, 2, 2, 4],
        '=' => [0, 7, 0, 7, 0],
        'A' => [2, 5, 7, 5, 5],
        'B' => [6, 5, 6, 5, 6],
        'C' => [3, 4, 4, 4, 3],
        'D' => [6, 5, 5, 5, 6],
        'E' => [7, 4, 6, 4, 7],
        'F' => [7, 4, 6, 4, 4],
        'G' => [3, 4, 5, 5, 3],
        'H' => [5, 5, 7, 5, 5],
        'I' => [7, 2, 2, 2, 7],
        'J' => [1, 1, 1, 5, 2],
        'K' => [5, 5, 6, 5, 5],
        'L' => [4, 4, 4, 4, 7],
        'M' => [5, 7, 7, 5, 5],
        'N' => [6, 5, 5, 5, 5],
        'O' => [2, 5, 5, 5, 2],
        'P' => [6, 5, 6, 4, 4],
        'Q' => [2, 5, 5, 6, 3],
        'R' => [6, 5, 6, 5, 5],
        'S' => [3, 4, 2, 1, 6],
        'T' => [7, 2, 2, 2, 2],
        'U' => [5, 5, 5, 5, 7],
        'V' => [5, 5, 5, 5, 2],
        'W' => [5, 5, 7, 7, 5],
        'X' => [5, 5, 2, 5, 5],
        'Y' => [5, 5, 2, 2, 2],
        'Z' => [7, 1, 2, 4, 7],
        _ => return None,
    })
}

fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    let start = out.len();
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let crc = crc32(&out[start..]);
    out.extend_from_slice(&crc.to_be_bytes());
}

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), as PNG chunks use.
pub fn crc32(data: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

/// Adler-32 (RFC 1950).
pub fn adler32(data: &[u8]) -> u32 {
    let (mut a, mut b) = (1u32, 0u32);
    for chunk in data.chunks(5552) {
        for &x in chunk {
            a += x as u32;
            b += a;
        }
        a %= 65521;
        b %= 65521;
    }
    (b << 16) | a
}

/// LSB-first bit writer (deflate bit order).
struct Bits {
    out: Vec<u8>,
    acc: u64,
    n: u32,
}

impl Bits {
    fn put(&mut self, value: u32, count: u32) {
        self.acc |= (value as u64) << self.n;
        self.n += count;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }
    /// A Huffman code, sent most-significant bit first.
    fn code(&mut self, code: u32, len: u32) {
        let rev = code.reverse_bits() >> (32 - len);
        self.put(rev, len);
    }
    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

fn literal(bits: &mut Bits, sym: u32) {
    match sym {
        0..=143 => bits.code(0x30 + sym, 8),
        144..=255 => bits.code(0x190 + sym - 144, 9),
        256..=279 => bits.code(sym - 256, 7),
        _ => bits.code(0xC0 + sym - 280, 8),
    }
}

const LEN_BASE: [u32; 29] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 13, 15, 17, 19, 23, 27, 31, 35, 43, 51, 59, 67, 83, 99, 115, 131,
    163, 195, 227, 258,
];
const LEN_EXTRA: [u32; 29] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0,
];

/// A match of `len` (3..=258) at distance 1.
fn run(bits: &mut Bits, len: u32) {
    let i = if len == 258 {
        28
    } else {
        (0..28).rev().find(|&i| LEN_BASE[i] <= len).unwrap_or(0)
    };
    literal(bits, 257 + i as u32);
    if LEN_EXTRA[i] > 0 {
        bits.put(len - LEN_BASE[i], LEN_EXTRA[i]);
    }
    bits.code(0, 5); // distance code 0 = distance 1
}

/// zlib stream (RFC 1950) of one fixed-Huffman block (RFC 1951 §3.2.6).
pub fn zlib(data: &[u8]) -> Vec<u8> {
    let mut bits = Bits {
        out: vec![0x78, 0x01],
        acc: 0,
        n: 0,
    };
    bits.put(1, 1); // BFINAL
    bits.put(1, 2); // BTYPE = 01, fixed Huffman
    let mut i = 0;
    while i < data.len() {
        if i > 0 {
            let prev = data[i - 1];
            let mut n = 0;
            while i + n < data.len() && data[i + n] == prev && n < 258 {
                n += 1;
            }
            if n >= 3 {
                run(&mut bits, n as u32);
                i += n;
                continue;
            }
        }
        literal(&mut bits, data[i] as u32);
        i += 1;
    }
    literal(&mut bits, 256); // end of block
    let mut out = bits.finish();
    out.extend_from_slice(&adler32(data).to_be_bytes());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Contract: the bitmap font draws every capital letter and digit (each a
    /// non-empty 3×5 glyph, no two letters alike), lower case as capitals, and
    /// a label advances 4 px per character at scale 1.
    #[test]
    fn the_font_draws_labels() {
        let mut seen = Vec::new();
        for c in ('A'..='Z').chain('0'..='9') {
            let g = glyph(c).unwrap_or_else(|| panic!("no glyph for {c}"));
            assert!(g.iter().any(|&r| r != 0), "{c} is empty");
            if c.is_ascii_alphabetic() {
                assert!(!seen.contains(&g), "{c} looks like another letter");
                seen.push(g);
            }
        }
        let draw = |t: &str| {
            let mut cv = Canvas::new(64, 8, vec![[255; 3], [0; 3]]);
            let w = cv.text(0.0, 0.0, t, 1.0, 1);
            (w, cv.pixels)
        };
        assert_eq!(draw("speed, km/h"), draw("SPEED, KM/H"));
        assert_eq!(draw("AB").0, 8.0);
    }

    /// Contract: CRC-32 and Adler-32 match their published check values
    /// ("123456789" → 0xCBF43926; "Wikipedia" → 0x11E60398).
    #[test]
    fn checksums_match_published_values() {
        assert_eq!(crc32(b"123456789"), 0xCBF4_3926);
        assert_eq!(adler32(b"Wikipedia"), 0x11E6_0398);
    }

    /// Contract: the zlib stream equals bytes checked with an independent
    /// decoder (Python's `zlib.decompress` returned the input: "aaaaaaaaab" +
    /// 300 zero bytes + "xyz"), covering literals, short and 258-long runs.
    #[test]
    fn zlib_matches_independently_decoded_bytes() {
        let mut data = b"aaaaaaaaab".to_vec();
        data.extend(std::iter::repeat_n(0u8, 300));
        data.extend_from_slice(b"xyz");
        let z = zlib(&data);
        let hex: String = z.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(hex, EXPECTED_ZLIB_HEX);
    }

    const EXPECTED_ZLIB_HEX: &str = "78014b84812486514034a8a8ac020096660537";
}
