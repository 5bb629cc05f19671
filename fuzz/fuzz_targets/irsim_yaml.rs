#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| guidebot_fuzz::irsim_yaml(data));
