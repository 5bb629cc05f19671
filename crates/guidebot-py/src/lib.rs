//! Python bindings of guidebot: the native module `guidebot._guidebot`.
#![forbid(unsafe_code)]
