//! A small animated-GIF encoder (GIF89a, one global 252-colour palette, LZW),
//! for the movies: no GIF crate is in the dependency tree.

use std::io::Write;

/// Width, height and RGBA pixels of one frame.
pub struct Frame {
    /// Width in pixels.
    pub width: u16,
    /// Height in pixels.
    pub height: u16,
    /// RGBA bytes, row-major (`width * height * 4`).
    pub rgba: Vec<u8>,
}

/// Index of the colour nearest to (r, g, b) in the 6 x 7 x 6 palette.
fn index(r: u8, g: u8, b: u8) -> u8 {
    let q = |v: u8, levels: u32| (v as u32 * (levels - 1) + 127) / 255;
    (q(r, 6) * 42 + q(g, 7) * 6 + q(b, 6)) as u8
}

fn palette() -> Vec<u8> {
    let mut p = Vec::with_capacity(768);
    for r in 0..6u32 {
        for g in 0..7u32 {
            for b in 0..6u32 {
                p.extend([
                    (r * 255 / 5) as u8,
                    (g * 255 / 6) as u8,
                    (b * 255 / 5) as u8,
                ]);
            }
        }
    }
    p.resize(768, 0);
    p
}

/// Bit packer emitting GIF sub-blocks.
struct Bits {
    out: Vec<u8>,
    acc: u32,
    n: u32,
}

impl Bits {
    fn put(&mut self, code: u16, size: u32) {
        self.acc |= (code as u32) << self.n;
        self.n += size;
        while self.n >= 8 {
            self.out.push(self.acc as u8);
            self.acc >>= 8;
            self.n -= 8;
        }
    }

    fn finish(mut self) -> Vec<u8> {
        if self.n > 0 {
            self.out.push(self.acc as u8);
        }
        self.out
    }
}

/// LZW-compresses palette indices with minimum code size 8.
pub fn lzw(indices: &[u8]) -> Vec<u8> {
    use std::collections::HashMap;
    const CLEAR: u16 = 256;
    const END: u16 = 257;
    let mut bits = Bits {
        out: vec![],
        acc: 0,
        n: 0,
    };
    let mut dict: HashMap<(u16, u8), u16> = HashMap::new();
    let (mut next, mut size) = (258u16, 9u32);
    bits.put(CLEAR, size);
    let Some((&first, rest)) = indices.split_first() else {
        bits.put(END, size);
        return bits.finish();
    };
    let mut prefix = first as u16;
    for &b in rest {
        if let Some(&c) = dict.get(&(prefix, b)) {
            prefix = c;
            continue;
        }
        bits.put(prefix, size);
        if next < 4096 {
            dict.insert((prefix, b), next);
            next += 1;
            if next as u32 > (1 << size) && size < 12 {
                size += 1;
            }
        } else {
            bits.put(CLEAR, size);
            dict.clear();
            next = 258;
            size = 9;
        }
        prefix = b as u16;
    }
    bits.put(prefix, size);
    bits.put(END, size);
    bits.finish()
}

/// Writes `frames` (all of the first frame's size) as a looping GIF with
/// `delay_cs` hundredths of a second per frame.
pub fn write_gif(w: &mut impl Write, frames: &[Frame], delay_cs: u16) -> std::io::Result<()> {
    let Some(first) = frames.first() else {
        return Err(std::io::Error::other("a GIF needs at least one frame"));
    };
    let (width, height) = (first.width, first.height);
    w.write_all(b"GIF89a")?;
    w.write_all(&width.to_le_bytes())?;
    w.write_all(&height.to_le_bytes())?;
    // Global colour table of 256 entries, 8 bits of colour resolution.
    w.write_all(&[0xF7, 0, 0])?;
    w.write_all(&palette())?;
    // Loop forever.
    w.write_all(&[0x21, 0xFF, 0x0B])?;
    w.write_all(b"NETSCAPE2.0")?;
    w.write_all(&[3, 1, 0, 0, 0])?;
    for f in frames {
        if (f.width, f.height) != (width, height) {
            return Err(std::io::Error::other("all GIF frames must have one size"));
        }
        w.write_all(&[0x21, 0xF9, 4, 0x04])?;
        w.write_all(&delay_cs.to_le_bytes())?;
        w.write_all(&[0, 0])?;
        w.write_all(&[0x2C, 0, 0, 0, 0])?;
        w.write_all(&width.to_le_bytes())?;
        w.write_all(&height.to_le_bytes())?;
        w.write_all(&[0])?;
        let idx: Vec<u8> = f
            .rgba
            .chunks_exact(4)
            .map(|p| index(p[0], p[1], p[2]))
            .collect();
        w.write_all(&[8])?;
        for block in lzw(&idx).chunks(255) {
            w.write_all(&[block.len() as u8])?;
            w.write_all(block)?;
        }
        w.write_all(&[0])?;
    }
    w.write_all(&[0x3B])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A minimal GIF LZW decoder, to check the encoder round trip.
    fn unlzw(data: &[u8]) -> Vec<u8> {
        let (mut pos, mut size) = (0usize, 9u32);
        let read = |pos: &mut usize, size: u32| -> u16 {
            let mut v = 0u32;
            for k in 0..size {
                let bit = (data[(*pos + k as usize) / 8] >> ((*pos + k as usize) % 8)) & 1;
                v |= (bit as u32) << k;
            }
            *pos += size as usize;
            v as u16
        };
        let mut table: Vec<Vec<u8>> = (0..=257u16).map(|i| vec![i as u8]).collect();
        let mut out = vec![];
        let mut prev: Option<Vec<u8>> = None;
        loop {
            let code = read(&mut pos, size);
            if code == 256 {
                table.truncate(258);
                size = 9;
                prev = None;
                continue;
            }
            if code == 257 {
                break;
            }
            let entry = if (code as usize) < table.len() {
                table[code as usize].clone()
            } else {
                let mut p = prev.clone().unwrap();
                p.push(p[0]);
                p
            };
            if let Some(mut p) = prev.take() {
                p.push(entry[0]);
                if table.len() < 4096 {
                    table.push(p);
                }
            }
            out.extend(&entry);
            prev = Some(entry);
            if table.len() == (1 << size) && size < 12 {
                size += 1;
            }
        }
        out
    }

    #[test]
    fn lzw_round_trips() {
        let mut data: Vec<u8> = (0..20000u32)
            .map(|i| ((i * 7919) % 251 % 13) as u8)
            .collect();
        data.extend((0..30000u32).map(|i| ((i / 100) % 256) as u8));
        assert_eq!(unlzw(&lzw(&data)), data);
    }
}
