//! The serial link's properties: every message reads back as it was written, and the decoder
//! survives any byte stream, recovering the frames after garbage and counting the garbage.
//!
//! `cargo test` runs 20,000 cases of each decoder property; for a million:
//! `PROPTEST_CASES=1000000 cargo test --release -p guidebot-core --features link --test link`.

mod decoder;
mod roundtrip;
mod strategies;
