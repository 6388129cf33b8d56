//! A simulation state's bytes (`SimState::from_bytes`) on any input: an error or a valid
//! state, never a panic; a state read back writes the same bytes' state again.
#![no_main]

use hexapod_sim::SimState;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(state) = SimState::from_bytes(data) {
        state
            .validate()
            .expect("from_bytes returns only valid states");
        let again = SimState::from_bytes(&state.to_bytes()).expect("a state's own bytes read");
        assert_eq!(again.to_bytes(), state.to_bytes());
    }
});
