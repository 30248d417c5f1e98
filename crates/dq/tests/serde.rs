//! With the `serde` feature, poses survive a JSON round trip bit for bit.
#![cfg(feature = "serde")]

use dq::{DualQuaternion, Quaternion};
use nalgebra::Vector3;

#[test]
fn pose_round_trips_through_json() {
    let q = DualQuaternion::from_rotation_translation_reference(
        Quaternion::from_axis_angle(Vector3::new(0.6, 0.0, 0.8), 0.7),
        Vector3::new(1.0 / 3.0, -2.5, 1e-9),
    );
    let text = serde_json::to_string(&q).expect("serializes");
    assert!(text.contains("\"r\"") && text.contains("\"w\""), "{text}");
    let back: DualQuaternion = serde_json::from_str(&text).expect("deserializes");
    assert_eq!(back, q);
}
