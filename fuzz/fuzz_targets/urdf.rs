//! The URDF loader on any text: an error or a robot, never a panic; a robot that loads
//! loads again, the same, from the URDF it writes.
#![no_main]

use hexapod_kin::Robot;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(robot) = Robot::from_urdf_str(text) {
        let again = Robot::from_urdf_str(robot.urdf()).expect("a robot's own URDF loads");
        assert_eq!(again.total_mass(), robot.total_mass());
    }
});
