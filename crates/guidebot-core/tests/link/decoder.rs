//! The decoder on any byte stream: it never panics, gives a result only at a delimiter,
//! recovers every frame sent after garbage and a delimiter, and counts the garbage.

use guidebot_core::link::{Decoder, LinkError, Message};
use proptest::prelude::*;

use crate::strategies::{cases, frame, message, same};

/// Bytes that are not a frame: noise, a frame cut short, a frame with a byte corrupted.
fn garbage() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        proptest::collection::vec(any::<u8>(), 0..48),
        (message(6), any::<prop::sample::Index>()).prop_map(|(m, cut)| {
            let bytes = frame(&m);
            bytes[..cut.index(bytes.len() - 1)].to_vec()
        }),
        (message(6), any::<prop::sample::Index>(), 1u8..=255).prop_map(|(m, at, flip)| {
            let mut bytes = frame(&m);
            let i = at.index(bytes.len() - 1);
            bytes[i] ^= flip;
            bytes.truncate(bytes.len() - 1);
            bytes
        }),
    ]
}

/// Runs of bytes other than 0x00 in `bytes`: each ends in a frame the decoder reads or drops
/// once a delimiter follows.
fn runs(bytes: &[u8]) -> usize {
    bytes.split(|&b| b == 0).filter(|run| !run.is_empty()).count()
}

proptest! {
    #![proptest_config(cases(20_000))]

    #[test]
    fn any_bytes_give_results_only_at_delimiters(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        let mut decoder = Decoder::new();
        let mut results = 0;
        for &byte in &bytes {
            let result = decoder.push(byte);
            prop_assert!(result.is_none() || byte == 0);
            results += usize::from(result.is_some());
        }
        let ended = runs(&bytes) - usize::from(bytes.last().is_some_and(|&b| b != 0));
        prop_assert_eq!(results, ended);
        prop_assert_eq!((decoder.frames() + decoder.bad_frames()) as usize, results);
    }

    #[test]
    fn frames_after_garbage_are_recovered_and_the_garbage_counted(
        sent in proptest::collection::vec((garbage(), message(6)), 1..6),
    ) {
        let mut decoder = Decoder::new();
        let mut expected_bad = 0;
        for (junk, message) in &sent {
            // Garbage followed by a delimiter: each run of it is one bad frame. (Noise that
            // happens to be a valid frame, version, kind, length, CRC-32 and all, would fail
            // this: far less than once in 2^32 runs.)
            for &byte in junk.iter().chain([&0u8]) {
                let result = decoder.push(byte);
                prop_assert!(!matches!(result, Some(Ok(_))), "{:?} read as {:?}", junk, result);
            }
            expected_bad += runs(junk);
            let bytes = frame(message);
            let (last, body) = bytes.split_last().expect("a frame is never empty");
            for &byte in body {
                prop_assert_eq!(decoder.push(byte), None);
            }
            match decoder.push(*last) {
                Some(Ok(read)) => prop_assert!(same(message, &read), "{:?} read as {:?}", message, read),
                other => prop_assert!(false, "{:?} after {:?} gave {:?}", message, junk, other),
            }
            prop_assert_eq!(decoder.bad_frames() as usize, expected_bad);
        }
        prop_assert_eq!(decoder.frames() as usize, sent.len());
    }

    #[test]
    fn garbage_glued_to_a_frame_costs_that_frame_and_no_more(
        junk in proptest::collection::vec(1u8..=255, 1..40),
        first in message(6),
        second in message(6),
    ) {
        // No delimiter between the noise and the first frame: the two are one bad frame, and
        // the frame after is read.
        let mut decoder = Decoder::new();
        let bytes: Vec<u8> = junk.iter().copied().chain(frame(&first)).chain(frame(&second)).collect();
        let results: Vec<_> = bytes.iter().filter_map(|&b| decoder.push(b)).collect();
        prop_assert_eq!(results.len(), 2);
        prop_assert!(results[0].is_err(), "{:?}", results[0]);
        let read = results[1].as_ref().map_err(|e: &LinkError| TestCaseError::fail(e.to_string()))?;
        prop_assert!(same(&second, read));
        prop_assert_eq!((decoder.frames(), decoder.bad_frames()), (1, 1));
    }
}

#[test]
fn a_valid_frame_is_not_mistaken_for_a_bad_one() {
    // The properties above would pass on a decoder that drops everything as garbage only if
    // the frames were never checked; this one pins that valid frames count as frames.
    let mut decoder = Decoder::new();
    let bytes = frame(&Message::Command(guidebot_core::WheelSpeeds::new(1.0, 1.0)));
    for &b in &bytes {
        let _ = decoder.push(b);
    }
    assert_eq!((decoder.frames(), decoder.bad_frames()), (1, 0));
}
