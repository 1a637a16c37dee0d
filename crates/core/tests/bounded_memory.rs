//! Hostile inputs cost bounded memory: each is read under a counting allocator, and the peak
//! of what the reader allocates beyond the input itself must stay within the bound
//! SECURITY.md states for its class.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is forwarded to the system allocator unchanged; only sizes are counted.
#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            if new_size >= layout.size() {
                let grown = new_size - layout.size();
                let live = LIVE.fetch_add(grown, Ordering::Relaxed) + grown;
                PEAK.fetch_max(live, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
            }
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// One test at a time: the counters are global.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// What `f` allocated at its peak beyond what was live when it started, and its result.
fn peak_of<T>(f: impl FnOnce() -> T) -> (usize, T) {
    let start = LIVE.load(Ordering::Relaxed);
    PEAK.store(start, Ordering::Relaxed);
    let out = f();
    (PEAK.load(Ordering::Relaxed) - start, out)
}

const MIB: usize = 1 << 20;

/// A zlib stream that inflates to `len` zero bytes (fixed Huffman: a literal 0, then
/// copies of 258 bytes at distance 1, 13 bits each: about 1/160 of the output).
fn zlib_zeros(len: usize) -> Vec<u8> {
    struct Bits {
        out: Vec<u8>,
        acc: u64,
        n: u32,
    }
    impl Bits {
        fn put(&mut self, value: u64, bits: u32) {
            self.acc |= value << self.n;
            self.n += bits;
            while self.n >= 8 {
                self.out.push(self.acc as u8);
                self.acc >>= 8;
                self.n -= 8;
            }
        }
        /// A Huffman code, most significant bit first.
        fn code(&mut self, code: u64, bits: u32) {
            let reversed = (0..bits).fold(0, |r, i| r | (((code >> i) & 1) << (bits - 1 - i)));
            self.put(reversed, bits);
        }
    }
    let mut b = Bits {
        out: vec![0x78, 0x01],
        acc: 0,
        n: 0,
    };
    b.put(1, 1); // final block
    b.put(1, 2); // fixed Huffman codes
    b.code(0x30, 8); // literal 0
    let mut written = 1;
    while written + 258 <= len {
        b.code(0xC5, 8); // length 258 (code 285)
        b.code(0, 5); // distance 1
        written += 258;
    }
    while written < len {
        b.code(0x30, 8);
        written += 1;
    }
    b.code(0, 7); // end of block
    if b.n > 0 {
        b.put(0, 8 - b.n);
    }
    // Adler-32 of `len` zeros: a = 1, b = len mod 65521.
    let adler = ((len % 65521) as u32) << 16 | 1;
    b.out.extend_from_slice(&adler.to_be_bytes());
    b.out
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &byte in bytes {
        crc ^= u32::from(byte);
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

/// A 2×2 PNG whose `surfcast-scene` iTXt chunk inflates to `len` zero bytes.
fn png_bomb(len: usize) -> Vec<u8> {
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, 2, 2);
        encoder.set_color(png::ColorType::Rgba);
        let mut writer = encoder.write_header().expect("header");
        writer.write_image_data(&[0; 16]).expect("image");
    }
    let mut data = b"surfcast-scene\0\x01\x00\0\0".to_vec();
    data.extend(zlib_zeros(len));
    let mut chunk = (data.len() as u32).to_be_bytes().to_vec();
    let typed = [b"iTXt".as_slice(), &data].concat();
    chunk.extend_from_slice(&typed);
    chunk.extend_from_slice(&crc32(&typed).to_be_bytes());
    // After the signature (8 bytes) and IHDR (25).
    png.splice(33..33, chunk);
    png
}

#[test]
fn the_zlib_stream_inflates_as_built() {
    let z = zlib_zeros(100_000);
    // Checked through the png crate's own reader on a small bomb: a scene of 100 000 zero
    // bytes is read whole, and is not TOML.
    let png = png_bomb(100_000);
    let e = surfcast_core::scene::SceneDescription::from_png_reader(
        std::io::Cursor::new(png),
        "small.png",
    )
    .expect_err("zeros are not a scene");
    assert!(!e.to_string().contains("longer than"), "{e}");
    assert!(z.len() < 1000, "{}", z.len());
}

