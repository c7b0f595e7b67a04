//! Helpers shared by the `pmp` binary's tests (each test binary uses a part of them).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs the `pmp` binary.
pub fn pmp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_pmp")).args(args).output().expect("the pmp binary runs")
}

/// The path of a robot file in the repository's `robots/`.
pub fn robot(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots").join(name).display().to_string()
}

/// The standard output of a run that must succeed.
pub fn stdout(out: &Output) -> String {
    assert!(out.status.success(), "pmp failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// A failure: non-zero exit, a message naming `needle`, no panic.
pub fn fails(args: &[&str], needle: &str) {
    let out = pmp(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert!(err.contains(needle), "{args:?}: stderr {err:?} does not mention {needle:?}");
    assert!(!err.contains("panicked") && !err.contains("RUST_BACKTRACE"), "{args:?} panicked: {err}");
}

/// A fresh, empty folder under the target directory's temp space.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pmp-cli-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Decodes a PNG and returns (width, height, distinct colours, fraction of non-white pixels).
pub fn png_stats(path: &Path) -> (u32, u32, usize, f64) {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{}", path.display());
    assert!(channels >= 3, "{}: colour PNG expected", path.display());
    let pixels: Vec<&[u8]> = buf[..info.buffer_size()].chunks(channels).collect();
    let mut colours: Vec<[u8; 3]> = pixels.iter().map(|p| [p[0], p[1], p[2]]).collect();
    colours.sort_unstable();
    colours.dedup();
    let drawn = pixels.iter().filter(|p| p[..3] != [255, 255, 255]).count() as f64 / pixels.len() as f64;
    (info.width, info.height, colours.len(), drawn)
}

/// Asserts that a PNG is a real plot: large enough, many colours (series, antialiased text),
/// a few per cent of its pixels drawn but mostly white background.
pub fn assert_real_plot(path: &Path) {
    let (w, h, colours, drawn) = png_stats(path);
    assert!(w >= 800 && h >= 350, "{}: {w}×{h}", path.display());
    assert!(colours >= 100, "{}: only {colours} colours", path.display());
    assert!((0.02..0.6).contains(&drawn), "{}: {:.1} % of pixels drawn", path.display(), drawn * 100.0);
}
