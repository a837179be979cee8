//! Facial Animation Parameter Units measured on a neutral face (§6.1 of bitstream.md,
//! §4.3 of vrml-face-nodes.md).

use super::tables::{fp, FapUnit, FeaturePointId, ANGLE_UNIT_RAD, NUM_FEATURE_POINTS};

/// The size of one FAP unit of each kind, in model units (the measured distance / 1024);
/// `au` is in radians.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fapu {
    /// IRISD0 / 1024.
    pub irisd: f64,
    /// ES0 / 1024.
    pub es: f64,
    /// ENS0 / 1024.
    pub ens: f64,
    /// MNS0 / 1024.
    pub mns: f64,
    /// MW0 / 1024.
    pub mw: f64,
    /// Angle unit in radians (1e-5).
    pub au: f64,
}

/// A FAPU could not be measured.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FapuError {
    /// A feature point that a unit is measured from is missing.
    #[error("cannot measure {unit}: feature point {point} is missing from the neutral face")]
    MissingPoint {
        /// Unit being measured.
        unit: &'static str,
        /// The missing point.
        point: FeaturePointId,
    },
    /// The measured distance is zero, negative or not finite.
    #[error("cannot measure {unit}: {definition} = {value} (must be positive)")]
    Degenerate {
        /// Unit being measured.
        unit: &'static str,
        /// Its definition.
        definition: &'static str,
        /// The measured distance.
        value: f64,
    },
}

impl Fapu {
    /// Size of one unit of `unit` (1.0 for `FapUnit::None`).
    pub fn size(&self, unit: FapUnit) -> f64 {
        match unit {
            FapUnit::None => 1.0,
            FapUnit::Irisd => self.irisd,
            FapUnit::Es => self.es,
            FapUnit::Ens => self.ens,
            FapUnit::Mns => self.mns,
            FapUnit::Mw => self.mw,
            FapUnit::Au => self.au,
        }
    }

    /// Measure the units on a neutral face given its 84 feature points in
    /// `featurePointsCoord` order (`None` = point absent). Coordinates are in the face frame
    /// (+x = the face's left, +y up). IRISD0 is the mean of the two eyes when both are
    /// present, else the one that is.
    pub fn from_feature_points(points: &[Option<[f32; 3]>; NUM_FEATURE_POINTS]) -> Result<Fapu, FapuError> {
        let get = |unit: &'static str, id: FeaturePointId| -> Result<[f64; 3], FapuError> {
            id.slot()
                .and_then(|s| points.get(s).copied().flatten())
                .map(|p| [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])])
                .ok_or(FapuError::MissingPoint { unit, point: id })
        };
        let positive = |unit, definition, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(value / 1024.0)
            } else {
                Err(FapuError::Degenerate { unit, definition, value })
            }
        };
        let left_iris = get("IRISD0", fp(3, 1)).and_then(|a| Ok(a[1] - get("IRISD0", fp(3, 3))?[1]));
        let right_iris = get("IRISD0", fp(3, 2)).and_then(|a| Ok(a[1] - get("IRISD0", fp(3, 4))?[1]));
        let irisd0 = match (left_iris, right_iris) {
            (Ok(l), Ok(r)) => (l + r) / 2.0,
            (Ok(l), Err(_)) => l,
            (Err(_), Ok(r)) => r,
            (Err(e), Err(_)) => return Err(e),
        };
        let es0 = get("ES0", fp(3, 5))?[0] - get("ES0", fp(3, 6))?[0];
        let ens0 = get("ENS0", fp(3, 5))?[1] - get("ENS0", fp(9, 15))?[1];
        let mns0 = get("MNS0", fp(9, 15))?[1] - get("MNS0", fp(2, 2))?[1];
        let mw0 = get("MW0", fp(8, 3))?[0] - get("MW0", fp(8, 4))?[0];
        Ok(Fapu {
            irisd: positive("IRISD0", "3.1.y - 3.3.y", irisd0)?,
            es: positive("ES0", "3.5.x - 3.6.x", es0)?,
            ens: positive("ENS0", "3.5.y - 9.15.y", ens0)?,
            mns: positive("MNS0", "9.15.y - 2.2.y", mns0)?,
            mw: positive("MW0", "8.3.x - 8.4.x", mw0)?,
            au: ANGLE_UNIT_RAD,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn face() -> [Option<[f32; 3]>; NUM_FEATURE_POINTS] {
        let mut p = [None; NUM_FEATURE_POINTS];
        let mut put = |id: FeaturePointId, v: [f32; 3]| p[id.slot().unwrap()] = Some(v);
        put(fp(3, 1), [30.0, 10.0, 0.0]);
        put(fp(3, 3), [30.0, 0.0, 0.0]);
        put(fp(3, 2), [-30.0, 10.0, 0.0]);
        put(fp(3, 4), [-30.0, 0.0, 0.0]);
        put(fp(3, 5), [32.0, 5.0, 0.0]);
        put(fp(3, 6), [-32.0, 5.0, 0.0]);
        put(fp(9, 15), [0.0, -45.0, 0.0]);
        put(fp(2, 2), [0.0, -75.0, 0.0]);
        put(fp(8, 3), [25.0, -76.0, 0.0]);
        put(fp(8, 4), [-25.0, -76.0, 0.0]);
        p
    }

    #[test]
    fn measures_every_unit() {
        let u = Fapu::from_feature_points(&face()).unwrap();
        assert_eq!(u.irisd, 10.0 / 1024.0);
        assert_eq!(u.es, 64.0 / 1024.0);
        assert_eq!(u.ens, 50.0 / 1024.0);
        assert_eq!(u.mns, 30.0 / 1024.0);
        assert_eq!(u.mw, 50.0 / 1024.0);
        assert_eq!(u.size(FapUnit::Au), 1e-5);
    }

    #[test]
    fn missing_point_is_named() {
        let mut p = face();
        p[fp(8, 3).slot().unwrap()] = None;
        let e = Fapu::from_feature_points(&p).unwrap_err();
        assert_eq!(e, FapuError::MissingPoint { unit: "MW0", point: fp(8, 3) });
        assert!(e.to_string().contains("8.3"));
    }
}
