//! The MCAP log reader on any bytes: an error or a log, never a panic nor an allocation
//! beyond the reader's limit of the input's size (libFuzzer's -rss_limit_mb and
//! -malloc_limit_mb catch one).
#![no_main]

use hexapod_sim::log::reader::{FIELDS, read_log_from};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut file = std::io::Cursor::new(data);
    if let Ok(log) = read_log_from(&mut file, data.len() as u64, "fuzz.mcap") {
        // Every column holds one row of its field's shape per time.
        let series = log.series();
        for (column, (name, _, shape, _)) in series.columns.iter().zip(FIELDS) {
            let row: usize = shape.iter().product();
            assert_eq!(column.len(), series.time.len() * row, "{name}");
        }
    }
});
