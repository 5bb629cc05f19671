//! The fuzz targets' committed corpus (`fuzz/corpus/<target>/`), replayed through the same
//! functions `cargo fuzz` drives, so every input that once found a bug or new code stays a
//! test; then a bounded run of random mutations of it, so the suite itself fuzzes a little
//! on every run (the long campaigns are `cargo fuzz run`, see `fuzz/README.md`).

#[path = "../../../fuzz/src/lib.rs"]
#[allow(unreachable_pub, dead_code)]
mod targets;

use std::fs;
use std::path::{Path, PathBuf};

/// Mutated inputs tried per target after the corpus.
const MUTATIONS: usize = 300;

fn corpus(target: &str) -> Vec<(PathBuf, Vec<u8>)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus").join(target);
    let mut files: Vec<PathBuf> = fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|entry| entry.expect("a directory entry").path())
        .collect();
    files.sort();
    files.into_iter().map(|path| (path.clone(), fs::read(&path).expect("readable"))).collect()
}

/// A small deterministic generator (SplitMix64), so a failing mutation can be run again.
struct Mutator(u64);

impl Mutator {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    /// `input` with a few bytes flipped, replaced, cut out or copied from elsewhere in it.
    fn mutate(&mut self, input: &[u8]) -> Vec<u8> {
        let mut out = input.to_vec();
        for _ in 0..1 + self.below(4) {
            let at = self.below(out.len());
            match self.below(4) {
                0 if !out.is_empty() => out[at] ^= 1 << self.below(8),
                1 if !out.is_empty() => out[at] = b"0-9.e[]{}=\n\"':,-_ "[self.below(18)],
                2 if !out.is_empty() => {
                    let end = (at + 1 + self.below(16)).min(out.len());
                    out.drain(at..end);
                }
                _ => {
                    let from = self.below(out.len());
                    let end = (from + 1 + self.below(32)).min(out.len());
                    let piece = out.get(from..end).unwrap_or_default().to_vec();
                    out.splice(at..at, piece);
                }
            }
        }
        out
    }
}

fn replay_and_mutate(target: &str, run: fn(&[u8])) {
    let inputs = corpus(target);
    assert!(!inputs.is_empty(), "fuzz/corpus/{target} is empty");
    for (path, bytes) in &inputs {
        eprintln!("{target}: {}", path.display());
        run(bytes);
    }
    let mut mutator = Mutator(0x6775_6964_6562_6f74);
    for i in 0..MUTATIONS {
        let (_, seed) = &inputs[mutator.below(inputs.len())];
        let input = mutator.mutate(seed);
        // Printed before the run, so a panic shows which input it was.
        if i % 50 == 0 {
            eprintln!("{target}: mutation {i}");
        }
        run(&input);
    }
}

#[test]
fn scenario_files() {
    replay_and_mutate("scenario_toml", targets::scenario_toml);
}

#[test]
fn irsim_worlds() {
    replay_and_mutate("irsim_yaml", targets::irsim_yaml);
}

#[test]
fn navigator_frames() {
    replay_and_mutate("navigator_step", targets::navigator_step);
}

#[test]
fn mcap_logs() {
    replay_and_mutate("mcap_log", targets::mcap_log);
}

/// A log whose first chunk holds a record claiming 2^62 bytes: the mcap crate's message
/// reader reserved that much before checking it against the chunk and aborted the process
/// (found by the mutations above); the log must be refused with an error instead.
#[test]
fn a_record_claiming_exabytes_inside_a_chunk_is_refused() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/corpus/mcap_log/paper-sim-1s.mcap");
    let log = fs::read(path).expect("the corpus's log of paper-sim");
    let damaged = with_first_chunk_record_length(&log, 1 << 62);
    let Err(error) = guidebot_cli::plot::figure_of_log(&damaged, Path::new("damaged.mcap")) else {
        panic!("a damaged log is read");
    };
    assert!(error.to_string().contains("damaged MCAP file"), "{error}");
    // The undamaged log still reads.
    assert!(guidebot_cli::plot::figure_of_log(&log, Path::new("log.mcap")).is_ok());
}

/// `log` with the length of the first record inside its first chunk set to `len`, the chunk
/// recompressed and its sizes fixed (its CRC set to 0, "not checked").
fn with_first_chunk_record_length(log: &[u8], len: u64) -> Vec<u8> {
    const CHUNK: u8 = 0x06;
    let u64_at = |b: &[u8], at: usize| u64::from_le_bytes(b[at..at + 8].try_into().expect("8"));
    let mut at = 8; // past the magic
    loop {
        let (op, record_len) = (log[at], u64_at(log, at + 1) as usize);
        let body = &log[at + 9..at + 9 + record_len];
        if op == CHUNK {
            let name_len = u32::from_le_bytes(body[28..32].try_into().expect("4")) as usize;
            let records_at = 32 + name_len + 8;
            let size = u64_at(body, 16) as usize;
            let mut inner = zstd::bulk::decompress(&body[records_at..], size).expect("zstd");
            inner[1..9].copy_from_slice(&len.to_le_bytes());
            let packed = zstd::bulk::compress(&inner, 3).expect("zstd");
            let mut chunk = body[..records_at - 8].to_vec();
            chunk[24..28].copy_from_slice(&0u32.to_le_bytes());
            chunk.extend_from_slice(&(packed.len() as u64).to_le_bytes());
            chunk.extend_from_slice(&packed);
            let mut out = log[..at].to_vec();
            out.push(CHUNK);
            out.extend_from_slice(&(chunk.len() as u64).to_le_bytes());
            out.extend_from_slice(&chunk);
            out.extend_from_slice(&log[at + 9 + record_len..]);
            return out;
        }
        at += 9 + record_len;
    }
}
