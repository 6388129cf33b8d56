//! A simulation state's bytes (`SimState::from_bytes`) on any input: an error or a state,
//! never a panic, and `validate` answers on it; a state read back writes the same bytes' state
//! again.
#![no_main]

use hexapod_sim::SimState;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(state) = SimState::from_bytes(data) {
        // Whether it can be simulated is `validate`'s answer (`set_state` asks it): an answer,
        // not a panic.
        let _ = state.validate();
        let again = SimState::from_bytes(&state.to_bytes()).expect("a state's own bytes read");
        assert_eq!(again.to_bytes(), state.to_bytes());
    }
});
