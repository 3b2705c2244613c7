//! The map under a geographic plan: tiles from a server the operator names, in the
//! OpenStreetMap `{z}/{x}/{y}` scheme (Web Mercator). Off unless configured; when on, the
//! page's Content-Security-Policy allows images from exactly that origin.

use std::str::FromStr;

/// A tile server's URL template, e.g. `https://tile.example.org/{z}/{x}/{y}.png`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TileLayer {
    template: String,
    origin: String,
}

impl TileLayer {
    /// The template, as configured.
    #[must_use]
    pub fn template(&self) -> &str {
        &self.template
    }

    /// Its origin (`scheme://host[:port]`): what the page may load images from.
    #[must_use]
    pub fn origin(&self) -> &str {
        &self.origin
    }
}

impl FromStr for TileLayer {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let rest = s
            .strip_prefix("https://")
            .or_else(|| s.strip_prefix("http://"))
            .ok_or("a tile URL template starts with http:// or https://")?;
        // It goes into the page's HTML and its CSP header as it is: nothing that could
        // end an attribute, a directive or a header.
        if !s
            .bytes()
            .all(|b| b.is_ascii_graphic() && !b"\"'<>;,\\`".contains(&b))
        {
            return Err(
                "a tile URL template is printable ASCII without quotes, <, >, ;, , or \\".into(),
            );
        }
        for part in ["{z}", "{x}", "{y}"] {
            if !s.contains(part) {
                return Err(format!("a tile URL template names {part}"));
            }
        }
        let host = rest.split('/').next().unwrap_or_default();
        if host.is_empty() || host.contains('{') || host.contains('@') {
            return Err("a tile URL template has a fixed host (no {…} or user@ in it)".into());
        }
        let scheme_len = s.len() - rest.len();
        Ok(TileLayer {
            template: s.to_owned(),
            origin: format!("{}{host}", &s[..scheme_len]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_template_gives_its_origin_and_bad_ones_are_refused() {
        let t: TileLayer = "https://tile.example.org:8443/osm/{z}/{x}/{y}.png"
            .parse()
            .unwrap();
        assert_eq!(t.origin(), "https://tile.example.org:8443");
        assert_eq!(
            t.template(),
            "https://tile.example.org:8443/osm/{z}/{x}/{y}.png"
        );
        for bad in [
            "ftp://tile.example.org/{z}/{x}/{y}.png",
            "https://tile.example.org/{z}/{x}.png",
            "https://{s}.tile.example.org/{z}/{x}/{y}.png",
            "https://tile.example.org/{z}/{x}/{y}.png\"><script>",
            "https://tile.example.org/{z}/{x}/{y}.png; script-src *",
            "https:///{z}/{x}/{y}.png",
            "https://user@tile.example.org/{z}/{x}/{y}.png",
        ] {
            assert!(bad.parse::<TileLayer>().is_err(), "{bad}");
        }
    }
}
