//! The built-in venues, embedded with their images so the binary needs no files beside it.

use std::sync::Arc;

use super::Image;

/// A built-in venue: its file and the images the file names.
#[derive(Debug)]
pub(super) struct Builtin {
    pub(super) name: &'static str,
    pub(super) text: &'static str,
    images: &'static [(&'static str, &'static [u8])],
}

macro_rules! image {
    ($file:literal) => {
        ($file, include_bytes!(concat!("../../venues/", $file)))
    };
}

/// Every built-in venue; the first is `guidebot serve`'s default.
pub(super) const BUILTINS: &[Builtin] = &[Builtin {
    name: "museum",
    text: include_str!("../../venues/museum.toml"),
    images: &[
        image!("museum/ammonite.svg"),
        image!("museum/orrery.svg"),
        image!("museum/tapestry.svg"),
        image!("museum/harbour.svg"),
        image!("museum/runner.svg"),
        image!("museum/map.svg"),
        image!("museum/cafe.svg"),
    ],
}];

/// The built-in venue of this name.
pub(super) fn find(name: &str) -> Option<&'static Builtin> {
    BUILTINS.iter().find(|v| v.name == name)
}

/// An image a built-in venue's file names, from the embedded files.
pub(super) fn image(venue: &Builtin, file: &str) -> Result<Image, String> {
    let (_, bytes) = venue
        .images
        .iter()
        .find(|(name, _)| *name == file)
        .ok_or_else(|| format!("no built-in image `{file}`"))?;
    Ok(Image { content_type: super::file::content_type(file)?, bytes: Arc::from(*bytes) })
}
