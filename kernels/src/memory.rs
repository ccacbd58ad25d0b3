//! Memory the OS can give us, to refuse allocations that cannot succeed before attempting them.

/// `MemAvailable` from `/proc/meminfo`, or 16 GiB where that cannot be read.
pub fn available_memory_bytes() -> u128 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|text| {
            text.lines()
                .find(|l| l.starts_with("MemAvailable:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u128>().ok())
        })
        .map(|kb| kb * 1024)
        .unwrap_or(16 << 30)
}
