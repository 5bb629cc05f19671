//! An IR-SIM object's behaviour beyond `dash`'s own numbers: IR-SIM's `rvo` (a robot avoiding
//! the others and the obstacles) and `wander` (a new random goal at each arrival).

use serde_yaml_ng::Value;

use super::Refusal;
use super::fields::{flag, number, numbers};
use crate::rvo::{Rvo, RvoMode};

/// How a behaviour steers besides `dash`.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Steering {
    /// IR-SIM's `rvo`, with its parameters, if the behaviour is `rvo`.
    pub rvo: Option<Rvo>,
    /// The corners ([x, y] low, high) `wander` draws goals between, if it wanders.
    pub wander: Option<[[f32; 2]; 2]>,
}

impl Steering {
    /// Whether a robot steered so needs a kinematic model (a wheeled robot only dashes).
    pub(super) fn needs_model(&self) -> bool {
        self.rvo.is_some() || self.wander.is_some()
    }
}

/// The steering of behaviour `b` (`at` names the object); `rvo` is read with IR-SIM's defaults.
pub(super) fn steering(b: Option<&Value>, at: &str) -> Result<Steering, Refusal> {
    let Some(b) = b else { return Ok(Steering::default()) };
    let at = format!("{at}.behavior");
    let mut out = Steering::default();
    if b.get("name").and_then(Value::as_str) == Some("rvo") {
        let d = Rvo::default();
        let mode = match b.get("mode").and_then(Value::as_str) {
            None | Some("rvo") => RvoMode::Rvo,
            Some("hrvo") => RvoMode::Hrvo,
            Some("vo") => RvoMode::Vo,
            Some(other) => {
                let why = format!("`{other}` is not an RVO mode; `rvo`, `hrvo` or `vo`");
                return Err((format!("{at}.mode"), why));
            }
        };
        if let Some(roles) = b.get("target_roles").filter(|r| r.as_str() != Some("all")) {
            let _ = roles;
            let why = "only `all` (avoiding robots and obstacles alike) is supported";
            return Err((format!("{at}.target_roles"), why.into()));
        }
        let rvo = Rvo {
            vxmax: number(b, "vxmax", &at)?.unwrap_or(d.vxmax),
            vymax: number(b, "vymax", &at)?.unwrap_or(d.vymax),
            acce: number(b, "acce", &at)?.unwrap_or(d.acce),
            factor: number(b, "factor", &at)?.unwrap_or(d.factor),
            mode,
            neighbor_threshold: number(b, "neighbor_threshold", &at)?
                .unwrap_or(d.neighbor_threshold),
        };
        for (key, x) in [("vxmax", rvo.vxmax), ("vymax", rvo.vymax), ("acce", rvo.acce)] {
            if x < 0.0 {
                return Err((format!("{at}.{key}"), "must be zero or more".into()));
            }
        }
        out.rvo = Some(rvo);
    }
    if flag(b, "wander", &at)? {
        // IR-SIM's defaults: [0, 0, -pi] to [10, 10, pi].
        let corner = |key: &str, default: [f32; 2]| -> Result<[f32; 2], Refusal> {
            match numbers(b, key, &at)? {
                None => Ok(default),
                Some(xs) if xs.len() >= 2 => Ok([xs[0], xs[1]]),
                Some(_) => Err((format!("{at}.{key}"), "must be [x, y] or [x, y, angle]".into())),
            }
        };
        out.wander = Some([corner("range_low", [0.0, 0.0])?, corner("range_high", [10.0, 10.0])?]);
    }
    Ok(out)
}