#[test]
fn a_png_scene_bomb_is_refused_within_bounded_memory() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    // 1 GiB of zeros in a 6.5 MB file.
    let png = png_bomb(1 << 30);
    let (peak, result) = peak_of(|| {
        surfcast_core::scene::SceneDescription::from_png_reader(
            std::io::Cursor::new(&png),
            "bomb.png",
        )
    });
    let e = result.expect_err("a bomb is refused");
    assert!(e.to_string().contains("longer than"), "{e}");
    // The compressed chunk (held by the png crate, and once copied) and the scene inflated
    // to its limit of 8 MiB and one byte.
    let bound = 2 * png.len() + 2 * surfcast_core::scene::MAX_SCENE_BYTES as usize + 4 * MIB;
    assert!(
        peak <= bound,
        "peak {} MiB > {} MiB",
        peak / MIB,
        bound / MIB
    );
}

#[test]
fn a_scene_of_millions_of_tables_is_refused_within_bounded_memory() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    use surfcast_core::scene::{MAX_SCENE_BYTES, SceneDescription};
    // 8 MiB of empty inline tables, keys and arrays: about 1.6 million nodes.
    let mut text = String::new();
    let mut i = 0;
    while text.len() + 24 < MAX_SCENE_BYTES as usize {
        text.push_str(&format!("k{i}={{}}\nl{i}=[[],]\n"));
        i += 1;
    }
    let (peak, result) = peak_of(|| SceneDescription::from_toml(&text, "tables.toml"));
    let e = result.expect_err("refused");
    assert!(e.to_string().contains("more than 65536"), "{e}");
    assert!(peak <= 4 * MIB, "peak {} MiB", peak / MIB);

    // So are 8 MiB of comment lines (the toml crate keeps each line's trivia).
    let comments = "# a comment line\n".repeat(MAX_SCENE_BYTES as usize / 17);
    let (peak, result) = peak_of(|| SceneDescription::from_toml(&comments, "comments.toml"));
    assert!(result.is_err());
    assert!(peak <= 4 * MIB, "peak {} MiB", peak / MIB);

    // The largest scenes a user can write parse within bounded memory: a 1 MiB equation
    // (and a title of 6 MiB), and the most lines allowed.
    let text = format!(
        "[surface]\nequation = \"{}1\"\ntitle = \"{}\"\n",
        "x^2+y^2+z^2-".repeat((1 << 20) / 13),
        "t".repeat(6 << 20)
    );
    let (peak, result) = peak_of(|| SceneDescription::from_toml(&text, "big.toml"));
    result.expect("a long equation is a scene");
    assert!(peak <= 64 * MIB, "peak {} MiB", peak / MIB);
    let lines = format!(
        "[surface]\nequation = \"x\"\n{}",
        "# a comment line\n".repeat(surfcast_core::scene::MAX_TOML_NODES - 10)
    );
    let (peak, result) = peak_of(|| SceneDescription::from_toml(&lines, "lines.toml"));
    result.expect("within the limit");
    assert!(peak <= 64 * MIB, "peak {} MiB", peak / MIB);
}

#[test]
fn a_jsurf_of_millions_of_properties_is_refused_within_bounded_memory() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let mut text = String::from("surface_equation=x^2+y^2+z^2-1\n");
    let mut i = 0;
    while text.len() + 12 < surfcast_core::scene::MAX_SCENE_BYTES as usize {
        text.push_str(&format!("k{i}=\n"));
        i += 1;
    }
    let (peak, result) = peak_of(|| surfcast_core::jsurf::from_jsurf(&text, "many.jsurf"));
    let e = result.expect_err("refused");
    assert!(e.to_string().contains("more than 65536 lines"), "{e}");
    assert!(peak <= MIB, "peak {} KiB", peak / 1024);
}
